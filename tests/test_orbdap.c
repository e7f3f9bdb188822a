/* OrbDAP: inertial and LVLH hold keep the attitude error within 1.25 x the
 * deadband once settled from an offset of a few degrees (LOW and HIGH
 * tables); track mode points the -Z body axis at a fixed and at a rotating
 * direction within the deadband; translation pulses give the commanded
 * delta-v with small cross-axis delta-v; jet selection; run-time Set; the
 * section-8 file (or, until Radar and OrbGuid exist, a copy without their
 * lines) holding attitude for 600 s. */
#include "gms/gms.h"
#include "gms/init.h"
#include "gms/models.h"
#include "t.h"

#include <stdlib.h>
#include <time.h>

#define DEG (3.14159265358979323846 / 180)

static gms_model *model(gms_sim *sim, const char *name) { return gms_model_get(sim, gms_model_find(sim, name)); }
static double norm(const double a[3]) { return sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }
static double dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static void cross(double r[3], const double a[3], const double b[3])
{
    double t[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    memcpy(r, t, sizeof t);
}

/* The section-8 orbiter (its orbit, attitude and mass properties) in the
 * file's own inertial frame; `extra` goes before the models. */
static gms_scenario *orbiter(const char *extra, int gravity)
{
    char text[8192];
    snprintf(text, sizeof text,
             "#define TimeIC 16939373.400\n#define deltaT 0.040\n%s\n%s"
             "Frame \"orbiter body\"\nFrame \"orbiter vehicle\"\n"
             "Transform \"[B:OV]\" To \"orbiter body\" From \"orbiter vehicle\"\n"
             "Construct \"static\" Matrix -1,0,0, 0,1,0, 0,0,-1, Vector 0,0,0\n"
             "Body \"Shuttle\"\nState \"Vehicle\"\n"
             "Pos 11915001.5369 , 8086863.11685 , -16878413.7981\n"
             "Vel -12956.2421875 , 21558.2304687 , 1171.98974609\n"
             "Tstate \"inertial\" Integ \"trapezoidal\"\nRstate \"orbiter body\" Integ \"Cowell\"\n"
             "AngVel 0.0, 0.0, 0.0\nEuler \"Pitch-Yaw-Roll\" 1.43620392, 0.69847930, 0.27676572\n"
             "Quat \"inertial\" Integ \"Cowell\"\n"
             "Mprop \"Shuttle Body\" Frame \"orbiter body\"\n"
             "Mass 7000. , CG 92.48 , 0. , 31.6 , \"orbiter vehicle\"\n"
             "Inertia 1005670. , 7419840. , 7760100. , -3545. , 1030. , -260180.\n"
             "Fvect \"total body force\" Frame \"orbiter body\"\n"
             "Mvect \"total body moment\" Frame \"orbiter body\"\n"
             "OrbRCS \"Shuttle RCS\" Vehicle \"Shuttle\"\n"
             "OrbDAP \"Shuttle DAP\" Vehicle \"Shuttle\" OrbRCS \"Shuttle RCS\"\n",
             extra ? extra : "", gravity ? "" : "Gravity Off\n");
    gms_scenario *sc = gms_scenario_new();
    T_OK(gms_models_register_builtin(sc) == 0);
    if (gms_scenario_load_string(sc, "orbiter.sim", text, strlen(text))) {
        gms_diags_render(gms_scenario_diags(sc), stderr);
        gms_scenario_free(sc);
        return NULL;
    }
    return sc;
}

/* M_LVLH<-I and Q_LVLH,I from a state */
static void lvlh_q(const gms_state *st, double q[4], double M[9])
{
    double h[3], X[3], Y[3], Z[3];
    cross(h, st->r, st->v);
    double rn = norm(st->r), hn = norm(h);
    for (int i = 0; i < 3; i++) {
        Z[i] = -st->r[i] / rn;
        Y[i] = -h[i] / hn;
    }
    cross(X, Y, Z);
    for (int i = 0; i < 3; i++) {
        M[i] = X[i];
        M[3 + i] = Y[i];
        M[6 + i] = Z[i];
    }
    gms_q_from_m3(q, M);
}

typedef struct run_stats {
    double emax[3], wmax[3], e0;      /* rad, rad/s; e0 = error at the first DAP cycle */
    double prop;
} run_stats;

/* step n times; track the DAP's errors from step `from` on */
static int run(gms_sim *sim, gms_model *dap, int n, int from, run_stats *rs)
{
    memset(rs, 0, sizeof *rs);
    for (int k = 0; k < n; k++) {
        int rc = gms_sim_step(sim);
        if (rc) {
            fprintf(stderr, "%s\n", gms_sim_error(sim));
            return rc;
        }
        double e[3], w[3];
        gms_orbdap_errors(dap, e, w, NULL, NULL);
        if (k == 2) rs->e0 = norm(e);
        if (k < from) continue;
        for (int i = 0; i < 3; i++) {
            rs->emax[i] = fmax(rs->emax[i], fabs(e[i]));
            rs->wmax[i] = fmax(rs->wmax[i], fabs(w[i]));
        }
    }
    return 0;
}

static double vmax3(const double a[3]) { return fmax(a[0], fmax(a[1], a[2])); }

/* hold from an offset: the reference is the current attitude turned by
 * `off` about (1, -2, 2)/3 */
static void hold_case(int mode, int table, double off_deg)
{
    char defs[256];
    snprintf(defs, sizeof defs, "#define DAP_gain %d\n#define DAP_limit %d\n#define DAP_dband %d\n", table, table, table);
    gms_scenario *sc = orbiter(defs, 1);
    T_CHECK(sc != NULL, "load");
    if (!sc) return;
    gms_sim *sim = gms_scenario_sim(sc);
    gms_model *dap = model(sim, "Shuttle DAP"), *rcs = model(sim, "Shuttle RCS");
    gms_state st;
    gms_body_state(sim, gms_body_find(sim, "Shuttle"), &st);
    double u[3] = {1.0 / 3, -2.0 / 3, 2.0 / 3}, qo[4], qref[4];
    gms_q_axis_angle(qo, u, off_deg * DEG);   /* Q_body,ref */
    double qoc[4];
    gms_q_conj(qoc, qo);                      /* Q_ref,body */
    if (mode == GMS_DAP_INERTIAL) {
        gms_q_mul(qref, qoc, st.q);
    } else {
        double ql[4], M[9], qlc[4], qbl[4];
        lvlh_q(&st, ql, M);
        gms_q_conj(qlc, ql);
        gms_q_mul(qbl, st.q, qlc);            /* Q_B,LVLH now */
        gms_q_mul(qref, qoc, qbl);
    }
    T_CHECK(gms_orbdap_set_mode(dap, mode, qref, NULL, NULL) == 0, "set mode");
    double db, rl;
    gms_orbdap_errors(dap, NULL, NULL, &db, &rl);
    T_NEAR(db, (table ? 5.0 : 1.0) * DEG, 1e-15);
    T_NEAR(rl, (table ? 0.2 : 0.02) * DEG, 1e-15);
    run_stats rs;
    const int settle = 7500, window = 30000;   /* 300 s, then 1200 s */
    int rc = run(sim, dap, settle + window, settle, &rs);
    T_CHECK(rc == 0, "run");
    double e = vmax3(rs.emax);
    T_NEAR(rs.e0, off_deg * DEG, 0.02 * DEG);
    T_CHECK(e <= 1.25 * db, "%s %s: max error %.4f deg > 1.25 x deadband %.2f", mode == 1 ? "inertial" : "LVLH",
            table ? "HIGH" : "LOW", e / DEG, db / DEG);
    T_CHECK(vmax3(rs.wmax) <= 2.0 * rl, "max rate error %.4f deg/s vs rate limit %.3f", vmax3(rs.wmax) / DEG,
            rl / DEG);
    printf("%-8s hold %s: offset %.1f deg, max |error| after 300 s over 1200 s: %.4f %.4f %.4f deg "
           "(%.3f x deadband %.1f), max |rate error| %.4f deg/s (limit %.3f), propellant %.2f lbm\n",
           mode == 1 ? "inertial" : "LVLH", table ? "HIGH" : "LOW ", off_deg, rs.emax[0] / DEG, rs.emax[1] / DEG,
           rs.emax[2] / DEG, e / db, db / DEG, vmax3(rs.wmax) / DEG, rl / DEG, gms_orbrcs_propellant(rcs));
    gms_scenario_free(sc);
}

static void test_hold(void)
{
    hold_case(GMS_DAP_INERTIAL, 0, 3.0);
    hold_case(GMS_DAP_INERTIAL, 1, 8.0);
    hold_case(GMS_DAP_LVLH, 0, 3.0);
    hold_case(GMS_DAP_LVLH, 1, 8.0);
}

/* track: point -Z body at a fixed direction 20 deg away (HIGH), then, with
 * the LOW table switched in at run time, at a direction fixed in LVLH (it
 * turns at the orbital rate, 0.065 deg/s) */
static void test_track(void)
{
    gms_scenario *sc = orbiter("#define DAP_gain 1\n#define DAP_limit 1\n#define DAP_dband 1\n", 1);
    T_CHECK(sc != NULL, "load");
    if (!sc) return;
    gms_sim *sim = gms_scenario_sim(sc);
    gms_model *dap = model(sim, "Shuttle DAP"), *rcs = model(sim, "Shuttle RCS");
    const gms_model_class *cls = gms_model_class_of(dap);
    int body = gms_body_find(sim, "Shuttle");
    gms_state st;
    gms_body_state(sim, body, &st);
    double M[9], axis[3] = {0, 0, -1}, a_i[3], dir[3];
    gms_q_to_m3(M, st.q);
    gms_m3_tvec(a_i, M, axis);
    /* 20 deg away, about an axis perpendicular to the current pointing */
    double p[3] = {1, 0, 0}, e[3], R[9];
    cross(e, a_i, p);
    gms_v3_normalize(e, e);
    gms_m3_axis_angle(R, e, 20 * DEG);
    gms_m3_vec(dir, R, a_i);
    double ang0 = acos(fmin(1, dot(dir, a_i))) / DEG;
    T_CHECK(gms_orbdap_set_mode(dap, GMS_DAP_TRACK, NULL, axis, dir) == 0, "track");
    T_CHECK(gms_orbdap_mode(dap) == GMS_DAP_TRACK, "mode");
    double db = 5 * DEG, pmax = 0, emax = 0;
    for (int k = 0; k < 7500 + 15000; k++) {   /* 300 s settle, 600 s window */
        if (gms_sim_step(sim)) {
            T_CHECK(0, "step: %s", gms_sim_error(sim));
            break;
        }
        if (k < 7500) continue;
        gms_body_state(sim, body, &st);
        gms_q_to_m3(M, st.q);
        gms_m3_tvec(a_i, M, axis);
        pmax = fmax(pmax, acos(fmin(1, dot(dir, a_i))));
        double er[3];
        gms_orbdap_errors(dap, er, NULL, NULL, NULL);
        emax = fmax(emax, vmax3((double[3]){fabs(er[0]), fabs(er[1]), fabs(er[2])}));
    }
    T_CHECK(emax <= 1.25 * db, "track HIGH max axis error %.3f deg", emax / DEG);
    T_CHECK(pmax <= 1.25 * sqrt(2) * db, "track HIGH pointing error %.3f deg", pmax / DEG);
    printf("track HIGH, fixed direction %.1f deg away: after 300 s max pointing error %.3f deg, max axis error "
           "%.3f deg (deadband 5)\n", ang0, pmax / DEG, emax / DEG);
    /* LOW, run-time switch; the direction is now fixed in LVLH */
    T_CHECK(cls->command(dap, "DAP_dband", 0) == 0 && cls->command(dap, "DAP_limit", 0) == 0 &&
            cls->command(dap, "DAP_gain", 0) == 0, "Set");
    T_CHECK(cls->command(dap, "DAP_dband", 2) != 0, "bad index rejected");
    T_CHECK(cls->command(dap, "nonsense", 0) != 0, "unknown key rejected");
    double Ml[9], ql[4], dl[3];
    gms_body_state(sim, body, &st);
    lvlh_q(&st, ql, Ml);
    gms_q_to_m3(M, st.q);
    gms_m3_tvec(a_i, M, axis);
    gms_m3_vec(dl, Ml, a_i);   /* where the axis points now, in LVLH */
    db = 1 * DEG;
    pmax = emax = 0;
    double prop0 = gms_orbrcs_propellant(rcs);
    for (int k = 0; k < 7500 + 30000; k++) {
        gms_body_state(sim, body, &st);
        lvlh_q(&st, ql, Ml);
        gms_m3_tvec(dir, Ml, dl);
        gms_orbdap_set_mode(dap, GMS_DAP_TRACK, NULL, NULL, dir);
        if (gms_sim_step(sim)) {
            T_CHECK(0, "step: %s", gms_sim_error(sim));
            break;
        }
        if (k < 7500) continue;
        gms_body_state(sim, body, &st);
        gms_q_to_m3(M, st.q);
        gms_m3_tvec(a_i, M, axis);
        pmax = fmax(pmax, acos(fmin(1, dot(dir, a_i))));
        double er[3];
        gms_orbdap_errors(dap, er, NULL, NULL, NULL);
        emax = fmax(emax, vmax3((double[3]){fabs(er[0]), fabs(er[1]), fabs(er[2])}));
    }
    T_CHECK(emax <= 1.25 * db, "track LOW max axis error %.3f deg", emax / DEG);
    T_CHECK(pmax <= 1.25 * sqrt(2) * db, "track LOW pointing error %.3f deg", pmax / DEG);
    printf("track LOW, direction fixed in LVLH (turning 0.065 deg/s): max pointing error %.3f deg, max axis error "
           "%.3f deg (deadband 1), propellant %.2f lbm over 1500 s\n", pmax / DEG, emax / DEG,
           gms_orbrcs_propellant(rcs) - prop0);
    gms_scenario_free(sc);
}

/* translation pulses along each body axis, free attitude, gravity off */
static void test_translation(void)
{
    static const char *const nm[6] = {"+X", "-X", "+Y", "-Y", "+Z", "-Z"};
    double worst_along = 0, worst_cross = 0;
    for (int c = 0; c < 6; c++) {
        gms_scenario *sc = orbiter("#define DAP_mode 0\n", 0);
        T_CHECK(sc != NULL, "load");
        if (!sc) return;
        gms_sim *sim = gms_scenario_sim(sc);
        gms_model *dap = model(sim, "Shuttle DAP"), *rcs = model(sim, "Shuttle RCS");
        int body = gms_body_find(sim, "Shuttle");
        T_CHECK(gms_orbdap_mode(dap) == GMS_DAP_FREE, "free");
        gms_state s0, s1;
        gms_body_state(sim, body, &s0);
        int cmd[3] = {0, 0, 0}, axis = c / 2;
        cmd[axis] = c % 2 ? -1 : 1;
        const double dur = 1.0;
        T_CHECK(gms_orbdap_translate(dap, cmd, dur) == 0, "translate");
        int rc = 0;
        for (int k = 0; k < 75 && !rc; k++) rc = gms_sim_step(sim);   /* 3 s */
        T_CHECK(rc == 0, "run");
        gms_body_state(sim, body, &s1);
        double dvi[3], dvb[3], M[9];
        gms_v3_sub(dvi, s1.v, s0.v);
        gms_q_to_m3(M, s0.q);
        gms_m3_vec(dvb, M, dvi);   /* body axes at the start (it turns < 0.3 deg) */
        int jets[8];
        double acc[3], lin[3];
        int n = gms_orbdap_jet_set(dap, 2, c, jets, 8, acc, lin);
        T_CHECK(n >= 1, "jet set");
        double want = lin[axis] * (dur - 0.012), along = dvb[axis];
        double crossv = sqrt(dot(dvb, dvb) - along * along);
        T_CHECK(along * cmd[axis] > 0, "%s: dv along the axis %.5f", nm[c], along);
        T_NEAR(along, want, 0.01 * fabs(want));
        T_CHECK(crossv <= 0.2 * fabs(along), "%s: cross-axis dv %.5f vs %.5f", nm[c], crossv, along);
        /* the impulse the RCS delivered agrees */
        double I[3];
        gms_orbrcs_impulse(rcs, I, NULL);
        T_NEAR(I[axis] / 7000, want, 0.01 * fabs(want));
        worst_along = fmax(worst_along, fabs(along - want) / fabs(want));
        worst_cross = fmax(worst_cross, crossv / fabs(along));
        printf("translate %s %.1f s: %d jets, dv body (%.5f, %.5f, %.5f) ft/s, expected along %.5f, cross/along "
               "%.3f\n", nm[c], dur, n, dvb[0], dvb[1], dvb[2], want, crossv / fabs(along));
        gms_scenario_free(sc);
    }
    printf("translation: worst along-axis error %.2e (relative), worst cross-axis ratio %.3f\n", worst_along,
           worst_cross);
}

/* translation while holding attitude with the verniers: the primaries'
 * coupled torques are caught and the error settles back into the deadband */
static void test_translation_hold(void)
{
    gms_scenario *sc = orbiter(NULL, 1);
    if (!sc) {
        T_CHECK(0, "load");
        return;
    }
    gms_sim *sim = gms_scenario_sim(sc);
    gms_model *dap = model(sim, "Shuttle DAP");
    int cmd[3] = {0, 1, 0};
    gms_orbdap_translate(dap, cmd, 1.0);
    run_stats a, b;
    int rc = run(sim, dap, 2500, 0, &a);   /* 100 s */
    rc = rc || run(sim, dap, 15000, 5000, &b);
    T_CHECK(rc == 0, "run");
    T_CHECK(vmax3(b.emax) <= 1.25 * DEG, "settled error %.3f deg", vmax3(b.emax) / DEG);
    printf("+Y translation 1 s in LOW inertial hold: peak error %.3f deg, after 300 s max %.3f deg\n",
           vmax3(a.emax) / DEG, vmax3(b.emax) / DEG);
    gms_scenario_free(sc);
}

static void test_jet_sets(void)
{
    gms_scenario *sc = orbiter(NULL, 0);
    if (!sc) {
        T_CHECK(0, "load");
        return;
    }
    gms_sim *sim = gms_scenario_sim(sc);
    gms_model *dap = model(sim, "Shuttle DAP"), *rcs = model(sim, "Shuttle RCS");
    static const char *const kind[3] = {"vernier rotation", "primary rotation", "translation"};
    for (int k = 0; k < 3; k++)
        for (int c = 0; c < 6; c++) {
            int jets[8];
            double acc[3], lin[3];
            int n = gms_orbdap_jet_set(dap, k, c, jets, 8, acc, lin);
            int axis = c / 2, sg = c % 2 ? -1 : 1;
            T_CHECK(n >= 1, "set %d %d", k, c);
            double w = sg * (k == 2 ? lin[axis] : acc[axis]);
            double u = 0;
            for (int i = 0; i < 3; i++)
                if (i != axis) u = fmax(u, fabs(k == 2 ? lin[i] : acc[i]));
            T_CHECK(w > 0, "%s %d: wanted component %.4g", kind[k], c, w);
            T_CHECK(u < 0.6 * w, "%s %d: unwanted %.4g vs wanted %.4g", kind[k], c, u, w);
            /* at least half the reference control acceleration (rotation) */
            static const double ref[2][3] = {{0.019, 0.013, 0.014}, {0.8, 0.9, 0.6}};
            if (k < 2) T_CHECK(w >= 0.5 * ref[k][axis] * DEG, "%s %d: %.4g deg/s2", kind[k], c, w / DEG);
            for (int i = 0; i < n; i++) {
                const gms_rcs_jet *jt = gms_orbrcs_jet(rcs, jets[i]);
                T_CHECK(jt->vernier == (k == 0), "%s uses %s", kind[k], jt->name);
            }
            char list[64] = "";
            for (int i = 0; i < n; i++) {
                strcat(list, " ");
                strcat(list, gms_orbrcs_jet(rcs, jets[i])->name);
            }
            printf("%-17s %c%c:%-16s rot acc (%8.4f %8.4f %8.4f) deg/s2, lin acc (%7.4f %7.4f %7.4f) ft/s2\n",
                   kind[k], sg > 0 ? '+' : '-', k == 2 ? "XYZ"[axis] : "rpy"[axis], list, acc[0] / DEG,
                   acc[1] / DEG, acc[2] / DEG, lin[0], lin[1], lin[2]);
        }
    /* outputs and print */
    const double *db = gms_sim_quantity(sim, "Shuttle DAP", "deadband");
    const double *md = gms_sim_quantity(sim, "Shuttle DAP", "mode");
    T_CHECK(db && md, "outputs");
    gms_sim_step(sim);
    gms_sim_step(sim);
    T_CHECK(db && *db == 1.0 && *md == 1, "deadband output %g deg, mode %g", db ? *db : -1, md ? *md : -1);
    FILE *f = tmpfile();
    gms_model_class_of(dap)->print(dap, f);
    T_CHECK(ftell(f) > 100, "print");
    fclose(f);
    gms_scenario_free(sc);
}

/* link errors */
static void test_errors(void)
{
    const char *cases[][2] = {
        {"OrbDAP \"D2\" Vehicle \"Shuttle\" OrbRCS \"nothing\"\n", "unknown model instance"},
        {"OrbDAP \"D2\" Vehicle \"Shuttle\"\n", "needs OrbRCS"},
        {"OrbDAP \"D2\" Vehicle \"Shutle\" OrbRCS \"Shuttle RCS\"\n", "unknown body"},
        {"OrbDAP \"D2\" Vehicle \"Shuttle\" OrbRCS \"Shuttle DAP\"\n", "is not an OrbRCS"},
        {"#define DAP_dband 2\n", "DAP_dband"},
    };
    for (int k = 0; k < 5; k++) {
        char text[8192];
        gms_scenario *sc0 = NULL;
        (void)sc0;
        /* append after the standard models */
        snprintf(text, sizeof text, "%s", cases[k][0]);
        gms_scenario *sc = gms_scenario_new();
        T_OK(gms_models_register_builtin(sc) == 0);
        char full[16384];
        const char *base =
            "#define TimeIC 0\nGravity Off\nFrame \"b\"\nFrame \"s\"\nTransform \"x\" To \"b\" From \"s\"\n"
            "Construct \"static\" Matrix -1,0,0, 0,1,0, 0,0,-1\n"
            "Body \"Shuttle\"\nState \"x\"\nPos 0,0,0\nVel 0,0,0\nTstate \"inertial\" Integ \"trapezoidal\"\n"
            "Rstate \"b\" Integ \"RK4\"\nAngVel 0,0,0\nEuler \"Yaw-Pitch-Roll\" 0,0,0\nQuat \"inertial\" Integ \"RK4\"\n"
            "Mprop \"m\" Frame \"b\"\nMass 7000., CG 92.48, 0, 31.6, \"s\"\nInertia 1e6, 7e6, 7e6, 0,0,0\n"
            "Fvect \"F\" Frame \"b\"\nOrbRCS \"Shuttle RCS\" Vehicle \"Shuttle\"\n"
            "OrbDAP \"Shuttle DAP\" Vehicle \"Shuttle\" OrbRCS \"Shuttle RCS\"\n";
        snprintf(full, sizeof full, "%s%s", base, text);
        int rc = gms_scenario_load_string(sc, "dap.sim", full, strlen(full));
        char msg[2048];
        gms_diags_render_str(gms_scenario_diags(sc), msg, sizeof msg);
        T_CHECK(rc != 0 && strstr(msg, cases[k][1]), "case %d: %s", k, msg);
        if (k != 1 && k != 4) T_CHECK(strstr(msg, "dap.sim:22:") != NULL, "located: %s", msg);
        gms_scenario_free(sc);
    }
}

/* the section-8 file without the Radar and OrbGuid lines */
static char *section8(int keep_all, size_t *len)
{
    FILE *f = fopen("examples/rendezvous.sim", "r");
    if (!f) return NULL;
    char *out = malloc(65536), line[1024];
    size_t n = 0;
    while (out && fgets(line, sizeof line, f)) {
        if (!keep_all && (!strncmp(line, "Radar", 5) || !strncmp(line, "OrbGuid", 7))) continue;
        size_t k = strlen(line);
        if (n + k + 1 > 65536) break;
        memcpy(out + n, line, k);
        n += k;
    }
    fclose(f);
    if (out) out[n] = 0;
    *len = n;
    return out;
}

static void test_section8(void)
{
    size_t len;
    char *text = section8(0, &len);
    T_CHECK(text != NULL, "examples/rendezvous.sim (run from the repository root)");
    if (!text) return;
    for (int pass = 0; pass < 2; pass++) {
        /* pass 1: LVLH hold from 1 s on, HIGH deadband from 300 s on */
        const char *ev = pass ? "After 1 Set \"Shuttle DAP\" mode 2\nAfter 300 Set \"Shuttle DAP\" \"DAP_dband\" 1\n" : "";
        char *full = malloc(len + 256);
        snprintf(full, len + 256, "%s%s", text, ev);
        gms_scenario *sc = gms_scenario_new();
        T_OK(gms_models_register_builtin(sc) == 0);
        int rc = gms_scenario_load_string(sc, "rendezvous-no-radar.sim", full, strlen(full));
        if (rc) gms_diags_render(gms_scenario_diags(sc), stderr);
        T_CHECK(rc == 0, "load the section-8 copy");
        free(full);
        if (rc) {
            gms_scenario_free(sc);
            continue;
        }
        gms_sim *sim = gms_scenario_sim(sc);
        gms_model *dap = model(sim, "Shuttle DAP"), *rcs = model(sim, "Shuttle RCS");
        const double *dbo = gms_sim_quantity(sim, "Shuttle DAP", "deadband");
        run_stats rs;
        struct timespec a, b;
        clock_gettime(CLOCK_MONOTONIC, &a);
        rc = run(sim, dap, 15000, pass ? 3000 : 0, &rs);   /* 600 s */
        clock_gettime(CLOCK_MONOTONIC, &b);
        double us = ((double)(b.tv_sec - a.tv_sec) * 1e9 + (double)(b.tv_nsec - a.tv_nsec)) / 1e3 / 15000;
        T_CHECK(rc == 0, "600 s run");
        double db = pass ? 5 : 1;
        T_CHECK(vmax3(rs.emax) <= 1.25 * db * DEG, "max error %.3f deg", vmax3(rs.emax) / DEG);
        if (pass) T_CHECK(dbo && *dbo == 5.0, "Set DAP_dband 1 took effect (%g)", dbo ? *dbo : -1);
        T_CHECK(gms_orbdap_mode(dap) == (pass ? GMS_DAP_LVLH : GMS_DAP_INERTIAL), "mode");
        printf("section-8 copy without Radar/OrbGuid, 600 s %s: max error %.4f deg, propellant %.3f lbm, "
               "%.2f us per step\n", pass ? "LVLH hold (LOW until 300 s, then deadband HIGH)" : "inertial hold",
               vmax3(rs.emax) / DEG, gms_orbrcs_propellant(rcs), us);
        gms_scenario_free(sc);
    }
    free(text);
    /* the file exactly as printed */
    {
        text = section8(1, &len);
        gms_scenario *sc = gms_scenario_new();
        T_OK(gms_models_register_builtin(sc) == 0);
        int rc = gms_scenario_load_string(sc, "examples/rendezvous.sim", text, len);
        if (rc) gms_diags_render(gms_scenario_diags(sc), stderr);
        T_CHECK(rc == 0, "examples/rendezvous.sim loads");
        if (!rc) {
            gms_sim *sim = gms_scenario_sim(sc);
            for (int k = 0; k < 1500 && !rc; k++) rc = gms_sim_step(sim);
            T_CHECK(rc == 0, "60 s of the section-8 run: %s", gms_sim_error(sim));
            printf("examples/rendezvous.sim: 60 s run, propellant %.3f lbm\n",
                   gms_orbrcs_propellant(model(sim, "Shuttle RCS")));
        }
        gms_scenario_free(sc);
        free(text);
    }
}

int main(void)
{
    T_RUN(test_jet_sets);
    T_RUN(test_errors);
    T_RUN(test_hold);
    T_RUN(test_track);
    T_RUN(test_translation);
    T_RUN(test_translation_hold);
    T_RUN(test_section8);
    T_END();
}
