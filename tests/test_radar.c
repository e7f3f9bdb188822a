/* The rendezvous radar (src/models/radar.c): geometry against a target at
 * a known position, range rate and angle rates against finite differences,
 * the rotating-frame velocity conversion (a radar spinning about its own z
 * axis sees a fixed target's azimuth turn the other way), the valid flag at
 * the range and cone limits, the noise (same seed same run, other seeds
 * other runs, spread as documented) and configuration errors. */
#include "gms/gms.h"
#include "gms/init.h"
#include "gms/models.h"
#include "t.h"
#include <stdlib.h>

#define DEG (GMS_PI / 180)

/* A vehicle V (no mass: constant rate, straight line) carrying radar frame
 * "radar" by [R:B] = (M, d), and a target T; gravity off.  %s slots: the
 * [R:B] construct, V's Vel, AngVel and Euler, T's Pos and Vel. */
static const char *const base =
    "#define TimeIC 0\n#define deltaT 0.01\nGravity Off\n"
    "Frame \"veh body\"\nFrame \"radar\"\n"
    "Transform \"[R:B]\" To \"radar\" From \"veh body\"\n%s\n"
    "Body \"V\"\nState \"v\"\nPos 10, -20, 5\nVel %s\nTstate \"inertial\" Integ \"RK4\"\n"
    "Rstate \"veh body\" Integ \"RK4\"\nAngVel %s\nEuler \"Yaw-Pitch-Roll\" %s\nQuat \"inertial\" Integ \"RK4\"\n"
    "Body \"T\"\nState \"t\"\nPos %s\nVel %s\nTstate \"inertial\" Integ \"RK4\"\n"
    "Radar \"R\" Vehicle \"V\" Target \"T\"\nRadar Frame \"radar\"\n";

/* an orthonormal radar mounting (rotation about a skew axis) and offset */
static const char *const mount_skew =
    "Construct \"constant\" Matrix 0.36, 0.48, -0.8, -0.8, 0.6, 0.0, 0.48, 0.64, 0.6, Vector 1.5, -0.7, 2.2";
static const double M_RB[9] = {0.36, 0.48, -0.8, -0.8, 0.6, 0.0, 0.48, 0.64, 0.6}, D_RB[3] = {1.5, -0.7, 2.2};
static const char *const mount_ident = "Construct \"constant\" Matrix 1,0,0, 0,1,0, 0,0,1";

static gms_scenario *load(const char *mount, const char *vel, const char *w, const char *eul, const char *tpos,
                          const char *tvel, const char *const *defs, int ndef, char *err, size_t nerr)
{
    char text[4096];
    snprintf(text, sizeof text, base, mount, vel, w, eul, tpos, tvel);
    gms_scenario *sc = gms_scenario_new();
    T_OK(gms_models_register_builtin(sc) == 0);
    for (int i = 0; i < ndef; i++) gms_scenario_define(sc, defs[i]);
    int rc = gms_scenario_load_string(sc, "radar.sim", text, strlen(text));
    if (err && nerr) {
        err[0] = 0;
        gms_diags_render_str(gms_scenario_diags(sc), err, nerr);
    }
    if (rc) {
        if (!err) gms_diags_render(gms_scenario_diags(sc), stderr);
        gms_scenario_free(sc);
        return NULL;
    }
    return sc;
}

static gms_model *radar_of(gms_sim *sim) { return gms_model_get(sim, gms_model_find(sim, "R")); }

/* the truth: target CG relative to the radar origin, in radar axes */
static void truth(gms_sim *sim, const double M[9], const double d[3], double p[3])
{
    gms_state v, t;
    gms_body_state(sim, gms_body_find(sim, "V"), &v);
    gms_body_state(sim, gms_body_find(sim, "T"), &t);
    double C[9], rel[3], pB[3];
    gms_q_to_m3(C, v.q);
    gms_v3_sub(rel, t.r, v.r);
    gms_m3_vec(pB, C, rel);
    gms_v3_sub(pB, pB, d);
    gms_m3_vec(p, M, pB);
}

static double wrap(double a)
{
    while (a > GMS_PI) a -= 2 * GMS_PI;
    while (a < -GMS_PI) a += 2 * GMS_PI;
    return a;
}

static void test_geometry(void)
{
    const char *defs[] = {"RadarNoise=0", "RadarDT=0.01", "RadarHalfAngle=3.1415926"};
    gms_scenario *sc = load(mount_skew, "1, -2, 0.5", "0.02, -0.03, 0.05", "0.3, -0.2, 0.1", "300, -120, 80",
                            "-0.5, 0.25, 0.1", defs, 3, NULL, 0);
    T_CHECK(sc != NULL, "load");
    if (!sc) return;
    gms_sim *sim = gms_scenario_sim(sc);
    gms_model *r = radar_of(sim);
    double worst = 0;
    int bad = 0;
    for (int k = 0; k <= 300; k++) {
        if (k) bad += gms_sim_step(sim) != 0;
        gms_radar_meas z;
        bad += gms_radar_measurement(r, &z) != 0;
        double p[3];
        truth(sim, M_RB, D_RB, p);
        double rho = gms_v3_norm(p);
        worst = fmax(worst, fabs(z.range - rho) / rho);
        worst = fmax(worst, fabs(wrap(z.az - atan2(p[1], p[0]))));
        worst = fmax(worst, fabs(z.el - atan2(-p[2], hypot(p[0], p[1]))));
        bad += !(z.valid == 1 && fabs(z.t - gms_sim_time(sim)) < 1e-12);
    }
    T_CHECK(bad == 0, "%d steps without a valid sample of this time", bad);
    T_CHECK(worst < 1e-12, "range (relative) / angle error %.3g", worst);
    gms_scenario_free(sc);
}

/* rates against central differences of the noise-free outputs */
static void test_rates(void)
{
    const char *defs[] = {"RadarNoise=0", "RadarDT=0.01", "RadarHalfAngle=3.1415926"};
    gms_scenario *sc = load(mount_skew, "1, -2, 0.5", "0.02, -0.03, 0.05", "0.3, -0.2, 0.1", "300, -120, 80",
                            "-0.5, 0.25, 0.1", defs, 3, NULL, 0);
    T_CHECK(sc != NULL, "load");
    if (!sc) return;
    gms_sim *sim = gms_scenario_sim(sc);
    gms_model *r = radar_of(sim);
    enum { N = 400 };
    static gms_radar_meas z[N];
    for (int k = 0; k < N; k++) {
        if (k) gms_sim_step(sim);
        gms_radar_measurement(r, &z[k]);
    }
    double h = gms_sim_dt(sim), er = 0, ea = 0, ee = 0, rr = 0, ar = 0;
    for (int k = 1; k + 1 < N; k++) {
        double fr = (z[k + 1].range - z[k - 1].range) / (2 * h);
        double fa = wrap(z[k + 1].az - z[k - 1].az) / (2 * h);
        double fe = (z[k + 1].el - z[k - 1].el) / (2 * h);
        er = fmax(er, fabs(fr - z[k].range_rate));
        ea = fmax(ea, fabs(fa - z[k].az_rate));
        ee = fmax(ee, fabs(fe - z[k].el_rate));
        rr = fmax(rr, fabs(z[k].range_rate));
        ar = fmax(ar, fabs(z[k].az_rate) + fabs(z[k].el_rate));
    }
    /* the rates are of order 1 ft/s and 0.05 rad/s; differences O(h^2) */
    T_CHECK(rr > 0.1 && ar > 0.01, "a case with motion (range rate %.3g, angle rates %.3g)", rr, ar);
    T_CHECK(er < 1e-6, "range rate vs differences: %.3g ft/s", er);
    T_CHECK(ea < 1e-6 && ee < 1e-6, "angle rates vs differences: %.3g, %.3g rad/s", ea, ee);
    gms_scenario_free(sc);
}

/* A radar at the vehicle's CG spinning at w about its own z axis, target at
 * rest: the transport theorem gives az_rate = -w exactly, el_rate = 0 and
 * range rate 0 (without it they would all be zero, or the target's
 * inertial velocity would show). */
static void test_rotating_frame(void)
{
    const char *defs[] = {"RadarNoise=0", "RadarDT=0.01", "RadarHalfAngle=3.14159"};
    const double w = 0.05;
    gms_scenario *sc = load(mount_ident, "0, 0, 0", "0, 0, 0.05", "0, 0, 0", "110, -20, -35", "0, 0, 0", defs, 3,
                            NULL, 0);
    T_CHECK(sc != NULL, "load");
    if (!sc) return;
    gms_sim *sim = gms_scenario_sim(sc);
    gms_model *r = radar_of(sim);
    double e = 0, el0 = 0, rho0 = 0;
    for (int k = 0; k < 500; k++) {
        if (k) gms_sim_step(sim);
        gms_radar_meas z;
        gms_radar_measurement(r, &z);
        if (!k) {
            el0 = z.el;
            rho0 = z.range;
        }
        e = fmax(e, fabs(z.az_rate + w));
        e = fmax(e, fabs(z.el_rate));
        e = fmax(e, fabs(z.range_rate));
        e = fmax(e, fabs(z.el - el0) + fabs(z.range - rho0) / rho0);
    }
    T_CHECK(e < 1e-9, "spinning radar: az rate -w, el and range constant (error %.3g)", e);
    /* and the azimuth has turned by -w t */
    gms_radar_meas z;
    gms_radar_measurement(r, &z);
    double az_expect = wrap(-w * gms_sim_time(sim));   /* target at az 0 at t = 0 */
    T_NEAR(wrap(z.az - az_expect), 0, 1e-6);
    /* the same through the named outputs */
    const double *q = gms_sim_quantity(sim, "R", "az_rate");
    T_CHECK(q && fabs(*q + w) < 1e-9, "\"R\".az_rate = %g", q ? *q : NAN);
    gms_scenario_free(sc);
}

/* valid flag just inside and just outside each limit */
static void test_limits(void)
{
    /* static case: range and off-boresight angle of the target known */
    const double pos[3] = {110, -20, -35}, v0[3] = {10, -20, 5};
    double p[3];
    gms_v3_sub(p, pos, v0);
    double rho = gms_v3_norm(p), off = acos(-p[2] / rho);   /* from -z (identity mount) */
    struct {
        const char *name;
        double value;
        int valid;
    } c[] = {
        {"RadarMaxRange", rho * (1 + 1e-9), 1}, {"RadarMaxRange", rho * (1 - 1e-9), 0},
        {"RadarMinRange", rho * (1 - 1e-9), 1}, {"RadarMinRange", rho * (1 + 1e-9), 0},
        {"RadarHalfAngle", off + 1e-9, 1},      {"RadarHalfAngle", off - 1e-9, 0},
    };
    for (int i = 0; i < 6; i++) {
        char d1[128];
        snprintf(d1, sizeof d1, "%s=%.17g", c[i].name, c[i].value);
        const char *defs[] = {"RadarNoise=0", d1};
        gms_scenario *sc = load(mount_ident, "0, 0, 0", "0, 0, 0", "0, 0, 0", "110, -20, -35", "0, 0, 0", defs, 2,
                                NULL, 0);
        T_CHECK(sc != NULL, "load %s", d1);
        if (!sc) continue;
        gms_sim *sim = gms_scenario_sim(sc);
        gms_radar_meas z;
        gms_radar_measurement(radar_of(sim), &z);
        T_CHECK(z.valid == c[i].valid, "%s: valid %d, want %d", d1, z.valid, c[i].valid);
        const double *vq = gms_sim_quantity(sim, "R", "valid");
        T_CHECK(vq && *vq == c[i].valid, "output valid");
        gms_scenario_free(sc);
    }
    /* a target that leaves the cone: the flag drops, the last values stay */
    const char *defs[] = {"RadarNoise=0", "RadarDT=0.01", "RadarHalfAngle=0.5"};
    gms_scenario *sc = load(mount_ident, "0, 0, 0", "0, 0.0, 0", "0, 0, 0", "10, -20, -100", "20, 0, 0", defs, 3, NULL, 0);
    T_CHECK(sc != NULL, "load");
    if (!sc) return;
    gms_sim *sim = gms_scenario_sim(sc);
    gms_model *r = radar_of(sim);
    int was = 1, drops = 0, wrong = 0, kept = 1;
    gms_radar_meas last = {0}, z;
    for (int k = 0; k < 600; k++) {
        if (k) gms_sim_step(sim);
        gms_radar_measurement(r, &z);
        double p2[3];
        truth(sim, (const double[9]){1, 0, 0, 0, 1, 0, 0, 0, 1}, (const double[3]){0, 0, 0}, p2);
        int inside = acos(-p2[2] / gms_v3_norm(p2)) <= 0.5;
        wrong += z.valid != inside;
        if (was && !z.valid) {
            drops++;
            kept &= z.range == last.range && z.az == last.az;
        }
        if (z.valid) last = z;
        was = z.valid;
    }
    T_CHECK(wrong == 0, "valid flag against the cone: %d wrong", wrong);
    T_CHECK(drops == 1 && kept, "the target left the cone once (%d), last valid values kept", drops);
    gms_scenario_free(sc);
}

/* noise: reproducible per seed, different across seeds, spread as documented */
static int noisy_run(const char *seed, gms_radar_meas *out, int n, double *truth_range, double (*tu)[3])
{
    char d[64];
    snprintf(d, sizeof d, "RadarSeed=%s", seed);
    const char *defs[] = {d, "RadarDT=0.01", "RadarHalfAngle=3.1415926"};
    gms_scenario *sc = load(mount_skew, "0, 0, 0", "0, 0, 0.01", "0.3, -0.2, 0.1", "300, -120, 80", "0, 0, 0",
                            defs, 3, NULL, 0);
    if (!sc) return -1;
    gms_sim *sim = gms_scenario_sim(sc);
    gms_model *r = radar_of(sim);
    for (int k = 0; k < n; k++) {
        if (k) gms_sim_step(sim);
        gms_radar_measurement(r, &out[k]);
        if (truth_range) {
            double p[3];
            truth(sim, M_RB, D_RB, p);
            truth_range[k] = gms_v3_norm(p);
            gms_v3_scale(tu[k], p, 1 / truth_range[k]);
        }
    }
    gms_scenario_free(sc);
    return 0;
}

static void test_noise(void)
{
    enum { N = 3000 };
    static gms_radar_meas a[N], b[N], c[N];
    static double rt[N], tu[N][3];
    T_OK(noisy_run("7", a, N, rt, tu) == 0);
    T_OK(noisy_run("7", b, N, NULL, NULL) == 0);
    T_OK(noisy_run("8", c, N, NULL, NULL) == 0);
    T_CHECK(!memcmp(a, b, sizeof a), "same seed, same measurements");
    int same = 0;
    for (int k = 0; k < N; k++) same += a[k].range == c[k].range;
    T_CHECK(same == 0, "another seed, other measurements (%d equal)", same);
    /* spread: range sigma = 1% of ~330 ft; LOS 0.16 deg per axis */
    double s1 = 0, s2 = 0, a2 = 0, rho = rt[0];
    for (int k = 0; k < N; k++) {
        double e = a[k].range - rt[k];
        s1 += e;
        s2 += e * e;
        double ce = cos(a[k].el), u[3] = {ce * cos(a[k].az), ce * sin(a[k].az), -sin(a[k].el)};
        double ang = acos(fmin(1, gms_v3_dot(u, tu[k])));
        a2 += ang * ang;
    }
    double mean = s1 / N, sd = sqrt(s2 / N - mean * mean), sr = 0.01 * rho;
    T_CHECK(sd > 0.93 * sr && sd < 1.07 * sr, "range noise sigma %.4g, documented %.4g", sd, sr);
    /* the bias is a constant of the run, N(0, 0.01 + 0.1% range) */
    T_CHECK(fabs(mean) < 4 * hypot(0.01, 0.001 * rho) + 4 * sr / sqrt(N), "range bias %.3g", mean);
    double arms = sqrt(a2 / N), sa = 0.16 * DEG * sqrt(2.0);
    /* rms angle off the true LOS: noise across two axes plus a small bias */
    T_CHECK(arms > 0.93 * sa && arms < 1.25 * sa, "LOS error rms %.4g deg, noise alone %.4g deg", arms / DEG,
            sa / DEG);
    /* a perfect sensor when RadarNoise = 0 is covered by test_geometry */
}

/* the sampling interval: RadarDT rounded to whole steps */
static void test_interval(void)
{
    const char *defs[] = {"RadarDT=0.2", "RadarHalfAngle=3.1415926"};
    gms_scenario *sc = load(mount_skew, "0, 0, 0", "0, 0, 0", "0, 0, 0", "300, -120, 80", "0, 0, 0", defs, 2, NULL, 0);
    T_CHECK(sc != NULL, "load");
    if (!sc) return;
    gms_sim *sim = gms_scenario_sim(sc);
    gms_model *r = radar_of(sim);
    T_CHECK(gms_model_every(r) == 20, "every %d steps", gms_model_every(r));
    int changes = 0;
    gms_radar_meas z0;
    gms_radar_measurement(r, &z0);
    double tl = z0.t;
    for (int k = 1; k <= 100; k++) {
        gms_sim_step(sim);
        gms_radar_meas z;
        gms_radar_measurement(r, &z);
        if (z.t != tl) changes++;
        tl = z.t;
    }
    T_CHECK(changes == 5, "5 samples in 1 s (%d)", changes);
    T_OK(gms_radar_frame(r) == gms_frame_find(sim, "radar"));
    gms_radar_meas z;
    T_OK(gms_radar_measurement(gms_model_get(sim, 99), &z) == -1);
    gms_scenario_free(sc);
}

static void test_errors(void)
{
    char err[2048];
    const char *defs[] = {"RadarNoise=0"};
    struct {
        const char *tpos, *extra, *msg;
    } c[] = {
        {"1, 2, 3", "Radar Target \"Targt\"\n", "unknown body \"Targt\""},
        {"1, 2, 3", "Radar Frame \"radr\"\n", "unknown frame \"radr\""},
        {"1, 2, 3", "Radar Boresight 0, 0, 0\n", "Boresight must not be the zero vector"},
        {"1, 2, 3", "Radar Range 5\n", "expected Vehicle"},
        {"1, 2, 3", "Radar \"R2\" Vehicle \"V\"\n", "Radar needs Target"},
    };
    for (int i = 0; i < 5; i++) {
        char text[4096];
        snprintf(text, sizeof text, base, mount_ident, "0,0,0", "0,0,0", "0,0,0", c[i].tpos, "0,0,0");
        strcat(text, c[i].extra);
        gms_scenario *sc = gms_scenario_new();
        T_OK(gms_models_register_builtin(sc) == 0);
        gms_scenario_define(sc, defs[0]);
        int rc = gms_scenario_load_string(sc, "radar.sim", text, strlen(text));
        gms_diags_render_str(gms_scenario_diags(sc), err, sizeof err);
        T_CHECK(rc != 0 && strstr(err, c[i].msg) && strstr(err, "radar.sim:"), "error \"%s\": got %s", c[i].msg, err);
        gms_scenario_free(sc);
    }
    /* a malformed symbol */
    const char *bad[] = {"RadarSeed=\"x\""};
    gms_scenario *sc = load(mount_ident, "0,0,0", "0,0,0", "0,0,0", "1,2,3", "0,0,0", bad, 1, err, sizeof err);
    T_CHECK(sc == NULL && strstr(err, "RadarSeed"), "bad RadarSeed: %s", err);
    gms_scenario_free(sc);
}

int main(void)
{
    T_RUN(test_geometry);
    T_RUN(test_rates);
    T_RUN(test_rotating_frame);
    T_RUN(test_limits);
    T_RUN(test_noise);
    T_RUN(test_interval);
    T_RUN(test_errors);
    T_END();
}
