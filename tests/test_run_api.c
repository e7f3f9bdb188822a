/* The public accessors the run driver (src/run) reads a simulation through,
 * now that it sees no engine structure: TimeIC, the log hook, and whether a
 * body is docked (the base of a stack too, which gms_body_attached_to does
 * not tell); and gms_run's print.txt, which shows them. */
#include "t.h"
#include "tfile.h"
#include "tsim.h"
#include "gms/gms.h"
#include "gms/init.h"
#include "gms/models.h"
#include "gms/run.h"
#include <stdlib.h>
#include <unistd.h>

static const char *root;

static int contains(const char *s, const char *w) { return s && strstr(s, w) != NULL; }

static gms_scenario *load_undock(void)
{
    char file[1024];
    snprintf(file, sizeof file, "%s/examples/undock.sim", root);
    gms_scenario *sc = gms_scenario_new();
    gms_models_register_builtin(sc);
    int rc = gms_scenario_load(sc, file);
    T_CHECK(rc == 0, "load %s: %s", file, gms_sim_error(gms_scenario_sim(sc)));
    return sc;
}

static void log_a(void *ctx, double t, const char *msg) { (void)ctx, (void)t, (void)msg; }

static void time_and_log(void)
{
    gms_scenario *sc = load_undock();
    gms_sim *sim = gms_scenario_sim(sc);
    /* undock.sim: TimeIC 16939373.400, deltaT 0.040 */
    T_CHECK(gms_sim_t0(sim) == 16939373.400, "t0 %.17g", gms_sim_t0(sim));
    T_CHECK(gms_sim_time(sim) == gms_sim_t0(sim), "time at cycle 0 %.17g", gms_sim_time(sim));
    T_OK(run_steps(sim, 10) == 0);
    T_CHECK(gms_sim_t0(sim) == 16939373.400, "t0 moved: %.17g", gms_sim_t0(sim));
    T_CHECK(gms_sim_time(sim) == gms_sim_t0(sim) + 10 * gms_sim_dt(sim), "time %.17g", gms_sim_time(sim));

    int tag = 0;
    gms_log_fn fn = log_a;
    void *ctx = &tag;
    gms_sim_set_log(sim, NULL, NULL);
    gms_sim_get_log(sim, &fn, &ctx);
    T_OK(fn == NULL && ctx == NULL);
    gms_sim_set_log(sim, log_a, &tag);
    fn = NULL, ctx = NULL;
    gms_sim_get_log(sim, &fn, &ctx);
    T_OK(fn == log_a && ctx == &tag);
    gms_sim_get_log(sim, NULL, NULL);   /* either output may be NULL */
    ctx = NULL;
    gms_sim_get_log(sim, NULL, &ctx);
    T_OK(ctx == &tag);
    gms_scenario_free(sc);
}

static void docked(void)
{
    gms_scenario *sc = load_undock();
    gms_sim *sim = gms_scenario_sim(sc);
    int sh = gms_body_find(sim, "Shuttle"), ss = gms_body_find(sim, "Space Station");
    int earth = gms_body_find(sim, "Earth");
    T_OK(sh >= 0 && ss >= 0 && earth >= 0);
    T_OK(!gms_body_docked(sim, sh) && !gms_body_docked(sim, ss));
    T_OK(run_steps(sim, 1) == 0);   /* After 0 Attach "Shuttle" To "Space Station" */
    T_CHECK(gms_body_attached_to(sim, sh) == ss && gms_body_attached_to(sim, ss) == -1, "attached_to %d %d",
            gms_body_attached_to(sim, sh), gms_body_attached_to(sim, ss));
    /* both members of the stack, the base as well */
    T_CHECK(gms_body_docked(sim, sh) == 1 && gms_body_docked(sim, ss) == 1, "docked %d %d", gms_body_docked(sim, sh),
            gms_body_docked(sim, ss));
    T_OK(gms_body_docked(sim, earth) == 0);
    T_OK(gms_body_docked(sim, -1) == 0 && gms_body_docked(sim, gms_body_count(sim)) == 0);
    T_OK(run_steps(sim, 15010) == 0);   /* past After 600 Detach "Shuttle" */
    T_OK(!gms_body_docked(sim, sh) && !gms_body_docked(sim, ss));
    gms_scenario_free(sc);
}

/* print.txt marks every member of a stack "(docked)", the base too, and
 * gives the elapsed time from TimeIC; the log hook installed before the run
 * is back after it */
static void run_print(void)
{
    gms_scenario *sc = load_undock();
    gms_sim *sim = gms_scenario_sim(sc);
    char dir[] = "/tmp/gms_test_run_api_XXXXXX";
    T_OK(mkdtemp(dir) != NULL);
    int tag = 0;
    gms_sim_set_log(sim, log_a, &tag);
    gms_run_opts o;
    memset(&o, 0, sizeof o);
    o.outdir = dir;
    o.use_steps = 1;
    o.nsteps = 2;
    o.log_every = 1;
    o.print_every = 1;
    gms_run_result res;
    T_CHECK(gms_run(sim, &o, &res) == 0, "%s", res.msg);
    gms_log_fn fn = NULL;
    void *ctx = NULL;
    gms_sim_get_log(sim, &fn, &ctx);
    T_OK(fn == log_a && ctx == &tag);
    char path[1100];
    snprintf(path, sizeof path, "%s/print.txt", dir);
    char *p = t_read_file(path, NULL);
    T_OK(p != NULL);
    /* cycle 1: attached at the first cycle */
    const char *b1 = p ? strstr(p, "==== t = 16939373.440000 s (elapsed 0.040 s) ====") : NULL;
    T_CHECK(b1 != NULL, "no block at cycle 1:\n%s", p ? p : "");
    T_CHECK(contains(b1, "body \"Shuttle\" (docked)\n") && contains(b1, "body \"Space Station\" (docked)\n") &&
                contains(b1, "body \"Earth\"\n"),
            "%s", b1 ? b1 : "");
    /* cycle 0, before the attach: free */
    const char *free0 = p ? strstr(p, "body \"Space Station\"\n") : NULL;
    T_CHECK(free0 && b1 && free0 < b1, "cycle 0 shows the station free");
    T_CHECK(contains(b1, "in \"inertial\"") && contains(b1, "mass = "), "%s", b1 ? b1 : "");
    free(p);
    const char *files[] = {"states.csv", "outputs.csv", "events.log", "print.txt"};
    for (int i = 0; i < 4; i++) {
        snprintf(path, sizeof path, "%s/%s", dir, files[i]);
        unlink(path);
    }
    rmdir(dir);
    gms_scenario_free(sc);
}

int main(void)
{
    root = getenv("GMS_ROOT");
    if (!root) root = ".";
    T_RUN(time_and_log);
    T_RUN(docked);
    T_RUN(run_print);
    T_END();
}
