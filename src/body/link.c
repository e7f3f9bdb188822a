/* The link step: after the whole configuration is known, bind transforms to
 * the bodies and models that compute them, resolve composites and chains,
 * check consistency, allocate the hot state and compute initial states. */
#include "internal.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* all primitive leaves of x are constant (non-rotating relation) */
static int all_constant(const gms_sim *sim, int x, int depth)
{
    const gms_xform_rec *r = &sim->xf[x];
    if (depth > GMS_XF_DEPTH) return 0;
    if (r->cls == GMS_XF_CONSTANT) return 1;
    if (r->cls == GMS_XF_USING || r->cls == GMS_XF_INVERSE || r->cls == GMS_XF_CHAIN) {
        for (int i = 0; i < r->ncomp; i++)
            if (!all_constant(sim, r->comp[i], depth + 1)) return 0;
        return 1;
    }
    return 0;
}

static int bind_bodies(gms_sim *sim)
{
    for (int b = 0; b < sim->nbody; b++) {
        gms_body_rec *br = &sim->body[b];
        if (br->rframe < 0) continue;
        if (br->qframe < 0) {
            br->qframe = GMS_FRAME_INERTIAL;   /* documented default */
            br->qmethod = br->wmethod;
        }
        if (sim->frame[br->rframe].body >= 0)
            return gms_err_(sim, GMS_EINPUT, "frame \"%s\" is the rotational frame of both \"%s\" and \"%s\"",
                            gms_frame_name(sim, br->rframe), gms_body_name(sim, sim->frame[br->rframe].body),
                            gms_body_name(sim, b));
        if (br->rframe == br->qframe)
            return gms_err_(sim, GMS_EINPUT, "body \"%s\": Rstate and Quat frames are the same (\"%s\")",
                            gms_body_name(sim, b), gms_frame_name(sim, br->rframe));
        sim->frame[br->rframe].body = b;
        /* a declared transform To F From R becomes class 2; otherwise one is
         * generated so the attitude is always known to the processor */
        int x = -1;
        for (int i = 0; i < sim->nxf; i++)
            if (sim->xf[i].to == br->rframe && sim->xf[i].from == br->qframe) x = i;
        if (x >= 0 && sim->xf[x].cls != GMS_XF_UNBOUND)
            return gms_err_(sim, GMS_EINPUT,
                            "transform \"%s\" is constructed, but it is also the attitude of body \"%s\" "
                            "(Rstate \"%s\", Quat \"%s\")",
                            gms_xform_name(sim, x) ? gms_xform_name(sim, x) : "?", gms_body_name(sim, b),
                            gms_frame_name(sim, br->rframe), gms_frame_name(sim, br->qframe));
        if (x < 0) {
            x = gms_xform_declare(sim, NULL, br->rframe, br->qframe);
            if (x < 0) return x;
        }
        sim->xf[x].cls = GMS_XF_ATTITUDE;
        sim->xf[x].body = b;
        br->xf_att = x;
    }
    /* class 3: the body summing mass in frame A with its CG in frame B */
    for (int i = 0; i < sim->nxf; i++) {
        gms_xform_rec *x = &sim->xf[i];
        if (x->cls != GMS_XF_CG) continue;
        for (int b = 0; b < sim->nbody && x->body < 0; b++) {
            gms_body_rec *br = &sim->body[b];
            if (br->mprop < 0 || br->xf_cgx >= 0) continue;
            const gms_comp_rec *root = &sim->comp[br->mprop];
            if (root->frame == x->to && root->cg_frame == x->from) {
                x->body = b;
                br->xf_cgx = i;
            }
        }
        if (x->body < 0)
            return gms_err_(sim, GMS_EINPUT,
                            "\"static\" transform \"%s\" (To \"%s\" From \"%s\") carries no body's CG: no body "
                            "sums its mass properties in \"%s\" with the CG referenced to \"%s\"",
                            gms_xform_name(sim, i) ? gms_xform_name(sim, i) : "?", gms_frame_name(sim, x->to),
                            gms_frame_name(sim, x->from), gms_frame_name(sim, x->to), gms_frame_name(sim, x->from));
    }
    return 0;
}

/* Without anything relating "geographic" to "inertial", the Earth turns
 * about z at its rate, zero angle at TimeIC (conventions.md). */
static int default_geographic(gms_sim *sim)
{
    for (int i = 0; i < sim->nxf; i++) {
        const gms_xform_rec *r = &sim->xf[i];
        if (r->to == GMS_FRAME_GEOGRAPHIC || r->from == GMS_FRAME_GEOGRAPHIC) return 0;
    }
    int x = gms_xform_declare(sim, NULL, GMS_FRAME_GEOGRAPHIC, GMS_FRAME_INERTIAL);
    if (x < 0) return x;
    gms_xf v;
    gms_xf_identity(&v);
    v.w[2] = 7.2921151467e-5;
    sim->xf[x].cls = GMS_XF_MODEL;
    sim->xf[x].model = -1;
    gms_xform_set_value_(sim, x, &v, sim->t0);
    sim->default_geo = 1;
    return 0;
}

static int lookup_or(gms_sim *sim, int b, int to, int from, int *out, const char *why)
{
    if (to < 0 || from < 0) return 0;
    int x = gms_xform_lookup(sim, to, from);
    if (x < 0)
        return gms_err_(sim, GMS_EINPUT, "body \"%s\": %s needs a transform To \"%s\" From \"%s\", and none "
                        "can be found or composed", gms_body_name(sim, b), why, gms_frame_name(sim, to),
                        gms_frame_name(sim, from));
    *out = x;
    return 0;
}

static int body_handles(gms_sim *sim, int b)
{
    gms_body_rec *br = &sim->body[b];
    int rc;
    if (br->tframe >= 0) {
        int x = -1;
        if ((rc = lookup_or(sim, b, br->tframe, GMS_FRAME_INERTIAL, &x, "the translational state frame")))
            return rc;
        if (!all_constant(sim, x, 0))
            return gms_err_(sim, GMS_EINPUT,
                            "body \"%s\": translational state frame \"%s\" must be non-rotating (\"inertial\" "
                            "or related to it by constant transforms)",
                            gms_body_name(sim, b), gms_frame_name(sim, br->tframe));
        if (sim->grav_on &&
            (rc = lookup_or(sim, b, GMS_FRAME_GEOGRAPHIC, br->tframe, &br->xf_grav, "gravity")))
            return rc;
        if (br->fvect >= 0 &&
            (rc = lookup_or(sim, b, br->tframe, sim->comp[br->fvect].frame, &br->xf_force, "the total force")))
            return rc;
    }
    if (br->rframe >= 0) {
        int x = -1;
        if ((rc = lookup_or(sim, b, br->qframe, GMS_FRAME_INERTIAL, &x, "the quaternion reference frame")))
            return rc;
        if (!all_constant(sim, x, 0))
            return gms_err_(sim, GMS_EINPUT, "body \"%s\": quaternion frame \"%s\" must be non-rotating",
                            gms_body_name(sim, b), gms_frame_name(sim, br->qframe));
        if (br->tframe >= 0 && br->tframe != br->qframe &&
            (rc = lookup_or(sim, b, br->qframe, br->tframe, &br->xf_tq, "the attitude transform")))
            return rc;
        if (br->mvect >= 0 &&
            (rc = lookup_or(sim, b, br->rframe, sim->comp[br->mvect].frame, &br->xf_mom, "the total moment")))
            return rc;
    }
    if (br->mprop >= 0) {
        const gms_comp_rec *root = &sim->comp[br->mprop];
        if (root->cg_frame != root->frame &&
            (rc = lookup_or(sim, b, root->frame, root->cg_frame, &br->xf_fs, "the mass summation")))
            return rc;
        if (br->rframe >= 0 && br->rframe != root->frame &&
            (rc = lookup_or(sim, b, br->rframe, root->frame, &br->xf_rf, "the inertia")))
            return rc;
        if (br->rframe >= 0 &&
            (rc = lookup_or(sim, b, br->rframe, root->cg_frame, &br->xf_cgr, "the CG location")))
            return rc;
    }
    return 0;
}

/* Initial state of one body; returns 1 when a transform it needs has no
 * value yet (another body's attitude), so it is retried later. */
static int init_state(gms_sim *sim, int b)
{
    gms_body_rec *br = &sim->body[b];
    double t0 = sim->t0;
    double *T = br->tslot >= 0 ? sim->tring[0] + (size_t)br->tslot * GMS_TS : NULL;
    double *R = br->rslot >= 0 ? sim->rring[0] + (size_t)br->rslot * GMS_RS : NULL;
    if (T) {
        int from = br->init_frame >= 0 ? br->init_frame : br->tframe;
        double p[3], v[3];
        if (from == br->tframe) {
            gms_v3_copy(p, br->pos0);
            gms_v3_copy(v, br->vel0);
        } else {
            int x = gms_xform_lookup(sim, br->tframe, from);
            if (x < 0) return x;
            const gms_xf *xv = gms_xform_eval(sim, x, t0);
            if (!xv) return 1;
            gms_xf_point_vel(xv, br->pos0, br->vel0, p, v);
        }
        memset(T, 0, GMS_TS * sizeof *T);
        gms_v3_copy(T, p);
        gms_v3_copy(T + 3, v);
    }
    if (R) {
        double q[4];
        int ref = br->init_frame >= 0 ? br->init_frame : br->qframe;
        if (br->att_is_q || !br->has_att) {
            gms_q_copy(q, br->q0);
        } else {
            gms_euler_to_q(q, &br->seq, br->euler0);
        }
        if (ref != br->qframe) {
            /* Q_FR = Q_F,ref (x) Q_ref,R */
            if (ref == br->rframe)
                return gms_err_(sim, GMS_EINPUT, "body \"%s\": the attitude cannot be given relative to its "
                                "own rotational frame", gms_body_name(sim, b));
            int x = gms_xform_lookup(sim, ref, br->qframe);
            if (x < 0) return x;
            const gms_xf *xv = gms_xform_eval(sim, x, t0);
            if (!xv) return 1;
            double qr[4];
            gms_q_from_m3(qr, xv->M);
            gms_q_mul(q, q, qr);
        }
        memset(R, 0, GMS_RS * sizeof *R);
        gms_q_normalize(R, q);
        gms_v3_copy(R + 4, br->w0);
        gms_body_push_attitude_(sim, b, T, R, t0);
    }
    return 0;
}

int gms_body_link_(gms_sim *sim)
{
    int rc;
    /* the CG frame of each mass chain is that of its first component */
    for (int b = 0; b < sim->nbody; b++) {
        gms_body_rec *br = &sim->body[b];
        if (br->mprop < 0) continue;
        gms_comp_rec *root = &sim->comp[br->mprop];
        if (root->cg_frame < 0) root->cg_frame = root->next >= 0 ? sim->comp[root->next].cg_frame : root->frame;
    }
    if ((rc = bind_bodies(sim))) return rc;
    if ((rc = gms_xform_resolve_using_(sim, 0))) return rc;
    /* models claim class-4 transforms and link components */
    for (int i = 0; i < sim->nmodel; i++) {
        gms_model *m = sim->model[i];
        if (m->cls->link && (rc = m->cls->link(m))) return rc < 0 ? rc : GMS_EINPUT;
    }
    if ((rc = default_geographic(sim))) return rc;
    if ((rc = gms_xform_resolve_unbound_(sim))) return rc;
    /* composites: a pool sized once, so docking allocates nothing */
    {
        double v;
        int n = sim->nbody < 16 ? sim->nbody : 16;
        if (gms_sim_param(sim, "CompositeMax", &v) == 1) {
            if (!(v >= 0 && v <= 2147483647.0 && v == floor(v)))
                return gms_err_(sim, GMS_EINPUT, "CompositeMax must be an integer 0..2147483647 (got %g)", v);
            /* a stack holds at least two bodies, so more stacks than half
             * the bodies can never exist: no need to allocate them */
            n = v > sim->nbody / 2 ? sim->nbody / 2 : (int)v;
        }
        sim->ncompo_cap = n;
        sim->comps = calloc((size_t)(n ? n : 1), sizeof *sim->comps);
        if (!sim->comps) return gms_err_(sim, GMS_ENOMEM, "out of memory");
    }
    if ((rc = gms_integ_alloc_(sim))) return rc;
    if ((rc = gms_comp_link_all_(sim))) return rc;
    for (int b = 0; b < sim->nbody; b++)
        if ((rc = body_handles(sim, b))) return rc;
    /* initial states, in as many passes as attitude dependencies need */
    {
        char *done = calloc((size_t)sim->nbody + 1, 1);
        if (!done) return gms_err_(sim, GMS_ENOMEM, "out of memory");
        int left = sim->nbody, stuck = -1;
        while (left > 0) {
            int progress = 0;
            for (int b = 0; b < sim->nbody; b++) {
                if (done[b]) continue;
                rc = init_state(sim, b);
                if (rc < 0) {
                    free(done);
                    return rc;
                }
                if (rc == 0) {
                    done[b] = 1;
                    left--;
                    progress = 1;
                } else {
                    stuck = b;
                }
            }
            if (!progress) {
                free(done);
                /* the reason is in sim->err, which the message overwrites */
                char why[sizeof sim->err];
                snprintf(why, sizeof why, "%s", sim->err);
                return gms_err_(sim, GMS_EINPUT,
                                "body \"%s\": its initial state depends on transforms that can never have a "
                                "value before it%s%s%s", gms_body_name(sim, stuck), why[0] ? " (" : "", why,
                                why[0] ? ")" : "");
            }
        }
        free(done);
    }
    /* a mass chain whose components sit in frames related by constant
     * transforms needs summing only when a component changes */
    for (int i = 0; i < sim->nmass; i++) {
        gms_body_rec *br = &sim->body[sim->mass_body[i]];
        int k = 1;
        if (br->xf_fs >= 0 && !all_constant(sim, br->xf_fs, 0)) k = 0;
        if (br->xf_rf >= 0 && !all_constant(sim, br->xf_rf, 0)) k = 0;
        for (int c = sim->comp[br->mprop].next; c >= 0 && k; c = sim->comp[c].next)
            if (!all_constant(sim, sim->comp[c].xf_axes, 0) || !all_constant(sim, sim->comp[c].xf_cg, 0)) k = 0;
        br->mass_const = k;
        br->mass_seen = sim->mass_version - 1;
    }
    for (int i = 0; i < sim->nmass; i++)
        if ((rc = gms_comp_sum_mass_(sim, sim->mass_body[i]))) return rc;
    for (int i = 0; i < sim->nmodel; i++) {
        gms_model *m = sim->model[i];
        if (m->cls->start && (rc = m->cls->start(m))) return rc < 0 ? rc : GMS_EINPUT;
    }
    return 0;
}
