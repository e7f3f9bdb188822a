/* The simulation object: creation, errors, name tables, the cycle. */
#include "internal.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

int gms_verr_(gms_sim *sim, int status, const char *fmt, va_list ap)
{
    if (sim) {
        vsnprintf(sim->err, sizeof sim->err, fmt, ap);
        sim->err_has_loc = 0;
    }
    return status;
}

int gms_err_(gms_sim *sim, int status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    gms_verr_(sim, status, fmt, ap);
    va_end(ap);
    return status;
}

const char *gms_sim_error(const gms_sim *sim) { return sim ? sim->err : "no simulation"; }

int gms_sim_error_loc(const gms_sim *sim, gms_loc *loc)
{
    if (!sim->err_has_loc) return 0;
    *loc = sim->err_loc;
    return 1;
}

/* Grow an array to hold `need` elements; doubles capacity.  NULL on
 * failure with the old block intact. */
void *gms_grow_(void *p, int *cap, int need, size_t elem)
{
    if (need <= *cap) return p;
    size_t nc = *cap ? (size_t)*cap : 8;
    while (nc < (size_t)need) nc *= 2;
    if (nc > (size_t)0x7fffffff / 2 || nc * elem / elem != nc) return NULL;
    void *q = realloc(p, nc * elem);
    if (!q) return NULL;
    memset((char *)q + (size_t)*cap * elem, 0, (nc - (size_t)*cap) * elem);
    *cap = (int)nc;
    return q;
}

/* ---- name tables (FNV-1a, linear probing) ---- */
static uint32_t name_hash(const char *s)
{
    uint32_t h = 2166136261u;
    for (; *s; s++) h = (h ^ (unsigned char)*s) * 16777619u;
    return h;
}

int gms_names_find(const gms_names *t, const char *s)
{
    if (!t->hcap || !s) return -1;
    uint32_t m = (uint32_t)t->hcap - 1, i = name_hash(s) & m;
    for (;; i = (i + 1) & m) {
        int e = t->hash[i];
        if (!e) return -1;
        if (strcmp(t->name[e - 1], s) == 0) return e - 1;
    }
}

static int names_rehash(gms_names *t, int hcap)
{
    int *h = calloc((size_t)hcap, sizeof *h);
    if (!h) return -1;
    for (int k = 0; k < t->n; k++) {
        uint32_t m = (uint32_t)hcap - 1, i = name_hash(t->name[k]) & m;
        while (h[i]) i = (i + 1) & m;
        h[i] = k + 1;
    }
    free(t->hash);
    t->hash = h;
    t->hcap = hcap;
    return 0;
}

int gms_names_add(gms_names *t, const char *s)
{
    if (!s) return -1;
    if (gms_names_find(t, s) >= 0) return -2;
    if ((t->n + 1) * 2 > t->hcap && names_rehash(t, t->hcap ? t->hcap * 2 : 64)) return -1;
    char **nn = gms_grow_(t->name, &t->cap, t->n + 1, sizeof *t->name);
    if (!nn) return -1;
    t->name = nn;
    size_t len = strlen(s);
    char *c = malloc(len + 1);
    if (!c) return -1;
    memcpy(c, s, len + 1);
    t->name[t->n] = c;
    uint32_t m = (uint32_t)t->hcap - 1, i = name_hash(s) & m;
    while (t->hash[i]) i = (i + 1) & m;
    t->hash[i] = t->n + 1;
    return t->n++;
}

void gms_names_free(gms_names *t)
{
    for (int i = 0; i < t->n; i++) free(t->name[i]);
    free(t->name);
    free(t->hash);
    memset(t, 0, sizeof *t);
}

/* ---- the simulation ---- */
gms_sim *gms_sim_create(void)
{
    gms_sim *sim = calloc(1, sizeof *sim);
    if (!sim) return NULL;
    sim->h = 0.1;
    sim->comp_free = -1;
    sim->xf_ident = -1;
    sim->max_bodies = sim->max_frames = GMS_DEFAULT_MAX_OBJECTS;
    if (gms_xform_init_(sim) || gms_frame_add(sim, "inertial") != GMS_FRAME_INERTIAL ||
        gms_frame_add(sim, "geographic") != GMS_FRAME_GEOGRAPHIC) {
        gms_sim_destroy(sim);
        return NULL;
    }
    sim->root_child = sim->root_last = -1;
    gms_sim_set_units(sim, GMS_UNITS_ENGLISH);
    sim->grav_on = 1;
    sim->grav_degree = 2;
    return sim;
}

void gms_sim_destroy(gms_sim *sim)
{
    if (!sim) return;
    gms_model_free_all_(sim);
    gms_quantity_free_(sim);
    free(sim->events);
    gms_integ_free_(sim);
    gms_body_free_(sim);
    gms_comp_free_all_(sim);
    gms_xform_free_(sim);
    gms_names_free(&sim->frame_names);
    gms_names_free(&sim->xf_names);
    gms_names_free(&sim->body_names);
    gms_names_free(&sim->comp_names);
    gms_names_free(&sim->model_names);
    free(sim->frame);
    free(sim);
}

int gms_sim_set_max_objects(gms_sim *sim, int max_bodies, int max_frames)
{
    if (max_bodies < 1 || max_frames < 2) return gms_err_(sim, GMS_EINPUT, "object limits must be positive");
    sim->max_bodies = max_bodies;
    sim->max_frames = max_frames;
    return 0;
}

int gms_sim_set_units(gms_sim *sim, int units)
{
    if (units != GMS_UNITS_ENGLISH && units != GMS_UNITS_SI)
        return gms_err_(sim, GMS_EINPUT, "unknown unit system %d", units);
    sim->units = units;
    if (!sim->grav_user) {
        /* WGS-84 / EGM96 (conventions.md) */
        const double ft = 0.3048;
        sim->grav_mu = 3.986004418e14;
        sim->grav_re = 6378137.0;
        if (units == GMS_UNITS_ENGLISH) {
            sim->grav_mu = 1.4076441757e16;
            sim->grav_re = 6378137.0 / ft;
        }
        memset(sim->grav_J, 0, sizeof sim->grav_J);
        sim->grav_J[2] = 1.08262668e-3;
        sim->grav_J[3] = -2.53265649e-6;
        sim->grav_J[4] = -1.61962159e-6;
    }
    return 0;
}

int gms_sim_units(const gms_sim *sim) { return sim->units; }

int gms_sim_set_time(gms_sim *sim, double t0, double h)
{
    if (sim->linked) return gms_err_(sim, GMS_EINPUT, "time base is fixed after link");
    if (!isfinite(t0) || !isfinite(h) || !(h > 0))
        return gms_err_(sim, GMS_EINPUT, "step must be positive and finite (got %g)", h);
    sim->t0 = t0;
    sim->h = h;
    return 0;
}

/* Simulated time is computed, never accumulated. */
double  gms_sim_time(const gms_sim *sim) { return sim->t0 + (double)sim->step * sim->h; }
int64_t gms_sim_step_count(const gms_sim *sim) { return sim->step; }
double  gms_sim_dt(const gms_sim *sim) { return sim->h; }

int gms_sim_set_start(gms_sim *sim, int paper_start)
{
    sim->paper_start = paper_start ? 1 : 0;
    return 0;
}

void gms_sim_set_params(gms_sim *sim, gms_param_fn fn, void *ctx)
{
    sim->param_fn = fn;
    sim->param_ctx = ctx;
}

int gms_sim_param(gms_sim *sim, const char *name, double *v)
{
    return sim->param_fn ? sim->param_fn(sim->param_ctx, name, v) : 0;
}

int gms_sim_link(gms_sim *sim)
{
    int rc;
    if (sim->linked) return gms_err_(sim, GMS_EINPUT, "simulation is already linked");
    if ((rc = gms_xform_link_(sim))) return rc;
    if ((rc = gms_body_link_(sim))) return rc;
    sim->linked = 1;
    gms_body_quantities_(sim);
    return 0;
}

/* One executive cycle (paper, figure 1). */
int gms_sim_step(gms_sim *sim)
{
    int rc;
    if (!sim->linked) return gms_err_(sim, GMS_EINPUT, "gms_sim_step before gms_sim_link");
    if (sim->nevent && (rc = gms_event_run_(sim))) return rc;
    if ((rc = gms_model_run_(sim, GMS_MODEL_ENV))) return rc;
    if ((rc = gms_integ_step_(sim))) return rc;
    if ((rc = gms_model_run_(sim, GMS_MODEL_SENSOR))) return rc;
    if ((rc = gms_model_run_(sim, GMS_MODEL_CTRL))) return rc;
    if ((rc = gms_model_run_(sim, -1))) return rc;   /* output, input */
    gms_body_quantities_(sim);
    return 0;
}

int gms_sim_stop_requested(const gms_sim *sim) { return sim->stop_requested; }
