/* The run driver and the output task through the library: gms_run's step
 * counts from raw times (a stop that is no step count refused, a huge
 * interval = never again, a positive duration at least one step) agree
 * with the counts the load checked; every failure of the output task
 * carries a message. */
#include "t.h"
#include "tfile.h"
#include "gms/init.h"
#include "gms/io.h"
#include "gms/run.h"
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

static char dir[256];

static int lines(const char *s)
{
    int n = 0;
    for (; s && *s; s++) n += *s == '\n';
    return n;
}

static const char SCEN[] = "#define deltaT 0.1\n#define Duration 2\n"
                           "Body \"B\"\nPos 7000000, 0, 0\nVel 0, 7500, 0\nTstate \"inertial\" Integ \"RK4\"\n";

/* run the scenario with the given options; returns the status */
static int run(gms_run_opts *o, const char *sub, gms_run_result *res)
{
    gms_scenario *sc = gms_scenario_new();
    int rc = gms_scenario_load_string(sc, "o.sim", SCEN, sizeof SCEN - 1);
    T_CHECK(rc == 0, "load");
    if (rc) {
        gms_scenario_free(sc);
        return -100;
    }
    char out[512];
    snprintf(out, sizeof out, "%s/%s", dir, sub);
    o->outdir = out;
    int st = gms_run(gms_scenario_sim(sc), o, res);
    T_CHECK(st == res->status, "status returned and stored");
    T_CHECK(st == 0 || res->msg[0], "a failure has a message");
    T_CHECK(!strstr(res->msg, "no error"), "%s", res->msg);
    gms_scenario_free(sc);
    return st;
}

static int states_rows(const char *sub)
{
    char p[600];
    snprintf(p, sizeof p, "%s/%s/states.csv", dir, sub);
    char *s = t_read_file(p, NULL);
    int n = s ? lines(s) - 1 : -1;
    free(s);
    return n;
}

static void step_counts(void)
{
    gms_run_opts o;
    gms_run_result res;
    const double t0 = 0;
    /* a stop beyond 2^53 steps: refused, nothing created */
    memset(&o, 0, sizeof o);
    o.tstop = t0 + 1e300;
    T_CHECK(run(&o, "huge", &res) == GMS_EINPUT && strstr(res.msg, "2^53") && !res.started, "%s", res.msg);
    struct stat st;
    char p[600];
    snprintf(p, sizeof p, "%s/huge", dir);
    T_CHECK(stat(p, &st) != 0, "no output directory for a refused run");
    o.tstop = INFINITY;
    T_CHECK(run(&o, "huge", &res) == GMS_EINPUT, "inf stop");
    o.tstop = NAN;
    T_CHECK(run(&o, "huge", &res) == GMS_EINPUT, "nan stop");
    o.tstop = t0 - 1;
    T_CHECK(run(&o, "huge", &res) == GMS_EINPUT && strstr(res.msg, "before TimeIC"), "%s", res.msg);
    /* a huge log interval: samples at TimeIC and at the end only */
    o.tstop = 2;
    o.log_dt = 1e300;
    o.print_dt = 1e300;
    T_CHECK(run(&o, "never", &res) == 0 && res.steps == 20, "steps %lld", (long long)res.steps);
    T_CHECK(states_rows("never") == 2, "two samples: %d", states_rows("never"));
    /* the same from the checked step counts */
    o.use_steps = 1;
    o.nsteps = 20;
    o.log_every = INT64_MAX;
    o.print_every = INT64_MAX;
    T_CHECK(run(&o, "never2", &res) == 0 && res.steps == 20 && states_rows("never2") == 2, "use_steps");
    o.log_every = 0;
    T_CHECK(run(&o, "never2", &res) == GMS_EINPUT, "log_every 0 refused");
    /* a positive duration below half a step is one step, as the load
     * counts it */
    memset(&o, 0, sizeof o);
    o.tstop = 0.04;
    T_CHECK(run(&o, "short", &res) == 0 && res.steps == 1, "steps %lld", (long long)res.steps);
    /* every 3 steps for LogDT 0.25 (rounded), and the final sample */
    o.tstop = 2;
    o.log_dt = 0.25;
    T_CHECK(run(&o, "grid", &res) == 0 && states_rows("grid") == 1 + 6 + 1, "%d", states_rows("grid"));
}

static int fmt_fail(void *ctx, const void *rec, size_t n, char *out, size_t cap)
{
    (void)ctx, (void)rec, (void)n, (void)out, (void)cap;
    return -1;
}

/* every failure of the output task records a message naming the file */
static void io_messages(void)
{
    char p[600];
    snprintf(p, sizeof p, "%s/io.txt", dir);
    gms_io *io = gms_io_open(fmt_fail, NULL);
    int ch = gms_io_add_file(io, p, 1024);
    T_OK(ch >= 0);
    T_CHECK(gms_io_reserve(io, ch, 4096, 100) == -1 && strstr(gms_io_error(io), "does not fit"), "%s",
            gms_io_error(io));
    double rec[4] = {1, 2, 3, 4};
    T_CHECK(gms_io_record(io, ch, rec, sizeof rec) == -1 && strstr(gms_io_error(io), "io.txt") &&
                strstr(gms_io_error(io), "larger than"),
            "%s", gms_io_error(io));
    T_CHECK(gms_io_text(io, 7, "x", 1) == -1 && strstr(gms_io_error(io), "not open"), "%s", gms_io_error(io));
    T_OK(gms_io_reserve(io, ch, sizeof rec, 100) == 0);
    T_OK(gms_io_start(io) == 0);
    T_OK(gms_io_record(io, ch, rec, sizeof rec) == 0);
    char msg[512] = "";
    /* the record cannot be formatted: an error, not a silently missing row */
    T_CHECK(gms_io_close(io, msg, sizeof msg) == -1 && strstr(msg, "io.txt") && strstr(msg, "formatted"), "%s", msg);
    /* long text is split to fit the ring, and all of it arrives */
    io = gms_io_open(NULL, NULL);
    ch = gms_io_add_file(io, p, 256);
    size_t n = 100000;
    char *big = malloc(n);
    for (size_t i = 0; i < n; i++) big[i] = (char)('a' + i % 26);
    T_OK(gms_io_start(io) == 0);
    T_OK(gms_io_text(io, ch, big, n) == 0);
    T_OK(gms_io_close(io, msg, sizeof msg) == 0);
    char *back = t_read_file(p, NULL);
    T_CHECK(back && strlen(back) == n && !memcmp(back, big, n), "split text complete");
    free(back);
    free(big);
}

int main(void)
{
    snprintf(dir, sizeof dir, "/tmp/gms_outputs_XXXXXX");
    if (!mkdtemp(dir)) return 1;
    T_RUN(step_counts);
    T_RUN(io_messages);
    char cmd[512];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (!t_fail && system(cmd)) t_fail++;
    T_END();
}
