/* Method switches in the middle of a run (conventions.md, 11.6): for every
 * ordered pair of methods, switching the translation, the angular rate, the
 * quaternion, or a docked stack, the error after the switch is that of a
 * fresh start of the target method from the state at the switch.  A switch
 * into a multistep method from a lower-order one (or with too short a
 * history) must rebuild the history by the backward start; the old
 * method's states are no valid history (issue 8, item 4: 12 km after a
 * rectangular -> Cowell switch where a fresh start is within 2e-5 m, and a
 * velocity 4.06 m/s off the rate of the positions).  Measured numbers are
 * printed, the bounds asserted. */
#include "gms/gms.h"
#include "gms/init.h"
#include "closed_forms.h"
#include "t.h"
#include "tmath.h"
#include "tsim.h"

#define MU 3.986004418e14   /* m^3/s^2 */
#define R0 7.0e6            /* m: circular orbit radius */

enum { PARTICLE, GENERIC, STACK };
static const char *const KIND[3] = {"particle", "6-DOF", "stack"};

/* |q - p| up to the sign (q and -q are the same attitude) */
static double q_dist(const double q[4], const double p[4])
{
    double s = 0, t = 0;
    for (int i = 0; i < 4; i++) {
        s += (q[i] - p[i]) * (q[i] - p[i]);
        t += (q[i] + p[i]) * (q[i] + p[i]);
    }
    return sqrt(fmin(s, t));
}

/* ------------------------------------------------------------ translation */

/* One orbiter (PARTICLE: translation only, the particle fast path;
 * GENERIC: with mass and a rotational state, the general path; STACK: two
 * coincident massless particles docked at link, the composite path) from
 * r0, v0 at t0 with step h, every group on `method`.  *b is the body whose
 * state is read; *sw the body a Switch is applied to (for a stack, the
 * attached member: a switch on any member switches the stack). */
static gms_sim *orbit_sim(int kind, int method, int paper, double t0, double h, const double r0[3],
                          const double v0[3], int *b, int *sw)
{
    gms_sim *sim = gms_sim_create();
    if (!sim) return NULL;
    if (gms_gravity_set(sim, 1, 0, MU, 6.378e6) || gms_sim_set_time(sim, t0, h) || gms_sim_set_start(sim, paper))
        goto fail;
    int n = kind == STACK ? 2 : 1;
    int id[2];
    for (int i = 0; i < n; i++) {
        id[i] = gms_body_add(sim, i ? "Dock" : "Sat", GMS_ROOT);
        if (id[i] < 0 || gms_body_set_tstate(sim, id[i], GMS_FRAME_INERTIAL, method) ||
            gms_body_set_pos(sim, id[i], r0) || gms_body_set_vel(sim, id[i], v0))
            goto fail;
    }
    if (kind == GENERIC) {
        int f = gms_frame_add(sim, "Sat body");
        if (f < 0 || gms_body_set_rstate(sim, id[0], f, method) ||
            gms_body_set_quat(sim, id[0], GMS_FRAME_INERTIAL, method))
            goto fail;
        int root = gms_body_set_mprop(sim, id[0], "mass", f);
        int c = gms_comp_alloc(sim, GMS_COMP_MASS, "structure", f);
        const double J[6] = {1, 2, 3, 0, 0, 0};
        if (root < 0 || c < 0 || gms_comp_set_mass(sim, c, 10.0, NULL, -1, J) || gms_comp_link(sim, root, c))
            goto fail;
    }
    if (gms_sim_link(sim)) goto fail;
    if (kind == STACK && gms_body_attach(sim, id[1], id[0])) goto fail;
    *b = id[0];
    *sw = id[n - 1];
    return sim;
fail:
    fprintf(stderr, "orbit_sim: %s\n", gms_sim_error(sim));
    gms_sim_destroy(sim);
    return NULL;
}

#define N1 1000   /* steps before the switch (h = 1 s) */
#define N2 2000   /* steps after it */

typedef struct tresult {
    double err_r, err_v;   /* at the end, against Kepler from the switch state */
    double vrate;          /* max |v - d r/dt| after the switch (4th-order difference) */
    int ok;
} tresult;

/* Propagate N steps from the sim's current state, recording the error at
 * the end against the Kepler solution from (rs, vs, ts) and the velocity
 * against the rate of the positions. */
static tresult follow(gms_sim *sim, int b, long N, const double rs[3], const double vs[3])
{
    tresult res = {0, 0, 0, 0};
    const double h = gms_sim_dt(sim);
    double r[5][3], v[5][3];   /* the last five states, r[4] newest */
    gms_state st;
    gms_body_state(sim, b, &st);
    memcpy(r[4], st.r, sizeof st.r);
    memcpy(v[4], st.v, sizeof st.v);
    for (long k = 1; k <= N; k++) {
        if (run_steps(sim, 1)) return res;
        memmove(r, r + 1, 4 * sizeof r[0]);
        memmove(v, v + 1, 4 * sizeof v[0]);
        gms_body_state(sim, b, &st);
        memcpy(r[4], st.r, sizeof st.r);
        memcpy(v[4], st.v, sizeof st.v);
        if (k >= 4) {
            /* (-r(n+2) + 8 r(n+1) - 8 r(n-1) + r(n-2)) / 12h: truncation
             * ~3e-10 m/s here, round-off ~2e-9 m/s */
            double d[3];
            for (int i = 0; i < 3; i++)
                d[i] = (-r[4][i] + 8 * r[3][i] - 8 * r[1][i] + r[0][i]) / (12 * h) - v[2][i];
            res.vrate = fmax(res.vrate, vnorm(d));
        }
    }
    double rk[3], vk[3];
    if (cf_kepler_propagate(MU, rs, vs, (double)N * h, rk, vk)) return res;
    res.err_r = vdist(r[4], rk);
    res.err_v = vdist(v[4], vk);
    res.ok = 1;
    return res;
}

/* from -> to at t = N1 against a fresh start of `to` from the switch state */
static void translation_case(int kind, int paper, int from, int to)
{
    const double r0[3] = {R0, 0, 0}, v0[3] = {0, sqrt(MU / R0), 0};
    int b, sw, fb, fsw;
    gms_sim *sim = orbit_sim(kind, from, paper, 0.0, 1.0, r0, v0, &b, &sw);
    T_OK(sim != NULL);
    if (!sim) return;
    T_OK(run_steps(sim, N1) == 0);
    gms_state s1;
    T_OK(gms_body_state(sim, b, &s1) & 1);
    T_OK(gms_body_set_methods(sim, sw, to, kind == GENERIC ? to : -1, kind == GENERIC ? to : -1) == 0);
    tresult sr = follow(sim, b, N2, s1.r, s1.v);
    gms_sim *fresh = orbit_sim(kind, to, paper, gms_sim_time(sim) - N2, 1.0, s1.r, s1.v, &fb, &fsw);
    T_OK(fresh != NULL);
    if (!fresh) {
        gms_sim_destroy(sim);
        return;
    }
    tresult fr = follow(fresh, fb, N2, s1.r, s1.v);
    T_CHECK(sr.ok && fr.ok, "%s %s -> %s: %s %s", KIND[kind], gms_integ_name(from), gms_integ_name(to),
            gms_sim_error(sim), gms_sim_error(fresh));
    printf("%-8s%s %-11s -> %-11s: |dr| %.3g m (fresh %.3g), |dv| %.3g m/s (fresh %.3g), |v - dr/dt| %.3g m/s "
           "(fresh %.3g)\n",
           KIND[kind], paper ? " paper" : "", gms_integ_name(from), gms_integ_name(to), sr.err_r, fr.err_r, sr.err_v,
           fr.err_v, sr.vrate, fr.vrate);
    /* as well as a fresh start (the floors: Cowell's round-off walk is
     * ~2e-5 m and ~1e-8 m/s here) */
    T_CHECK(sr.err_r <= 2 * fr.err_r + 1e-4, "%s %s -> %s: position error %.3g m, fresh start %.3g m", KIND[kind],
            gms_integ_name(from), gms_integ_name(to), sr.err_r, fr.err_r);
    T_CHECK(sr.err_v <= 2 * fr.err_v + 1e-7, "%s %s -> %s: velocity error %.3g m/s, fresh start %.3g m/s",
            KIND[kind], gms_integ_name(from), gms_integ_name(to), sr.err_v, fr.err_v);
    if (to == GMS_INTEG_COWELL && !paper) {
        /* the reported velocity is the rate of the reported positions */
        T_CHECK(sr.vrate < 1e-6, "%s %s -> Cowell: |v - dr/dt| = %.3g m/s", KIND[kind], gms_integ_name(from),
                sr.vrate);
        T_CHECK(sr.err_r < 1e-3, "%s %s -> Cowell: %.3g m from the exact solution", KIND[kind], gms_integ_name(from),
                sr.err_r);
    }
    if (paper) {
        /* and no better: the rebuilt history is the paper's first-order
         * one, not the old method's states */
        T_CHECK(sr.err_r >= 0.5 * fr.err_r, "%s paper %s -> %s: position error %.3g m, fresh start %.3g m",
                KIND[kind], gms_integ_name(from), gms_integ_name(to), sr.err_r, fr.err_r);
    }
    gms_sim_destroy(fresh);
    gms_sim_destroy(sim);
}

static void test_translation_pairs(void)
{
    for (int from = 0; from < GMS_INTEG_COUNT; from++)
        for (int to = 0; to < GMS_INTEG_COUNT; to++) translation_case(PARTICLE, 0, from, to);
}

static void test_translation_pairs_generic(void)
{
    for (int from = 0; from < GMS_INTEG_COUNT; from++)
        for (int to = 0; to < GMS_INTEG_COUNT; to++) translation_case(GENERIC, 0, from, to);
}

static void test_stack_pairs(void)
{
    for (int from = 0; from < GMS_INTEG_COUNT; from++)
        for (int to = 0; to < GMS_INTEG_COUNT; to++) translation_case(STACK, 0, from, to);
}

/* with PaperStart the rebuilt history is the paper's first-order one, as
 * for a fresh start */
static void test_paper_start_switch(void)
{
    for (int from = 0; from < GMS_INTEG_COUNT; from++) translation_case(PARTICLE, 1, from, GMS_INTEG_COWELL);
    translation_case(GENERIC, 1, GMS_INTEG_RECTANGULAR, GMS_INTEG_COWELL);
    translation_case(STACK, 1, GMS_INTEG_TRAPEZOIDAL, GMS_INTEG_COWELL);
}

/* A switch of one group leaves the valid histories of the others alone: a
 * 6-DOF body whose translation is Cowell throughout, its rotation switched
 * from rectangular to Cowell, moves exactly like one never switched. */
static void test_groups_independent(void)
{
    const double r0[3] = {R0, 0, 0}, v0[3] = {0, sqrt(MU / R0), 0};
    int b1, s1, b2, s2;
    gms_sim *a = orbit_sim(GENERIC, GMS_INTEG_COWELL, 0, 0.0, 1.0, r0, v0, &b1, &s1);
    gms_sim *c = orbit_sim(GENERIC, GMS_INTEG_COWELL, 0, 0.0, 1.0, r0, v0, &b2, &s2);
    T_OK(a && c);
    if (!a || !c) goto out;
    T_OK(gms_body_set_methods(a, s1, -1, GMS_INTEG_RECTANGULAR, GMS_INTEG_RECTANGULAR) == 0);
    T_OK(run_steps(a, 100) == 0 && run_steps(c, 100) == 0);
    T_OK(gms_body_set_methods(a, s1, -1, GMS_INTEG_COWELL, GMS_INTEG_COWELL) == 0);
    T_OK(run_steps(a, 100) == 0 && run_steps(c, 100) == 0);
    gms_state x, y;
    gms_body_state(a, b1, &x);
    gms_body_state(c, b2, &y);
    T_CHECK(vdist(x.r, y.r) == 0 && vdist(x.v, y.v) == 0, "translation changed by a rotation switch: %.3g m",
            vdist(x.r, y.r));
out:
    gms_sim_destroy(a);
    gms_sim_destroy(c);
}

/* The reproduction through the scenario language: the event
 * action goes through the same switch. */
static void test_scenario_switch(void)
{
    char text[1024];
    snprintf(text, sizeof text,
             "Units \"SI\"\nGravity On Degree 0 GM %.17g\n#define deltaT 1\n"
             "Body \"Sat\"\nPos %.17g, 0, 0\nVel 0, %.17g, 0\nTstate \"inertial\" Integ \"rectangular\"\n"
             "After 1000 Switch \"Sat\" Tstate \"Cowell\"\n",
             MU, R0, sqrt(MU / R0));
    gms_scenario *sc = gms_scenario_new();
    T_OK(sc != NULL);
    if (!sc) return;
    int rc = gms_scenario_load_string(sc, "switch.sim", text, strlen(text));
    T_CHECK(rc == 0, "load: %d", rc);
    gms_sim *sim = rc ? NULL : gms_scenario_sim(sc);
    if (sim) {
        int b = gms_body_find(sim, "Sat");
        T_OK(run_steps(sim, N1) == 0);
        gms_state s1;
        gms_body_state(sim, b, &s1);
        tresult sr = follow(sim, b, N2, s1.r, s1.v);
        int tm = -1;
        gms_body_methods(sim, b, &tm, NULL, NULL);
        printf("scenario rectangular -> Cowell at 1000 s: |dr| %.3g m at 3000 s, |v - dr/dt| %.3g m/s\n", sr.err_r,
               sr.vrate);
        T_CHECK(tm == GMS_INTEG_COWELL, "method %d", tm);
        T_CHECK(sr.ok && sr.err_r < 1e-3, "position error %.3g m (a fresh start: 5e-5 m)", sr.err_r);
        T_CHECK(sr.vrate < 1e-6, "|v - dr/dt| = %.3g m/s", sr.vrate);
    }
    gms_scenario_free(sc);
}

/* --------------------------------------------------------------- rotation */

static const double I3[3] = {1, 2, 3};

/* a torque-free rigid body (rotational state only) from w0, q0 at t0 */
static gms_sim *rigid_sim(int wm, int qm, double t0, double h, const double w0[3], const double q0[4], int *b)
{
    gms_sim *sim = gms_sim_create();
    if (!sim || gms_gravity_set(sim, 0, 0, 1, 1) || gms_sim_set_time(sim, t0, h)) goto fail;
    int f = gms_frame_add(sim, "body axes");
    *b = gms_body_add(sim, "rigid", GMS_ROOT);
    if (f < 0 || *b < 0) goto fail;
    if (gms_body_set_rstate(sim, *b, f, wm) || gms_body_set_quat(sim, *b, GMS_FRAME_INERTIAL, qm) ||
        gms_body_set_angvel(sim, *b, w0) || (q0 && gms_body_set_quat_ic(sim, *b, q0)))
        goto fail;
    int root = gms_body_set_mprop(sim, *b, "mass", f);
    int c = gms_comp_alloc(sim, GMS_COMP_MASS, "structure", f);
    const double J[6] = {I3[0], I3[1], I3[2], 0, 0, 0}, cg[3] = {0, 0, 0};
    if (root < 0 || c < 0 || gms_comp_set_mass(sim, c, 1.0, cg, -1, J) || gms_comp_link(sim, root, c)) goto fail;
    if (gms_sim_link(sim)) goto fail;
    return sim;
fail:
    if (sim) fprintf(stderr, "rigid_sim: %s\n", gms_sim_error(sim));
    gms_sim_destroy(sim);
    return NULL;
}

#define RH 0.01   /* s */
#define RN1 100
#define RN2 300

/* group 0: the angular rate switches (the quaternion on Cowell
 * throughout); 1: the quaternion switches (the rate on Cowell); 2: both.  The rate is compared with
 * the Jacobi-elliptic solution from the switch state, the attitude with an
 * RK4 run at h/20 from it. */
static void rotation_case(int group, int from, int to)
{
    static const char *const what[3] = {"rate", "quaternion", "both"};
    const double w0[3] = {1, 0.2, 2};
    const int wf = group == 1 ? GMS_INTEG_COWELL : from, qf = group == 0 ? GMS_INTEG_COWELL : from;
    const int wt = group == 1 ? GMS_INTEG_COWELL : to, qt = group == 0 ? GMS_INTEG_COWELL : to;
    int b, fb, rb;
    gms_sim *sim = rigid_sim(wf, qf, 0.0, RH, w0, NULL, &b);
    T_OK(sim != NULL);
    if (!sim) return;
    T_OK(run_steps(sim, RN1) == 0);
    gms_state s1;
    T_OK(gms_body_state(sim, b, &s1) == 2);
    T_OK(gms_body_set_methods(sim, b, -1, group == 1 ? -1 : to, group == 0 ? -1 : to) == 0);
    gms_sim *fresh = rigid_sim(wt, qt, RN1 * RH, RH, s1.w, s1.q, &fb);
    gms_sim *ref = rigid_sim(GMS_INTEG_RK4, GMS_INTEG_RK4, RN1 * RH, RH / 20, s1.w, s1.q, &rb);
    T_OK(fresh && ref);
    if (!fresh || !ref) goto out;
    cf_torque_free tf;
    T_OK(cf_torque_free_init(&tf, I3, s1.w) == 0);
    double ew = 0, ewf = 0, eq = 0, eqf = 0;
    int bad = 0;
    for (int k = 1; k <= RN2; k++) {
        bad |= run_steps(sim, 1) | run_steps(fresh, 1) | run_steps(ref, 20);
        gms_state x, y, z;
        gms_body_state(sim, b, &x);
        gms_body_state(fresh, fb, &y);
        gms_body_state(ref, rb, &z);
        double w[3];
        cf_torque_free_omega(&tf, k * RH, w);
        ew = fmax(ew, vdist(x.w, w));
        ewf = fmax(ewf, vdist(y.w, w));
        eq = fmax(eq, q_dist(x.q, z.q));
        eqf = fmax(eqf, q_dist(y.q, z.q));
    }
    T_OK(bad == 0);
    printf("rotation %-10s %-11s -> %-11s: max |dw| %.3g (fresh %.3g), max |dq| %.3g (fresh %.3g)\n", what[group],
           gms_integ_name(from), gms_integ_name(to), ew, ewf, eq, eqf);
    /* floors: round-off of the rate and RK4 at h/20 for the attitude */
    T_CHECK(ew <= 2 * ewf + 1e-12, "%s %s -> %s: rate error %.3g, fresh start %.3g", what[group],
            gms_integ_name(from), gms_integ_name(to), ew, ewf);
    T_CHECK(eq <= 2 * eqf + 1e-11, "%s %s -> %s: attitude error %.3g, fresh start %.3g", what[group],
            gms_integ_name(from), gms_integ_name(to), eq, eqf);
out:
    gms_sim_destroy(ref);
    gms_sim_destroy(fresh);
    gms_sim_destroy(sim);
}

static void test_rotation_pairs(void)
{
    for (int g = 0; g < 3; g++)
        for (int from = 0; from < GMS_INTEG_COUNT; from++)
            for (int to = 0; to < GMS_INTEG_COUNT; to++) rotation_case(g, from, to);
}

int main(void)
{
    T_RUN(test_translation_pairs);
    T_RUN(test_translation_pairs_generic);
    T_RUN(test_stack_pairs);
    T_RUN(test_paper_start_switch);
    T_RUN(test_groups_independent);
    T_RUN(test_scenario_switch);
    T_RUN(test_rotation_pairs);
    T_END();
}
