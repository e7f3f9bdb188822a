/* Numbers from a scenario reaching the built-in models (issue 8): a Set
 * value or a symbol parameter is range-checked before it becomes an int,
 * so 1e300, NaN or a fraction is a named error, never an undefined
 * conversion (the ASan build traps float-cast-overflow) or a silently
 * different run; the interval symbols have finite upper bounds; and a
 * model class with GMS_MODEL_OUTPUT_MAX or more outputs is refused at link
 * rather than losing columns. */
#include "gms/init.h"
#include "gms/models.h"
#include "gms/run.h"
#include "t.h"
#include <unistd.h>
#include "tfile.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

static char *read_text(const char *rel)
{
    const char *root = getenv("GMS_ROOT");
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", root ? root : ".", rel);
    return t_read_file(path, NULL);
}

/* the section-8 file with definitions and extra lines; NULL and the
 * rendered diagnostics in err on a load error */
static gms_scenario *load8(const char *const *defs, int ndef, const char *tail, char *err, size_t nerr)
{
    char *text = read_text("examples/rendezvous.sim");
    T_CHECK(text != NULL, "examples/rendezvous.sim readable");
    if (!text) return NULL;
    size_t n = strlen(text) + strlen(tail) + 2;
    char *all = malloc(n);
    snprintf(all, n, "%s\n%s", text, tail);
    gms_scenario *sc = gms_scenario_new();
    T_OK(gms_models_register_builtin(sc) == 0);
    for (int i = 0; i < ndef; i++) gms_scenario_define(sc, defs[i]);
    err[0] = 0;
    int rc = gms_scenario_load_string(sc, "rendezvous.sim", all, strlen(all));
    if (rc) gms_diags_render_str(gms_scenario_diags(sc), err, nerr);
    free(all);
    free(text);
    if (rc) {
        gms_scenario_free(sc);
        return NULL;
    }
    return sc;
}

/* steps until an error (or n steps); the error text in err */
static int step_until_error(gms_sim *sim, long n, char *err, size_t nerr)
{
    for (long i = 0; i < n; i++) {
        int rc = gms_sim_step(sim);
        if (rc) {
            snprintf(err, nerr, "%s", gms_sim_error(sim));
            return rc;
        }
    }
    err[0] = 0;
    return 0;
}

static gms_model *model(gms_sim *sim, const char *name) { return gms_model_get(sim, gms_model_find(sim, name)); }

/* Set commands: every out-of-range or non-integer value is refused with the
 * value in the message, and a valid one still works */
static void test_commands(void)
{
    char err[4096];
    gms_scenario *sc = load8(NULL, 0, "", err, sizeof err);
    T_CHECK(sc != NULL, "section 8 loads: %s", err);
    if (!sc) return;
    gms_sim *sim = gms_scenario_sim(sc);
    gms_model *g = model(sim, "Shuttle Guidance"), *d = model(sim, "Shuttle DAP"), *r = model(sim, "Shuttle Radar");
    T_OK(g && d && r);
    if (!g || !d || !r) {
        gms_scenario_free(sc);
        return;
    }
    const double bad[] = {1e300, -1e300, 3e9, -1, 4, 1.5, NAN, INFINITY, -INFINITY};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        int rc = gms_model_class_of(g)->command(g, "mode", bad[i]);
        T_CHECK(rc == GMS_ERUN && strstr(gms_sim_error(sim), "mode must be 0 (dock)"), "guidance mode %g: %d %s",
                bad[i], rc, gms_sim_error(sim));
        rc = gms_model_class_of(d)->command(d, "mode", bad[i]);
        T_CHECK(rc == GMS_ERUN && strstr(gms_sim_error(sim), "mode must be 0 (free)"), "DAP mode %g: %d %s", bad[i],
                rc, gms_sim_error(sim));
    }
    T_CHECK(gms_model_class_of(g)->command(g, "mode", 1) == 0, "guidance mode 1 accepted: %s", gms_sim_error(sim));
    T_CHECK(gms_model_class_of(d)->command(d, "mode", 2) == 0, "DAP mode 2 accepted: %s", gms_sim_error(sim));
    const double badnoise[] = {-1, NAN, INFINITY};
    for (int i = 0; i < 3; i++)
        T_CHECK(gms_model_class_of(r)->command(r, "noise", badnoise[i]) == GMS_ERUN, "radar noise %g refused",
                badnoise[i]);
    T_CHECK(gms_model_class_of(r)->command(r, "noise", 2) == 0, "radar noise 2 accepted");
    gms_scenario_free(sc);

    /* the case of the issue: a Set event with 1e300 stops the run with the error */
    sc = load8(NULL, 0, "After 1 Set \"Shuttle Guidance\" mode 1e300\n", err, sizeof err);
    T_CHECK(sc != NULL, "loads with the Set event: %s", err);
    if (sc) {
        int rc = step_until_error(gms_scenario_sim(sc), 100, err, sizeof err);
        T_CHECK(rc == GMS_ERUN && strstr(err, "model \"Shuttle Guidance\"") && strstr(err, "got 1e+300"),
                "Set mode 1e300 is a run error: %d %s", rc, err);
        gms_scenario_free(sc);
    }
}

/* Thruster "on": NaN is neither off nor on */
static void test_thruster(void)
{
    static const char text[] = "Gravity Off\nFrame \"b\"\nBody \"V\"\nState \"v\"\nPos 0, 0, 0\nVel 0, 0, 0\n"
                               "Tstate \"inertial\" Integ \"RK4\"\nRstate \"b\" Integ \"RK4\"\n"
                               "Mprop \"m\" Frame \"b\"\nMass 10\n"
                               "Inertia 1, 1, 1, 0, 0, 0\nQuat \"inertial\" Integ \"RK4\"\n"
                               "Fvect \"f\" Frame \"b\"\n"
                               "Thruster \"T\" Vehicle \"V\" Frame \"b\" Force 1, 0, 0\n";
    gms_scenario *sc = gms_scenario_new();
    T_OK(gms_models_register_builtin(sc) == 0);
    char err[2048] = "";
    if (gms_scenario_load_string(sc, "t.sim", text, strlen(text)))
        gms_diags_render_str(gms_scenario_diags(sc), err, sizeof err);
    T_CHECK(!err[0], "thruster scenario loads: %s", err);
    gms_sim *sim = gms_scenario_sim(sc);
    gms_model *t = err[0] ? NULL : model(sim, "T");
    if (t) {
        T_CHECK(gms_model_class_of(t)->command(t, "on", NAN) == GMS_ERUN, "on NaN refused");
        T_CHECK(gms_model_class_of(t)->command(t, "on", 1) == 0, "on 1 accepted");
    }
    gms_scenario_free(sc);
}

/* symbol parameters: finite bounds, whole numbers where a count is meant,
 * and an interval that cannot be counted in steps by an int is refused */
static void test_symbols(void)
{
    static const struct {
        const char *def, *want;
    } c[] = {
        {"RadarDT=1e300", "symbol RadarDT = 1e+300 is out of range [0, 1e+06]"},
        {"RadarDT=1e12", "symbol RadarDT = 1e+12 is out of range [0, 1e+06]"},
        {"RadarSeed=1e300", "symbol RadarSeed = 1e+300 is out of range"},
        {"GuidDT=1e300", "symbol GuidDT = 1e+300 is out of range [0, 1e+06]"},
        {"DAP_rot_jets_vernier=2.5", "parameter DAP_rot_jets_vernier must be a whole number, got 2.5"},
        {"DAP_trans_jets=3.25", "parameter DAP_trans_jets must be a whole number"},
        {"DAP_mode=1.5", "parameter DAP_mode must be a whole number"},
    };
    char err[4096];
    for (size_t i = 0; i < sizeof c / sizeof c[0]; i++) {
        gms_scenario *sc = load8(&c[i].def, 1, "", err, sizeof err);
        T_CHECK(sc == NULL && strstr(err, c[i].want), "-D %s: want \"%s\", got: %s", c[i].def, c[i].want, err);
        gms_scenario_free(sc);
    }
    /* 1e6 s in steps of 1e-4 s is past INT_MAX: named, not wrapped */
    const char *tiny[] = {"RadarDT=1e6", "deltaT=1e-4"};
    gms_scenario *sc = load8(tiny, 2, "", err, sizeof err);
    T_CHECK(sc == NULL && strstr(err, "symbol RadarDT = 1e+06 s is 1e+10 steps"), "RadarDT in steps: %s", err);
    gms_scenario_free(sc);
    const char *dapc[] = {"DAP_cycle=10", "deltaT=1e-9", "TimeIC=0"};
    sc = load8(dapc, 3, "", err, sizeof err);
    T_CHECK(sc == NULL && strstr(err, "parameter DAP_cycle = 10 s is 1e+10 steps"), "DAP_cycle in steps: %s", err);
    gms_scenario_free(sc);
    /* the largest RadarDT is accepted: one sample at TimeIC, then none */
    const char *big[] = {"RadarDT=1e6"};
    sc = load8(big, 1, "", err, sizeof err);
    T_CHECK(sc != NULL, "RadarDT=1e6 loads: %s", err);
    if (sc) {
        gms_model *r = model(gms_scenario_sim(sc), "Shuttle Radar");
        T_CHECK(gms_model_every(r) == 25000000, "every %d steps", gms_model_every(r));
        gms_scenario_free(sc);
    }
    /* GuidDT beyond 64 autopilot cycles was silently cut to 64: now refused at start */
    const char *slow[] = {"GuidDT=100"};
    sc = load8(slow, 1, "", err, sizeof err);
    int rc = sc ? step_until_error(gms_scenario_sim(sc), 5, err, sizeof err) : -1;
    T_CHECK(rc != 0 && strstr(err, "symbol GuidDT = 100 s is") && strstr(err, "at most 64"), "GuidDT=100: %s", err);
    gms_scenario_free(sc);
    const char *ok[] = {"GuidDT=2", "DAP_rot_jets_vernier=2", "RadarSeed=-12345"};
    sc = load8(ok, 3, "", err, sizeof err);
    rc = sc ? step_until_error(gms_scenario_sim(sc), 5, err, sizeof err) : -1;
    T_CHECK(rc == 0, "valid values load and run: %s", err);
    gms_scenario_free(sc);
}

/* ------------------------------------------------------ output table cap */
typedef struct wide {
    int count;
    char names[GMS_MODEL_OUTPUT_MAX + 8][16];
    double v[GMS_MODEL_OUTPUT_MAX + 8];
} wide;

static int wide_init(gms_model *m, gms_scan *s, int first)
{
    wide *w = gms_model_data(m);
    (void)first;
    double n;
    if (gms_scan_keyword(s, "Count")) {
        if (gms_scan_number(s, &n) <= 0 || !(n >= 0 && n <= GMS_MODEL_OUTPUT_MAX + 8))
            return gms_scan_error(s, "expected a count");
        w->count = (int)n;
    }
    for (int i = 0; i < w->count; i++) {
        snprintf(w->names[i], sizeof w->names[i], "o%d", i);
        w->v[i] = i;
    }
    return 0;
}

static int wide_outputs(gms_model *m, const char **names, const double **values, int max)
{
    wide *w = gms_model_data(m);
    int n = w->count < max ? w->count : max;
    for (int i = 0; i < n; i++) {
        names[i] = w->names[i];
        values[i] = &w->v[i];
    }
    return n;
}

static const gms_model_class wide_class = {
    .keyword = "Wide", .kind = GMS_MODEL_SENSOR, .size = sizeof(wide), .init = wide_init, .outputs = wide_outputs,
};

static gms_scenario *load_wide(int count, const char *tail, char *err, size_t nerr)
{
    char text[1024];
    snprintf(text, sizeof text,
             "Gravity Off\nBody \"B\"\nPos 0, 0, 0\nVel 0, 0, 0\nTstate \"inertial\" Integ \"RK4\"\n"
             "Wide \"w\" Count %d\n%s",
             count, tail);
    gms_scenario *sc = gms_scenario_new();
    T_OK(gms_scenario_register_model(sc, &wide_class) == 0);
    err[0] = 0;
    if (gms_scenario_load_string(sc, "wide.sim", text, strlen(text))) {
        gms_diags_render_str(gms_scenario_diags(sc), err, nerr);
        gms_scenario_free(sc);
        return NULL;
    }
    return sc;
}

static void test_output_cap(void)
{
    char err[4096];
    /* one below the cap: every output reachable by name, the last included */
    gms_scenario *sc = load_wide(GMS_MODEL_OUTPUT_MAX - 1, "", err, sizeof err);
    T_CHECK(sc != NULL, "%d outputs load: %s", GMS_MODEL_OUTPUT_MAX - 1, err);
    if (sc) {
        char last[16];
        snprintf(last, sizeof last, "o%d", GMS_MODEL_OUTPUT_MAX - 2);
        const double *p = gms_sim_quantity(gms_scenario_sim(sc), "w", last);
        T_CHECK(p && *p == GMS_MODEL_OUTPUT_MAX - 2, "the last output %s found", last);
        /* and outputs.csv has a column for every one (the run driver cut
         * at 128 before) */
        char out[] = "/tmp/gms_wide_XXXXXX";
        if (mkdtemp(out)) {
            gms_run_opts o = {0};
            o.outdir = out;
            o.tstop = gms_sim_time(gms_scenario_sim(sc)) + 1;
            o.log_dt = 1;
            o.print_dt = 1;
            gms_run_result res;
            int rc = gms_run(gms_scenario_sim(sc), &o, &res);
            T_CHECK(rc == 0, "run: %s", res.msg);
            char path[256];
            snprintf(path, sizeof path, "%s/outputs.csv", out);
            FILE *f = fopen(path, "r");
            int commas = 0, c;
            while (f && (c = fgetc(f)) != EOF && c != '\n') commas += c == ',';
            if (f) fclose(f);
            T_CHECK(commas == GMS_MODEL_OUTPUT_MAX - 1, "outputs.csv header has %d columns after time", commas);
            const char *files[] = {"outputs.csv", "states.csv", "print.txt", "events.log"};
            for (int i = 0; i < 4; i++) {
                snprintf(path, sizeof path, "%s/%s", out, files[i]);
                remove(path);
            }
            rmdir(out);
        }
        gms_scenario_free(sc);
    }
    /* at the cap (or past it) the table may have been cut: refused, naming the model */
    for (int extra = 0; extra <= 5; extra += 5) {
        sc = load_wide(GMS_MODEL_OUTPUT_MAX + extra, "", err, sizeof err);
        T_CHECK(sc == NULL && strstr(err, "model \"w\"") && strstr(err, "class Wide has 256 or more outputs"),
                "%d outputs refused: %s", GMS_MODEL_OUTPUT_MAX + extra, err);
        gms_scenario_free(sc);
    }
    /* an event condition naming one of them says why, not "no output" */
    sc = load_wide(GMS_MODEL_OUTPUT_MAX, "When \"w\".o3 > 1 Print \"x\"\n", err, sizeof err);
    T_CHECK(sc == NULL && strstr(err, "256 or more outputs") && !strstr(err, "has no output"),
            "event on a cut table: %s", err);
    gms_scenario_free(sc);
}

int main(void)
{
    T_RUN(test_commands);
    T_RUN(test_thruster);
    T_RUN(test_symbols);
    T_RUN(test_output_cap);
    T_END();
}
