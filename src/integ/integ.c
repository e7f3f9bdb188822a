/* State propagation (paper, section 4).
 *
 * Every method is written on the same four canonical stages:
 *   S0 at t (the current state), S1 and S2 at t + h/2, S3 at t + h.
 * rectangular uses S0; trapezoidal (Heun) S0 and S3; RK4 all four; Cowell
 * (a PECE multistep pair) S0 and S3.  A body's translation, angular rate
 * and quaternion choose their methods independently: the body is evaluated
 * at the union of the stages its methods need, and a group whose method has
 * no such stage supplies its Euler prediction there.
 *
 * All methods keep the same ring of previous states (GMS_RING entries of
 * state and derivative).  Each entry also records, per group, the order of
 * the method whose step made it (a tag after the slots of each ring array,
 * so it rotates with the entry): the states of a low-order method are no
 * valid history for a high-order one, so a switch into a multistep method
 * rebuilds the history of each group whose newest entries were made by a
 * lower-order method (or are too few).  Multistep histories are started by
 * integrating backwards from the current state: RK4 with substeps by
 * default, or the paper's single first-order step with -h. */
#include "internal.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#define S0 1
#define S1 2
#define S2 4
#define S3 8

const gms_method_desc gms_methods_[GMS_INTEG_COUNT] = {
    {"rectangular", 1, S0, 0},
    {"trapezoidal", 2, S0 | S3, 0},
    {"RK4", 4, S0 | S1 | S2 | S3, 0},
    {"Cowell", GMS_COWELL_K, S0 | S3, GMS_COWELL_K},
};

/* Adams-Bashforth / Adams-Moulton and Stoermer / Cowell coefficients for
 * GMS_COWELL_K = 6 points, exact rationals (derived from the moment
 * conditions; docs/conventions.md). ab, st: f_n ... f_{n-5};
 * am, co: f_{n+1} ... f_{n-4}. */
static const double AB[6] = {4277 / 1440., -2641 / 480., 4991 / 720., -3649 / 720., 959 / 480., -95 / 288.};
static const double AM[6] = {95 / 288., 1427 / 1440., -133 / 240., 241 / 720., -173 / 1440., 3 / 160.};
static const double ST[6] = {317 / 240., -133 / 120., 187 / 120., -23 / 20., 109 / 240., -3 / 40.};
static const double CO[6] = {3 / 40., 209 / 240., 1 / 60., 7 / 120., -1 / 40., 1 / 240.};

int gms_integ_find(const char *name)
{
    if (!name) return -1;
    for (int i = 0; i < GMS_INTEG_COUNT; i++)
        if (strcasecmp(name, gms_methods_[i].name) == 0) return i;
    if (strcasecmp(name, "Euler") == 0) return GMS_INTEG_RECTANGULAR;
    if (strcasecmp(name, "Heun") == 0) return GMS_INTEG_TRAPEZOIDAL;
    return -1;
}

const char *gms_integ_name(int m) { return (m >= 0 && m < GMS_INTEG_COUNT) ? gms_methods_[m].name : "none"; }
int gms_integ_order(int m) { return (m >= 0 && m < GMS_INTEG_COUNT) ? gms_methods_[m].order : 0; }

#define TR(sim, k, s) ((sim)->tring[k] + (size_t)(s) * GMS_TS)
#define RR(sim, k, s) ((sim)->rring[k] + (size_t)(s) * GMS_RS)

/* Producer tags of ring entry k: after the tslot_cap translational slots
 * of each ring array one tag per slot, after the rotational slots two (rate,
 * quaternion).  A tag is the order of the method whose step made the entry,
 * TAG_START for an entry of the backward start, 0 for none (calloc). */
#define TAG_START 100.0
#define TTAG_AT(sim, s) ((size_t)(sim)->tslot_cap * GMS_TS + (size_t)(s))
#define WTAG_AT(sim, s) ((size_t)(sim)->rslot_cap * GMS_RS + 2 * (size_t)(s))
#define TTAG(sim, k, s) ((sim)->tring[k][TTAG_AT(sim, s)])
#define WTAG(sim, k, s) ((sim)->rring[k][WTAG_AT(sim, s)])
#define QTAG(sim, k, s) ((sim)->rring[k][WTAG_AT(sim, s) + 1])
enum { G_T = 1, G_W = 2, G_Q = 4 };   /* state groups */

static const double C_STAGE[4] = {0.0, 0.5, 0.5, 1.0};

/* ---------------------------------------------------- stage formulas */
/* group value at stage s (1..3) from y0 and the derivatives so far;
 * hk[j] is the derivative j steps back (hk[0] = k[0]) for Cowell */
static inline void grp_stage(int m, int s, int n, double h, const double *y0, double k[4][10],
                             double *ys, const double *const *hk)
{
    int i;
    if (m == GMS_INTEG_RK4) {
        const double *kk = k[s - 1];
        double c = s == 3 ? h : 0.5 * h;
        for (i = 0; i < n; i++) ys[i] = y0[i] + c * kk[i];
    } else if (m == GMS_INTEG_COWELL && s == 3) {
        for (i = 0; i < n; i++) {
            double acc = 0;
            for (int j = 0; j < GMS_COWELL_K; j++) acc += AB[j] * hk[j][i];
            ys[i] = y0[i] + h * acc;
        }
    } else {
        double c = s == 3 ? h : 0.5 * h;
        for (i = 0; i < n; i++) ys[i] = y0[i] + c * k[0][i];
    }
}

static inline void grp_final(int m, int n, double h, const double *y0, double k[4][10], double *y1,
                             const double *const *hk)
{
    int i;
    switch (m) {
    case GMS_INTEG_RK4:
        for (i = 0; i < n; i++) y1[i] = y0[i] + h / 6 * (k[0][i] + 2 * k[1][i] + 2 * k[2][i] + k[3][i]);
        break;
    case GMS_INTEG_TRAPEZOIDAL:
        for (i = 0; i < n; i++) y1[i] = y0[i] + 0.5 * h * (k[0][i] + k[3][i]);
        break;
    case GMS_INTEG_COWELL:
        for (i = 0; i < n; i++) {
            double acc = AM[0] * k[3][i];
            for (int j = 1; j < GMS_COWELL_K; j++) acc += AM[j] * hk[j - 1][i];
            y1[i] = y0[i] + h * acc;
        }
        break;
    default:
        for (i = 0; i < n; i++) y1[i] = y0[i] + h * k[0][i];
    }
}

/* Stoermer predictor / Cowell corrector for position from the
 * accelerations; r_{n+1} = 2 r_n - r_{n-1} + h^2 sum(...) */
static inline void stoermer(double h, const double *r0, const double *rm1, const double *const *ha,
                            const double *anew, const double *ext, double *r1)
{
    for (int i = 0; i < 3; i++) {
        double acc = ext ? ext[i] : 0;   /* mean external acceleration over the two steps */
        if (anew) {
            acc += CO[0] * anew[i];
            for (int j = 1; j < GMS_COWELL_K; j++) acc += CO[j] * ha[j - 1][i];
        } else {
            for (int j = 0; j < GMS_COWELL_K; j++) acc += ST[j] * ha[j][i];
        }
        r1[i] = 2 * r0[i] - rm1[i] + h * h * acc;
    }
}

/* ---------------------------------------------------- derivatives */
void gms_gravity_T_(gms_sim *sim, const gms_xf *g, const double r[3], double a[3])
{
    double rg[3], ag[3];
    gms_xf_point(g, r, rg);
    gms_gravity_accel(sim, rg, ag);
    gms_m3_tvec(a, g->M, ag);
}

int gms_integ_fault_(gms_sim *sim, double t, int b, const char *what)
{
    return gms_err_(sim, GMS_ERUN, "t=%.17g: body \"%s\": non-finite %s", t, gms_body_name(sim, b), what);
}

int gms_finite_n_(const double *v, int n)
{
    double s = 0;
    for (int i = 0; i < n; i++) s += v[i] * 0.0;
    return s == 0.0;   /* NaN or Inf anywhere makes s NaN */
}

/* Derivative of a generic body at time t and stage state (yT = r,v;
 * yR = q,w).  kT = (v, a, a_ext), kR = (qd, wd, wd_ext): the parts due to
 * the components' forces and moments, which are constant over a step, are
 * also given alone so multistep methods can keep them out of their
 * (smooth) history and apply them impulse-exact. */
static int deriv_body(gms_sim *sim, int b, double t, const double *yT, const double *yR, double *kT,
                      double *kR)
{
    gms_body_rec *br = &sim->body[b];
    int rc;
    if (yR) gms_body_push_attitude_(sim, b, yT, yR, t);
    for (int i = 0; i < br->nstage; i++) {
        gms_model *m = sim->model[br->stage_models[i]];
        if ((rc = m->cls->stage(m, b, t))) return rc;
    }
    double FT[3] = {0, 0, 0}, MR[3] = {0, 0, 0};
    int massive = br->mass > 0;
    if (massive && (br->fvect >= 0 || br->mvect >= 0)) {
        if ((rc = gms_comp_sum_forces_(sim, b, t, FT, MR))) return rc;
    }
    if (yT) {
        gms_v3_copy(kT, yT + 3);
        double a[3] = {0, 0, 0};
        if (sim->grav_on && br->xf_grav >= 0) {
            const gms_xf *g = gms_xform_eval(sim, br->xf_grav, t);
            if (!g) return GMS_ERUN;
            gms_gravity_T_(sim, g, yT, a);
        }
        double ae[3] = {0, 0, 0};
        if (massive) gms_v3_scale(ae, FT, 1.0 / br->mass);
        gms_v3_add(kT + 3, a, ae);
        gms_v3_copy(kT + 6, ae);
        if (!gms_finite_n_(kT, 9)) return gms_integ_fault_(sim, t, b, "acceleration");
    }
    if (yR) {
        gms_q_deriv(kR, yR, yR + 4);
        if (massive) {
            /* Euler's equations: J wd = M - w x J w */
            double Jw[3], wxJw[3], rhs[3];
            gms_m3_vec(Jw, br->Jr, yR + 4);
            gms_v3_cross(wxJw, yR + 4, Jw);
            gms_v3_sub(rhs, MR, wxJw);
            gms_m3_vec(kR + 4, br->Jrinv, rhs);
            gms_m3_vec(kR + 7, br->Jrinv, MR);
        } else {
            memset(kR + 4, 0, 6 * sizeof *kR);   /* particle: constant rate */
        }
        if (!gms_finite_n_(kR, 10)) return gms_integ_fault_(sim, t, b, "angular acceleration");
    }
    return 0;
}

/* ---------------------------------------------------- one body */
static int needs_history(const gms_body_rec *br)
{
    return (br->tslot >= 0 && gms_methods_[br->tmethod].multistep) ||
           (br->rslot >= 0 && (gms_methods_[br->wmethod].multistep || gms_methods_[br->qmethod].multistep));
}

/* ---------------------------------------------------- history validity */
/* The K - 1 steps between a group's K newest entries were all taken by a
 * method of at least the given order, or made by the backward start. */
static int hist_at_least(double *const *ring, size_t tag, int K, int order)
{
    for (int j = 0; j + 1 < K; j++)
        if (ring[j][tag] < order) return 0;
    return 1;
}

static int hist_valid(double *const *ring, size_t tag, int m)
{
    return hist_at_least(ring, tag, gms_methods_[m].multistep, gms_methods_[m].order);
}

/* The groups whose method needs a history they lack.  The smooth
 * derivatives of translation and rate depend on their own group only; the
 * quaternion's on the rate as well, so its history also needs rate entries
 * as good as the rate's method now is (up to the quaternion's order): after
 * the rate leaves rectangular, quaternion derivatives computed from the
 * rectangular rates are no history either. */
static int stale_groups(const gms_sim *sim, const gms_prop *p)
{
    int g = 0;
    if (p->tslot >= 0 && !hist_valid(sim->tring, TTAG_AT(sim, p->tslot), p->tmethod)) g |= G_T;
    if (p->rslot >= 0) {
        size_t w = WTAG_AT(sim, p->rslot);
        const gms_method_desc *wm = &gms_methods_[p->wmethod], *qm = &gms_methods_[p->qmethod];
        if (!hist_valid(sim->rring, w, p->wmethod)) g |= G_W;
        if (!hist_valid(sim->rring, w + 1, p->qmethod) ||
            !hist_at_least(sim->rring, w, qm->multistep, wm->order < qm->order ? wm->order : qm->order))
            g |= G_Q;
    }
    return g;
}

/* Rebuild the stale groups' histories by the backward start from the
 * current state.  The start integrates the whole state, so the groups whose
 * history is valid get theirs back: a switch of one group leaves the
 * others alone. */
static int rebuild_history(gms_sim *sim, const gms_prop *p, int stale)
{
    enum { K = GMS_COWELL_K };
    double keepT[K][GMS_TS], keepR[K][GMS_RS], tagT[K], tagW[K], tagQ[K];
    const int kt = p->tslot >= 0 && !(stale & G_T);
    const int kw = p->rslot >= 0 && !(stale & G_W), kq = p->rslot >= 0 && !(stale & G_Q);
    for (int j = 0; j < K; j++) {
        if (kt) {
            memcpy(keepT[j], TR(sim, j, p->tslot), sizeof keepT[j]);
            tagT[j] = TTAG(sim, j, p->tslot);
        }
        if (kw || kq) {
            memcpy(keepR[j], RR(sim, j, p->rslot), sizeof keepR[j]);
            tagW[j] = WTAG(sim, j, p->rslot);
            tagQ[j] = QTAG(sim, j, p->rslot);
        }
    }
    int rc = gms_integ_start_prop_(sim, p);
    if (rc) return rc;
    for (int j = 0; j < K; j++) {
        if (kt) {
            memcpy(TR(sim, j, p->tslot), keepT[j], sizeof keepT[j]);
            TTAG(sim, j, p->tslot) = tagT[j];
        }
        double *R = p->rslot >= 0 ? RR(sim, j, p->rslot) : NULL;
        if (kw) {   /* w[3] at 4, its derivative at 11 */
            memcpy(R + 4, keepR[j] + 4, 3 * sizeof(double));
            memcpy(R + 11, keepR[j] + 11, 3 * sizeof(double));
            WTAG(sim, j, p->rslot) = tagW[j];
        }
        if (kq) {   /* q[4] at 0, its derivative at 7 */
            memcpy(R, keepR[j], 4 * sizeof(double));
            memcpy(R + 7, keepR[j] + 7, 4 * sizeof(double));
            QTAG(sim, j, p->rslot) = tagQ[j];
        }
    }
    return 0;
}

/* One step of a propagated state from t to t+h (h may be negative: the
 * backward start).  Reads ring[0], writes the new state to outT/outR and
 * the S0 derivative into ring[0]. */
/* the message names the body (or the stack) only when there is a fault */
static int prop_fault(gms_sim *sim, const gms_prop *p, double t, const char *what)
{
    if (p->composite)
        return gms_err_(sim, GMS_ERUN, "t=%.17g: docked stack of \"%s\": non-finite %s", t,
                        gms_body_name(sim, sim->comps[p->id].member[0]), what);
    return gms_integ_fault_(sim, t, p->id, what);
}

int gms_integ_advance_(gms_sim *sim, const gms_prop *p, double t, double h, double *outT, double *outR,
                       int use_hist)
{
    double *T0 = p->tslot >= 0 ? TR(sim, 0, p->tslot) : NULL;
    double *R0 = p->rslot >= 0 ? RR(sim, 0, p->rslot) : NULL;
    double kT[4][10], kq[4][10], kw[4][10], kR[10], eT[4][3], eW[4][3];
    double yT[6], yR[7];
    const double *hT[GMS_COWELL_K] = {0}, *hq[GMS_COWELL_K] = {0}, *hw[GMS_COWELL_K] = {0};
    int tm = p->tmethod, wm = p->wmethod, qm = p->qmethod;
    int rc;
    if (use_hist) {
        /* after a switch into a multistep method, a history it can use */
        int stale = stale_groups(sim, p);
        if (stale && (rc = rebuild_history(sim, p, stale))) return rc;
    } else {
        /* backward start and explicit sub-stepping use RK4 or Euler */
        tm = wm = qm = (sim->paper_start ? GMS_INTEG_RECTANGULAR : GMS_INTEG_RK4);
    }
    const int tc = tm == GMS_INTEG_COWELL, wc = wm == GMS_INTEG_COWELL;
    /* The Stoermer recursion r+ = 2 r - r- + h^2 sum(...) spans two steps:
     * the external (piecewise constant) acceleration adds h^2/2 (A- + A)
     * to it, A- being that of the previous step.  Every step leaves its A
     * in the acceleration slot of the state it produces (outT + 6), which
     * holds it until the S0 evaluation below replaces it with the smooth
     * acceleration of the history. */
    double aprev[3] = {0, 0, 0};
    if (T0 && tc) gms_v3_copy(aprev, T0 + 6);
    int mask = S0;
    if (T0) mask |= gms_methods_[tm].stages;
    if (R0) mask |= gms_methods_[wm].stages | gms_methods_[qm].stages;
    double vk[4][10];   /* velocity-group derivatives: a (smooth part for Cowell) */
    for (int s = 0; s <= 3; s++) {
        if (!(mask & (1 << s))) continue;
        double ts = t + C_STAGE[s] * h;
        if (s > 0) {
            if (T0) {
                if (tc && s == 3) {
                    /* predictor on the smooth history, plus the step's
                     * constant external acceleration */
                    double e2[3];
                    gms_v3_add(e2, aprev, eT[0]);
                    gms_v3_scale(e2, e2, 0.5);
                    stoermer(h, T0, TR(sim, 1, p->tslot), hT, NULL, e2, yT);
                    grp_stage(tm, s, 3, h, T0 + 3, vk, yT + 3, hT);
                    gms_v3_axpy(yT + 3, yT + 3, h, eT[0]);
                } else {
                    grp_stage(tm, s, 6, h, T0, kT, yT, NULL);
                }
            }
            if (R0) {
                grp_stage(qm, s, 4, h, R0, kq, yR, hq);
                grp_stage(wm, s, 3, h, R0 + 4, kw, yR + 4, hw);
                if (wc && s == 3) gms_v3_axpy(yR + 4, yR + 4, h, eW[0]);
                gms_q_normalize(yR, yR);
            }
        }
        const double *sT = s ? yT : T0, *sR = s ? yR : R0;
        if ((rc = p->deriv(sim, p->id, ts, T0 ? sT : NULL, R0 ? sR : NULL, T0 ? kT[s] : NULL, R0 ? kR : NULL)))
            return rc;
        if (T0) {
            gms_v3_copy(eT[s], kT[s] + 6);
            if (tc) gms_v3_sub(vk[s], kT[s] + 3, kT[s] + 6);
            else gms_v3_copy(vk[s], kT[s] + 3);
        }
        if (R0) {
            memcpy(kq[s], kR, 4 * sizeof(double));
            gms_v3_copy(eW[s], kR + 7);
            if (wc) gms_v3_sub(kw[s], kR + 4, kR + 7);
            else gms_v3_copy(kw[s], kR + 4);
        }
        if (s == 0) {
            /* the ring keeps the smooth part of the derivative: history for
             * the multistep methods, whatever method is selected now */
            if (T0) gms_v3_sub(T0 + 6, kT[0] + 3, kT[0] + 6);
            if (R0) {
                memcpy(R0 + 7, kR, 4 * sizeof(double));
                gms_v3_sub(R0 + 11, kR + 4, kR + 7);
            }
            for (int j = 0; j < GMS_COWELL_K; j++) {
                if (T0) hT[j] = TR(sim, j, p->tslot) + 6;
                if (R0) {
                    hq[j] = RR(sim, j, p->rslot) + 7;
                    hw[j] = RR(sim, j, p->rslot) + 11;
                }
            }
        }
    }
    if (T0) {
        if (tc) {
            /* Stoermer-Cowell / Adams-Moulton on the smooth part; the
             * external part is constant over the step: exactly h and h^2/2 */
            double ae[3], e2[3];
            gms_v3_add(ae, eT[0], eT[3]);
            gms_v3_scale(ae, ae, 0.5);
            gms_v3_add(e2, aprev, ae);
            gms_v3_scale(e2, e2, 0.5);
            stoermer(h, T0, TR(sim, 1, p->tslot), hT, vk[3], e2, outT);
            grp_final(tm, 3, h, T0 + 3, vk, outT + 3, hT);
            gms_v3_axpy(outT + 3, outT + 3, h, ae);
            gms_v3_copy(outT + 6, ae);
        } else {
            grp_final(tm, 6, h, T0, kT, outT, NULL);
            /* this step's external acceleration, for a Cowell step next */
            if (mask & S3) {
                gms_v3_add(outT + 6, eT[0], eT[3]);
                gms_v3_scale(outT + 6, outT + 6, 0.5);
            } else {
                gms_v3_copy(outT + 6, eT[0]);
            }
        }
        if (!gms_finite_n_(outT, 6))
            return prop_fault(sim, p, t + h, "position or velocity");
    }
    if (R0) {
        grp_final(qm, 4, h, R0, kq, outR, hq);
        grp_final(wm, 3, h, R0 + 4, kw, outR + 4, hw);
        if (wc) {
            double we[3];
            gms_v3_add(we, eW[0], eW[3]);
            gms_v3_axpy(outR + 4, outR + 4, 0.5 * h, we);
        }
        if (!gms_finite_n_(outR, 7))
            return prop_fault(sim, p, t + h, "attitude or angular rate");
        double n = gms_q_norm(outR);
        if (!(n > 1e-3)) return prop_fault(sim, p, t + h, "attitude quaternion (degenerate)");
        gms_q_normalize(outR, outR);
    }
    if (use_hist) {
        /* the entry made, tagged with the order of each group's method */
        if (T0 && outT == TR(sim, GMS_RING - 1, p->tslot)) TTAG(sim, GMS_RING - 1, p->tslot) = gms_methods_[tm].order;
        if (R0 && outR == RR(sim, GMS_RING - 1, p->rslot)) {
            WTAG(sim, GMS_RING - 1, p->rslot) = gms_methods_[wm].order;
            QTAG(sim, GMS_RING - 1, p->rslot) = gms_methods_[qm].order;
        }
    }
    return 0;
}

static void body_prop(gms_sim *sim, int b, gms_prop *p)
{
    gms_body_rec *br = &sim->body[b];
    p->tslot = br->tslot;
    p->rslot = br->rslot;
    p->tmethod = br->tmethod;
    p->wmethod = br->wmethod;
    p->qmethod = br->qmethod;
    p->deriv = deriv_body;
    p->id = b;
    p->composite = 0;
}

/* Fill ring[1..K-1] of a state by integrating backwards from ring[0]. */
int gms_integ_start_prop_(gms_sim *sim, const gms_prop *p)
{
    double t = gms_sim_time(sim), h = sim->h;
    int sub = sim->paper_start ? 1 : 8;
    double T[GMS_TS], R[GMS_RS], T0s[GMS_TS], R0s[GMS_RS];
    int rc;
    /* keep the true current entry; step a copy backwards through ring[0] */
    if (p->tslot >= 0) memcpy(T0s, TR(sim, 0, p->tslot), sizeof T0s);
    if (p->rslot >= 0) memcpy(R0s, RR(sim, 0, p->rslot), sizeof R0s);
    for (int j = 1; j < GMS_COWELL_K; j++) {
        for (int k = 0; k < sub; k++) {
            double tk = t - (double)(j - 1) * h - (double)k * h / sub;
            if ((rc = gms_integ_advance_(sim, p, tk, -h / sub, T, R, 0))) goto done;
            if (p->tslot >= 0) memcpy(TR(sim, 0, p->tslot), T, 6 * sizeof(double));
            if (p->rslot >= 0) memcpy(RR(sim, 0, p->rslot), R, 7 * sizeof(double));
        }
        /* derivative at the new point: one S0 evaluation */
        double kT[10], kR[10];
        double *T0 = p->tslot >= 0 ? TR(sim, 0, p->tslot) : NULL;
        double *R0 = p->rslot >= 0 ? RR(sim, 0, p->rslot) : NULL;
        if ((rc = p->deriv(sim, p->id, t - j * h, T0, R0, T0 ? kT : NULL, R0 ? kR : NULL))) goto done;
        if (T0) {
            gms_v3_sub(T0 + 6, kT + 3, kT + 6);
            memcpy(TR(sim, j, p->tslot), T0, GMS_TS * sizeof(double));
        }
        if (R0) {
            memcpy(R0 + 7, kR, 4 * sizeof(double));
            gms_v3_sub(R0 + 11, kR + 4, kR + 7);
            memcpy(RR(sim, j, p->rslot), R0, GMS_RS * sizeof(double));
        }
    }
    rc = 0;
done:
    if (p->tslot >= 0) memcpy(TR(sim, 0, p->tslot), T0s, sizeof T0s);
    if (p->rslot >= 0) memcpy(RR(sim, 0, p->rslot), R0s, sizeof R0s);
    /* re-evaluate at the current state so transforms and totals are current */
    if (!rc) {
        double kT[10], kR[10];
        double *T0 = p->tslot >= 0 ? TR(sim, 0, p->tslot) : NULL;
        double *R0 = p->rslot >= 0 ? RR(sim, 0, p->rslot) : NULL;
        rc = p->deriv(sim, p->id, t, T0, R0, T0 ? kT : NULL, R0 ? kR : NULL);
        /* the external acceleration over the step into the current state,
         * as the backward start integrated it (see gms_integ_advance_) */
        if (!rc && T0) gms_v3_copy(T0 + 6, kT + 6);
    }
    for (int j = 0; !rc && j < GMS_COWELL_K; j++) {
        if (p->tslot >= 0) TTAG(sim, j, p->tslot) = TAG_START;
        if (p->rslot >= 0) WTAG(sim, j, p->rslot) = QTAG(sim, j, p->rslot) = TAG_START;
    }
    return rc;
}

int gms_integ_start_(gms_sim *sim, int b)
{
    gms_prop p;
    body_prop(sim, b, &p);
    int rc = gms_integ_start_prop_(sim, &p);
    if (!rc) sim->body[b].hist_base = sim->step - (GMS_COWELL_K - 1);
    return rc;
}

/* ---------------------------------------------------- particle runs */
/* Zero-mass translational bodies with default gravity and nothing else:
 * independent of each other, so a run of them is one tight loop over
 * contiguous slots, the gravity transform evaluated once per stage time.
 *
 * Each method has its own loop, and the field is computed inline: the same
 * operations in the same order as gms_gravity_T_ (gms_xf_point, the closed
 * form of gms_gravity_accel for degree <= 2, gms_m3_tvec), so the results
 * are bit-identical to the generic path's, without five calls into other
 * files per derivative (they were a third of the run time).  Degree > 2
 * calls gms_gravity_accel for the recurrences. */
/* the field of a run: fixed while it runs, so each loop is compiled once
 * per kind (no test, no call and no reload of the rotation per body) */
enum { FIELD_OFF, FIELD_POINT, FIELD_J2, FIELD_ZONAL };
typedef struct fast_field {
    gms_sim *sim;
    int kind;         /* FIELD_* */
    double mu, kj;    /* kj = 1.5 J2 R^2, gravity.c's leading factors */
} fast_field;

static void fast_field_init(fast_field *f, gms_sim *sim, int on)
{
    f->sim = sim;
    f->kind = !on ? FIELD_OFF : sim->grav_degree > 2 ? FIELD_ZONAL : sim->grav_degree == 2 ? FIELD_J2 : FIELD_POINT;
    f->mu = sim->grav_mu;
    f->kj = 1.5 * sim->grav_J[2] * sim->grav_re * sim->grav_re;
}

/* the part of a transform value the field uses: geographic <- Tstate */
typedef struct fast_rot {
    double M[9], d[3];
} fast_rot;

static inline fast_rot fast_rot_of(const gms_xf *x)
{
    fast_rot r;
    memcpy(r.M, x->M, sizeof r.M);
    memcpy(r.d, x->d, sizeof r.d);
    return r;
}

/* acceleration in the Tstate axes at Tstate position r */
static inline void fast_accel(const fast_field *f, int kind, const fast_rot *G, const double r[3], double a[3])
{
    if (kind == FIELD_OFF) {
        a[0] = a[1] = a[2] = 0;
        return;
    }
    const double *M = G->M;
    /* geographic position M (r - d) */
    double p0 = r[0] - G->d[0], p1 = r[1] - G->d[1], p2 = r[2] - G->d[2];
    double x = M[0] * p0 + M[1] * p1 + M[2] * p2;
    double y = M[3] * p0 + M[4] * p1 + M[5] * p2;
    double z = M[6] * p0 + M[7] * p1 + M[8] * p2;
    double gx, gy, gz;
    if (kind == FIELD_ZONAL) {
        double rg[3] = {x, y, z}, ag[3];
        gms_gravity_accel(f->sim, rg, ag);
        gx = ag[0];
        gy = ag[1];
        gz = ag[2];
    } else {
        /* point mass, then J2 (gravity.c) */
        double r2 = x * x + y * y + z * z;
        double rn = sqrt(r2), ir = 1.0 / rn, ir3 = ir * ir * ir;
        double g = -f->mu * ir3;
        gx = g * x;
        gy = g * y;
        gz = g * z;
        if (kind == FIELD_J2) {
            double u = z * ir;
            double k = f->kj * ir * ir;
            double c = g * k * (1 - 5 * u * u);
            gx += c * x;
            gy += c * y;
            gz += c * z + 2 * g * k * z;
        }
    }
    /* back to the Tstate axes: M^T a */
    a[0] = M[0] * gx + M[3] * gy + M[6] * gz;
    a[1] = M[1] * gx + M[4] * gy + M[7] * gz;
    a[2] = M[2] * gx + M[5] * gy + M[8] * gz;
}

/* the new state is finite: what gms_finite_n_ decides, as six independent
 * tests rather than a chain of dependent additions */
static inline int fast_finite(const double r[3], const double v[3])
{
    return isfinite(r[0]) & isfinite(r[1]) & isfinite(r[2]) & isfinite(v[0]) & isfinite(v[1]) & isfinite(v[2]);
}

static int fast_fault(gms_sim *sim, int s, double t)
{
    return gms_integ_fault_(sim, t, sim->tslot_owner[s], "position or velocity");
}

/* Each loop: the S0 derivative goes into ring[0] (the history every method
 * keeps), the new state into the oldest ring entry.  The rotations, r and
 * v are copied into locals first: the compiler cannot know that the ring
 * entries alias neither them nor each other. */
static inline int rect_loop(gms_sim *sim, const fast_field *f, const int kind, const gms_xf G[3], const gms_prun *run,
                            double t, double h)
{
    const fast_rot G0 = fast_rot_of(&G[0]);
    for (int i = 0; i < run->n; i++) {
        int s = run->slot0 + i;
        double *T0 = TR(sim, 0, s), *T1 = TR(sim, GMS_RING - 1, s);
        double r[3] = {T0[0], T0[1], T0[2]}, v[3] = {T0[3], T0[4], T0[5]}, a0[3];
        double r1[3], v1[3];
        fast_accel(f, kind, &G0, r, a0);
        for (int q = 0; q < 3; q++) {
            r1[q] = r[q] + h * v[q];
            v1[q] = v[q] + h * a0[q];
        }
        for (int q = 0; q < 3; q++) {
            T0[6 + q] = a0[q];
            T1[q] = r1[q];
            T1[3 + q] = v1[q];
        }
        if (!fast_finite(r1, v1)) return fast_fault(sim, s, t + h);
    }
    return 0;
}

static inline int trap_loop(gms_sim *sim, const fast_field *f, const int kind, const gms_xf G[3], const gms_prun *run,
                            double t, double h)
{
    const fast_rot G0 = fast_rot_of(&G[0]), G2 = fast_rot_of(&G[2]);
    const double c = 0.5 * h;
    for (int i = 0; i < run->n; i++) {
        int s = run->slot0 + i;
        double *T0 = TR(sim, 0, s), *T1 = TR(sim, GMS_RING - 1, s);
        double r[3] = {T0[0], T0[1], T0[2]}, v[3] = {T0[3], T0[4], T0[5]}, a0[3], a3[3], r3[3], v3[3];
        fast_accel(f, kind, &G0, r, a0);
        for (int q = 0; q < 3; q++) {
            T0[6 + q] = a0[q];
            r3[q] = r[q] + h * v[q];
            v3[q] = v[q] + h * a0[q];
        }
        fast_accel(f, kind, &G2, r3, a3);
        double r1[3], v1[3];
        for (int q = 0; q < 3; q++) {
            r1[q] = r[q] + c * (v[q] + v3[q]);
            v1[q] = v[q] + c * (a0[q] + a3[q]);
        }
        for (int q = 0; q < 3; q++) {
            T1[q] = r1[q];
            T1[3 + q] = v1[q];
        }
        if (!fast_finite(r1, v1)) return fast_fault(sim, s, t + h);
    }
    return 0;
}

static inline int rk4_loop(gms_sim *sim, const fast_field *f, const int kind, const gms_xf G[3], const gms_prun *run,
                           double t, double h)
{
    const fast_rot G0 = fast_rot_of(&G[0]), G1 = fast_rot_of(&G[1]), G2 = fast_rot_of(&G[2]);
    const double c = 0.5 * h, h6 = h / 6;
    for (int i = 0; i < run->n; i++) {
        int s = run->slot0 + i;
        double *T0 = TR(sim, 0, s), *T1 = TR(sim, GMS_RING - 1, s);
        double r[3] = {T0[0], T0[1], T0[2]}, v[3] = {T0[3], T0[4], T0[5]};
        double a0[3], a1[3], a2[3], a3[3], r1[3], v1[3], r2[3], v2[3], r3[3], v3[3];
        fast_accel(f, kind, &G0, r, a0);
        for (int q = 0; q < 3; q++) {
            T0[6 + q] = a0[q];
            r1[q] = r[q] + c * v[q];
            v1[q] = v[q] + c * a0[q];
        }
        fast_accel(f, kind, &G1, r1, a1);
        for (int q = 0; q < 3; q++) {
            r2[q] = r[q] + c * v1[q];
            v2[q] = v[q] + c * a1[q];
        }
        fast_accel(f, kind, &G1, r2, a2);
        for (int q = 0; q < 3; q++) {
            r3[q] = r[q] + h * v2[q];
            v3[q] = v[q] + h * a2[q];
        }
        fast_accel(f, kind, &G2, r3, a3);
        double rn[3], vn[3];
        for (int q = 0; q < 3; q++) {
            rn[q] = r[q] + h6 * (v[q] + 2 * v1[q] + 2 * v2[q] + v3[q]);
            vn[q] = v[q] + h6 * (a0[q] + 2 * a1[q] + 2 * a2[q] + a3[q]);
        }
        for (int q = 0; q < 3; q++) {
            T1[q] = rn[q];
            T1[3 + q] = vn[q];
        }
        if (!fast_finite(rn, vn)) return fast_fault(sim, s, t + h);
    }
    return 0;
}

/* Stoermer predictor and Cowell corrector for r, Adams-Moulton for v (the
 * Adams-Bashforth velocity prediction is not needed: the field depends on
 * position only) */
static inline int cowell_loop(gms_sim *sim, const fast_field *f, const int kind, const gms_xf G[3],
                              const gms_prun *run, double t, double h)
{
    const fast_rot G0 = fast_rot_of(&G[0]), G2 = fast_rot_of(&G[2]);
    const double *ring[GMS_COWELL_K];
    for (int j = 0; j < GMS_COWELL_K; j++) ring[j] = sim->tring[j];
    for (int i = 0; i < run->n; i++) {
        int s = run->slot0 + i;
        double *T0 = TR(sim, 0, s), *T1 = TR(sim, GMS_RING - 1, s);
        const double *Tm1 = TR(sim, 1, s);
        const double *hT[GMS_COWELL_K];
        for (int j = 0; j < GMS_COWELL_K; j++) hT[j] = ring[j] + (size_t)s * GMS_TS + 6;
        double r[3] = {T0[0], T0[1], T0[2]}, v[3] = {T0[3], T0[4], T0[5]}, a0[3], a3[3], y[3];
        fast_accel(f, kind, &G0, r, a0);
        T0[6] = a0[0];
        T0[7] = a0[1];
        T0[8] = a0[2];
        for (int q = 0; q < 3; q++) {
            double acc = 0;
            for (int j = 0; j < GMS_COWELL_K; j++) acc += ST[j] * hT[j][q];
            y[q] = 2 * r[q] - Tm1[q] + h * h * acc;
        }
        fast_accel(f, kind, &G2, y, a3);
        double rn[3], vn[3];
        for (int q = 0; q < 3; q++) {
            double ar = CO[0] * a3[q], av = AM[0] * a3[q];
            for (int j = 1; j < GMS_COWELL_K; j++) {
                ar += CO[j] * hT[j - 1][q];
                av += AM[j] * hT[j - 1][q];
            }
            rn[q] = 2 * r[q] - Tm1[q] + h * h * ar;
            vn[q] = v[q] + h * av;
        }
        for (int q = 0; q < 3; q++) {
            T1[q] = rn[q];
            T1[3 + q] = vn[q];
        }
        if (!fast_finite(rn, vn)) return fast_fault(sim, s, t + h);
    }
    return 0;
}

/* one instance of a loop per field kind */
#define FAST_KINDS(loop)                                                                                   \
    switch (f->kind) {                                                                                     \
    case FIELD_J2: return loop(sim, f, FIELD_J2, G, run, t, h);                                            \
    case FIELD_POINT: return loop(sim, f, FIELD_POINT, G, run, t, h);                                      \
    case FIELD_ZONAL: return loop(sim, f, FIELD_ZONAL, G, run, t, h);                                      \
    default: return loop(sim, f, FIELD_OFF, G, run, t, h);                                                 \
    }
typedef int (*fast_loop_fn)(gms_sim *sim, const fast_field *f, const gms_xf G[3], const gms_prun *run, double t,
                            double h);
static int fast_rect(gms_sim *sim, const fast_field *f, const gms_xf G[3], const gms_prun *run, double t, double h)
{
    FAST_KINDS(rect_loop)
}
static int fast_trap(gms_sim *sim, const fast_field *f, const gms_xf G[3], const gms_prun *run, double t, double h)
{
    FAST_KINDS(trap_loop)
}
static int fast_rk4(gms_sim *sim, const fast_field *f, const gms_xf G[3], const gms_prun *run, double t, double h)
{
    FAST_KINDS(rk4_loop)
}
static int fast_cowell(gms_sim *sim, const fast_field *f, const gms_xf G[3], const gms_prun *run, double t, double h)
{
    FAST_KINDS(cowell_loop)
}

/* ---- Cowell histories of a particle run ----
 * gms_integ_start_ for particles, with the gravity transform evaluated once
 * per stage time for the whole run instead of once per body and stage (the
 * transform is the same for every body of the run): the same backward
 * steps, the same operations, the same fault messages, the same body
 * order.  deriv_body for a particle is k = (v, a + 0, 0). */
#define FAST_SUB_MAX 8
typedef struct fast_start {   /* ~12 kB, on the stack: no allocation in a step */
    int sub, rk4;
    double t, h;
    fast_rot Gs[GMS_COWELL_K - 1][FAST_SUB_MAX][3];   /* substep stage times */
    fast_rot Gh[GMS_COWELL_K];                         /* t - j h; [0] = t */
} fast_start;


static int fast_start_init(gms_sim *sim, const gms_prun *run, int gon, fast_start *S)
{
    S->t = gms_sim_time(sim);
    S->h = sim->h;
    S->sub = sim->paper_start ? 1 : FAST_SUB_MAX;
    S->rk4 = !sim->paper_start;
    if (!gon) return 0;
    const double t = S->t, h = S->h;
    const int sub = S->sub;
    for (int j = 1; j < GMS_COWELL_K; j++)
        for (int k = 0; k < sub; k++) {
            double tk = t - (double)(j - 1) * h - (double)k * h / sub, hh = -h / sub;
            static const int st[3] = {0, 1, 3};
            for (int i = 0; i < 3; i++) {
                const gms_xf *g = gms_xform_eval(sim, run->xf_grav, tk + C_STAGE[st[i]] * hh);
                if (!g) return GMS_ERUN;
                S->Gs[j - 1][k][i] = fast_rot_of(g);
            }
        }
    for (int j = 0; j < GMS_COWELL_K; j++) {
        const gms_xf *g = gms_xform_eval(sim, run->xf_grav, t - j * h);
        if (!g) return GMS_ERUN;
        S->Gh[j] = fast_rot_of(g);
    }
    return 0;
}

static int fast_start_deriv(gms_sim *sim, const fast_field *f, const fast_rot *G, int b, double t,
                            const double y[6], double k[6])
{
    double a[3];
    fast_accel(f, f->kind, G, y, a);
    for (int q = 0; q < 3; q++) {
        k[q] = y[3 + q];
        k[3 + q] = a[q] + 0.0;
    }
    if (!fast_finite(k, k + 3)) return gms_integ_fault_(sim, t, b, "acceleration");
    return 0;
}

static int fast_start_body(gms_sim *sim, const fast_field *f, const fast_start *S, int s)
{
    const int b = sim->tslot_owner[s], sub = S->sub;
    const double t = S->t, h = S->h;
    double y[6], k[4][6];
    int rc;
    memcpy(y, TR(sim, 0, s), sizeof y);
    for (int j = 1; j < GMS_COWELL_K; j++) {
        for (int kk = 0; kk < sub; kk++) {
            double tk = t - (double)(j - 1) * h - (double)kk * h / sub, hh = -h / sub;
            const fast_rot *G = S->Gs[j - 1][kk];
            double ys[6], out[6];
            if ((rc = fast_start_deriv(sim, f, &G[0], b, tk + C_STAGE[0] * hh, y, k[0]))) return rc;
            if (S->rk4) {
                double c = 0.5 * hh;
                for (int q = 0; q < 6; q++) ys[q] = y[q] + c * k[0][q];
                if ((rc = fast_start_deriv(sim, f, &G[1], b, tk + C_STAGE[1] * hh, ys, k[1]))) return rc;
                for (int q = 0; q < 6; q++) ys[q] = y[q] + c * k[1][q];
                if ((rc = fast_start_deriv(sim, f, &G[1], b, tk + C_STAGE[2] * hh, ys, k[2]))) return rc;
                for (int q = 0; q < 6; q++) ys[q] = y[q] + hh * k[2][q];
                if ((rc = fast_start_deriv(sim, f, &G[2], b, tk + C_STAGE[3] * hh, ys, k[3]))) return rc;
                for (int q = 0; q < 6; q++) out[q] = y[q] + hh / 6 * (k[0][q] + 2 * k[1][q] + 2 * k[2][q] + k[3][q]);
            } else {
                for (int q = 0; q < 6; q++) out[q] = y[q] + hh * k[0][q];
            }
            if (!fast_finite(out, out + 3))
                return gms_err_(sim, GMS_ERUN, "t=%.17g: body \"%.200s\": non-finite position or velocity", tk + hh,
                                gms_body_name(sim, b));
            memcpy(y, out, sizeof y);
        }
        /* the history point: state and (smooth) derivative */
        if ((rc = fast_start_deriv(sim, f, &S->Gh[j], b, t - j * h, y, k[0]))) return rc;
        double *Tj = TR(sim, j, s);
        memcpy(Tj, y, sizeof y);
        for (int q = 0; q < 3; q++) Tj[6 + q] = k[0][3 + q] - 0.0;
    }
    /* the generic start ends with a derivative at the current state */
    memcpy(y, TR(sim, 0, s), sizeof y);
    if ((rc = fast_start_deriv(sim, f, &S->Gh[0], b, t, y, k[0]))) return rc;
    sim->body[b].hist_base = sim->step - (GMS_COWELL_K - 1);
    for (int j = 0; j < GMS_COWELL_K; j++) TTAG(sim, j, s) = TAG_START;
    return 0;
}

/* Start the histories a run lacks.  A massive particle with a moment chain
 * keeps the generic start: its derivative also sums the (unused) moments. */
static int fast_start_run(gms_sim *sim, const fast_field *f, const gms_prun *run)
{
    fast_start S;
    int have = 0, rc = 0;
    for (int i = 0; i < run->n && !rc; i++) {
        int s = run->slot0 + i, b = sim->tslot_owner[s];
        const gms_body_rec *br = &sim->body[b];
        if (gms_body_hist_(sim, b) >= GMS_COWELL_K && hist_valid(sim->tring, TTAG_AT(sim, s), run->tmethod))
            continue;
        if (br->mass > 0 && br->mvect >= 0) {
            rc = gms_integ_start_(sim, b);
            continue;
        }
        if (!have && (rc = fast_start_init(sim, run, f->kind != FIELD_OFF, &S))) break;
        have = 1;
        rc = fast_start_body(sim, f, &S, s);
    }
    return rc;
}

/* one loop per method, called through the table (which also keeps each
 * loop a function of its own, compiled apart from the step) */
static const fast_loop_fn fast_loop[GMS_INTEG_COUNT] = {fast_rect, fast_trap, fast_rk4, fast_cowell};

static int advance_fast_run(gms_sim *sim, gms_prun *run, double t, double h)
{
    gms_xf G[3];
    const double cs[3] = {0.0, 0.5, 1.0};
    int gon = sim->grav_on && run->xf_grav >= 0;
    if (!gon) memset(G, 0, sizeof G);   /* no field: unused, but copied */
    for (int i = 0; gon && i < 3; i++) {
        const gms_xf *g = gms_xform_eval(sim, run->xf_grav, t + cs[i] * h);
        if (!g) return GMS_ERUN;
        G[i] = *g;
    }
    const int m = run->tmethod;
    fast_field f;
    fast_field_init(&f, sim, gon);
    if (m == GMS_INTEG_COWELL && !run->hist_ready) {
        /* histories are checked once per run, not per body-step */
        int rc = fast_start_run(sim, &f, run);
        if (rc) return rc;
        run->hist_ready = 1;
    }
    int rc = fast_loop[m](sim, &f, G, run, t, h);
    const double order = gms_methods_[m].order;
    for (int i = 0; i < run->n; i++) TTAG(sim, GMS_RING - 1, run->slot0 + i) = order;
    return rc;
}

/* ---------------------------------------------------- runs and slots */
static int is_fast(const gms_sim *sim, int b)
{
    const gms_body_rec *br = &sim->body[b];
    return br->tslot >= 0 && br->rslot < 0 && br->composite < 0 && br->nstage == 0 &&
           !(br->mass > 0 && br->fvect >= 0);
}

/* Group the propagation order into runs: maximal sequences of fast bodies
 * with the same method and gravity transform on consecutive slots. */
static int build_runs(gms_sim *sim)
{
    gms_body_order_(sim);
    sim->nrun = 0;
    for (int i = 0; i < sim->norder; i++) {
        int b = sim->order[i];
        gms_body_rec *br = &sim->body[b];
        int fast = is_fast(sim, b);
        /* a body leaving the particle path: the particle loops leave no
         * external acceleration in the state they write, which the general
         * path reads for a Cowell step (see gms_integ_advance_) */
        if (br->fast && !fast && br->tslot >= 0) memset(TR(sim, 0, br->tslot) + 6, 0, 3 * sizeof(double));
        br->fast = fast;
        gms_prun *last = sim->nrun ? &sim->runs[sim->nrun - 1] : NULL;
        if (fast && last && last->fast && last->tmethod == br->tmethod && last->xf_grav == br->xf_grav &&
            last->slot0 + last->n == br->tslot) {
            last->n++;
            continue;
        }
        gms_prun *r = &sim->runs[sim->nrun++];
        r->fast = fast;
        r->body = b;
        r->slot0 = br->tslot;
        r->n = 1;
        r->tmethod = br->tmethod;
        r->xf_grav = br->xf_grav;
        r->hist_ready = 0;
    }
    sim->order_dirty = 0;
    return 0;
}

int gms_integ_alloc_(gms_sim *sim)
{
    int nt = 0, nr = 0;
    for (int b = 0; b < sim->nbody; b++) {
        if (sim->body[b].tframe >= 0) nt++;
        if (sim->body[b].rframe >= 0) nr++;
    }
    int nc = sim->ncompo_cap;
    sim->tslot_cap = nt + nc;
    sim->rslot_cap = nr + nc;
    /* each array: the slots, then their producer tags (TTAG, WTAG) */
    for (int k = 0; k < GMS_RING; k++) {
        sim->tring[k] = calloc((size_t)(sim->tslot_cap ? sim->tslot_cap : 1) * (GMS_TS + 1), sizeof(double));
        sim->rring[k] = calloc((size_t)(sim->rslot_cap ? sim->rslot_cap : 1) * (GMS_RS + 2), sizeof(double));
        if (!sim->tring[k] || !sim->rring[k]) return gms_err_(sim, GMS_ENOMEM, "out of memory for states");
    }
    sim->tslot_owner = calloc((size_t)sim->tslot_cap + 1, sizeof(int));
    sim->rslot_owner = calloc((size_t)sim->rslot_cap + 1, sizeof(int));
    sim->order = calloc((size_t)sim->nbody + 1, sizeof(int));
    sim->runs = calloc((size_t)sim->nbody + 1, sizeof(gms_prun));
    sim->mass_body = calloc((size_t)sim->nbody + 1, sizeof(int));
    if (!sim->tslot_owner || !sim->rslot_owner || !sim->order || !sim->runs || !sim->mass_body)
        return gms_err_(sim, GMS_ENOMEM, "out of memory");
    /* slots in propagation order, so runs of particles are contiguous */
    gms_body_order_(sim);
    for (int i = 0; i < sim->norder; i++) {
        int b = sim->order[i];
        gms_body_rec *br = &sim->body[b];
        if (br->tframe >= 0) {
            br->tslot = sim->ntslot++;
            sim->tslot_owner[br->tslot] = b;
        }
        if (br->rframe >= 0) {
            br->rslot = sim->nrslot++;
            sim->rslot_owner[br->rslot] = b;
        }
        br->hist_base = sim->step;
        if (br->mprop >= 0) sim->mass_body[sim->nmass++] = b;
    }
    sim->order_dirty = 1;
    return 0;
}

void gms_integ_free_(gms_sim *sim)
{
    for (int k = 0; k < GMS_RING; k++) {
        free(sim->tring[k]);
        free(sim->rring[k]);
        sim->tring[k] = sim->rring[k] = NULL;
    }
    free(sim->tslot_owner);
    free(sim->rslot_owner);
    free(sim->runs);
    free(sim->mass_body);
    sim->mass_body = NULL;
    sim->tslot_owner = sim->rslot_owner = NULL;
    sim->runs = NULL;
}

/* Rotate the ring: the newest entry (written into the oldest position)
 * becomes current.  Pointers move, not data. */
static void rotate_ring(double **ring)
{
    double *newest = ring[GMS_RING - 1];
    memmove(ring + 1, ring, (GMS_RING - 1) * sizeof *ring);
    ring[0] = newest;
}

int gms_integ_step_(gms_sim *sim)
{
    double t = gms_sim_time(sim), h = sim->h;
    int rc;
    /* masses first: a body that gains or loses its mass leaves or joins
     * the particle path (gms_comp_sum_mass_ marks the order dirty) */
    for (int i = 0; i < sim->nmass; i++)
        if ((rc = gms_comp_sum_mass_(sim, sim->mass_body[i]))) return rc;
    if (sim->order_dirty) build_runs(sim);
    for (int i = 0; i < sim->nrun; i++) {
        gms_prun *r = &sim->runs[i];
        if (r->fast) {
            if ((rc = advance_fast_run(sim, r, t, h))) return rc;
            continue;
        }
        int b = r->body;
        gms_body_rec *br = &sim->body[b];
        if (br->composite >= 0) {
            if ((rc = gms_composite_advance_(sim, b, t, h))) return rc;
            continue;
        }
        if (br->tslot < 0 && br->rslot < 0) continue;
        if (needs_history(br) && gms_body_hist_(sim, b) < GMS_COWELL_K && (rc = gms_integ_start_(sim, b))) return rc;
        double *T1 = br->tslot >= 0 ? TR(sim, GMS_RING - 1, br->tslot) : NULL;
        double *R1 = br->rslot >= 0 ? RR(sim, GMS_RING - 1, br->rslot) : NULL;
        gms_prop p;
        body_prop(sim, b, &p);
        if ((rc = gms_integ_advance_(sim, &p, t, h, T1, R1, 1))) return rc;
        /* the body's own transforms now carry the new state */
        if (R1) gms_body_push_attitude_(sim, b, T1, R1, t + h);
    }
    rotate_ring(sim->tring);
    rotate_ring(sim->rring);
    sim->step++;
    return 0;
}
