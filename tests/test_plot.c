/* End-to-end tests of `gms plot DIR`: PNGs from a run's outputs; nothing
 * from a scenario (body names), an output directory's path or the
 * environment reaches gnuplot or a shell as code; a missing or failing
 * gnuplot is reported.  Without gnuplot the drawing checks cannot run: that
 * is a failure under CI (which installs it) and a reported skip elsewhere. */
#include "t.h"
#include "tfile.h"
#include <errno.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

static char dir[256];
static const char *gms_bin;
static int gnuplot_ok;

static void path_in(char *p, size_t n, const char *name) { snprintf(p, n, "%s/%s", dir, name); }

static void write_file(const char *name, const char *text)
{
    char p[1024];
    path_in(p, sizeof p, name);
    FILE *f = fopen(p, "w");
    if (!f) return;
    fputs(text, f);
    fclose(f);
}

static char *read_file(const char *name)
{
    char p[1024];
    path_in(p, sizeof p, name);
    return t_read_file(p, NULL);
}

static int exists(const char *abs)
{
    struct stat st;
    return stat(abs, &st) == 0;
}

static int contains(const char *hay, const char *needle) { return hay && strstr(hay, needle) != NULL; }

/* gnuplot on PATH, found without a shell */
static int have_gnuplot(void)
{
    const char *path = getenv("PATH");
    if (!path) return 0;
    while (*path) {
        size_t n = strcspn(path, ":");
        char p[4096];
        snprintf(p, sizeof p, "%.*s/gnuplot", (int)n, n ? path : ".");
        if (access(p, X_OK) == 0) return 1;
        path += n;
        if (*path == ':') path++;
    }
    return 0;
}

/* Run gms with argv (argv[0] is ignored) in the temp dir, without a shell;
 * env: NULL-terminated "NAME=VALUE" settings ("NAME" alone unsets).
 * stdout and stderr go to out.txt and err.txt.  Returns the exit code, or
 * 128 + signal. */
static int gms(const char *const *argv, const char *const *env)
{
    pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        if (chdir(dir)) _exit(99);
        if (!freopen("out.txt", "w", stdout) || !freopen("err.txt", "w", stderr)) _exit(99);
        for (int i = 0; env && env[i]; i++) {
            const char *eq = strchr(env[i], '=');
            if (!eq) {
                unsetenv(env[i]);
                continue;
            }
            char name[64];
            snprintf(name, sizeof name, "%.*s", (int)(eq - env[i]), env[i]);
            if (setenv(name, eq + 1, 1)) _exit(99);
        }
        execv(gms_bin, (char *const *)argv);
        _exit(98);
    }
    int st = 0;
    while (waitpid(pid, &st, 0) < 0)
        if (errno != EINTR) return -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

/* the plots a vehicle/target pair gives, fresh in out/ (stale ones removed
 * first, so an old PNG cannot pass) */
static const char *const PAIR_PNG[] = {"approach.png", "range.png", "profile.png"};

static void remove_pngs(const char *out)
{
    for (int i = 0; i < 3; i++) {
        char p[1024];
        snprintf(p, sizeof p, "%s/%s/%s", dir, out, PAIR_PNG[i]);
        unlink(p);
    }
}

static void check_pngs(const char *out, const char *what)
{
    for (int i = 0; i < 3; i++) {
        char p[1024];
        snprintf(p, sizeof p, "%s/%s", out, PAIR_PNG[i]);
        char *b = read_file(p);
        T_CHECK(b && !memcmp(b + 1, "PNG", 3), "%s: %s is a PNG", what, p);
        free(b);
    }
}

/* the drawing checks need gnuplot: under CI its absence is a failure */
static int need_gnuplot(const char *test)
{
    if (gnuplot_ok) return 1;
    if (getenv("CI")) T_CHECK(0, "%s: gnuplot is not installed, but CI is set (CI installs it)", test);
    else fprintf(stderr, "test_plot: SKIPPED %s: gnuplot is not installed\n", test);
    return 0;
}

/* a run of two translating bodies with the usual pair, and its plots */
static void plots(void)
{
    if (!need_gnuplot("plots")) return;
    write_file("pl.sim", "#define Duration 50\nUnits \"SI\"\nFrame \"b\"\n"
                         "Body \"T\"\nPos 7000000, 0, 0\nVel 0, 7546.05, 0\nTstate \"inertial\" Integ \"RK4\"\n"
                         "Body \"V\"\nPos 7000000, -100, 0\nVel 0, 7546.05, 0.01\nTstate \"inertial\" Integ \"RK4\"\n"
                         "Rstate \"b\" Integ \"RK4\"\nQuat \"inertial\" Integ \"RK4\"\n");
    T_OK(gms((const char *[]){"gms", "run", "pl.sim", "--quiet", "--out", "plo", NULL}, NULL) == 0);
    int rc = gms((const char *[]){"gms", "plot", "plo", NULL}, (const char *[]){"PLOT_VEHICLE", "PLOT_TARGET", NULL});
    char *err = read_file("err.txt");
    T_CHECK(rc == 0, "plot: exit %d\n%s", rc, err ? err : "");
    check_pngs("plo", "plots");
    T_CHECK(contains(err, "attitude plot skipped"), "series a run lacks are skipped with a note");
    free(err);
    /* the section-8 example, briefly: its DAP's and RCS's outputs too */
    const char *root = getenv("GMS_ROOT");
    char ex[1024];
    snprintf(ex, sizeof ex, "%s/examples/rendezvous.sim", root ? root : ".");
    T_OK(gms((const char *[]){"gms", "run", ex, "--quiet", "--duration", "30", "--out", "rv", NULL}, NULL) == 0);
    rc = gms((const char *[]){"gms", "plot", "rv", NULL}, (const char *[]){"PLOT_VEHICLE", "PLOT_TARGET", NULL});
    err = read_file("err.txt");
    char *out = read_file("out.txt");
    T_CHECK(rc == 0 && contains(out, "5 plots"), "plot of the example: exit %d\n%s%s", rc, out ? out : "", err ? err : "");
    check_pngs("rv", "the example");
    static const char *const more[] = {"rv/attitude.png", "rv/jets.png"};
    for (int i = 0; i < 2; i++) {
        char *b = read_file(more[i]);
        T_CHECK(b && !memcmp(b + 1, "PNG", 3), "%s is a PNG", more[i]);
        free(b);
    }
    free(err);
    free(out);
}

/* Hostile body names: each would run a command if pasted into gnuplot's
 * command text (quotes of either kind, string concatenation with
 * system(), backquote substitution, a newline, a backslash, a macro, a
 * shell command substitution for gnuplot's '< cmd' files); one is
 * non-ASCII.  Every pair is plotted by naming it in PLOT_VEHICLE and
 * PLOT_TARGET; no marker file may appear and every plot must succeed. */
#define NHOST 8
static void hostile_names(void)
{
    if (!need_gnuplot("hostile_names")) return;
    char name[NHOST][600], mark[NHOST][300];
    for (int i = 0; i < NHOST; i++) {
        snprintf(mark[i], sizeof mark[i], "%s/mark%d", dir, i);
        unlink(mark[i]);
    }
    snprintf(name[0], sizeof name[0], "v'; system 'touch %s'; x='", mark[0]);
    snprintf(name[1], sizeof name[1], "t\"; system \"touch %s\"; x=\"", mark[1]);
    snprintf(name[2], sizeof name[2], "b`touch %s`", mark[2]);
    snprintf(name[3], sizeof name[3], "'.system(\"touch %s\").'", mark[3]);
    snprintf(name[4], sizeof name[4], "n'\nsystem 'touch %s'\nx='", mark[4]);
    snprintf(name[5], sizeof name[5], "\\'; system 'touch %s'; x='@x\\", mark[5]);
    snprintf(name[6], sizeof name[6], "\xce\xa8 v\xc3\xa9hicule $(touch %s)", mark[6]);
    snprintf(name[7], sizeof name[7], "\"'.system('touch %s').'\"", mark[7]);
    /* the scenario: each name as a string literal of the language */
    char *sim = malloc(32768);
    T_OK(sim != NULL);
    if (!sim) return;
    size_t k = (size_t)snprintf(sim, 32768, "#define Duration 20\nUnits \"SI\"\n");
    for (int i = 0; i < NHOST; i++) {
        k += (size_t)snprintf(sim + k, 32768 - k, "Body \"");
        for (const char *c = name[i]; *c; c++) {
            if (*c == '"' || *c == '\\') sim[k++] = '\\', sim[k++] = *c;
            else if (*c == '\n') sim[k++] = '\\', sim[k++] = 'n';
            else sim[k++] = *c;
        }
        k += (size_t)snprintf(sim + k, 32768 - k,
                              "\"\nPos 7000000, %d, 0\nVel 0, 7546.05, %g\nTstate \"inertial\" Integ \"RK4\"\n",
                              -100 * i, 0.01 * i);
    }
    write_file("hostile.sim", sim);
    free(sim);
    int rc = gms((const char *[]){"gms", "run", "hostile.sim", "--quiet", "--out", "ho", NULL}, NULL);
    char *err = read_file("err.txt");
    T_CHECK(rc == 0, "run of hostile.sim: exit %d\n%s", rc, err ? err : "");
    free(err);
    for (int p = 0; p < NHOST; p += 2) {
        char ev[600 + 16], et[600 + 16];
        snprintf(ev, sizeof ev, "PLOT_VEHICLE=%.590s", name[p]);
        snprintf(et, sizeof et, "PLOT_TARGET=%.590s", name[p + 1]);
        remove_pngs("ho");
        rc = gms((const char *[]){"gms", "plot", "ho", NULL}, (const char *[]){ev, et, NULL});
        err = read_file("err.txt");
        T_CHECK(rc == 0, "plot of pair %d: exit %d\n%s", p, rc, err ? err : "");
        T_CHECK(!contains(err, "no vehicle/target pair"), "pair %d is found by its names:\n%s", p, err ? err : "");
        free(err);
        check_pngs("ho", name[p]);
    }
    for (int i = 0; i < NHOST; i++) T_CHECK(!exists(mark[i]), "body name %d ran a command: %s exists", i, mark[i]);
}

/* Names longer than any fixed buffer: two bodies whose 300-character names
 * differ only at the end are two series, each one series over all its rows
 * (a truncated copy made every row of a long name a new series, each with
 * its own large buffer). */
static void long_names(void)
{
    if (!need_gnuplot("long_names")) return;
    static const char sim[] =
        "#define Duration 30\nUnits \"SI\"\nFrame \"vb\"\n"
        "Body \"VVV\"\nPos 7000000, 0, 0\nVel 0, 7546.05, 0\nTstate \"inertial\" Integ \"RK4\"\n"
        "Rstate \"vb\" Integ \"RK4\"\nQuat \"inertial\" Integ \"RK4\"\n"
        "Body \"TTT\"\nPos 7000000, -100, 0\nVel 0, 7546.05, 0.01\nTstate \"inertial\" Integ \"RK4\"\n";
    write_file("long.sim", sim);
    int rc = gms((const char *[]){"gms", "run", "long.sim", "--quiet", "--out", "lo", NULL}, NULL);
    T_CHECK(rc == 0, "run of long.sim: exit %d", rc);
    /* the same states.csv with 300-character names (longer than a run
     * writes: a crafted or foreign file) */
    char a[301], b[301];
    memset(a, 'x', 299);
    memcpy(b, a, 299);
    a[299] = 'A', b[299] = 'B';
    a[300] = b[300] = 0;
    char *st = read_file("lo/states.csv");
    T_OK(st != NULL);
    if (!st) return;
    char *out = malloc(strlen(st) * 80 + 1), *o = out;
    for (const char *c = st; out && *c;) {
        if (!strncmp(c, ",VVV,", 5) || !strncmp(c, ",TTT,", 5)) {
            o += sprintf(o, ",%s,", c[1] == 'V' ? a : b);
            c += 5;
        } else {
            *o++ = *c++;
        }
    }
    if (out) *o = 0;
    if (out) write_file("lo/states.csv", out);
    free(out);
    free(st);
    char ev[400], et[400];
    snprintf(ev, sizeof ev, "PLOT_VEHICLE=%s", a);
    snprintf(et, sizeof et, "PLOT_TARGET=%s", b);
    remove_pngs("lo");
    rc = gms((const char *[]){"gms", "plot", "lo", NULL}, (const char *[]){ev, et, NULL});
    char *err = read_file("err.txt");
    T_CHECK(rc == 0, "plot: exit %d\n%s", rc, err ? err : "");
    T_CHECK(!contains(err, "no vehicle/target pair"), "the pair is found by its full names:\n%s", err ? err : "");
    free(err);
    check_pngs("lo", "long names");
    /* one row of the pair per sample (31 samples at LogDT 1 s over 30 s) */
    char *rel = read_file("lo/plot_rel.dat");
    int rows = 0;
    for (const char *c = rel; c && *c; c++) rows += *c == '\n';
    T_CHECK(rows >= 31 && rows <= 33, "plot_rel.dat has %d lines", rows);
    free(rel);
}

/* Output directories whose paths are shell code: `gms plot` must not pass
 * them through a shell. */
static void hostile_paths(void)
{
    if (!need_gnuplot("hostile_paths")) return;
    static const char *const text = "#define Duration 20\nUnits \"SI\"\nFrame \"b\"\n"
                                    "Body \"T\"\nPos 7000000, 0, 0\nVel 0, 7546.05, 0\nTstate \"inertial\" Integ \"RK4\"\n"
                                    "Body \"V\"\nPos 7000000, -100, 0\nVel 0, 7546.05, 0.01\nTstate \"inertial\" Integ \"RK4\"\n"
                                    "Rstate \"b\" Integ \"RK4\"\nQuat \"inertial\" Integ \"RK4\"\n";
    char pw[300], pw2[300], pwo[600];
    snprintf(pw, sizeof pw, "%s/PWNED", dir);
    snprintf(pw2, sizeof pw2, "%s/PWNED2", dir);
    snprintf(pwo, sizeof pwo, "%s/r';touch PWNED;'.out/PWNED", dir);
    unlink(pw);
    unlink(pw2);
    write_file("r';touch PWNED;'.sim", text);
    /* the default output directory: ./r';touch PWNED;'.out */
    int rc = gms((const char *[]){"gms", "run", "r';touch PWNED;'.sim", "--quiet", NULL}, NULL);
    T_CHECK(rc == 0, "run: exit %d", rc);
    rc = gms((const char *[]){"gms", "plot", "./r';touch PWNED;'.out", NULL}, (const char *[]){"PLOT_VEHICLE", "PLOT_TARGET", NULL});
    char *err = read_file("err.txt");
    T_CHECK(rc == 0, "plot: exit %d\n%s", rc, err ? err : "");
    free(err);
    check_pngs("r';touch PWNED;'.out", "quote in the path");
    T_CHECK(!exists(pw) && !exists(pwo), "the path ran a command: PWNED exists");
    /* double quotes, command substitution, backquotes and a newline */
    static const char *const out2 = "o\"$(touch PWNED2)\"`touch PWNED2`\n';touch PWNED2;'";
    rc = gms((const char *[]){"gms", "run", "r';touch PWNED;'.sim", "--quiet", "--out", out2, NULL}, NULL);
    T_CHECK(rc == 0, "run: exit %d", rc);
    rc = gms((const char *[]){"gms", "plot", out2, NULL}, (const char *[]){"PLOT_VEHICLE", "PLOT_TARGET", NULL});
    err = read_file("err.txt");
    T_CHECK(rc == 0, "plot: exit %d\n%s", rc, err ? err : "");
    free(err);
    check_pngs(out2, "shell characters in the path");
    T_CHECK(!exists(pw2), "the path ran a command: PWNED2 exists");
}

/* Without gnuplot: a message and exit 1, whether gnuplot is installed or
 * not (PATH leads nowhere). */
static void no_gnuplot(void)
{
    write_file("ng.sim", "#define Duration 5\nUnits \"SI\"\n"
                         "Body \"T\"\nPos 7000000, 0, 0\nVel 0, 7546.05, 0\nTstate \"inertial\" Integ \"RK4\"\n");
    T_OK(gms((const char *[]){"gms", "run", "ng.sim", "--quiet", "--out", "ngo", NULL}, NULL) == 0);
    int rc = gms((const char *[]){"gms", "plot", "ngo", NULL}, (const char *[]){"PATH=/nonexistent", NULL});
    char *err = read_file("err.txt");
    T_CHECK(rc == 1, "exit %d without gnuplot", rc);
    T_CHECK(contains(err, "gnuplot is not installed"), "%s", err ? err : "");
    free(err);
}

/* A gnuplot that fails is reported (exit 2, its status named); one that
 * exits without reading its script does not kill gms by SIGPIPE.  Stand-in
 * gnuplots (shell scripts of builtins only) on PATH make both certain. */
static void failing_gnuplot(void)
{
    char bin[300], p[400];
    snprintf(bin, sizeof bin, "%s/fakebin", dir);
    mkdir(bin, 0755);
    snprintf(p, sizeof p, "%s/gnuplot", bin);
    write_file("fakebin/gnuplot", "#!/bin/sh\nwhile read -r l; do :; done\nexit 3\n");
    chmod(p, 0755);
    write_file("fg.sim", "#define Duration 5\nUnits \"SI\"\nFrame \"b\"\n"
                         "Body \"T\"\nPos 7000000, 0, 0\nVel 0, 7546.05, 0\nTstate \"inertial\" Integ \"RK4\"\n"
                         "Body \"V\"\nPos 7000000, -100, 0\nVel 0, 7546.05, 0.01\nTstate \"inertial\" Integ \"RK4\"\n"
                         "Rstate \"b\" Integ \"RK4\"\nQuat \"inertial\" Integ \"RK4\"\n");
    T_OK(gms((const char *[]){"gms", "run", "fg.sim", "--quiet", "--out", "fgo", NULL}, NULL) == 0);
    char path_env[400];
    snprintf(path_env, sizeof path_env, "PATH=%s", bin);
    int rc = gms((const char *[]){"gms", "plot", "fgo", NULL}, (const char *[]){path_env, NULL});
    char *err = read_file("err.txt");
    T_CHECK(rc == 2, "a failing gnuplot: exit %d", rc);
    T_CHECK(contains(err, "gnuplot exited with status 3"), "%s", err ? err : "");
    free(err);
    /* exits at once: writes to its pipe may fail with EPIPE, never a signal */
    write_file("fakebin/gnuplot", "#!/bin/sh\nexec 0<&-\nexit 0\n");
    rc = gms((const char *[]){"gms", "plot", "fgo", NULL}, (const char *[]){path_env, NULL});
    T_CHECK(rc == 0 || rc == 2, "a gnuplot that reads nothing: exit %d (not killed by a signal)", rc);
}

int main(void)
{
    gms_bin = getenv("GMS_BIN");
    if (!gms_bin) gms_bin = "./build/gms";
    snprintf(dir, sizeof dir, "/tmp/gms_plot_XXXXXX");
    if (!mkdtemp(dir)) return 1;
    gnuplot_ok = have_gnuplot();
    T_RUN(plots);
    T_RUN(hostile_names);
    T_RUN(long_names);
    T_RUN(hostile_paths);
    T_RUN(no_gnuplot);
    T_RUN(failing_gnuplot);
    if (!t_fail) {
        /* no shell for the clean-up either: the directory holds hostile names */
        pid_t pid = fork();
        if (pid == 0) {
            execlp("rm", "rm", "-rf", "--", dir, (char *)NULL);
            execl("/bin/rm", "rm", "-rf", "--", dir, (char *)NULL);   /* PATH may lead nowhere */
            _exit(127);
        }
        int st = 0;
        if (pid < 0 || waitpid(pid, &st, 0) < 0 || !WIFEXITED(st) || WEXITSTATUS(st)) t_fail++;
    }
    T_END();
}
