/* Docking and undocking: bodies attached rigidly propagate as one composite
 * (paper, section 3: "new bodies may be created by vehicles docking or
 * undocking from each other").
 *
 * A composite is hidden state from a pool sized at link: its CG position and
 * velocity in the members' Tstate frame, and the attitude and rate of its
 * axes, which are those of the carrier (the first member with a rotational
 * state, the target preferred).  Each member keeps its rows: its state is
 * derived every step from the composite and its fixed offset and relative
 * attitude.  Building a composite conserves linear and angular momentum;
 * splitting one gives each part the rigid motion it had. */
#include "internal.h"
#include <math.h>
#include <string.h>

#define TR(sim, k, s) ((sim)->tring[k] + (size_t)(s) * GMS_TS)
#define RR(sim, k, s) ((sim)->rring[k] + (size_t)(s) * GMS_RS)

int gms_body_attached_to(const gms_sim *sim, int a)
{
    if (a < 0 || a >= sim->nbody || sim->body[a].composite < 0) return -1;
    const gms_composite *c = &sim->comps[sim->body[a].composite];
    return c->member[0] == a ? -1 : c->member[0];
}

/* rotation R<-T between a member's Tstate and Quat frames (constant; the
 * relation may be a generated transform, valid once evaluated) */
static void tq_rot(gms_sim *sim, int b, double M_RT[9])
{
    const gms_body_rec *br = &sim->body[b];
    const gms_xf *x = br->xf_tq >= 0 ? gms_xform_eval(sim, br->xf_tq, gms_sim_time(sim)) : NULL;
    if (x) gms_m3_copy(M_RT, x->M);
    else gms_m3_identity(M_RT);
}

/* Member states from the composite state (r,v in T; q = Q_CR, w in C). */
static void derive_member(gms_sim *sim, const gms_composite *c, int k, const double *cT, const double *cR,
                          double *mT, double *mR)
{
    int b = c->member[k];
    double M_RT[9], C_CR[9], rho_R[3], rho_T[3], wxr[3], w_R[3];
    tq_rot(sim, c->member[0], M_RT);
    if (cR) {
        gms_q_to_m3(C_CR, cR);
        gms_m3_tvec(rho_R, C_CR, c->rho[k]);
        gms_m3_tvec(w_R, C_CR, cR + 4);
    } else {
        gms_v3_copy(rho_R, c->rho[k]);
        memset(w_R, 0, sizeof w_R);
    }
    gms_m3_tvec(rho_T, M_RT, rho_R);
    gms_v3_cross(wxr, w_R, rho_R);
    double vrel_T[3];
    gms_m3_tvec(vrel_T, M_RT, wxr);
    if (mT) {
        gms_v3_add(mT, cT, rho_T);
        gms_v3_add(mT + 3, cT + 3, vrel_T);
    }
    if (mR && cR && sim->body[b].rslot >= 0) {
        /* Q_iR = Q_iC (x) Q_CR, w_i = R_iC w_C */
        double qi[4], Mi[9];
        gms_q_mul(qi, c->qrel[k], cR);
        gms_q_normalize(mR, qi);
        gms_q_to_m3(Mi, c->qrel[k]);
        gms_m3_vec(mR + 4, Mi, cR + 4);
    }
}

/* Composite derivative: gravity at the composite CG plus the members'
 * forces; moments of the members' forces about the composite CG. */
static int deriv_composite(gms_sim *sim, int ci, double t, const double *yT, const double *yR, double *kT,
                           double *kR)
{
    gms_composite *c = &sim->comps[ci];
    double F[3] = {0, 0, 0}, Mc[3] = {0, 0, 0};
    double M_RT[9], C_CR[9];
    int rc;
    tq_rot(sim, c->member[0], M_RT);
    if (yR) gms_q_to_m3(C_CR, yR);
    for (int k = 0; k < c->n; k++) {
        int b = c->member[k];
        gms_body_rec *br = &sim->body[b];
        double mT[6], mR[7];
        derive_member(sim, c, k, yT, yR, mT, yR ? mR : NULL);
        if (br->rslot >= 0 && yR) gms_body_push_attitude_(sim, b, mT, mR, t);
        if (!(br->mass > 0) || (br->fvect < 0 && br->mvect < 0)) continue;
        double FT[3], MR[3];
        if ((rc = gms_comp_sum_forces_(sim, b, t, FT, MR))) return rc;
        gms_v3_add(F, F, FT);
        if (yR) {
            /* member moment (member axes) into composite axes, plus rho x F */
            double Mi[9], m1[3], fR[3], fC[3], rxf[3];
            if (br->rslot >= 0) {
                gms_q_to_m3(Mi, c->qrel[k]);
                gms_m3_tvec(m1, Mi, MR);
                gms_v3_add(Mc, Mc, m1);
            }
            gms_m3_vec(fR, M_RT, FT);
            gms_m3_vec(fC, C_CR, fR);
            gms_v3_cross(rxf, c->rho[k], fC);
            gms_v3_add(Mc, Mc, rxf);
        }
    }
    if (yT) {
        double a[3] = {0, 0, 0};
        int b0 = c->member[0];
        if (sim->grav_on && sim->body[b0].xf_grav >= 0) {
            const gms_xf *g = gms_xform_eval(sim, sim->body[b0].xf_grav, t);
            if (!g) return GMS_ERUN;
            gms_gravity_T_(sim, g, yT, a);
        }
        double ae[3] = {0, 0, 0};
        if (c->mass > 0) gms_v3_scale(ae, F, 1.0 / c->mass);
        gms_v3_copy(kT, yT + 3);
        gms_v3_add(kT + 3, a, ae);
        gms_v3_copy(kT + 6, ae);
        if (!gms_finite_n_(kT, 9)) return gms_err_(sim, GMS_ERUN, "t=%.17g: docked stack of \"%s\": non-finite acceleration",
                                                   t, gms_body_name(sim, c->member[0]));
    }
    if (yR) {
        gms_q_deriv(kR, yR, yR + 4);
        if (c->mass > 0 && c->rot_massive) {
            double Jw[3], wxJw[3], rhs[3];
            gms_m3_vec(Jw, c->J, yR + 4);
            gms_v3_cross(wxJw, yR + 4, Jw);
            gms_v3_sub(rhs, Mc, wxJw);
            gms_m3_vec(kR + 4, c->Jinv, rhs);
            gms_m3_vec(kR + 7, c->Jinv, Mc);
        } else {
            memset(kR + 4, 0, 6 * sizeof *kR);
        }
    }
    return 0;
}

static void comp_prop(gms_sim *sim, int ci, gms_prop *p)
{
    gms_composite *c = &sim->comps[ci];
    p->tslot = c->tslot;
    p->rslot = c->rslot;
    p->tmethod = c->tmethod;
    p->wmethod = c->wmethod;
    p->qmethod = c->qmethod;
    p->deriv = deriv_composite;
    p->id = ci;
    p->composite = 1;
}

/* Write every member's derived state into ring entry k and push their
 * attitudes at time t. */
static void write_members(gms_sim *sim, gms_composite *c, int k, double t)
{
    const double *cT = TR(sim, k, c->tslot);
    const double *cR = c->rslot >= 0 ? RR(sim, k, c->rslot) : NULL;
    for (int i = 0; i < c->n; i++) {
        int b = c->member[i];
        gms_body_rec *br = &sim->body[b];
        double *mT = TR(sim, k, br->tslot);
        double *mR = br->rslot >= 0 ? RR(sim, k, br->rslot) : NULL;
        derive_member(sim, c, i, cT, cR, mT, mR);
        if (mR) gms_body_push_attitude_(sim, b, mT, mR, t);
    }
}

int gms_composite_advance_(gms_sim *sim, int b, double t, double h)
{
    int ci = sim->body[b].composite;
    gms_composite *c = &sim->comps[ci];
    if (c->lead != b) return 0;   /* propagated once, at its lead member */
    gms_prop p;
    comp_prop(sim, ci, &p);
    int rc;
    int multi = c->tmethod == GMS_INTEG_COWELL || (c->rslot >= 0 && (c->wmethod == GMS_INTEG_COWELL ||
                                                                    c->qmethod == GMS_INTEG_COWELL));
    if (multi && sim->step - c->hist_base + 1 < GMS_COWELL_K) {
        if ((rc = gms_integ_start_prop_(sim, &p))) return rc;
        c->hist_base = sim->step - (GMS_COWELL_K - 1);
    }
    double *T1 = TR(sim, GMS_RING - 1, c->tslot);
    double *R1 = c->rslot >= 0 ? RR(sim, GMS_RING - 1, c->rslot) : NULL;
    if ((rc = gms_integ_advance_(sim, &p, t, h, T1, R1, 1))) return rc;
    write_members(sim, c, GMS_RING - 1, t + h);
    return 0;
}

/* Build composite ci from members' current states (ring[0]). */
static int build(gms_sim *sim, int ci)
{
    gms_composite *c = &sim->comps[ci];
    double t = gms_sim_time(sim);
    int car = -1;
    for (int k = 0; k < c->n; k++)
        if (sim->body[c->member[k]].rslot >= 0) {
            car = c->member[k];
            break;
        }
    c->carrier = car;
    int b0 = c->member[0];
    double M_RT[9];
    tq_rot(sim, b0, M_RT);
    /* mass and CG */
    double m = 0, r[3] = {0, 0, 0}, v[3] = {0, 0, 0};
    for (int k = 0; k < c->n; k++) {
        const gms_body_rec *br = &sim->body[c->member[k]];
        const double *s = TR(sim, 0, br->tslot);
        m += br->mass;
        gms_v3_axpy(r, r, br->mass, s);
        gms_v3_axpy(v, v, br->mass, s + 3);
    }
    if (m > 0) {
        gms_v3_scale(r, r, 1.0 / m);
        gms_v3_scale(v, v, 1.0 / m);
    } else {
        /* massless stack: it moves with the lead member */
        const double *s = TR(sim, 0, sim->body[b0].tslot);
        gms_v3_copy(r, s);
        gms_v3_copy(v, s + 3);
    }
    c->mass = m;
    double *cT = TR(sim, 0, c->tslot);
    memset(cT, 0, GMS_TS * sizeof *cT);
    gms_v3_copy(cT, r);
    gms_v3_copy(cT + 3, v);
    /* axes: the carrier's; offsets and relative attitudes */
    double Q_CR[4] = {1, 0, 0, 0}, C_CR[9];
    if (car >= 0) gms_q_copy(Q_CR, RR(sim, 0, sim->body[car].rslot));
    gms_q_to_m3(C_CR, Q_CR);
    double J[9] = {0}, H_R[3] = {0, 0, 0};
    for (int k = 0; k < c->n; k++) {
        const gms_body_rec *br = &sim->body[c->member[k]];
        const double *s = TR(sim, 0, br->tslot);
        double d_T[3], d_R[3], rho[3], dv_T[3], dv_R[3], hc[3];
        gms_v3_sub(d_T, s, r);
        gms_m3_vec(d_R, M_RT, d_T);
        gms_m3_vec(rho, C_CR, d_R);
        gms_v3_copy(c->rho[k], rho);
        gms_v3_sub(dv_T, s + 3, v);
        gms_m3_vec(dv_R, M_RT, dv_T);
        gms_v3_cross(hc, d_R, dv_R);
        gms_v3_axpy(H_R, H_R, br->mass, hc);
        double d2 = gms_v3_dot(rho, rho);
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) J[3 * i + j] += br->mass * ((i == j ? d2 : 0) - rho[i] * rho[j]);
        if (br->rslot >= 0) {
            const double *q = RR(sim, 0, br->rslot);
            double qc[4], Mi[9], Ji[9], T9[9], JiC[9], Jw[3], h_R[3];
            /* Q_iC = Q_iR (x) Q_CR* */
            double qcr[4];
            gms_q_conj(qcr, Q_CR);
            gms_q_mul(qc, q, qcr);
            gms_q_normalize(c->qrel[k], qc);
            if (br->mass > 0) {
                gms_q_to_m3(Mi, c->qrel[k]);   /* i <- C */
                gms_m3_copy(Ji, br->Jr);
                gms_m3_tmul(T9, Mi, Ji);
                gms_m3_mul(JiC, T9, Mi);     /* R_Ci Ji R_Ci^T */
                for (int e = 0; e < 9; e++) J[e] += JiC[e];
                /* own spin angular momentum, in R */
                double Mq[9];
                gms_q_to_m3(Mq, q);
                gms_m3_vec(Jw, Ji, q + 4);
                gms_m3_tvec(h_R, Mq, Jw);
                gms_v3_add(H_R, H_R, h_R);
            }
        } else {
            gms_q_identity(c->qrel[k]);
        }
    }
    gms_m3_copy(c->J, J);
    c->rot_massive = m > 0 && gms_m3_inverse(c->Jinv, J) && gms_m3_det(J) > 1e-12 * pow(J[0] + J[4] + J[8], 3);
    if (c->rslot >= 0) {
        double *cR = RR(sim, 0, c->rslot);
        memset(cR, 0, GMS_RS * sizeof *cR);
        gms_q_copy(cR, Q_CR);
        if (c->rot_massive) {
            double H_C[3];
            gms_m3_vec(H_C, C_CR, H_R);
            gms_m3_vec(cR + 4, c->Jinv, H_C);
        } else if (car >= 0) {
            gms_v3_copy(cR + 4, RR(sim, 0, sim->body[car].rslot) + 4);
        }
    }
    if (car < 0) c->rslot = -1;
    c->hist_base = sim->step;
    /* members take the rigid motion from now on */
    write_members(sim, c, 0, t);
    sim->order_dirty = 1;
    return 0;
}

static int alloc_composite(gms_sim *sim)
{
    for (int i = 0; i < sim->ncompo_cap; i++)
        if (!sim->comps[i].in_use) return i;
    return gms_err_(sim, GMS_ERUN, "too many docked stacks at once (CompositeMax = %d)", sim->ncompo_cap);
}

int gms_body_attach(gms_sim *sim, int a, int b)
{
    if (!sim->linked) return gms_err_(sim, GMS_EINPUT, "attach needs a linked simulation");
    if (a < 0 || a >= sim->nbody || b < 0 || b >= sim->nbody) return gms_err_(sim, GMS_EINPUT, "bad body id");
    if (a == b) return gms_err_(sim, GMS_EINPUT, "a body cannot be attached to itself");
    gms_body_rec *ba = &sim->body[a], *bb = &sim->body[b];
    if (ba->composite >= 0)
        return gms_err_(sim, GMS_EINPUT, "body \"%s\" is already attached", gms_body_name(sim, a));
    if (ba->tslot < 0 || bb->tslot < 0 || ba->tframe != bb->tframe)
        return gms_err_(sim, GMS_EINPUT, "attach \"%s\" to \"%s\": both need translational states in the same frame",
                        gms_body_name(sim, a), gms_body_name(sim, b));
    if (ba->rslot >= 0 && bb->rslot >= 0 && ba->qframe != bb->qframe)
        return gms_err_(sim, GMS_EINPUT, "attach \"%s\" to \"%s\": quaternion frames differ",
                        gms_body_name(sim, a), gms_body_name(sim, b));
    int ci = bb->composite;
    if (ci < 0) {
        ci = alloc_composite(sim);
        if (ci < 0) return ci;
        gms_composite *c = &sim->comps[ci];
        memset(c, 0, sizeof *c);
        c->in_use = 1;
        c->n = 1;
        c->member[0] = b;
        c->lead = b;
        c->tslot = sim->ntslot + ci;
        c->rslot = sim->nrslot + ci;
        c->tmethod = bb->tmethod;
        c->wmethod = bb->rslot >= 0 ? bb->wmethod : ba->wmethod;
        c->qmethod = bb->rslot >= 0 ? bb->qmethod : ba->qmethod;
        bb->composite = ci;
    }
    gms_composite *c = &sim->comps[ci];
    if (c->n == GMS_COMPOSITE_MEMBERS)
        return gms_err_(sim, GMS_ERUN, "a docked stack holds at most %d bodies", GMS_COMPOSITE_MEMBERS);
    if (c->rslot < 0 && ba->rslot >= 0) c->rslot = sim->nrslot + ci;
    if (bb->rslot < 0 && ba->rslot >= 0) {
        c->wmethod = ba->wmethod;
        c->qmethod = ba->qmethod;
    }
    c->member[c->n] = a;
    c->parent0[c->n] = ba->parent;
    c->n++;
    ba->composite = ci;
    int rc = gms_body_relink(sim, a, b);
    if (rc) return rc;
    return build(sim, ci);
}

int gms_body_detach(gms_sim *sim, int a)
{
    if (a < 0 || a >= sim->nbody) return gms_err_(sim, GMS_EINPUT, "bad body id");
    gms_body_rec *ba = &sim->body[a];
    if (ba->composite < 0) return gms_err_(sim, GMS_EINPUT, "body \"%s\" is not attached", gms_body_name(sim, a));
    gms_composite *c = &sim->comps[ba->composite];
    int k = 0;
    while (k < c->n && c->member[k] != a) k++;
    if (k == 0)
        return gms_err_(sim, GMS_EINPUT, "body \"%s\" is the base of its stack; detach the bodies attached to it",
                        gms_body_name(sim, a));
    /* members already carry their rigid-motion states (ring[0]) */
    int parent = c->parent0[k];
    for (int i = k; i + 1 < c->n; i++) {
        c->member[i] = c->member[i + 1];
        c->parent0[i] = c->parent0[i + 1];
        gms_v3_copy(c->rho[i], c->rho[i + 1]);
        gms_q_copy(c->qrel[i], c->qrel[i + 1]);
    }
    c->n--;
    ba->composite = -1;
    ba->hist_base = sim->step;
    int rc = gms_body_relink(sim, a, parent >= -1 ? parent : GMS_ROOT);
    if (rc) return rc;
    if (c->n == 1) {
        sim->body[c->member[0]].composite = -1;
        sim->body[c->member[0]].hist_base = sim->step;
        c->in_use = 0;
        sim->order_dirty = 1;
        return 0;
    }
    return build(sim, (int)(c - sim->comps));
}
