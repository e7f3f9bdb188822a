/* The initialization processor in-process: initial states from files
 * (attitude per Euler sequence, states in other frames, chains), units and
 * gravity parameters, -D precedence, an event that switches methods at an
 * exact step, and a 10^6-body scenario that must still load. */
#include "gms/init.h"
#include "gms/models.h"
#include "t.h"
#include <stdlib.h>

static gms_scenario *load(const char *text, const char *def)
{
    gms_scenario *sc = gms_scenario_new();
    T_OK(gms_models_register_builtin(sc) == 0);
    if (def) gms_scenario_define(sc, def);
    if (gms_scenario_load_string(sc, "test.sim", text, strlen(text))) {
        gms_diags_render(gms_scenario_diags(sc), stderr);
        gms_scenario_free(sc);
        return NULL;
    }
    return sc;
}

/* conventions.md: M_F<-ref = R_a3(t3) R_a2(t2) R_a1(t1) */
static void euler_from_file(void)
{
    static const struct { const char *name; int a[3]; } seqs[] = {
        {"Yaw-Pitch-Roll", {3, 2, 1}}, {"Pitch-Yaw-Roll", {2, 3, 1}}, {"Roll-Pitch-Yaw", {1, 2, 3}},
        {"Yaw-Roll-Pitch", {3, 1, 2}}, {"Pitch-Roll-Yaw", {2, 1, 3}}, {"Roll-Yaw-Pitch", {1, 3, 2}},
        {"3-1-3", {3, 1, 3}}, {"ZXZ", {3, 1, 3}}, {"2-1-2", {2, 1, 2}}, {"x-y-x", {1, 2, 1}}};
    const double ang[3] = {0.3, -0.4, 1.1};
    for (size_t k = 0; k < sizeof seqs / sizeof seqs[0]; k++) {
        char text[512];
        snprintf(text, sizeof text,
                 "Frame \"f\"\nBody \"B\"\nRstate \"f\" Integ \"RK4\"\nEuler \"%s\" %.17g, %.17g, %.17g\n"
                 "Quat \"inertial\" Integ \"RK4\"\n",
                 seqs[k].name, ang[0], ang[1], ang[2]);
        gms_scenario *sc = load(text, NULL);
        T_CHECK(sc != NULL, "%s", seqs[k].name);
        if (!sc) continue;
        gms_state st;
        gms_body_state(gms_scenario_sim(sc), 0, &st);
        double M[9], R1[9], R2[9], R3[9], T[9], Mq[9];
        gms_m3_rot(R1, seqs[k].a[0], ang[0]);
        gms_m3_rot(R2, seqs[k].a[1], ang[1]);
        gms_m3_rot(R3, seqs[k].a[2], ang[2]);
        gms_m3_mul(T, R3, R2);
        gms_m3_mul(M, T, R1);
        gms_q_to_m3(Mq, st.q);
        double e = 0;
        for (int i = 0; i < 9; i++) e = fmax(e, fabs(M[i] - Mq[i]));
        T_CHECK(e < 1e-14, "%s: |M - M(q)| = %g", seqs[k].name, e);
        gms_scenario_free(sc);
    }
}

static const char *M50 = "Frame \"mean 1950\"\n"
                         "Transform \"[I:M50]\" To \"inertial\" From \"mean 1950\"\n"
                         "Construct \"constant\" Matrix \\\n"
                         "  0.683481810691 , -.729963786754 , -.00233360053191 , \\\n"
                         "  0.729959452662 , 0.683485794199 , -.00251551851639 , \\\n"
                         "  0.003431220390 , 0.000015877300 , 0.999994113200\n";

/* a state given in "mean 1950" lands in "inertial" as M p; the attitude
 * given relative to it composes with M */
static void state_in_m50(void)
{
    char text[2048];
    snprintf(text, sizeof text,
             "%sFrame \"body\"\nBody \"V\"\nState \"s\" Frame \"mean 1950\"\nPos 11915001.5369, 8086863.11685, -16878413.7981\n"
             "Vel -12956.2421875, 21558.2304687, 1171.98974609\nTstate \"inertial\" Integ \"RK4\"\n"
             "Rstate \"body\" Integ \"RK4\"\nEuler \"Pitch-Yaw-Roll\" 1.43620392, 0.69847930, 0.27676572\n"
             "Quat \"inertial\" Integ \"RK4\"\n",
             M50);
    gms_scenario *sc = load(text, NULL);
    T_OK(sc != NULL);
    if (!sc) return;
    gms_sim *sim = gms_scenario_sim(sc);
    int x = gms_xform_find(sim, "[I:M50]");
    const gms_xf *v = gms_xform_eval(sim, x, gms_sim_time(sim));
    const double p[3] = {11915001.5369, 8086863.11685, -16878413.7981};
    const double vv[3] = {-12956.2421875, 21558.2304687, 1171.98974609};
    double r[3], w[3];
    gms_m3_vec(r, v->M, p);
    gms_m3_vec(w, v->M, vv);
    gms_state st;
    gms_body_state(sim, 0, &st);
    for (int i = 0; i < 3; i++) {
        T_NEAR(st.r[i], r[i], 1e-8);
        T_NEAR(st.v[i], w[i], 1e-10);
    }
    /* the corrected matrix is within 1.5e-8 of the file's and a rotation */
    T_CHECK(gms_m3_orth_error(v->M) < 1e-15, "corrected matrix orthonormal");
    /* Q_FR = Q_F,M50 (x) Q_M50,I: the body matrix is R_euler * M^T */
    gms_euler_seq seq;
    gms_euler_parse(&seq, "Pitch-Yaw-Roll");
    double ang[3] = {1.43620392, 0.69847930, 0.27676572}, E[9], B[9], Mq[9];
    gms_euler_to_m3(E, &seq, ang);
    gms_m3_mult(B, E, v->M);
    gms_q_to_m3(Mq, st.q);
    double e = 0;
    for (int i = 0; i < 9; i++) e = fmax(e, fabs(B[i] - Mq[i]));
    T_CHECK(e < 1e-14, "attitude relative to mean 1950: %g", e);
    gms_scenario_free(sc);
}

/* a state given in a frame reachable only through a chain of transforms */
static void state_through_chain(void)
{
    const char *text = "Frame \"A\"\nFrame \"B\"\n"
                       "Transform \"[A:I]\" To \"A\" From \"inertial\"\n"
                       "Construct \"constant\" Matrix cos(0.5), sin(0.5), 0, -sin(0.5), cos(0.5), 0, 0, 0, 1 "
                       "Vector 100, 200, 300\n"
                       "Transform \"[B:A]\" To \"B\" From \"A\"\n"
                       "Construct \"constant\" Matrix 1, 0, 0, 0, 0, 1, 0, -1, 0 Vector -5, 7, 11\n"
                       "Body \"P\"\nState \"s\" Frame \"B\"\nPos 1000, 2000, 3000\nVel 1, 2, 3\n"
                       "Tstate \"inertial\" Integ \"RK4\"\n";
    gms_scenario *sc = load(text, NULL);
    T_OK(sc != NULL);
    if (!sc) return;
    gms_sim *sim = gms_scenario_sim(sc);
    /* explicit: p_A = M_BA^T p_B + d_BA ; p_I = M_AI^T p_A + d_AI */
    double c = cos(0.5), s = sin(0.5);
    double MAI[9] = {c, s, 0, -s, c, 0, 0, 0, 1}, dAI[3] = {100, 200, 300};
    double MBA[9] = {1, 0, 0, 0, 0, 1, 0, -1, 0}, dBA[3] = {-5, 7, 11};
    double pB[3] = {1000, 2000, 3000}, vB[3] = {1, 2, 3}, pA[3], pI[3], vA[3], vI[3];
    gms_m3_tvec(pA, MBA, pB);
    gms_v3_add(pA, pA, dBA);
    gms_m3_tvec(pI, MAI, pA);
    gms_v3_add(pI, pI, dAI);
    gms_m3_tvec(vA, MBA, vB);
    gms_m3_tvec(vI, MAI, vA);
    gms_state st;
    gms_body_state(sim, 0, &st);
    for (int i = 0; i < 3; i++) {
        T_NEAR(st.r[i], pI[i], 1e-9);
        T_NEAR(st.v[i], vI[i], 1e-12);
    }
    gms_scenario_free(sc);
}

static void units_and_gravity(void)
{
    const char *b = "Body \"S\"\nPos 7000000, 0, 0\nVel 0, 7500, 0\nTstate \"inertial\" Integ \"RK4\"\n";
    char text[1024];
    int on, deg;
    double mu, re;
    gms_scenario *sc = load(b, NULL);
    gms_gravity_get(gms_scenario_sim(sc), &on, &deg, &mu, &re);
    T_CHECK(on && deg == 2 && mu == 1.4076441757e16 && fabs(re - 20925646.3255) < 1e-4, "English defaults %g %g", mu, re);
    gms_scenario_free(sc);
    snprintf(text, sizeof text, "Units \"SI\"\n#define GravityDegree 4\n%s", b);
    sc = load(text, NULL);
    gms_gravity_get(gms_scenario_sim(sc), &on, &deg, &mu, &re);
    T_CHECK(deg == 4 && mu == 3.986004418e14 && re == 6378137.0, "SI %d %g %g", deg, mu, re);
    gms_scenario_free(sc);
    snprintf(text, sizeof text, "Units \"SI\"\nGravity Degree 0 GM 398600e9 Radius 6.4e6\n%s", b);
    sc = load(text, NULL);
    gms_gravity_get(gms_scenario_sim(sc), &on, &deg, &mu, &re);
    T_CHECK(deg == 0 && mu == 398600e9 && re == 6.4e6, "Gravity command");
    gms_scenario_free(sc);
    snprintf(text, sizeof text, "Units \"SI\"\nGravity Off\n%s", b);
    sc = load(text, NULL);
    gms_gravity_get(gms_scenario_sim(sc), &on, &deg, &mu, &re);
    T_CHECK(!on, "Gravity Off");
    gms_scenario_free(sc);
}

static void define_precedence(void)
{
    const char *text = "#define deltaT 0.5\n#define Duration 100\n#define X 1+2\n"
                       "Body \"S\"\nPos X*3, 0, 0\nVel 0, 1, 0\nTstate \"inertial\" Integ \"RK4\"\nGravity Off\n";
    gms_scenario *sc = load(text, "deltaT=0.125");
    T_OK(sc != NULL);
    if (!sc) return;
    const gms_params *p = gms_scenario_params(sc);
    T_CHECK(p->h == 0.125 && p->tstop == 100, "h %g stop %g", p->h, p->tstop);
    gms_state st;
    gms_body_state(gms_scenario_sim(sc), 0, &st);
    T_CHECK(st.r[0] == 9, "X*3 with X = 1+2 is 9 (got %g)", st.r[0]);
    gms_scenario_free(sc);
}

/* An event that switches methods at a time takes effect at exactly the
 * step that starts then: compare with a switch made through the API. */
static void event_switch_exact(void)
{
    const char *base = "#define deltaT 2\nUnits \"SI\"\nBody \"S\"\nPos 7000000, 0, 0\nVel 0, 7546, 100\n"
                       "Tstate \"inertial\" Integ \"trapezoidal\"\n";
    char text[1024];
    snprintf(text, sizeof text, "%sAt 200 Switch \"S\" Tstate \"RK4\"\n", base);
    gms_scenario *a = load(text, NULL), *b = load(base, NULL);
    T_OK(a && b);
    if (!a || !b) return;
    gms_sim *sa = gms_scenario_sim(a), *sb = gms_scenario_sim(b);
    int ok = 1;
    for (int n = 0; n < 300; n++) {
        int tm;
        gms_body_methods(sa, 0, &tm, NULL, NULL);
        /* before step 100 the file's run still uses trapezoidal */
        if (n < 100 && tm != GMS_INTEG_TRAPEZOIDAL) ok = 0;
        if (n == 100) gms_body_set_methods(sb, 0, GMS_INTEG_RK4, -1, -1);
        gms_sim_step(sa);
        gms_sim_step(sb);
        gms_body_methods(sa, 0, &tm, NULL, NULL);
        if (n >= 100 && tm != GMS_INTEG_RK4) ok = 0;
        gms_state x, y;
        gms_body_state(sa, 0, &x);
        gms_body_state(sb, 0, &y);
        if (memcmp(x.r, y.r, sizeof x.r) || memcmp(x.v, y.v, sizeof x.v)) ok = 0;
    }
    T_CHECK(ok, "event switch identical to an API switch at step 100");
    gms_scenario_free(a);
    gms_scenario_free(b);
}

/* Bounds sit well above real use: 10^6 bodies must load (plain build;
 * the sanitizer build checks 10^5). */
static void million_bodies(void)
{
#if defined(__SANITIZE_ADDRESS__)
    const int n = 100000;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
    const int n = 100000;
#else
    const int n = 1000000;
#endif
#else
    const int n = 1000000;
#endif
    size_t cap = (size_t)n * 96 + 64, k = 0;
    char *text = malloc(cap);
    T_OK(text != NULL);
    if (!text) return;
    k += (size_t)snprintf(text + k, cap - k, "Units \"SI\"\n");
    for (int i = 0; i < n; i++)
        k += (size_t)snprintf(text + k, cap - k, "Body \"S%d\"\nPos %d, 0, 0\nVel 0, 7500, 0\nTstate \"inertial\" Integ \"RK4\"\n",
                              i, 7000000 + i);
    gms_scenario *sc = gms_scenario_new();
    T_OK(gms_models_register_builtin(sc) == 0);
    int rc = gms_scenario_load_string(sc, "big.sim", text, k);
    T_CHECK(rc == 0, "%d bodies load", n);
    T_CHECK(gms_body_count(gms_scenario_sim(sc)) == n, "count");
    gms_scenario_free(sc);
    free(text);
}

/* the Thruster model: a constant force on a free body gives F/m * t; an
 * event switches it off; "sim".elapsed in a condition */
static void thruster_and_events(void)
{
    const char *text = "Units \"SI\"\nGravity Off\n#define deltaT 0.5\nFrame \"b\"\n"
                       "Body \"V\"\nPos 0, 0, 0\nVel 0, 0, 0\nTstate \"inertial\" Integ \"RK4\"\n"
                       "Rstate \"b\" Integ \"RK4\"\nQuat \"inertial\" Integ \"RK4\"\n"
                       "Mprop \"m\" Frame \"b\"\nMass 50\nInertia 10, 10, 10, 0, 0, 0\n"
                       "Fvect \"F\" Frame \"b\"\nMvect \"M\" Frame \"b\"\n"
                       "Thruster \"T\" Vehicle \"V\" Frame \"b\" Force 20, 0, 0\n"
                       "When \"sim\".elapsed >= 10 Set \"T\" on 0\n"
                       "When \"T\".impulse > 1e9 Print \"never\"\n";
    gms_scenario *sc = load(text, NULL);
    T_OK(sc != NULL);
    if (!sc) return;
    gms_sim *sim = gms_scenario_sim(sc);
    for (int n = 0; n < 40; n++) T_OK(gms_sim_step(sim) == 0);
    gms_state st;
    gms_body_state(sim, 0, &st);
    /* on for the steps starting at 0 .. 9.5 s: 20 steps of 0.5 s = 10 s */
    T_NEAR(st.v[0], 20.0 / 50 * 10, 1e-12);
    T_NEAR(st.v[1], 0, 1e-12);
    T_NEAR(st.r[0], 0.5 * 20.0 / 50 * 100 + 20.0 / 50 * 10 * 10, 1e-9);
    const double *imp = gms_sim_quantity(sim, "T", "impulse");
    T_CHECK(imp && fabs(*imp - 200) < 1e-9, "impulse %g", imp ? *imp : -1);
    gms_scenario_free(sc);
}

int main(void)
{
    T_RUN(thruster_and_events);
    T_RUN(euler_from_file);
    T_RUN(state_in_m50);
    T_RUN(state_through_chain);
    T_RUN(units_and_gravity);
    T_RUN(define_precedence);
    T_RUN(event_switch_exact);
    T_RUN(million_bodies);
    T_END();
}
