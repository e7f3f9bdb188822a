/* The scheduler of the propagation phase of the cycle: sum the masses,
 * group the propagation order (children before parent) into runs, and
 * advance each run: particles through the fast path, docked stacks at their
 * lead member, other bodies one by one; then rotate the rings. */
#include "exec/exec.h"
#include <stdlib.h>
#include <string.h>

int gms_sched_alloc_(gms_sim *sim)
{
    gms_exec *ex = sim->ex;
    ex->order = calloc((size_t)sim->nbody + 1, sizeof(int));
    ex->runs = calloc((size_t)sim->nbody + 1, sizeof(gms_prun));
    ex->mass_body = calloc((size_t)sim->nbody + 1, sizeof(int));
    ex->fast = calloc((size_t)sim->nbody + 1, 1);
    if (!ex->order || !ex->runs || !ex->mass_body || !ex->fast) return gms_err_(sim, GMS_ENOMEM, "out of memory");
    return 0;
}

void gms_sched_free_(gms_sim *sim)
{
    gms_exec *ex = sim->ex;
    free(ex->order);
    free(ex->runs);
    free(ex->mass_body);
    free(ex->fast);
    ex->order = ex->mass_body = NULL;
    ex->runs = NULL;
    ex->fast = NULL;
}

/* Group the propagation order into runs: maximal sequences of fast bodies
 * with the same method and gravity transform on consecutive slots. */
static int build_runs(gms_sim *sim)
{
    gms_exec *ex = sim->ex;
    ex->norder = gms_body_order_(sim, ex->order);
    sim->bd->order_dirty = 0;
    ex->nrun = 0;
    for (int i = 0; i < sim->ex->norder; i++) {
        int b = sim->ex->order[i];
        gms_body_st *br = &sim->body[b];
        gms_body_lk *br_k = &sim->bd->lk[b];
        int fast = gms_integ_is_fast_(sim, b);
        /* a body leaving the particle path: the particle loops leave no
         * external acceleration of their steps, which the general path
         * reads for a Cowell step (see gms_integ_advance_) */
        if (ex->fast[b] && !fast && br_k->tslot >= 0) memset(GMS_AEXT(sim, br_k->tslot), 0, 3 * sizeof(double));
        ex->fast[b] = (unsigned char)fast;
        gms_prun *last = sim->ex->nrun ? &sim->ex->runs[sim->ex->nrun - 1] : NULL;
        if (fast && last && last->fast && last->tmethod == br->tmethod && last->xf_grav == br_k->xf_grav &&
            last->slot0 + last->n == br_k->tslot) {
            last->n++;
            continue;
        }
        gms_prun *r = &sim->ex->runs[sim->ex->nrun++];
        r->fast = fast;
        r->body = b;
        r->slot0 = br_k->tslot;
        r->n = 1;
        r->tmethod = br->tmethod;
        r->xf_grav = br_k->xf_grav;
        r->hist_ready = 0;
    }
    sim->bd->order_dirty = 0;
    return 0;
}

int gms_sched_step_(gms_sim *sim)
{
    double t = gms_sim_time(sim), h = sim->h;
    int rc;
    /* masses first: a body that gains or loses its mass leaves or joins
     * the particle path (gms_comp_sum_mass_ marks the order dirty) */
    for (int i = 0; i < sim->ex->nmass; i++)
        if ((rc = gms_comp_sum_mass_(sim, sim->ex->mass_body[i]))) return rc;
    if (sim->bd->order_dirty) build_runs(sim);
    for (int i = 0; i < sim->ex->nrun; i++) {
        gms_prun *r = &sim->ex->runs[i];
        if (r->fast) {
            if ((rc = gms_integ_fast_run_(sim, r, t, h))) return rc;
            continue;
        }
        int b = r->body;
        gms_body_st *br = &sim->body[b];
        gms_body_lk *br_k = &sim->bd->lk[b];
        if (br->composite >= 0) {
            if ((rc = gms_stack_advance_(sim, b, t, h))) return rc;
            continue;
        }
        if (br_k->tslot < 0 && br_k->rslot < 0) continue;
        if (gms_integ_needs_history_(sim, b) && gms_body_hist_(sim, b) < GMS_COWELL_K && (rc = gms_integ_start_(sim, b))) return rc;
        double *T1 = br_k->tslot >= 0 ? GMS_TR(sim, GMS_RING - 1, br_k->tslot) : NULL;
        double *R1 = br_k->rslot >= 0 ? GMS_RR(sim, GMS_RING - 1, br_k->rslot) : NULL;
        gms_prop p;
        gms_prop_body_(sim, b, &p);
        if ((rc = gms_integ_advance_(sim, &p, t, h, T1, R1, 1))) return rc;
        /* the body's own transforms now carry the new state */
        if (R1) gms_body_push_attitude_(sim, b, T1, R1, t + h);
    }
    gms_store_rotate_(sim);
    sim->step++;
    return 0;
}
