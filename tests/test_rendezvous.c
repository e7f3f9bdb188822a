/* The section-8 rendezvous closed loop (radar -> guidance -> autopilot ->
 * jets -> dynamics) on examples/rendezvous.sim exactly as printed: it docks
 * within the default duration inside the capture limits, with delta-v and
 * propellant in the reference's range, and keeps doing so for 20 radar
 * noise seeds; the guidance never reads the target's true state (a decoy
 * test); the stack flies on as one body; a failed capture attaches nothing;
 * stationkeeping and the undocking example (examples/undock.sim).
 * Run from the repository root. */
#include "gms/gms.h"
#include "gms/init.h"
#include "gms/models.h"
#include "t.h"
#include "tfile.h"
#include <stdlib.h>
#include <time.h>

#if defined(__SANITIZE_ADDRESS__)
#define SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(undefined_behavior_sanitizer)
#define SANITIZED 1
#endif
#endif
#ifndef SANITIZED
#define SANITIZED 0
#endif

#define EXAMPLE "examples/rendezvous.sim"

/* ---- the event log, captured ---- */
typedef struct logbuf {
    char line[128][320];
    int n;
} logbuf;

static void on_log(void *ctx, double t, const char *msg)
{
    logbuf *b = ctx;
    if (b->n < 128) snprintf(b->line[b->n++], sizeof b->line[0], "%.3f %s", t, msg);
}

static int logged(const logbuf *b, const char *s)
{
    for (int i = 0; i < b->n; i++)
        if (strstr(b->line[i], s)) return 1;
    return 0;
}

/* replace the first occurrence of a by b in s (a new string) */
static char *subst(const char *s, const char *a, const char *b)
{
    const char *p = strstr(s, a);
    if (!p) return NULL;
    size_t n = strlen(s) - strlen(a) + strlen(b) + 1;
    char *r = malloc(n);
    if (!r) return NULL;
    snprintf(r, n, "%.*s%s%s", (int)(p - s), s, b, p + strlen(a));
    return r;
}

static gms_scenario *load(const char *path, const char *text, const char *const *defs, int ndef)
{
    gms_scenario *sc = gms_scenario_new();
    T_OK(gms_models_register_builtin(sc) == 0);
    for (int i = 0; i < ndef; i++) gms_scenario_define(sc, defs[i]);
    int rc = text ? gms_scenario_load_string(sc, path, text, strlen(text)) : gms_scenario_load(sc, path);
    if (rc) {
        gms_diags_render(gms_scenario_diags(sc), stderr);
        gms_scenario_free(sc);
        return NULL;
    }
    return sc;
}

static const double *out(gms_sim *sim, const char *field)
{
    const double *p = gms_sim_quantity(sim, "Shuttle Guidance", field);
    if (!p) fprintf(stderr, "no output %s: %s\n", field, gms_sim_error(sim));
    return p;
}

static double body_distance(gms_sim *sim, const char *a, const char *b)
{
    gms_state sa, sb;
    gms_body_state(sim, gms_body_find(sim, a), &sa);
    gms_body_state(sim, gms_body_find(sim, b), &sb);
    double d[3];
    gms_v3_sub(d, sa.r, sb.r);
    return gms_v3_norm(d);
}

/* the result of one closed-loop run */
typedef struct dock_result {
    int ok, docked, steps_fault;
    double t_contact, closing, lateral, dv, prop, us_per_step;
    double rigid;     /* spread of the vehicle-target distance after docking */
} dock_result;

/* Run the loaded example until docked + `after` seconds or its default
 * duration (7200 s), whichever first. */
static void fly(gms_scenario *sc, double after, logbuf *lb, dock_result *r)
{
    memset(r, 0, sizeof *r);
    gms_sim *sim = gms_scenario_sim(sc);
    const gms_params *par = gms_scenario_params(sc);
    if (lb) gms_sim_set_log(sim, on_log, lb);
    const double *docked = out(sim, "docked"), *dv = out(sim, "dv"), *prop = out(sim, "propellant");
    const double *tc = out(sim, "contact_time"), *cc = out(sim, "contact_closing"), *cl = out(sim, "contact_lateral");
    if (!docked || !dv || !prop || !tc || !cc || !cl) return;
    int64_t nstop = llround((par->tstop - par->t0) / gms_sim_dt(sim));
    double t_dock = INFINITY, dmin = INFINITY, dmax = -INFINITY;
    struct timespec a, b;
    clock_gettime(CLOCK_MONOTONIC, &a);
    int64_t k;
    for (k = 0; k < nstop; k++) {
        if (gms_sim_step(sim)) {
            fprintf(stderr, "run-time fault: %s\n", gms_sim_error(sim));
            r->steps_fault = 1;
            return;
        }
        double t = gms_sim_time(sim);
        if (*docked && t_dock == INFINITY) {
            t_dock = t;
            r->dv = *dv;
            r->prop = *prop;
        }
        if (t_dock < INFINITY) {
            double d = body_distance(sim, "Shuttle", "Space Station");
            dmin = fmin(dmin, d);
            dmax = fmax(dmax, d);
            if (t - t_dock >= after) break;
        }
    }
    clock_gettime(CLOCK_MONOTONIC, &b);
    r->us_per_step = ((double)(b.tv_sec - a.tv_sec) * 1e9 + (double)(b.tv_nsec - a.tv_nsec)) / 1e3 / (double)(k + 1);
    r->ok = 1;
    r->docked = t_dock < INFINITY;
    r->t_contact = *tc > 0 ? *tc - par->t0 : 0;
    r->closing = *cc;
    r->lateral = *cl;
    r->rigid = r->docked ? dmax - dmin : NAN;
    if (!r->docked) {
        r->dv = *dv;
        r->prop = *prop;
    }
}

static int captured(const dock_result *r)
{
    return r->ok && r->docked && r->t_contact > 0 && r->t_contact <= 7200 && r->closing >= 0.05 &&
           r->closing <= 0.15 && r->lateral >= 0 && r->lateral <= 0.25;
}

static void test_example(void)
{
    gms_scenario *sc = load(EXAMPLE, NULL, NULL, 0);
    T_CHECK(sc != NULL, "%s loads as printed (run from the repository root)", EXAMPLE);
    if (!sc) return;
    static logbuf lb;
    dock_result r;
    fly(sc, 100, &lb, &r);
    gms_sim *sim = gms_scenario_sim(sc);
    printf("%s: contact at %.1f s, closing %.4f ft/s, lateral %.4f ft, delta-v %.2f ft/s, propellant %.1f lbm, "
           "%.2f us per step\n", EXAMPLE, r.t_contact, r.closing, r.lateral, r.dv, r.prop, r.us_per_step);
    T_CHECK(captured(&r), "docked within 7200 s inside the capture limits (contact %.1f s, closing %.4f, lateral %.4f)",
            r.t_contact, r.closing, r.lateral);
    T_CHECK(r.dv >= 15 && r.dv <= 40, "delta-v %.2f ft/s in [15, 40]", r.dv);
    T_CHECK(r.prop >= 500 && r.prop <= 1500, "propellant %.1f lbm in [500, 1500]", r.prop);
    /* the stack flies on as one body */
    T_CHECK(gms_body_attached_to(sim, gms_body_find(sim, "Shuttle")) == gms_body_find(sim, "Space Station"),
            "Shuttle attached to Space Station");
    T_CHECK(r.rigid < 1e-6, "rigid after docking: distance spread %.3g ft over 100 s", r.rigid);
    /* phases and the capture numbers are logged */
    T_CHECK(logged(&lb, "phase approach") && logged(&lb, "phase final") && logged(&lb, "phase docked"),
            "phases logged");
    T_CHECK(logged(&lb, "contact and capture") && logged(&lb, "closing rate") && logged(&lb, "lateral error") &&
                logged(&lb, "delta-v") && logged(&lb, "propellant"),
            "capture numbers logged");
    T_CHECK(!logged(&lb, "filter reset"), "the filter never lost the target");
    const double *ph = out(sim, "phase");
    T_CHECK(ph && *ph == 3, "phase output docked (3): %g", ph ? *ph : -1);
    gms_scenario_free(sc);
}

static void test_seeds(void)
{
    int nseed = SANITIZED ? 3 : 20;
    const char *env = getenv("GMS_RENDEZVOUS_SEEDS");
    if (env && atoi(env) > 0) nseed = atoi(env);
    int good = 0;
    double tmin = INFINITY, tmax = -INFINITY, lmax = 0, cmin = INFINITY, cmax = 0, dvmin = INFINITY, dvmax = 0,
           pmin = INFINITY, pmax = 0;
    for (int s = 1; s <= nseed; s++) {
        char d[64];
        snprintf(d, sizeof d, "RadarSeed=%d", 1000 + 17 * s);
        const char *defs[] = {d};
        gms_scenario *sc = load(EXAMPLE, NULL, defs, 1);
        if (!sc) continue;
        dock_result r;
        fly(sc, 0, NULL, &r);
        int ok = captured(&r) && r.dv >= 15 && r.dv <= 40 && r.prop >= 500 && r.prop <= 1500;
        good += ok;
        printf("  %-16s contact %7.1f s  closing %.4f ft/s  lateral %.4f ft  delta-v %5.2f ft/s  propellant %6.1f "
               "lbm%s\n", d, r.t_contact, r.closing, r.lateral, r.dv, r.prop, ok ? "" : "  FAILED");
        tmin = fmin(tmin, r.t_contact);
        tmax = fmax(tmax, r.t_contact);
        lmax = fmax(lmax, r.lateral);
        cmin = fmin(cmin, r.closing);
        cmax = fmax(cmax, r.closing);
        dvmin = fmin(dvmin, r.dv);
        dvmax = fmax(dvmax, r.dv);
        pmin = fmin(pmin, r.prop);
        pmax = fmax(pmax, r.prop);
        gms_scenario_free(sc);
    }
    printf("%d seeds%s: contact %.1f..%.1f s, closing %.4f..%.4f ft/s, lateral <= %.4f ft, delta-v %.2f..%.2f ft/s, "
           "propellant %.1f..%.1f lbm\n", nseed, SANITIZED ? " (sanitizer build)" : "", tmin, tmax, cmin, cmax, lmax,
           dvmin, dvmax, pmin, pmax);
    T_CHECK(good == nseed, "%d of %d seeds docked inside the limits", good, nseed);
    T_CHECK(nseed < 2 || tmax > tmin, "the seeds make different runs");
}

/* The guidance never reads the target's true state.  Run B differs from the
 * example only in what is true: the radar looks at "Decoy", a body with the
 * station's initial state, while the guidance's Target "Space Station" is
 * put 1000 ft elsewhere.  Guidance outputs and the vehicle's motion must be
 * bit-identical to the example's: everything the guidance knows of its
 * target came through the radar. */
static void test_truth_blind(void)
{
    size_t len;
    char *text = t_read_file(EXAMPLE, &len);
    T_CHECK(text != NULL, "read %s", EXAMPLE);
    if (!text) return;
    char *b1 = subst(text, "Radar \"Shuttle Radar\" Vehicle \"Shuttle\" Target \"Space Station\"",
                     "Radar \"Shuttle Radar\" Vehicle \"Shuttle\" Target \"Decoy\"");
    char *b2 = b1 ? subst(b1, "Pos 11912409.98 , 8091174.56 , -16878178.96", "Pos 11913409.98 , 8091174.56 , -16878178.96")
                  : NULL;
    const char *decoy = "\nBody \"Decoy\" Parent \"Earth\"\nState \"Target\" Frame \"mean 1950\"\n"
                        "Pos 11912409.98 , 8091174.56 , -16878178.96\nVel -12959.3049 , 21556.1509 , 1176.3413\n"
                        "Tstate \"inertial\" Integ \"trapezoidal\"\n";
    char *b3 = b2 ? malloc(strlen(b2) + strlen(decoy) + 1) : NULL;
    if (b3) {
        strcpy(b3, b2);
        strcat(b3, decoy);
    }
    T_CHECK(b3 != NULL, "decoy scenario built");
    gms_scenario *A = load(EXAMPLE, NULL, NULL, 0), *B = b3 ? load("decoy.sim", b3, NULL, 0) : NULL;
    T_CHECK(A && B, "both load");
    if (A && B) {
        gms_sim *sa = gms_scenario_sim(A), *sb = gms_scenario_sim(B);
        static const char *const f[] = {"range", "range_rate", "phase", "lateral", "closing", "dv"};
        const double *pa[6], *pb[6];
        int have = 1;
        for (int i = 0; i < 6; i++) have &= (pa[i] = out(sa, f[i])) != NULL && (pb[i] = out(sb, f[i])) != NULL;
        int sh_a = gms_body_find(sa, "Shuttle"), sh_b = gms_body_find(sb, "Shuttle");
        long diff = 0, steps = 15000;   /* 600 s: acquisition and the start of the approach */
        double sep = 0;
        for (long k = 0; k < steps && have; k++) {
            if (gms_sim_step(sa) || gms_sim_step(sb)) {
                diff++;
                break;
            }
            for (int i = 0; i < 6; i++) diff += memcmp(pa[i], pb[i], sizeof(double)) != 0;
            gms_state x, y;
            gms_body_state(sa, sh_a, &x);
            gms_body_state(sb, sh_b, &y);
            diff += memcmp(&x, &y, sizeof x) != 0;
            /* in B the guidance's target is really ~1000 ft from where it flies */
            sep = fabs(body_distance(sb, "Shuttle", "Space Station") - body_distance(sb, "Shuttle", "Decoy"));
        }
        T_CHECK(have && diff == 0, "guidance outputs and vehicle state identical with the target's truth moved "
                                   "(%ld differences)", diff);
        T_CHECK(sep > 300, "the moved target is really elsewhere (%.1f ft)", sep);
        const double *ph = out(sa, "phase");
        T_CHECK(ph && *ph == 1, "the comparison reached the approach phase (%g)", ph ? *ph : -1);
    }
    gms_scenario_free(A);
    gms_scenario_free(B);
    free(text);
    free(b1);
    free(b2);
    free(b3);
}

/* outside the capture limits: contact is logged as failed, nothing attaches,
 * the vehicle backs off to the retreat range */
static void test_failed_capture(void)
{
    const char *defs[] = {"DockClosingMax=0.08"};
    gms_scenario *sc = load(EXAMPLE, NULL, defs, 1);
    T_CHECK(sc != NULL, "load");
    if (!sc) return;
    static logbuf lb;
    dock_result r;
    fly(sc, 0, &lb, &r);
    gms_sim *sim = gms_scenario_sim(sc);
    T_CHECK(r.ok && !r.docked, "not docked");
    T_CHECK(logged(&lb, "FAILED capture"), "failed capture logged");
    T_CHECK(gms_body_attached_to(sim, gms_body_find(sim, "Shuttle")) < 0, "nothing attached");
    T_CHECK(r.closing > 0.08 && r.t_contact > 0, "contact at %.1f s with closing %.4f > 0.08", r.t_contact, r.closing);
    const double *ph = out(sim, "phase"), *rg = out(sim, "range");
    T_CHECK(ph && *ph == 4, "stationkeeping after the failure (phase %g)", ph ? *ph : -1);
    T_CHECK(rg && fabs(*rg - 30) < 5, "held near the 30 ft retreat range (%.2f ft)", rg ? *rg : -1);
    gms_scenario_free(sc);
}

static void test_stationkeep(void)
{
    const char *defs[] = {"GuidStopRange=170"};
    gms_scenario *sc = load(EXAMPLE, NULL, defs, 1);
    T_CHECK(sc != NULL, "load");
    if (!sc) return;
    dock_result r;
    fly(sc, 0, NULL, &r);
    gms_sim *sim = gms_scenario_sim(sc);
    T_CHECK(r.ok && !r.docked && r.t_contact == 0, "no contact");
    const double *ph = out(sim, "phase"), *rg = out(sim, "range");
    T_CHECK(ph && *ph == 4, "phase stationkeep (%g)", ph ? *ph : -1);
    T_CHECK(rg && fabs(*rg - 170) < 8, "estimated range %.2f ft near 170", rg ? *rg : -1);
    /* and truly there: CG to station, with the port 38 ft above the CG */
    double d = body_distance(sim, "Shuttle", "Space Station");
    T_CHECK(d > 165 && d < 190, "true CG distance %.1f ft", d);
    printf("stationkeeping at 170 ft: estimated range %.2f ft, true CG distance %.1f ft, delta-v %.2f ft/s, "
           "propellant %.1f lbm\n", rg ? *rg : -1, d, r.dv, r.prop);
    gms_scenario_free(sc);
}

static void test_undock(void)
{
    gms_scenario *sc = load("examples/undock.sim", NULL, NULL, 0);
    T_CHECK(sc != NULL, "examples/undock.sim loads");
    if (!sc) return;
    gms_sim *sim = gms_scenario_sim(sc);
    static logbuf lb;
    gms_sim_set_log(sim, on_log, &lb);
    const gms_params *par = gms_scenario_params(sc);
    int64_t n = llround((par->tstop - par->t0) / gms_sim_dt(sim));
    int sh = gms_body_find(sim, "Shuttle"), st = gms_body_find(sim, "Space Station");
    int fault = 0, attached_early = 1, reattached = 0;
    double d_docked = -1, dmax_docked = 0;
    for (int64_t k = 0; k < n && !fault; k++) {
        fault = gms_sim_step(sim) != 0;
        double t = gms_sim_time(sim) - par->t0;
        int att = gms_body_attached_to(sim, sh) == st;
        if (t < 599) {
            attached_early &= att;
            double d = body_distance(sim, "Shuttle", "Space Station");
            if (d_docked < 0) d_docked = d;
            dmax_docked = fmax(dmax_docked, fabs(d - d_docked));
        } else if (t > 601) {
            reattached |= att;
        }
    }
    T_CHECK(!fault, "no fault: %s", gms_sim_error(sim));
    T_CHECK(attached_early && dmax_docked < 1e-6, "docked and rigid for 600 s (%.3g ft)", dmax_docked);
    T_CHECK(!reattached, "released at 600 s and stays free");
    T_CHECK(logged(&lb, "phase docked") && logged(&lb, "phase depart") && logged(&lb, "departure range reached"),
            "docked, depart, stationkeep logged");
    const double *rg = out(sim, "range"), *ph = out(sim, "phase");
    T_CHECK(rg && fabs(*rg - 300) < 15, "stationkeeping at the departure range (%.1f ft)", rg ? *rg : -1);
    T_CHECK(ph && *ph == 4, "phase stationkeep (%g)", ph ? *ph : -1);
    printf("examples/undock.sim: released at 600 s, holding at %.1f ft at %.0f s\n", rg ? *rg : -1,
           gms_sim_time(sim) - par->t0);
    gms_scenario_free(sc);
}

static void test_errors(void)
{
    size_t len;
    char *text = t_read_file(EXAMPLE, &len);
    if (!text) return;
    struct {
        const char *from, *to, *msg;
    } c[] = {
        {"OrbGuid OrbDAP \"Shuttle DAP\" Radar \"Shuttle Radar\"", "OrbGuid OrbDAP \"Shuttle DAP\"",
         "OrbGuid needs Radar"},
        {"OrbGuid OrbDAP \"Shuttle DAP\"", "OrbGuid OrbDAP \"Shuttle DP\"", "unknown model instance \"Shuttle DP\""},
        {"OrbGuid OrbDAP \"Shuttle DAP\" Radar \"Shuttle Radar\"", "OrbGuid OrbDAP \"Shuttle Radar\" Radar \"Shuttle Radar\"",
         "is not an OrbDAP"},
        {"OrbGuid \"Shuttle Guidance\" Vehicle \"Shuttle\" Target \"Space Station\"",
         "OrbGuid \"Shuttle Guidance\" Vehicle \"Shuttle\" Target \"Space Statoin\"", "did you mean \"Space Station\""},
        {"OrbGuid OrbDAP \"Shuttle DAP\" Radar \"Shuttle Radar\"", "OrbGuid OrbDAP \"Shuttle DAP\" Lidar \"x\"",
         "OrbGuid: expected"},
    };
    for (int i = 0; i < 5; i++) {
        char *t = subst(text, c[i].from, c[i].to);
        if (!t) {
            T_CHECK(0, "case %d: pattern not found", i);
            continue;
        }
        gms_scenario *sc = gms_scenario_new();
        T_OK(gms_models_register_builtin(sc) == 0);
        int rc = gms_scenario_load_string(sc, "bad.sim", t, strlen(t));
        char msg[4096] = "";
        gms_diags_render_str(gms_scenario_diags(sc), msg, sizeof msg);
        T_CHECK(rc != 0 && strstr(msg, c[i].msg) && strstr(msg, "bad.sim:"), "want \"%s\", got: %s", c[i].msg, msg);
        gms_scenario_free(sc);
        free(t);
    }
    /* run-time commands */
    gms_scenario *sc = load(EXAMPLE, NULL, NULL, 0);
    if (sc) {
        gms_sim *sim = gms_scenario_sim(sc);
        gms_model *g = gms_model_get(sim, gms_model_find(sim, "Shuttle Guidance"));
        const gms_model_class *cls = gms_model_class_of(g);
        T_OK(cls->command(g, "mode", 7) != 0);
        T_OK(cls->command(g, "speed", 1) != 0);
        T_OK(cls->command(g, "hold_range", 200) == 0);
        gms_scenario_free(sc);
    }
    free(text);
}

int main(void)
{
    T_RUN(test_example);
    T_RUN(test_truth_blind);
    T_RUN(test_seeds);
    T_RUN(test_failed_capture);
    T_RUN(test_stationkeep);
    T_RUN(test_undock);
    T_RUN(test_errors);
    T_END();
}
