/* The particle path: runs of zero-mass translational bodies with default
 * gravity and nothing else, one tight loop per method (integ.c is the
 * general path; both keep the same ring). */
#include "integ/ring.h"
#include <math.h>
#include <string.h>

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
    f->kind = !on ? FIELD_OFF : sim->bd->grav_degree > 2 ? FIELD_ZONAL : sim->bd->grav_degree == 2 ? FIELD_J2 : FIELD_POINT;
    f->mu = sim->bd->grav_mu;
    f->kj = 1.5 * sim->bd->grav_J[2] * sim->bd->grav_re * sim->bd->grav_re;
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
    return gms_body_fault_(sim, t, sim->st->tslot_owner[s], "position or velocity");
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
    for (int j = 0; j < GMS_COWELL_K; j++) ring[j] = sim->st->tring[j];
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
    if (!fast_finite(k, k + 3)) return gms_body_fault_(sim, t, b, "acceleration");
    return 0;
}

static int fast_start_body(gms_sim *sim, const fast_field *f, const fast_start *S, int s)
{
    const int b = sim->st->tslot_owner[s], sub = S->sub;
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
        int s = run->slot0 + i, b = sim->st->tslot_owner[s];
        const gms_body_st *br = &sim->body[b];
        const gms_body_cfg *br_c = &sim->bd->cfg[b];
        if (gms_body_hist_(sim, b) >= GMS_COWELL_K && hist_valid(sim->st->tring, TTAG_AT(sim, s), run->tmethod))
            continue;
        if (br->mass > 0 && br_c->mvect >= 0) {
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

int gms_integ_fast_run_(gms_sim *sim, gms_prun *run, double t, double h)
{
    gms_xf G[3];
    const double cs[3] = {0.0, 0.5, 1.0};
    int gon = sim->bd->grav_on && run->xf_grav >= 0;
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
