/* Parts of the public C API the scenario tests do not reach: unlinking and
 * relinking components at run time (gms_comp_unlink), the refusal of a
 * component of the wrong type, and class-4 transforms that a model claims
 * (gms_xform_claim) and updates (gms_xform_update), seen through time-tag
 * refresh, extrapolation, a Using composite and the force summation.
 * Expected values are computed here from the conventions' formulas. */
#include "gms/gms.h"
#include "t.h"
#include "tmath.h"
#include "tsim.h"

#include <stdlib.h>

static int has(const char *hay, const char *needle) { return hay && strstr(hay, needle) != NULL; }

/* a translating body in inertial with mass m (one mass component) and a
 * force chain summed in inertial; rectangular integration, so the step's
 * velocity change is h F(t_n) / m exactly */
static int point_body(gms_sim *sim, const char *name, double m, int *froot)
{
    int b = gms_body_add(sim, name, GMS_ROOT);
    if (b < 0) return b;
    if (gms_body_set_tstate(sim, b, GMS_FRAME_INERTIAL, GMS_INTEG_RECTANGULAR)) return -1;
    const double zero[3] = {0, 0, 0};
    if (gms_body_set_pos(sim, b, zero) || gms_body_set_vel(sim, b, zero)) return -1;
    int mr = gms_body_set_mprop(sim, b, "mass", GMS_FRAME_INERTIAL);
    int mc = gms_comp_alloc(sim, GMS_COMP_MASS, "structure", GMS_FRAME_INERTIAL);
    if (mr < 0 || mc < 0 || gms_comp_set_mass(sim, mc, m, zero, -1, NULL) || gms_comp_link(sim, mr, mc)) return -1;
    *froot = gms_body_set_fvect(sim, b, "forces", GMS_FRAME_INERTIAL);
    return *froot < 0 ? -1 : b;
}

static void body_force(gms_sim *sim, int b, double f[3])
{
    double mo[3];
    T_OK(gms_body_force(sim, b, f, mo) == 0);
}

static void body_vel(gms_sim *sim, int b, double v[3])
{
    gms_state st;
    T_OK((gms_body_state(sim, b, &st) & 1) == 1);
    memcpy(v, st.v, sizeof st.v);
}

/* ---- gms_comp_unlink ---- */
static void test_comp_unlink(void)
{
    gms_sim *sim = gms_sim_create();
    T_OK(gms_gravity_set(sim, 0, 0, 1, 1) == 0);
    const double h = 0.5, m = 2;
    T_OK(gms_sim_set_time(sim, 0, h) == 0);
    int fr = -1, b = point_body(sim, "B", m, &fr);
    T_OK(b >= 0);
    const double F[3][3] = {{10, 0, 0}, {0, 4, 0}, {0, 0, -6}};
    int fc[3];
    for (int i = 0; i < 3; i++) {
        char nm[16];
        snprintf(nm, sizeof nm, "F%d", i + 1);
        fc[i] = gms_comp_alloc(sim, GMS_COMP_FORCE, nm, GMS_FRAME_INERTIAL);
        T_OK(fc[i] >= 0 && gms_comp_set_vector(sim, fc[i], F[i], NULL) == 0 && gms_comp_link(sim, fr, fc[i]) == 0);
    }
    T_OK(gms_comp_next(sim, fr) == fc[0] && gms_comp_next(sim, fc[0]) == fc[1] && gms_comp_next(sim, fc[1]) == fc[2] &&
         gms_comp_next(sim, fc[2]) == -1);
    T_CHECK(gms_sim_link(sim) == 0, "%s", gms_sim_error(sim));
    /* each step: the force the components give now, and v += h F / m */
    double vexp[3] = {0, 0, 0};
    struct {
        int unlink, relink;          /* component index or -1 */
        double f[3];                 /* expected total */
    } plan[] = {
        {-1, -1, {10, 4, -6}},
        {1, -1, {10, 0, -6}},        /* the middle one out */
        {0, -1, {0, 0, -6}},         /* the first one out */
        {-1, 1, {0, 4, -6}},         /* relinked at the end */
        {2, -1, {0, 4, 0}},          /* the first one of the chain now */
        {-1, 0, {10, 4, 0}},
        {-1, 2, {10, 4, -6}},
    };
    for (size_t k = 0; k < sizeof plan / sizeof plan[0]; k++) {
        if (plan[k].unlink >= 0) T_OK(gms_comp_unlink(sim, fc[plan[k].unlink]) == 0);
        if (plan[k].relink >= 0) T_OK(gms_comp_link(sim, fr, fc[plan[k].relink]) == 0);
        T_OK(run_steps(sim, 1) == 0);
        double f[3], v[3];
        body_force(sim, b, f);
        T_CHECK(max_diff(f, plan[k].f, 3) == 0, "step %zu: force %g %g %g, expected %g %g %g", k, f[0], f[1], f[2],
                plan[k].f[0], plan[k].f[1], plan[k].f[2]);
        for (int i = 0; i < 3; i++) vexp[i] += h * plan[k].f[i] / m;
        body_vel(sim, b, v);
        T_CHECK(max_diff(v, vexp, 3) < 1e-12, "step %zu: velocity off by %.3g", k, max_diff(v, vexp, 3));
    }
    /* the chain after the relinks: F2, F1, F3 */
    T_OK(gms_comp_next(sim, fr) == fc[1] && gms_comp_next(sim, fc[1]) == fc[0] && gms_comp_next(sim, fc[0]) == fc[2] &&
         gms_comp_next(sim, fc[2]) == -1);
    /* errors are values: something not linked, a summation element, no component */
    T_OK(gms_comp_unlink(sim, fc[1]) == 0);
    T_CHECK(gms_comp_unlink(sim, fc[1]) == GMS_EINPUT, "unlinking a component that is not linked is an error");
    T_OK(gms_comp_link(sim, fr, fc[1]) == 0);
    T_CHECK(gms_comp_unlink(sim, fr) == GMS_EINPUT && has(gms_sim_error(sim), "summation element"), "%s",
            gms_sim_error(sim));
    T_OK(gms_comp_unlink(sim, 12345) == GMS_EINPUT && gms_comp_unlink(sim, -1) == GMS_EINPUT);
    /* a freed component leaves its chain */
    T_OK(gms_comp_free(sim, fc[2]) == 0);
    T_OK(run_steps(sim, 1) == 0);
    double f[3];
    body_force(sim, b, f);
    const double f12[3] = {10, 4, 0};
    T_CHECK(max_diff(f, f12, 3) == 0, "after free: %g %g %g", f[0], f[1], f[2]);
    gms_sim_destroy(sim);
}

/* unlinking a mass component changes the total mass */
static void test_mass_unlink(void)
{
    gms_sim *sim = gms_sim_create();
    T_OK(gms_gravity_set(sim, 0, 0, 1, 1) == 0);
    T_OK(gms_sim_set_time(sim, 0, 0.25) == 0);
    int fr = -1, b = point_body(sim, "B", 2, &fr);
    int mr = gms_body_mprop(sim, b);
    int extra = gms_comp_alloc(sim, GMS_COMP_MASS, "payload", GMS_FRAME_INERTIAL);
    const double cg[3] = {3, 0, 0};
    T_OK(b >= 0 && extra >= 0 && gms_comp_set_mass(sim, extra, 6, cg, -1, NULL) == 0);
    T_OK(gms_comp_link(sim, mr, extra) == 0);
    int fc = gms_comp_alloc(sim, GMS_COMP_FORCE, "push", GMS_FRAME_INERTIAL);
    const double F[3] = {8, 0, 0};
    T_OK(fc >= 0 && gms_comp_set_vector(sim, fc, F, NULL) == 0 && gms_comp_link(sim, fr, fc) == 0);
    T_CHECK(gms_sim_link(sim) == 0, "%s", gms_sim_error(sim));
    double m, c[3], J[9], v[3];
    T_OK(gms_body_mass(sim, b, &m, c, J) == 0);
    T_NEAR(m, 8, 0);
    T_NEAR(c[0], 6.0 * 3 / 8, 1e-15);
    T_OK(run_steps(sim, 1) == 0);
    body_vel(sim, b, v);
    T_NEAR(v[0], 0.25 * 8 / 8, 1e-15);
    T_OK(gms_comp_unlink(sim, extra) == 0);
    T_OK(run_steps(sim, 1) == 0);
    T_OK(gms_body_mass(sim, b, &m, c, J) == 0);
    T_NEAR(m, 2, 0);
    T_NEAR(c[0], 0, 0);
    body_vel(sim, b, v);
    T_NEAR(v[0], 0.25 + 0.25 * 8 / 2, 1e-15);
    T_OK(gms_comp_link(sim, mr, extra) == 0);
    T_OK(run_steps(sim, 1) == 0);
    T_OK(gms_body_mass(sim, b, &m, c, J) == 0);
    T_NEAR(m, 8, 0);
    body_vel(sim, b, v);
    T_NEAR(v[0], 0.25 + 1 + 0.25, 1e-15);
    gms_sim_destroy(sim);
}

/* ---- the component type refusal ---- */
static void refusals(gms_sim *sim, const int root[3], const int comp[3], const char *when)
{
    static const char *const tn[3] = {"mass", "force", "moment"};
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
            if (r == c) continue;
            int rc = gms_comp_link(sim, root[r], comp[c]);
            char want[64];
            snprintf(want, sizeof want, "cannot link %s component", tn[c]);
            T_CHECK(rc == GMS_EINPUT && has(gms_sim_error(sim), want) && has(gms_sim_error(sim), tn[r]),
                    "%s: %s into a %s chain: %d, %s", when, tn[c], tn[r], rc, gms_sim_error(sim));
            /* refused means untouched: still unlinked, the chain unchanged */
            T_CHECK(gms_comp_next(sim, root[r]) == -1, "%s: the %s chain gained a component", when, tn[r]);
        }
}

static void test_type_refusal(void)
{
    gms_sim *sim = gms_sim_create();
    T_OK(gms_gravity_set(sim, 0, 0, 1, 1) == 0);
    T_OK(gms_sim_set_time(sim, 0, 0.5) == 0);
    int b = gms_body_add(sim, "B", GMS_ROOT);
    const double zero[3] = {0, 0, 0};
    T_OK(b >= 0 && gms_body_set_tstate(sim, b, GMS_FRAME_INERTIAL, GMS_INTEG_RECTANGULAR) == 0);
    T_OK(gms_body_set_pos(sim, b, zero) == 0 && gms_body_set_vel(sim, b, zero) == 0);
    int root[3] = {gms_body_set_mprop(sim, b, "M", GMS_FRAME_INERTIAL), gms_body_set_fvect(sim, b, "F", GMS_FRAME_INERTIAL),
                   gms_body_set_mvect(sim, b, "T", GMS_FRAME_INERTIAL)};
    /* the empty mass chain's element is the body's constant mass */
    T_OK(root[0] >= 0 && gms_comp_set_mass(sim, root[0], 4, zero, -1, NULL) == 0);
    int comp[3] = {gms_comp_alloc(sim, GMS_COMP_MASS, "m", GMS_FRAME_INERTIAL),
                   gms_comp_alloc(sim, GMS_COMP_FORCE, "f", GMS_FRAME_INERTIAL),
                   gms_comp_alloc(sim, GMS_COMP_MOMENT, "t", GMS_FRAME_INERTIAL)};
    for (int i = 0; i < 3; i++) T_OK(root[i] >= 0 && comp[i] >= 0 && gms_comp_type(sim, comp[i]) == GMS_COMP_MASS + i);
    refusals(sim, root, comp, "before link");
    /* other refusals: an unknown type, a value of the wrong kind, a root
     * into a chain, a component as a root, a second link */
    T_OK(gms_comp_alloc(sim, 7, "x", GMS_FRAME_INERTIAL) == GMS_EINPUT);
    T_OK(gms_comp_set_vector(sim, comp[0], zero, NULL) == GMS_EINPUT);
    T_OK(gms_comp_set_mass(sim, comp[1], 1, zero, -1, NULL) == GMS_EINPUT);
    T_OK(gms_comp_set_vector(sim, comp[2], zero, zero) == GMS_EINPUT);   /* a moment has no point */
    T_OK(gms_comp_link(sim, root[1], root[1]) == GMS_EINPUT);
    T_OK(gms_comp_link(sim, comp[1], comp[1]) == GMS_EINPUT && has(gms_sim_error(sim), "not a summation element"));
    T_CHECK(gms_sim_link(sim) == 0, "%s", gms_sim_error(sim));
    refusals(sim, root, comp, "after link");
    /* and the right chain takes each, once */
    const double f[3] = {2, -4, 6};
    T_OK(gms_comp_set_vector(sim, comp[1], f, NULL) == 0);
    for (int i = 0; i < 3; i++) T_OK(gms_comp_link(sim, root[i], comp[i]) == 0);
    T_OK(gms_comp_link(sim, root[1], comp[1]) == GMS_EINPUT && has(gms_sim_error(sim), "already linked"));
    T_OK(gms_comp_set_mass(sim, comp[0], 4, zero, -1, NULL) == 0);
    T_OK(run_steps(sim, 1) == 0);
    double F[3], v[3];
    body_force(sim, b, F);
    T_OK(max_diff(F, f, 3) == 0);
    body_vel(sim, b, v);
    const double ve[3] = {0.5 * 2 / 4, -0.5 * 4 / 4, 0.5 * 6 / 4};
    T_CHECK(max_diff(v, ve, 3) < 1e-15, "velocity %g %g %g", v[0], v[1], v[2]);
    gms_sim_destroy(sim);
}

/* ---- class 4: a model-updated transform ----
 * "Spin" claims [A:I] at link and keeps it at A turning about z at rate
 * w: M = R3(w t), rate (0, 0, w) in A, time tag t. */
typedef struct spin {
    int xf, updates;
    double w;
} spin;

static void spin_value(gms_xf *v, double w, double t)
{
    gms_xf_identity(v);
    rot(v->M, 3, w * t);
    v->w[2] = w;
}

static int spin_link(gms_model *m)
{
    spin *s = gms_model_data(m);
    gms_sim *sim = gms_model_sim(m);
    s->xf = gms_xform_find(sim, "[A:I]");
    if (s->xf < 0) return gms_model_error(m, GMS_EINPUT, "no [A:I]");
    int rc = gms_xform_claim(sim, s->xf, gms_model_id(m));
    if (rc) return rc;
    /* claiming again is harmless for the same model */
    return gms_xform_claim(sim, s->xf, gms_model_id(m));
}

static int spin_update(gms_model *m, double t)
{
    spin *s = gms_model_data(m);
    gms_xf v;
    spin_value(&v, s->w, t);
    s->updates++;
    return gms_xform_update(gms_model_sim(m), s->xf, &v, t);
}

static int spin_start(gms_model *m) { return spin_update(m, gms_sim_time(gms_model_sim(m))); }

static const gms_model_class spin_class = {
    .keyword = "Spin",
    .kind = GMS_MODEL_ENV,
    .size = sizeof(spin),
    .summary = "turns frame A about z",
    .link = spin_link,
    .start = spin_start,
    .update = spin_update,
};

static void test_class4(void)
{
    const double w = 0.05, h = 0.5;
    gms_sim *sim = gms_sim_create();
    T_OK(gms_gravity_set(sim, 0, 0, 1, 1) == 0);
    T_OK(gms_sim_set_time(sim, 0, h) == 0);
    int A = gms_frame_add(sim, "A"), B = gms_frame_add(sim, "B");
    int xa = gms_xform_declare(sim, "[A:I]", A, GMS_FRAME_INERTIAL);
    int xba = gms_xform_declare(sim, "[B:A]", B, A);
    int xbi = gms_xform_declare(sim, "[B:I]", B, GMS_FRAME_INERTIAL);
    double MBA[9];
    rot(MBA, 1, 0.3);
    const double dBA[3] = {1, 2, 3};
    T_OK(xa >= 0 && xba >= 0 && xbi >= 0);
    T_OK(gms_xform_set_constant(sim, xba, MBA, dBA) == 0);
    T_OK(gms_xform_set_using(sim, xbi, xba, xa) == 0);
    int mid = gms_model_create(sim, &spin_class, "spinner");
    T_OK(mid >= 0);
    spin *sp = gms_model_data(gms_model_get(sim, mid));
    sp->w = w;
    /* only a claimed transform takes updates; a constant cannot be claimed */
    gms_xf v0;
    spin_value(&v0, w, 0);
    T_OK(gms_xform_update(sim, xa, &v0, 0) == GMS_ERUN);
    T_OK(gms_xform_claim(sim, xba, mid) == GMS_EINPUT && has(gms_sim_error(sim), "already computed otherwise"));
    /* a body pushed by a force fixed in A */
    int fr = -1, b = point_body(sim, "P", 2, &fr);
    int fc = gms_comp_alloc(sim, GMS_COMP_FORCE, "jet", A);
    const double FA[3] = {3, 0, 0};
    T_OK(b >= 0 && fc >= 0 && gms_comp_set_vector(sim, fc, FA, NULL) == 0 && gms_comp_link(sim, fr, fc) == 0);
    T_CHECK(gms_sim_link(sim) == 0, "%s", gms_sim_error(sim));
    T_OK(gms_xform_class(sim, xa) == GMS_XF_MODEL);
    char desc[256];
    gms_xform_describe(sim, xa, desc, sizeof desc);
    T_CHECK(has(desc, "updated by model \"spinner\""), "%s", desc);
    /* another model may not take it over */
    T_OK(gms_xform_claim(sim, xa, mid + 1) == GMS_EINPUT);
    T_OK(sp->updates == 1);   /* Start */

    /* through the run: the model updates at the start of each cycle, the
     * force follows A, the composite [B:I] = [B:A][A:I] follows too */
    double vexp[3] = {0, 0, 0};
    for (int n = 0; n < 40; n++) {
        double tn = n * h, MA[9], fI[3], f[3], v[3];
        T_OK(run_steps(sim, 1) == 0);
        rot(MA, 3, w * tn);
        mtvec(fI, MA, FA);
        body_force(sim, b, f);
        T_CHECK(max_diff(f, fI, 3) < 1e-14, "t=%g: force %g %g %g, expected %g %g %g", tn, f[0], f[1], f[2], fI[0],
                fI[1], fI[2]);
        for (int i = 0; i < 3; i++) vexp[i] += h * fI[i] / 2;
        body_vel(sim, b, v);
        T_CHECK(max_diff(v, vexp, 3) < 1e-13, "t=%g: velocity off by %.3g", tn, max_diff(v, vexp, 3));
    }
    T_OK(sp->updates == 41);
    /* now t = 20, the last update at 19.5: [A:I] is extrapolated with its
     * rate to the exact value, and the composite is [B:A] after it */
    double t = gms_sim_time(sim), MA[9], MB[9], dB[3];
    T_NEAR(t, 20, 0);
    const gms_xf *xv = gms_xform_eval(sim, xa, t);
    rot(MA, 3, w * t);
    T_OK(xv && max_diff(xv->M, MA, 9) < 1e-14);
    xv = gms_xform_eval(sim, xbi, t);
    mmul(MB, MBA, MA);
    /* d of [B:I]: B's origin in I = A's origin in I (zero) + [A:I]^T dBA */
    mtvec(dB, MA, dBA);
    T_OK(xv && max_diff(xv->M, MB, 9) < 1e-14 && max_diff(xv->d, dB, 3) < 1e-14);

    /* time-tag refresh: a new value at the same time reaches the
     * composite (no stale cache), and one at a later time too */
    gms_xf v1;
    spin_value(&v1, w, t);
    v1.d[0] = 5;
    T_OK(gms_xform_update(sim, xa, &v1, t) == 0);
    xv = gms_xform_eval(sim, xbi, t);
    double e5[3] = {5, 0, 0}, d5[3];
    mtvec(d5, MA, dBA);
    for (int i = 0; i < 3; i++) d5[i] += e5[i];
    T_CHECK(xv && max_diff(xv->d, d5, 3) < 1e-14, "the composite kept the old value");
    gms_xf v2;
    spin_value(&v2, -w, 100);   /* a jump: another angle, the other way round */
    T_OK(gms_xform_update(sim, xa, &v2, 100) == 0);
    xv = gms_xform_eval(sim, xbi, 100);
    rot(MA, 3, -w * 100);
    mmul(MB, MBA, MA);
    T_CHECK(xv && max_diff(xv->M, MB, 9) < 1e-14, "the composite did not follow the update at t=100");
    /* and between updates it is extrapolated with the new rate */
    xv = gms_xform_eval(sim, xbi, 104);
    rot(MA, 3, -w * 104);
    mmul(MB, MBA, MA);
    T_CHECK(xv && max_diff(xv->M, MB, 9) < 1e-14, "extrapolation with the updated rate");
    xv = gms_xform_eval(sim, xa, 104);
    T_OK(xv && xv->w[2] == -w);
    gms_sim_destroy(sim);
}

/* a claimed transform that is never updated has no value: an error, not
 * an identity */
static int nop_link(gms_model *m) { return gms_xform_claim(gms_model_sim(m), gms_xform_find(gms_model_sim(m), "[A:I]"), gms_model_id(m)); }
static const gms_model_class lazy_class = {
    .keyword = "Lazy",
    .kind = GMS_MODEL_ENV,
    .summary = "claims [A:I] and never updates it",
    .link = nop_link,
};

static void test_class4_no_value(void)
{
    gms_sim *sim = gms_sim_create();
    T_OK(gms_gravity_set(sim, 0, 0, 1, 1) == 0);
    T_OK(gms_sim_set_time(sim, 0, 1) == 0);
    int A = gms_frame_add(sim, "A");
    int xa = gms_xform_declare(sim, "[A:I]", A, GMS_FRAME_INERTIAL);
    T_OK(xa >= 0 && gms_model_create(sim, &lazy_class, "lazy") >= 0);
    T_CHECK(gms_sim_link(sim) == 0, "%s", gms_sim_error(sim));
    T_OK(gms_xform_class(sim, xa) == GMS_XF_MODEL);
    T_CHECK(gms_xform_eval(sim, xa, 0) == NULL && has(gms_sim_error(sim), "has no value yet"), "%s", gms_sim_error(sim));
    gms_sim_destroy(sim);
}

/* Attaching a body to one of its descendants is refused before any stack
 * is touched: the failed attach leaves no half-built stack, and a valid
 * attach afterwards works (found by review: the relink failed after the
 * stack had taken the member). */
static void test_attach_to_descendant(void)
{
    gms_sim *sim = gms_sim_create();
    int fa, fb;
    T_OK(gms_gravity_set(sim, 0, 0, 1, 1) == 0);
    int a = point_body(sim, "A", 10, &fa), b = point_body(sim, "B", 5, &fb);
    T_OK(a >= 0 && b >= 0 && gms_body_relink(sim, b, a) == 0);
    T_CHECK(gms_sim_link(sim) == 0, "%s", gms_sim_error(sim));
    T_CHECK(gms_body_attach(sim, a, b) != 0, "attach of A to its child B accepted");
    T_CHECK(has(gms_sim_error(sim), "own ancestor"), "%s", gms_sim_error(sim));
    T_OK(gms_body_attached_to(sim, a) == -1 && gms_body_attached_to(sim, b) == -1);
    T_OK(!gms_body_docked(sim, a) && !gms_body_docked(sim, b));
    T_OK(gms_body_parent(sim, b) == a && gms_body_parent(sim, a) == GMS_ROOT);
    T_CHECK(gms_sim_step(sim) == 0, "%s", gms_sim_error(sim));
    T_CHECK(gms_body_attach(sim, b, a) == 0, "%s", gms_sim_error(sim));
    T_OK(gms_body_attached_to(sim, b) == a && gms_body_docked(sim, a) && gms_body_docked(sim, b));
    for (int i = 0; i < 3; i++) T_CHECK(gms_sim_step(sim) == 0, "%s", gms_sim_error(sim));
    T_CHECK(gms_body_detach(sim, b) == 0, "%s", gms_sim_error(sim));
    T_OK(!gms_body_docked(sim, a) && !gms_body_docked(sim, b));
    gms_sim_destroy(sim);
}

/* A model whose update fails without a message, and a Set action naming
 * no model: each is an error naming what failed (review: the first gave an
 * empty or stale message, the second indexed past the models). */
static int silent_update(gms_model *m, double t)
{
    (void)m;
    return t >= 1 ? -1 : 0;
}

static const gms_model_class silent_class = {
    .keyword = "Silent",
    .kind = GMS_MODEL_CTRL,
    .summary = "fails at t = 1 without a message",
    .update = silent_update,
};

static void test_failure_messages(void)
{
    gms_sim *sim = gms_sim_create();
    T_OK(gms_gravity_set(sim, 0, 0, 1, 1) == 0);
    T_OK(gms_sim_set_time(sim, 0, 0.5) == 0);
    int fr, b = point_body(sim, "B", 1, &fr);
    T_OK(b >= 0 && gms_model_create(sim, &silent_class, "quiet one") >= 0);
    gms_event ev = {0};
    ev.kind = GMS_EVENT_AT;
    ev.time = 0.5;
    ev.once = 1;
    ev.action.type = GMS_ACT_SET;
    ev.action.model = 7;   /* no such model */
    snprintf(ev.action.key, sizeof ev.action.key, "on");
    T_OK(gms_event_add(sim, &ev) == 0);
    T_CHECK(gms_sim_link(sim) == 0, "%s", gms_sim_error(sim));
    T_CHECK(gms_sim_step(sim) == 0, "%s", gms_sim_error(sim));
    int rc = gms_sim_step(sim);   /* the event at 0.5 s */
    T_CHECK(rc != 0 && has(gms_sim_error(sim), "no model 7"), "rc %d: %s", rc, gms_sim_error(sim));
    gms_sim_destroy(sim);
    /* the silent failure, without the event */
    sim = gms_sim_create();
    T_OK(gms_gravity_set(sim, 0, 0, 1, 1) == 0);
    T_OK(gms_sim_set_time(sim, 0, 0.5) == 0);
    b = point_body(sim, "B", 1, &fr);
    T_OK(b >= 0 && gms_model_create(sim, &silent_class, "quiet one") >= 0);
    T_CHECK(gms_sim_link(sim) == 0, "%s", gms_sim_error(sim));
    rc = 0;
    for (int i = 0; i < 4 && !rc; i++) rc = gms_sim_step(sim);
    T_CHECK(rc != 0 && has(gms_sim_error(sim), "model \"quiet one\": update failed"), "rc %d: %s", rc,
            gms_sim_error(sim));
    gms_sim_destroy(sim);
}

int main(void)
{
    T_RUN(test_failure_messages);
    T_RUN(test_attach_to_descendant);
    T_RUN(test_comp_unlink);
    T_RUN(test_mass_unlink);
    T_RUN(test_type_refusal);
    T_RUN(test_class4);
    T_RUN(test_class4_no_value);
    T_END();
}
