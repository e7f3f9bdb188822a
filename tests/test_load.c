/* What the load step range-checks and reports (issue 8, items 5, 7, 9-12):
 * times and intervals that cannot be represented on the step grid, huge
 * intervals as "never again", gravity and CompositeMax parameters located
 * at their definitions, the integration-error warning, load-time checks of
 * Attach and Set, and run-time faults of events with their time and
 * FILE:LINE.  In-process, except a few through the gms program ($GMS_BIN). */
#include "gms/init.h"
#include "gms/models.h"
#include "t.h"
#include <stdint.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

static gms_scenario *try_load(const char *text, const char *def)
{
    gms_scenario *sc = gms_scenario_new();
    T_OK(gms_models_register_builtin(sc) == 0);
    if (def) gms_scenario_define(sc, def);
    gms_scenario_load_string(sc, "test.sim", text, strlen(text));
    return sc;
}

/* the first diagnostic of a severity whose message holds `part`; its line */
static int find_diag(gms_scenario *sc, int sev, const char *part, int *line)
{
    gms_diags *d = gms_scenario_diags(sc);
    for (int i = 0; i < gms_diags_count(d); i++) {
        int s;
        gms_loc loc;
        const char *msg;
        gms_diags_get(d, i, &s, &loc, &msg);
        if (s == sev && strstr(msg, part)) {
            if (line) *line = loc.line;
            return 1;
        }
    }
    return 0;
}

static void dump(gms_scenario *sc)
{
    char buf[4096];
    gms_diags_render_str(gms_scenario_diags(sc), buf, sizeof buf);
    fprintf(stderr, "%s", buf);
}

/* text must fail to load with an error holding msg at line (0: no location) */
static void bad(const char *text, int line, const char *msg)
{
    gms_scenario *sc = try_load(text, NULL);
    int at = -1;
    int found = find_diag(sc, GMS_DIAG_ERROR, msg, &at);
    T_CHECK(found && at == line, "expected \"%s\" at line %d (found %d, at %d) for:\n%s", msg, line, found, at, text);
    if (!found || at != line) dump(sc);
    gms_scenario_free(sc);
}

static gms_scenario *good(const char *text, const char *def)
{
    gms_scenario *sc = try_load(text, def);
    if (gms_diags_errors(gms_scenario_diags(sc))) {
        T_CHECK(0, "does not load:\n%s", text);
        dump(sc);
        gms_scenario_free(sc);
        return NULL;
    }
    return sc;
}

#define ORBIT "Units \"SI\"\nBody \"S\"\nPos 6778137, 0, 0\nVel 0, 7668.6, 0\nTstate \"inertial\" Integ \"RK4\"\n"

/* item 5: what cannot be represented is an error at the symbol's definition */
static void unrepresentable_times(void)
{
    bad("#define Duration 1e300\n" ORBIT, 1, "2^53");
    bad("#define deltaT 1e-300\n" ORBIT, 1, "2^53");
    bad("#define TimeIC 1e300\n" ORBIT, 1, "cannot be represented");
    /* t0 + h advances, but a step is not resolved to 1/1000 */
    bad("#define TimeIC 1e12\n#define deltaT 1e-4\n" ORBIT, 1, "TimeIC = 1000000000000");
    bad("#define TimeStop 1e300\n" ORBIT, 1, "TimeStop = 1");
    bad("#define Duration -5\n" ORBIT, 1, "Duration must be >= 0");
    bad("#define TimeIC 100\n#define TimeStop 50\n" ORBIT, 2, "is before TimeIC");
    bad("#define LogDT -1\n" ORBIT, 1, "LogDT must be >= 0");
    bad("#define PrintDT -1\n" ORBIT, 1, "PrintDT must be >= 0");
    bad("#define deltaT -1\n" ORBIT, 1, "deltaT must be a positive step");
    /* the section-8 times are fine: ulp(1.7e7) = 3.7e-9 s, deltaT/1000 = 4e-5 s */
    gms_scenario *sc = good("#define TimeIC 16939373.400\n#define deltaT 0.040\n" ORBIT, NULL);
    if (sc) T_CHECK(gms_scenario_params(sc)->nsteps == 180000, "%lld", (long long)gms_scenario_params(sc)->nsteps);
    gms_scenario_free(sc);
}

/* item 5: a huge interval means never again, not every step; the step
 * counts are computed at load */
static void grid_counts(void)
{
    gms_scenario *sc = good("#define LogDT 1e300\n#define PrintDT 1e300\n" ORBIT, NULL);
    if (sc) {
        const gms_params *p = gms_scenario_params(sc);
        T_CHECK(p->log_every == INT64_MAX && p->print_every == INT64_MAX, "%lld %lld", (long long)p->log_every,
                (long long)p->print_every);
        T_CHECK(p->nsteps == 72000, "%lld", (long long)p->nsteps);
        /* the seconds form stays usable: one step past the run */
        T_CHECK(p->log_dt / p->h < 72002 && p->log_dt / p->h > 72000, "%g", p->log_dt);
    }
    gms_scenario_free(sc);
    sc = good("#define LogDT 0\n#define PrintDT 0.25\n" ORBIT, NULL);
    if (sc) {
        const gms_params *p = gms_scenario_params(sc);
        T_CHECK(p->log_every == 1 && p->print_every == 3, "%lld %lld", (long long)p->log_every, (long long)p->print_every);
    }
    gms_scenario_free(sc);
    /* Duration 0.04 with deltaT 0.1: the warning says one step, and the
     * run is one step */
    sc = good("#define Duration 0.04\n" ORBIT, NULL);
    if (sc) {
        const gms_params *p = gms_scenario_params(sc);
        int line = 0;
        T_CHECK(find_diag(sc, GMS_DIAG_WARNING, "(1 step)", &line) && line == 1, "rounding warning");
        T_CHECK(p->nsteps == 1 && fabs(p->tstop - 0.1) < 1e-15, "%lld %g", (long long)p->nsteps, p->tstop);
    }
    gms_scenario_free(sc);
    /* an event beyond any countable step: a warning, and it never fires
     * (not step -2^63) */
    sc = good("At 1e300 Print \"never\"\n" ORBIT, NULL);
    if (sc) {
        int line = 0;
        T_CHECK(find_diag(sc, GMS_DIAG_WARNING, "never fires", &line) && line == 1, "warning");
        const gms_event *e = gms_event_get(gms_scenario_sim(sc), 0);
        T_CHECK(e && e->step == INT64_MAX, "step %lld", e ? (long long)e->step : 0);
    }
    gms_scenario_free(sc);
}

/* item 5: the command-line values */
static void cmdline_times(void)
{
    gms_scenario *sc = gms_scenario_new();
    T_OK(gms_models_register_builtin(sc) == 0);
    T_OK(gms_scenario_set_duration(sc, INFINITY) < 0);
    T_OK(gms_scenario_set_duration(sc, -1) < 0);
    T_OK(gms_scenario_set_log_dt(sc, NAN) < 0);
    T_OK(gms_scenario_load_string(sc, "test.sim", ORBIT, strlen(ORBIT)) < 0);
    T_OK(find_diag(sc, GMS_DIAG_ERROR, "--duration must be a finite number", NULL));
    T_OK(find_diag(sc, GMS_DIAG_ERROR, "--log-dt must be a finite number", NULL));
    gms_scenario_free(sc);

    sc = gms_scenario_new();
    T_OK(gms_models_register_builtin(sc) == 0);
    T_OK(gms_scenario_set_duration(sc, 1e300) == 0);
    T_OK(gms_scenario_load_string(sc, "test.sim", ORBIT, strlen(ORBIT)) < 0);
    T_OK(find_diag(sc, GMS_DIAG_ERROR, "--duration = 1", NULL));
    gms_scenario_free(sc);

    sc = gms_scenario_new();
    T_OK(gms_models_register_builtin(sc) == 0);
    T_OK(gms_scenario_set_log_dt(sc, 1e300) == 0);
    T_OK(gms_scenario_set_duration(sc, 50) == 0);
    T_OK(gms_scenario_load_string(sc, "test.sim", ORBIT, strlen(ORBIT)) == 0);
    const gms_params *p = gms_scenario_params(sc);
    T_CHECK(p->log_every == INT64_MAX && p->nsteps == 500, "%lld %lld", (long long)p->log_every, (long long)p->nsteps);
    /* after load: recomputed, and refused when unrepresentable */
    T_OK(gms_scenario_set_duration(sc, 10) == 0 && p->nsteps == 100);
    T_OK(gms_scenario_set_duration(sc, 1e300) < 0);
    gms_scenario_free(sc);
}

/* items 7, 10, 12: gravity and CompositeMax values out of range, located */
static void located_parameters(void)
{
    bad("#define GravityDegree 1e300\n" ORBIT, 1, "GravityDegree must be 0..8 (got 1e+300)");
    bad("#define GravityDegree -1\n" ORBIT, 1, "GravityDegree must be 0..8");
    bad("#define GravityGM -1\n" ORBIT, 1, "GravityGM must be positive");
    bad("#define GravityRadius 0\n" ORBIT, 1, "GravityRadius must be positive");
    bad("Units \"SI\"\nGravity GM -1\nBody \"S\"\n", 2, "GM must be positive");
    bad("Units \"SI\"\nGravity Radius 0\nBody \"S\"\n", 2, "Radius must be positive");
    bad("#define CompositeMax 1e300\n" ORBIT, 1, "CompositeMax must be an integer");
    bad("#define CompositeMax -1\n" ORBIT, 1, "CompositeMax must be an integer");
    bad("#define CompositeMax 2.5\n" ORBIT, 1, "CompositeMax must be an integer");
    gms_scenario *sc = good("#define CompositeMax 1e6\n" ORBIT, NULL);
    gms_scenario_free(sc);
    /* zero inertia with a rotational state: at the Inertia line */
    bad("Frame \"f\"\nBody \"B\"\nRstate \"f\" Integ \"RK4\"\nMprop \"M\" Frame \"f\"\nMass 10\n"
        "Inertia 0, 0, 0, 0, 0, 0\n",
        6, "Inertia is zero");
}

/* item 7: the message of a circular initial state is not garbled */
static void circular_initial_state(void)
{
    const char *text = "Frame \"fa\"\nFrame \"fb\"\n"
                       "Body \"A\"\nState \"a\" Frame \"fb\"\nRstate \"fa\" Integ \"RK4\"\nEuler \"3-2-1\" 0, 0, 0\n"
                       "Quat \"inertial\" Integ \"RK4\"\n"
                       "Body \"B\"\nState \"b\" Frame \"fa\"\nRstate \"fb\" Integ \"RK4\"\nEuler \"3-2-1\" 0, 0, 0\n"
                       "Quat \"inertial\" Integ \"RK4\"\n";
    gms_scenario *sc = try_load(text, NULL);
    const char *msg = gms_sim_error(gms_scenario_sim(sc));
    T_CHECK(strstr(msg, "can never have a value"), "%s", msg);
    const char *first = strstr(msg, "its initial state");
    T_CHECK(first && !strstr(first + 1, "its initial state"), "garbled: %s", msg);
    gms_scenario_free(sc);
}

/* item 9: a large integration error is a warning naming the line to change */
static void integration_error_warning(void)
{
    const char *iss = "#define Duration 86400\nUnits \"SI\"\nBody \"ISS\"\nPos 6778137, 0, 0\nVel 0, 7668.6, 0\n"
                      "Tstate \"inertial\"\n";
    gms_scenario *sc = good(iss, NULL);
    int line = 0;
    T_CHECK(sc && find_diag(sc, GMS_DIAG_WARNING, "add Integ \"", &line) && line == 6, "no Integ: line %d", line);
    gms_scenario_free(sc);
    /* trapezoidal with 1 s steps for a day: about 1.2 km (measured), warned */
    char text[512];
    snprintf(text, sizeof text, "#define deltaT 1\n%.*s Integ \"trapezoidal\"\n", (int)strlen(iss) - 1, iss);
    sc = good(text, NULL);
    T_CHECK(sc && find_diag(sc, GMS_DIAG_WARNING, "use Integ \"RK4\"", &line) && line == 7, "trapezoidal");
    gms_scenario_free(sc);
    /* RK4 at 1 s: no warning */
    snprintf(text, sizeof text, "#define deltaT 1\n%.*s Integ \"RK4\"\n", (int)strlen(iss) - 1, iss);
    sc = good(text, NULL);
    T_CHECK(sc && gms_diags_warnings(gms_scenario_diags(sc)) == 0, "RK4");
    gms_scenario_free(sc);
    /* the section-8 file: no warning */
    const char *root = getenv("GMS_ROOT");
    char path[1024];
    snprintf(path, sizeof path, "%s/examples/rendezvous.sim", root ? root : ".");
    sc = gms_scenario_new();
    T_OK(gms_models_register_builtin(sc) == 0);
    T_CHECK(gms_scenario_load(sc, path) == 0 && gms_diags_warnings(gms_scenario_diags(sc)) == 0, "section 8");
    gms_scenario_free(sc);
}

#define TWO "Units \"SI\"\nGravity Off\nBody \"A\"\nPos 0, 0, 0\nVel 0, 0, 0\nTstate \"inertial\" Integ \"RK4\"\n" \
            "Body \"B\"\nPos 10, 0, 0\nVel 0.1, 0, 0\nTstate \"inertial\" Integ \"RK4\"\n"

/* item 11: what is knowable at load is refused at load */
static void load_time_checks(void)
{
    /* lines 1-10 are TWO */
    bad(TWO "Body \"C\"\nAfter 1 Attach \"C\" To \"A\"\n", 12, "has no translational state");
    bad("Frame \"m\"\nTransform \"T\" To \"inertial\" From \"m\"\nConstruct \"constant\" Matrix 1,0,0, 0,1,0, 0,0,1\n"
        TWO "Body \"C\"\nPos 0, 0, 0\nTstate \"m\" Integ \"RK4\"\nAfter 1 Attach \"C\" To \"A\"\n",
        17, "different frames");
    bad(TWO "After 1 Attach \"A\" To \"A\"\n", 11, "to itself");
    const char *thr = "Units \"SI\"\nGravity Off\nFrame \"b\"\n"
                      "Body \"V\"\nPos 0, 0, 0\nVel 0, 0, 0\nTstate \"inertial\" Integ \"RK4\"\n"
                      "Rstate \"b\" Integ \"RK4\"\nQuat \"inertial\" Integ \"RK4\"\n"
                      "Mprop \"m\" Frame \"b\"\nMass 50\nInertia 10, 10, 10, 0, 0, 0\n"
                      "Fvect \"F\" Frame \"b\"\nMvect \"M\" Frame \"b\"\n"
                      "Thruster \"T\" Vehicle \"V\" Frame \"b\" Force 20, 0, 0\n";
    char text[2048];
    snprintf(text, sizeof text, "%sAfter 10 Set \"T\" onn 1\n", thr);
    bad(text, 16, "did you mean \"on\"");
    snprintf(text, sizeof text, "%sAfter 10 Set \"T\" on 0\n", thr);
    gms_scenario *sc = good(text, NULL);
    gms_scenario_free(sc);
}

/* run until a step fails (at most n steps); the message, or "" */
static const char *run_to_fault(gms_sim *sim, int n)
{
    for (int i = 0; i < n; i++)
        if (gms_sim_step(sim)) return gms_sim_error(sim);
    return "";
}

/* item 10: faults of event actions and conditions carry t= and FILE:LINE */
static void event_faults(void)
{
    struct { const char *events; const char *want[3]; } c[] = {
        {"After 0 Attach \"A\" To \"B\"\nAfter 1 Detach \"B\"\n", {"t=1", "event at test.sim:12", "base"}},
        {"After 0 Attach \"A\" To \"B\"\nAfter 1 Attach \"B\" To \"A\"\n", {"t=1", "event at test.sim:12", "attached"}},
        {"When 1 / (\"B\".x - 10) > 0 Print \"x\"\n", {"t=0", "event at test.sim:11", "division by zero (at test.sim:11:8)"}},
    };
    for (size_t k = 0; k < sizeof c / sizeof c[0]; k++) {
        char text[1024];
        snprintf(text, sizeof text, TWO "%s", c[k].events);
        gms_scenario *sc = good(text, NULL);
        if (!sc) continue;
        const char *msg = run_to_fault(gms_scenario_sim(sc), 100);
        for (int i = 0; i < 3; i++) T_CHECK(strstr(msg, c[k].want[i]), "case %zu: \"%s\" in \"%s\"", k, c[k].want[i], msg);
        T_CHECK(!strncmp(msg, "t=", 2), "starts with the time: %s", msg);
        gms_scenario_free(sc);
    }
}

/* item 11: an attach beyond the capture distance or rate is refused */
static void attach_capture(void)
{
    const char *far = "Units \"SI\"\nGravity Off\n"
                      "Body \"A\"\nPos 7000e3, 0, 0\nVel 0, 7500, 0\nTstate \"inertial\" Integ \"RK4\"\n"
                      "Body \"B\"\nPos -7000e3, 0, 0\nVel 0, -7500, 0\nTstate \"inertial\" Integ \"RK4\"\n"
                      "After 0 Attach \"A\" To \"B\"\n";
    gms_scenario *sc = good(far, NULL);
    if (sc) {
        const char *msg = run_to_fault(gms_scenario_sim(sc), 5);
        T_CHECK(strstr(msg, "refused") && strstr(msg, "AttachMaxDistance") && strstr(msg, "test.sim:11"), "%s", msg);
        T_OK(gms_body_attached_to(gms_scenario_sim(sc), 0) < 0);
    }
    gms_scenario_free(sc);
    sc = good(far, "AttachMaxDistance=2e7");
    if (sc) {
        const char *msg = run_to_fault(gms_scenario_sim(sc), 5);
        T_CHECK(strstr(msg, "refused") && strstr(msg, "AttachMaxRate"), "%s", msg);
    }
    gms_scenario_free(sc);
    /* both bounds raised: it docks */
    sc = gms_scenario_new();
    T_OK(gms_models_register_builtin(sc) == 0);
    gms_scenario_define(sc, "AttachMaxDistance=2e7");
    gms_scenario_define(sc, "AttachMaxRate=2e4");
    T_OK(gms_scenario_load_string(sc, "test.sim", far, strlen(far)) == 0);
    T_OK(!*run_to_fault(gms_scenario_sim(sc), 3));
    T_OK(gms_body_attached_to(gms_scenario_sim(sc), 0) >= 0);
    gms_scenario_free(sc);
    /* 10 m apart at 0.1 m/s: within the defaults */
    sc = good(TWO "After 0 Attach \"A\" To \"B\"\n", NULL);
    if (sc) {
        T_OK(!*run_to_fault(gms_scenario_sim(sc), 3));
        T_OK(gms_body_attached_to(gms_scenario_sim(sc), 0) >= 0);
    }
    gms_scenario_free(sc);
    bad("#define AttachMaxRate 0\n" ORBIT, 1, "AttachMaxRate must be > 0");
}

/* through the program: the options and the outputs agree with the checks */
static char dir[256];
static int gms(const char *args)
{
    const char *bin = getenv("GMS_BIN");
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "cd '%s' && '%s' %s >out.txt 2>err.txt", dir, bin ? bin : "./build/gms", args);
    int st = system(cmd);
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

static char *slurp(const char *name)
{
    char p[512];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    FILE *f = fopen(p, "rb");
    if (!f) return NULL;
    char *b = calloc(1, 1 << 20);
    if (b && fread(b, 1, (1 << 20) - 1, f) == 0) b[0] = 0;
    fclose(f);
    return b;
}

static int lines(const char *s)
{
    int n = 0;
    for (; s && *s; s++) n += *s == '\n';
    return n;
}

static void program(void)
{
    snprintf(dir, sizeof dir, "/tmp/gms_load_XXXXXX");
    if (!mkdtemp(dir)) {
        T_CHECK(0, "mkdtemp");
        return;
    }
    char p[512];
    snprintf(p, sizeof p, "%s/o.sim", dir);
    FILE *f = fopen(p, "w");
    if (!f) return;
    fputs(ORBIT, f);
    fclose(f);
    T_OK(gms("run o.sim --duration 1e300 --quiet") == 1);
    char *err = slurp("err.txt");
    T_CHECK(err && strstr(err, "--duration"), "%s", err ? err : "");
    free(err);
    /* LogDT 1e300: the first and the last sample only */
    T_OK(gms("run o.sim --log-dt 1e300 --duration 10 --out o1 --quiet") == 0);
    char *csv = slurp("o1/states.csv");
    T_CHECK(lines(csv) == 3, "%d lines:\n%s", lines(csv), csv ? csv : "");
    free(csv);
    /* Duration 0.04 with deltaT 0.1: one step, as the warning says */
    T_OK(gms("run o.sim -D Duration=0.04 --out o2 --quiet") == 0);
    csv = slurp("o2/states.csv");
    T_CHECK(lines(csv) == 3 && strstr(csv, "\n0.10000000000000001,S,"), "%s", csv ? csv : "");
    free(csv);
    err = slurp("err.txt");
    T_CHECK(err && strstr(err, "(1 step)"), "%s", err ? err : "");
    free(err);
    snprintf(p, sizeof p, "rm -rf '%s'", dir);
    if (system(p)) fprintf(stderr, "cleanup failed\n");
}

int main(void)
{
    T_RUN(unrepresentable_times);
    T_RUN(grid_counts);
    T_RUN(cmdline_times);
    T_RUN(located_parameters);
    T_RUN(circular_initial_state);
    T_RUN(integration_error_warning);
    T_RUN(load_time_checks);
    T_RUN(event_faults);
    T_RUN(attach_capture);
    T_RUN(program);
    T_END();
}
