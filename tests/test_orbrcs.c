/* OrbRCS: every one of the 44 jets fired alone for a 0.04 s command in a
 * 0.1 s step (shorter than the step, with its on/off delays) gives the
 * impulse and the angular impulse about the CG expected from the jet table
 * (force * on-time; r x F about the CG in body axes through [B:OV] =
 * diag(-1, 1, -1) with the CG), observed as the velocity and angular
 * velocity change of a free vehicle with gravity off, for several
 * integration methods; propellant; multi-step pulses; SI units; link
 * errors. */
#include "gms/gms.h"
#include "gms/init.h"
#include "gms/models.h"
#include "t.h"

#include <stdlib.h>

/* the jet table as printed in reference/orbiter-rcs-jets.csv: structural
 * position (in) and structural-axes force (lbf), to check the model's copy */
static const double table[44][6] = {
    {306.7, -14.7, 393.0, 879.4, 26.2, -119.9},   {306.7, 14.7, 393.0, 879.4, -26.2, -119.9},
    {306.7, 0.0, 394.5, 879.4, 0.0, -119.9},      {362.7, -69.5, 373.7, 26.3, 873.6, -18.2},
    {364.7, -71.7, 359.3, 21.0, 870.3, -0.5},     {362.7, 69.5, 373.7, 26.3, -873.6, -18.2},
    {364.7, 71.7, 359.3, 21.0, -870.3, -0.5},     {350.9, -14.4, 413.5, 32.3, 11.7, -874.4},
    {350.9, 14.4, 413.5, 32.3, -11.7, -874.4},    {350.9, 0.0, 414.5, 31.9, 0.0, -873.5},
    {333.8, -61.4, 357.0, 28.0, 616.4, 639.5},    {333.8, 61.4, 357.0, 28.0, -616.4, 639.5},
    {348.4, -66.2, 358.4, 24.8, 612.6, 639.4},    {348.4, 66.2, 358.4, 24.8, -612.6, 639.4},
    {324.4, -59.7, 350.1, 0.8, 17.0, 17.6},       {324.4, 59.7, 350.1, 0.8, -17.0, 17.6},
    {1555.3, -124.0, 473.1, -856.8, 0.0, -151.1}, {1555.3, -137.0, 473.1, -856.8, 0.0, -151.1},
    {1516.0, -149.9, 459.0, 0.0, 870.5, 22.4},    {1529.0, -149.9, 459.0, 0.0, 870.5, 22.4},
    {1542.0, -149.9, 459.0, 0.0, 870.5, 22.4},    {1555.0, -149.9, 459.0, 0.0, 870.5, 22.4},
    {1516.0, -132.0, 480.5, 0.0, 0.0, -870.0},    {1529.0, -132.0, 480.5, 0.0, 0.0, -870.0},
    {1542.0, -132.0, 480.5, 0.0, 0.0, -870.0},    {1516.0, -112.0, 437.4, -170.4, 291.8, 801.7},
    {1529.0, -111.0, 440.0, -170.4, 291.8, 801.7}, {1542.0, -110.1, 442.6, -170.4, 291.8, 801.7},
    {1565.0, -149.9, 459.0, 0.0, 24.0, 0.6},      {1565.0, -118.0, 455.4, 0.0, 0.0, 24.0},
    {1555.3, 124.0, 473.1, -856.8, 0.0, -151.1},  {1555.3, 137.0, 473.1, -856.8, 0.0, -151.1},
    {1516.0, 149.9, 459.0, 0.0, -870.5, 22.4},    {1529.0, 149.9, 459.0, 0.0, -870.5, 22.4},
    {1542.0, 149.9, 459.0, 0.0, -870.5, 22.4},    {1555.0, 149.9, 459.0, 0.0, -870.5, 22.4},
    {1516.0, 132.0, 480.5, 0.0, 0.0, -870.0},     {1529.0, 132.0, 480.5, 0.0, 0.0, -870.0},
    {1542.0, 132.0, 480.5, 0.0, 0.0, -870.0},     {1516.0, 112.0, 437.4, -170.4, -291.8, 801.7},
    {1529.0, 111.0, 440.0, -170.4, -291.8, 801.7}, {1542.0, 110.1, 442.6, -170.4, -291.8, 801.7},
    {1565.0, 149.9, 459.0, 0.0, -24.0, 0.6},      {1565.0, 118.0, 455.4, 0.0, 0.0, 24.0},
};

static const double CG[3] = {92.48, 0.0, 31.6}, MASS = 7000.0;

/* a free vehicle at rest, gravity off, identity attitude (body = inertial) */
static gms_scenario *vehicle(const char *tm, const char *wm, const char *qm, double h, const char *extra)
{
    char text[4096];
    snprintf(text, sizeof text,
             "#define TimeIC 0\n#define deltaT %.17g\n"
             "%s\n"
             "Gravity Off\n"
             "Frame \"orbiter body\"\nFrame \"orbiter vehicle\"\n"
             "Transform \"[B:OV]\" To \"orbiter body\" From \"orbiter vehicle\"\n"
             "Construct \"static\" Matrix -1,0,0, 0,1,0, 0,0,-1, Vector 0,0,0\n"
             "Body \"Shuttle\"\nState \"s\"\nPos 0,0,0\nVel 0,0,0\n"
             "Tstate \"inertial\" Integ \"%s\"\nRstate \"orbiter body\" Integ \"%s\"\nAngVel 0,0,0\n"
             "Euler \"Yaw-Pitch-Roll\" 0,0,0\nQuat \"inertial\" Integ \"%s\"\n"
             "Mprop \"Shuttle Body\" Frame \"orbiter body\"\n"
             "Mass 7000., CG 92.48, 0., 31.6, \"orbiter vehicle\"\n"
             "Inertia 1005670., 7419840., 7760100., -3545., 1030., -260180.\n"
             "Fvect \"total body force\" Frame \"orbiter body\"\n"
             "Mvect \"total body moment\" Frame \"orbiter body\"\n"
             "OrbRCS \"Shuttle RCS\" Vehicle \"Shuttle\"\n",
             h, extra ? extra : "", tm, wm, qm);
    gms_scenario *sc = gms_scenario_new();
    T_OK(gms_models_register_builtin(sc) == 0);
    if (gms_scenario_load_string(sc, "vehicle.sim", text, strlen(text))) {
        gms_diags_render(gms_scenario_diags(sc), stderr);
        gms_scenario_free(sc);
        return NULL;
    }
    return sc;
}

static gms_model *model(gms_sim *sim, const char *name) { return gms_model_get(sim, gms_model_find(sim, name)); }

static void cross(double r[3], const double a[3], const double b[3])
{
    double t[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    memcpy(r, t, sizeof t);
}

static double norm(const double a[3]) { return sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

/* expected body-axes impulse and angular impulse of jet j on for `on` s */
static void expected(int j, double on, double I[3], double L[3])
{
    double r[3] = {-(table[j][0] / 12 - CG[0]), table[j][1] / 12 - CG[1], -(table[j][2] / 12 - CG[2])};
    double f[3] = {-table[j][3], table[j][4], -table[j][5]};
    double mom[3];
    cross(mom, r, f);
    for (int i = 0; i < 3; i++) {
        I[i] = f[i] * on;
        L[i] = mom[i] * on;
    }
}

static void solve3(double x[3], const double J[9], const double b[3])
{
    double A[9];
    memcpy(A, J, sizeof A);
    double det = A[0] * (A[4] * A[8] - A[5] * A[7]) - A[1] * (A[3] * A[8] - A[5] * A[6]) +
                 A[2] * (A[3] * A[7] - A[4] * A[6]);
    for (int c = 0; c < 3; c++) {
        double B[9];
        memcpy(B, A, sizeof B);
        for (int r = 0; r < 3; r++) B[3 * r + c] = b[r];
        x[c] = (B[0] * (B[4] * B[8] - B[5] * B[7]) - B[1] * (B[3] * B[8] - B[5] * B[6]) +
                B[2] * (B[3] * B[7] - B[4] * B[6])) / det;
    }
}

static void test_table(void)
{
    gms_scenario *sc = vehicle("trapezoidal", "Cowell", "Cowell", 0.1, NULL);
    T_CHECK(sc != NULL, "load");
    if (!sc) return;
    gms_model *rcs = model(gms_scenario_sim(sc), "Shuttle RCS");
    T_CHECK(gms_orbrcs_jet_count(rcs) == 44, "44 jets");
    int npri = 0, nver = 0;
    double maxd = 0;
    for (int j = 0; j < 44; j++) {
        const gms_rcs_jet *jt = gms_orbrcs_jet(rcs, j);
        for (int i = 0; i < 3; i++) {
            maxd = fmax(maxd, fabs(jt->pos_s[i] - table[j][i] / 12));
            maxd = fmax(maxd, fabs(jt->force_s[i] - table[j][3 + i]));
        }
        double f = norm(jt->force_s);
        if (jt->vernier) {
            nver++;
            T_CHECK(f > 20 && f < 30 && jt->on_delay == 0.015 && jt->off_delay == 0.010, "vernier %s", jt->name);
        } else {
            npri++;
            T_CHECK(f > 850 && f < 900 && jt->on_delay == 0.034 && jt->off_delay == 0.022, "primary %s", jt->name);
        }
    }
    T_CHECK(npri == 38 && nver == 6, "38 primary + 6 vernier (%d, %d)", npri, nver);
    T_NEAR(maxd, 0, 1e-12);
    gms_scenario_free(sc);
}

/* Fire jet j alone: command on at t0 and off at t0 + 0.04 (both inside the
 * first 0.1 s step); after the step compare dv and dw with the table. */
static void one_jet(const char *tm, const char *wm, const char *qm, double *err_v, double *err_w, double *err_i)
{
    for (int j = 0; j < 44; j++) {
        gms_scenario *sc = vehicle(tm, wm, qm, 0.1, NULL);
        if (!sc) {
            T_CHECK(0, "load");
            return;
        }
        gms_sim *sim = gms_scenario_sim(sc);
        gms_model *rcs = model(sim, "Shuttle RCS");
        int body = gms_body_find(sim, "Shuttle");
        const gms_rcs_jet *jt = gms_orbrcs_jet(rcs, j);
        unsigned char on[44] = {0};
        on[j] = 1;
        double t0 = gms_sim_time(sim);
        gms_orbrcs_command(rcs, on, t0);
        on[j] = 0;
        gms_orbrcs_command(rcs, on, t0 + 0.04);
        int rc = gms_sim_step(sim);
        T_CHECK(rc == 0, "step: %s", gms_sim_error(sim));
        T_CHECK(gms_orbrcs_jet_firing(rcs, j), "jet %s fired in the step", jt->name);
        /* nothing more in the next steps */
        rc = gms_sim_step(sim) || gms_sim_step(sim);
        T_CHECK(rc == 0, "steps");
        double ton = 0.04 - jt->on_delay + jt->off_delay;
        double I[3], L[3], dv[3], dw[3], J[9];
        expected(j, ton, I, L);
        gms_state st;
        gms_body_state(sim, body, &st);
        gms_body_mass(sim, body, NULL, NULL, J);
        solve3(dw, J, L);
        for (int i = 0; i < 3; i++) dv[i] = I[i] / MASS;
        /* the body turned by < 1e-4 rad after the pulse: compare velocity in
         * body axes at the end (the force was applied in rotating body axes,
         * the rotation during the pulse is ~1e-6 rad) */
        double ev = 0, ew = 0;
        for (int i = 0; i < 3; i++) {
            ev = fmax(ev, fabs(st.v[i] - dv[i]));
            ew = fmax(ew, fabs(st.w[i] - dw[i]));
        }
        double rv = ev / norm(dv), rw = ew / norm(dw);
        *err_v = fmax(*err_v, rv);
        *err_w = fmax(*err_w, rw);
        T_CHECK(rv < 1e-4, "%s %s/%s: dv (%.9g %.9g %.9g) expected (%.9g %.9g %.9g)", jt->name, tm, wm, st.v[0],
                st.v[1], st.v[2], dv[0], dv[1], dv[2]);
        T_CHECK(rw < 1e-4, "%s %s/%s: dw (%.9g %.9g %.9g) expected (%.9g %.9g %.9g)", jt->name, tm, wm, st.w[0],
                st.w[1], st.w[2], dw[0], dw[1], dw[2]);
        /* the model's own accumulators are exact */
        double Ia[3], La[3];
        gms_orbrcs_impulse(rcs, Ia, La);
        double ei = 0;
        for (int i = 0; i < 3; i++) {
            ei = fmax(ei, fabs(Ia[i] - I[i]) / norm(I));
            ei = fmax(ei, fabs(La[i] - L[i]) / norm(L));
        }
        *err_i = fmax(*err_i, ei);
        T_CHECK(ei < 1e-12, "%s accumulated impulse error %.3g", jt->name, ei);
        double flow = jt->vernier ? 0.00735 / 0.08 : 0.25 / 0.08;
        T_NEAR(gms_orbrcs_propellant(rcs), flow * ton, 1e-12);
        gms_scenario_free(sc);
    }
}

static void test_each_jet(void)
{
    static const char *const m[][3] = {{"trapezoidal", "Cowell", "Cowell"},
                                       {"rectangular", "rectangular", "rectangular"},
                                       {"RK4", "RK4", "trapezoidal"}};
    for (int k = 0; k < 3; k++) {
        double ev = 0, ew = 0, ei = 0;
        one_jet(m[k][0], m[k][1], m[k][2], &ev, &ew, &ei);
        printf("each jet alone, %s/%s/%s: max relative error dv %.2e, dw %.2e, accumulated impulse %.2e\n",
               m[k][0], m[k][1], m[k][2], ev, ew, ei);
    }
}

/* a pulse spanning several steps and a command that lies inside a step */
static void test_long_pulse(void)
{
    gms_scenario *sc = vehicle("trapezoidal", "Cowell", "Cowell", 0.04, NULL);
    if (!sc) {
        T_CHECK(0, "load");
        return;
    }
    gms_sim *sim = gms_scenario_sim(sc);
    gms_model *rcs = model(sim, "Shuttle RCS");
    int L1A = -1, L5D = -1;
    for (int j = 0; j < 44; j++) {
        if (!strcmp(gms_orbrcs_jet(rcs, j)->name, "L1A")) L1A = j;
        if (!strcmp(gms_orbrcs_jet(rcs, j)->name, "L5D")) L5D = j;
    }
    unsigned char on[44] = {0};
    on[L1A] = on[L5D] = 1;
    double t0 = gms_sim_time(sim);
    gms_orbrcs_command(rcs, on, t0);
    int rc = 0;
    for (int i = 0; i < 10 && !rc; i++) rc = gms_sim_step(sim);   /* 0.4 s */
    memset(on, 0, sizeof on);
    double toff = gms_sim_time(sim) + 0.013;                      /* inside the next step */
    gms_orbrcs_command(rcs, on, toff);
    for (int i = 0; i < 10 && !rc; i++) rc = gms_sim_step(sim);
    T_CHECK(rc == 0, "run: %s", gms_sim_error(sim));
    double on_p = toff - t0 - 0.034 + 0.022, on_v = toff - t0 - 0.015 + 0.010;
    double Ip[3], Lp[3], Iv[3], Lv[3], I[3], L[3];
    expected(L1A, on_p, Ip, Lp);
    expected(L5D, on_v, Iv, Lv);
    gms_orbrcs_impulse(rcs, I, L);
    for (int i = 0; i < 3; i++) {
        T_NEAR(I[i], Ip[i] + Iv[i], 1e-9 * norm(Ip));
        T_NEAR(L[i], Lp[i] + Lv[i], 1e-9 * norm(Lp));
    }
    double t;
    long n;
    gms_orbrcs_jet_propellant(rcs, L1A, &t, &n);
    T_NEAR(t, on_p, 1e-12);
    T_CHECK(n == 1, "one firing (%ld)", n);
    T_NEAR(gms_orbrcs_propellant(rcs), 0.25 / 0.08 * on_p + 0.00735 / 0.08 * on_v, 1e-12);
    /* the named outputs */
    const double *p = gms_sim_quantity(sim, "Shuttle RCS", "propellant");
    T_CHECK(p && fabs(*p - gms_orbrcs_propellant(rcs)) < 1e-12, "propellant output");
    const double *jo = gms_sim_quantity(sim, "Shuttle RCS", "jets_on");
    T_CHECK(jo && *jo == 0, "no jets on at the end");
    /* a command shorter than on - off delay gives no thrust */
    on[L1A] = 1;
    gms_orbrcs_command(rcs, on, gms_sim_time(sim));
    on[L1A] = 0;
    gms_orbrcs_command(rcs, on, gms_sim_time(sim) + 0.01);
    rc = gms_sim_step(sim) || gms_sim_step(sim);
    double I2[3];
    gms_orbrcs_impulse(rcs, I2, NULL);
    T_NEAR(I2[0], I[0], 0);
    /* command_until: a 0.05 s pulse without an off command */
    double until[44];
    for (int j = 0; j < 44; j++) until[j] = INFINITY;
    on[L1A] = 1;
    until[L1A] = gms_sim_time(sim) + 0.05;
    gms_orbrcs_command_until(rcs, on, until, gms_sim_time(sim));
    for (int i = 0; i < 5 && !rc; i++) rc = gms_sim_step(sim);
    gms_orbrcs_impulse(rcs, I2, NULL);
    T_NEAR(I2[0] - I[0], -(-856.8) * (0.05 - 0.012), 1e-9);
    T_CHECK(rc == 0, "run");
    /* print */
    FILE *f = tmpfile();
    gms_model_class_of(rcs)->print(rcs, f);
    long sz = ftell(f);
    fclose(f);
    T_CHECK(sz > 100, "print wrote %ld bytes", sz);
    gms_scenario_free(sc);
}

/* the same vehicle in SI: jets in m and N, propellant in kg */
static void test_si(void)
{
    const char *text =
        "Units \"SI\"\n#define TimeIC 0\n#define deltaT 0.1\nGravity Off\n"
        "Frame \"b\"\nFrame \"s\"\nTransform \"[B:S]\" To \"b\" From \"s\"\n"
        "Construct \"static\" Matrix -1,0,0, 0,1,0, 0,0,-1, Vector 0,0,0\n"
        "Body \"V\"\nState \"x\"\nPos 0,0,0\nVel 0,0,0\nTstate \"inertial\" Integ \"trapezoidal\"\n"
        "Rstate \"b\" Integ \"RK4\"\nAngVel 0,0,0\nEuler \"Yaw-Pitch-Roll\" 0,0,0\nQuat \"inertial\" Integ \"RK4\"\n"
        "Mprop \"m\" Frame \"b\"\nMass 100000., CG 28.188, 0., 9.632, \"s\"\nInertia 1.36e6, 1.0e7, 1.05e7, 0,0,0\n"
        "Fvect \"F\" Frame \"b\"\nOrbRCS \"R\" Vehicle \"V\"\n";
    gms_scenario *sc = gms_scenario_new();
    T_OK(gms_models_register_builtin(sc) == 0);
    int rc = gms_scenario_load_string(sc, "si.sim", text, strlen(text));
    if (rc) gms_diags_render(gms_scenario_diags(sc), stderr);
    T_CHECK(rc == 0, "SI load");
    if (rc) {
        gms_scenario_free(sc);
        return;
    }
    gms_sim *sim = gms_scenario_sim(sc);
    gms_model *rcs = model(sim, "R");
    const gms_rcs_jet *jt = gms_orbrcs_jet(rcs, 16);   /* L1A */
    T_NEAR(jt->pos_s[0], 1555.3 * 0.0254, 1e-12);
    T_NEAR(jt->force_s[0], -856.8 * 4.4482216153, 1e-9);
    unsigned char on[44] = {0};
    on[16] = 1;
    gms_orbrcs_command(rcs, on, 0);
    on[16] = 0;
    gms_orbrcs_command(rcs, on, 0.04);
    rc = gms_sim_step(sim);
    gms_state st;
    gms_body_state(sim, gms_body_find(sim, "V"), &st);
    T_NEAR(st.v[0], 856.8 * 4.4482216153 * 0.028 / 100000., 1e-6 * 856.8 * 4.4482216153 * 0.028 / 100000.);
    T_NEAR(gms_orbrcs_propellant(rcs), 0.25 / 0.08 * 0.028 * 0.45359237, 1e-12);
    gms_scenario_free(sc);
}

/* link errors are located at the offending name */
static void test_errors(void)
{
    const char *base =
        "#define TimeIC 0\nGravity Off\nFrame \"b\"\nBody \"V\"\nState \"x\"\nPos 0,0,0\nVel 0,0,0\n"
        "Tstate \"inertial\" Integ \"trapezoidal\"\nRstate \"b\" Integ \"RK4\"\nAngVel 0,0,0\n"
        "Euler \"Yaw-Pitch-Roll\" 0,0,0\nQuat \"inertial\" Integ \"RK4\"\n"
        "Mprop \"m\" Frame \"b\"\nMass 1000., CG 0,0,0\nInertia 1e4, 1e4, 1e4, 0,0,0\n";
    const char *cases[][2] = {
        {"OrbRCS \"R\" Vehicle \"V\"\n", "no Fvect"},
        {"Fvect \"F\" Frame \"b\"\nOrbRCS \"R\" Vehicle \"W\"\n", "unknown body"},
        {"Fvect \"F\" Frame \"b\"\nOrbRCS \"R\"\n", "needs Vehicle"},
        {"Fvect \"F\" Frame \"b\"\nOrbRCS \"R\" Vehicle \"V\" Thrust 3\n", "unexpected"},
    };
    for (int k = 0; k < 4; k++) {
        char text[2048];
        snprintf(text, sizeof text, "%s%s", base, cases[k][0]);
        gms_scenario *sc = gms_scenario_new();
        T_OK(gms_models_register_builtin(sc) == 0);
        int rc = gms_scenario_load_string(sc, "err.sim", text, strlen(text));
        char msg[2048];
        gms_diags_render_str(gms_scenario_diags(sc), msg, sizeof msg);
        T_CHECK(rc != 0 && strstr(msg, cases[k][1]), "case %d: %s", k, msg);
        if (k < 2) T_CHECK(strstr(msg, "err.sim:17:") || strstr(msg, "err.sim:16:"), "located: %s", msg);
        gms_scenario_free(sc);
    }
    /* a symbol overrides a default; a bad one is an error */
    gms_scenario *sc = vehicle("trapezoidal", "RK4", "RK4", 0.1, "#define RCS_on_delay_primary 0.05");
    T_CHECK(sc && gms_orbrcs_jet(model(gms_scenario_sim(sc), "Shuttle RCS"), 0)->on_delay == 0.05, "symbol");
    gms_scenario_free(sc);
    sc = vehicle("trapezoidal", "RK4", "RK4", 0.1, "#define RCS_flow_vernier -1");
    T_CHECK(sc == NULL, "negative flow rejected");
}

int main(void)
{
    T_RUN(test_table);
    T_RUN(test_each_jet);
    T_RUN(test_long_pulse);
    T_RUN(test_si);
    T_RUN(test_errors);
    T_END();
}
