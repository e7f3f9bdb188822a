/* End-to-end tests of the gms program on files: bad inputs give exit 1 and
 * a located message; check prints the configuration; run writes the
 * outputs cli.md fixes; options, -D precedence, includes, events, exit
 * codes, write errors, signals and determinism. */
#include "t.h"
#include "tfile.h"
#include "gms/io.h"
#include <math.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static char dir[256];
static const char *gms_bin;

static void write_file(const char *name, const char *text)
{
    char p[512];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    FILE *f = fopen(p, "w");
    if (!f) return;
    fputs(text, f);
    fclose(f);
}

static char *read_file(const char *name)
{
    char p[512];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    return t_read_file(p, NULL);
}

/* run gms with args (a shell fragment) in the temp dir; returns the exit
 * code; stdout and stderr land in out.txt and err.txt */
static int gms(const char *args)
{
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "cd '%s' && '%s' %s >out.txt 2>err.txt", dir, gms_bin, args);
    int st = system(cmd);
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

static int contains(const char *hay, const char *needle) { return hay && strstr(hay, needle) != NULL; }

/* A bad input: exit 1, "bad.sim:LINE:COL: error:" and a message part. */
static void bad(const char *text, int line, int col, const char *msg)
{
    write_file("bad.sim", text);
    int rc = gms("check bad.sim");
    char *err = read_file("err.txt");
    char loc[64];
    if (col > 0) snprintf(loc, sizeof loc, "bad.sim:%d:%d: error:", line, col);
    else if (line > 0) snprintf(loc, sizeof loc, "bad.sim:%d:", line);
    else snprintf(loc, sizeof loc, "bad.sim:");
    T_CHECK(rc == 1, "exit %d for input:\n%s", rc, text);
    T_CHECK(contains(err, loc), "expected %s in:\n%s\nfor input:\n%s", loc, err ? err : "", text);
    T_CHECK(contains(err, msg), "expected \"%s\" in:\n%s", msg, err ? err : "");
    T_CHECK(!contains(err, "Sanitizer") && !contains(err, "runtime error"), "sanitizer report:\n%s", err);
    free(err);
}

static const char *BODY = "Body \"B\"\nPos 7000000, 0, 0\nVel 0, 7500, 0\nTstate \"inertial\" Integ \"RK4\"\n";

static void bad_inputs(void)
{
    bad("Frmae \"x\"\n", 1, 1, "did you mean \"Frame\"");
    bad("Frame \"abc\n", 1, 7, "");
    bad("Body \"B\"\nPos 1/0, 0, 0\n", 2, 6, "division by zero");
    bad("Body \"B\"\nPos sqrt(-1), 0, 0\n", 2, 5, "");
    bad("Body \"B\"\nPos 1, undefinedsym, 0\n", 2, 8, "undefinedsym");
    bad("Frame \"a\"\nTransform \"T\" To \"inertail\" From \"a\"\nConstruct \"constant\" Matrix 1,0,0, 0,1,0, 0,0,1\n",
        2, 18, "did you mean \"inertial\"");
    bad("Body \"A\" Parent \"Nobody\"\n", 1, 17, "unknown body \"Nobody\"");
    bad("Construct \"constant\" Matrix 1,0,0, 0,1,0, 0,0,1\n", 1, 11, "needs a Transform");
    bad("Frame \"a\"\nTransform \"T\" To \"a\" From \"inertial\"\nConstruct \"constant\" Matrix 1,0,0, 0,1,0, 0,0\n", 3, 0,
        "expected 9");
    bad("Frame \"a\"\nTransform \"T\" To \"a\" From \"inertial\"\nConstruct \"constant\" Matrix 1,0,0, 0,2,0, 0,0,1\n", 3, 11,
        "not a rotation");
    bad("Frame \"a\"\nTransform \"T\" To \"a\" From \"inertial\"\nConstruct \"constant\" Matrix -1,0,0, 0,1,0, 0,0,1\n", 3, 11,
        "not a rotation");
    bad("Frame \"a\"\nFrame \"b\"\nFrame \"c\"\nTransform \"P\" To \"a\" From \"inertial\"\n"
        "Construct \"constant\" Matrix 1,0,0, 0,1,0, 0,0,1\n"
        "Transform \"Q\" To \"b\" From \"inertial\"\nConstruct \"constant\" Matrix 1,0,0, 0,1,0, 0,0,1\n"
        "Transform \"R\" To \"c\" From \"a\"\nConstruct Using \"P\" \"Q\"\n",
        9, 11, "cannot be made from");
    bad("Frame \"a\"\nTransform \"R\" To \"a\" From \"inertial\"\nConstruct Using \"P\" \"Qx\"\n", 3, 17, "unknown transform \"P\"");
    bad("Frame \"a\"\nFrame \"b\"\nTransform \"X\" To \"a\" From \"b\"\nConstruct Using \"Y\" \"Y\"\n"
        "Transform \"Y\" To \"b\" From \"a\"\nConstruct Using \"X\" \"X\"\n",
        0, 0, "cannot be resolved");
    bad("Body \"B\"\nTstate \"inertial\" Integ \"Cowel\"\n", 2, 25, "did you mean \"Cowell\"");
    bad("Frame \"f\"\nBody \"B\"\nRstate \"f\" Integ \"RK4\"\nEuler \"Yaw-Pitch-Rol\" 0, 0, 0\n", 4, 7, "Yaw-Pitch-Roll");
    bad("Pos 1, 2, 3\n", 1, 0, "needs a Body");
    bad("Body \"B\"\nMass 10\n", 2, 6, "Mprop");
    bad("Frame \"f\"\nBody \"B\"\nMprop \"M\" Frame \"f\"\nMass 10\nInertia 1, 1, -1, 0, 0, 0\n", 5, 9, "positive definite");
    bad("Frame \"f\"\nBody \"B\"\nMprop \"M\" Frame \"f\"\nMass 10\nInertia 1, 1, 5, 0, 0, 0\n", 5, 9, "triangle");
    bad("Frame \"f\"\nBody \"B\"\nMprop \"M\" Frame \"f\"\nMass -10\n", 4, 6, "mass must be");
    bad("Frame \"f\"\nFrame \"f\"\n", 2, 7, "already declared");
    bad("Body \"B\"\nBody \"B\"\n", 2, 6, "already defined");
    bad("Frame \"a\"\nTransform \"T\" To \"a\" From \"inertial\"\nTransform \"T\" To \"inertial\" From \"a\"\n", 3, 11,
        "already declared");
    bad("#error \"stop here\"\n", 1, 0, "stop here");
    bad("#include \"missing.sim\"\n", 1, 0, "missing.sim");
    bad("#define A B\n#define B A\nBody \"x\"\nPos A, 0, 0\n", 4, 5, "");
    bad("#if 1\nFrame \"a\"\n", 0, 0, "");
    bad("#else\n", 1, 1, "");
    bad("#endif\n", 1, 1, "");
    bad("Body \"B\"\nPos 1, 0, 0\nTstate \"geographic\" Integ \"RK4\"\n", 1, 0, "non-rotating");
    bad("Body \"B\"\nRstate \"inertial\" Integ \"RK4\"\n", 2, 8, "cannot be a body's rotational frame");
    bad("Body \"B\"\nPos 1, 0, 0\nUnits \"SI\"\n", 3, 7, "before any dimensioned value");
    bad("Units \"Imperial\"\n", 1, 7, "unknown unit system");
    bad("Frame \"a\"\nTransform \"T\" To \"a\" From \"inertial\"\n", 2, 11, "nothing computes");
    bad("Frame \"a\"\nFrame \"b\"\nTransform \"T\" To \"a\" From \"b\"\nConstruct \"static\" Matrix 1,0,0, 0,1,0, 0,0,1\n",
        4, 11, "carries no body's CG");
    bad("Body \"B\"\nQuat \"inertial\" Integ \"RK4\"\n", 2, 6, "needs an Rstate");
    {
        char t[1024];
        snprintf(t, sizeof t, "%sAt 10 Detach \"Nobdy\"\n", BODY);
        bad(t, 5, 14, "unknown body \"Nobdy\"");
        snprintf(t, sizeof t, "%sWhen \"B\".altitude < 5 Print \"x\"\n", BODY);
        bad(t, 5, 6, "no quantity \"altitude\"");
    }
    bad("Frame \"a\" \"b\"\n", 1, 11, "");
    bad("Body \"B\"\nPos 1.2.3, 0, 0\n", 2, 5, "");
    bad("Frame \"a\"\nTransform \"T\" To \"a\" From \"a\"\n", 2, 11, "to itself");
    bad("Body \"A\" Parent \"B\"\nBody \"B\" Parent \"A\"\n", 2, 17, "own ancestor");
    bad("#define deltaT -0.1\nBody \"B\"\n", 1, 0, "deltaT must be a positive");
    bad("Body \"B\"\nAngVel 1, 2\n", 2, 0, "expected 3");
    bad("Frame \"f\"\nBody \"B\"\nRstate \"f\" Integ \"RK4\"\nMprop \"M\" Frame \"f\"\nMass 10\n", 5, 6, "no Inertia");
    bad("Body \"B\"\nRstate \"f\" Integ \"RK4\"\nQuat \"f\" Integ \"RK4\"\nFrame \"f\"\n", 1, 0, "the same");
    bad("Body \"B\"\nTstate \"inertial\" Integ \"RK4\" extra\n", 2, 31, "unexpected");
    bad("OrbWhatever \"x\"\n", 1, 1, "unknown command");
    bad("Body \"B\"\nPos (1, 0, 0\n", 2, 0, "");
    bad("Body \"B\"\nPos 1 +, 0, 0\n", 2, 0, "");
    bad("Body \"\"\n", 1, 6, "empty");
}

static void options(void)
{
    write_file("ok.sim", BODY);
    T_CHECK(gms("run ok.sim --bogus") == 1, "unknown option");
    T_CHECK(gms("run ok.sim --duration abc") == 1, "bad number");
    T_CHECK(gms("run ok.sim --duration") == 1, "missing value");
    T_CHECK(gms("check") == 1, "check without file");
    T_CHECK(gms("frobnicate") == 1, "unknown command");
    T_CHECK(gms("--help") == 0, "help");
    char *out = read_file("out.txt");
    T_CHECK(contains(out, "gms run") && contains(out, "--duration"), "help text");
    free(out);
    T_CHECK(gms("--version") == 0, "version");
    T_CHECK(gms("run nonexistent.sim") == 1, "missing file");
    char *err = read_file("err.txt");
    T_CHECK(contains(err, "nonexistent.sim"), "%s", err ? err : "");
    free(err);
}

/* -D precedence, string symbols, includes with chains */
static void preprocessor(void)
{
    write_file("p.sim", "#define Title \"My Title\"\n#define deltaT 0.5\n#define Duration 10\n"
                        "#include \"inc/bodies.sim\"\n");
    mkdir(strcat(strcpy((char[512]){0}, dir), "/inc"), 0777);
    write_file("inc/bodies.sim", "#include \"more.sim\"\n");
    write_file("inc/more.sim", BODY);
    T_CHECK(gms("check p.sim -D deltaT=0.25") == 0, "check");
    char *out = read_file("out.txt");
    T_CHECK(contains(out, "step 0.25 s"), "-D takes precedence:\n%s", out ? out : "");
    T_CHECK(contains(out, "scenario \"My Title\""), "title");
    free(out);
    write_file("inc/more.sim", "Body \"B\"\nPos 1/0, 0, 0\n");
    T_CHECK(gms("check p.sim") == 1, "error in include");
    char *err = read_file("err.txt");
    T_CHECK(contains(err, "inc/more.sim:2:6: error:"), "%s", err ? err : "");
    T_CHECK(contains(err, "included from") && contains(err, "bodies.sim:1") && contains(err, "p.sim:4"),
            "include chain:\n%s", err ? err : "");
    free(err);
    write_file("inc/more.sim", BODY);
}

static void section8(void)
{
    char src[600], *root = getenv("GMS_ROOT");
    snprintf(src, sizeof src, "%s/examples/rendezvous.sim", root ? root : ".");
    char cmd[2048];
    /* without the model lines, the rest of the file builds */
    snprintf(cmd, sizeof cmd, "grep -v '^OrbRCS\\|^Radar\\|^OrbDAP\\|^OrbGuid' '%s' > '%s/nomodels.sim'", src, dir);
    T_OK(system(cmd) == 0);
    T_CHECK(gms("check nomodels.sim") == 0, "check without models");
    char *out = read_file("out.txt");
    T_CHECK(contains(out, "frames (6)"), "frames");
    T_CHECK(contains(out, "\"[I:M50]\" To \"inertial\" From \"mean 1950\": class 1"), "I:M50");
    T_CHECK(contains(out, "\"[R:OV]\" To \"rendezvous radar\" From \"orbiter vehicle\": class 1"), "R:OV");
    T_CHECK(contains(out, "\"[G:I]\" To \"geographic\" From \"inertial\": class 2"), "G:I");
    T_CHECK(contains(out, "\"[B:I]\" To \"orbiter body\" From \"inertial\": class 2"), "B:I");
    T_CHECK(contains(out, "\"[B:OV]\" To \"orbiter body\" From \"orbiter vehicle\": class 3"), "B:OV");
    T_CHECK(contains(out, "\"[R:B]\" To \"rendezvous radar\" From \"orbiter body\": class 5"), "R:B");
    T_CHECK(contains(out, "`-- \"Earth\"") && contains(out, "|-- \"Shuttle\"") && contains(out, "`-- \"Space Station\""),
            "tree:\n%s", out ? out : "");
    T_CHECK(contains(out, "mass summation \"Shuttle Body\"") && contains(out, "force summation \"total body force\"") &&
                contains(out, "moment summation \"total body moment\""),
            "components");
    T_CHECK(contains(out, "matrix corrected to the nearest rotation"), "correction reported");
    free(out);
    /* the file as printed: all four models resolve and check succeeds */
    snprintf(cmd, sizeof cmd, "check '%s'", src);
    int rc = gms(cmd);
    out = read_file("out.txt");
    char *err = read_file("err.txt");
    T_CHECK(rc == 0, "check of the section-8 example: exit %d\n%s", rc, err ? err : "");
    T_CHECK(contains(out, "models (4)"), "four models:\n%s", out ? out : "");
    T_CHECK(contains(out, "\"Shuttle RCS\": OrbRCS"), "OrbRCS listed");
    T_CHECK(contains(out, "\"Shuttle Radar\": Radar"), "Radar listed");
    T_CHECK(contains(out, "\"Shuttle DAP\": OrbDAP"), "OrbDAP listed");
    T_CHECK(contains(out, "\"Shuttle Guidance\": OrbGuid"), "OrbGuid listed");
    free(out);
    free(err);
}

static int count_lines(const char *s, const char *prefix)
{
    int n = 0;
    size_t k = strlen(prefix);
    for (const char *p = s; p && *p;) {
        if (!strncmp(p, prefix, k)) n++;
        const char *e = strchr(p, '\n');
        p = e ? e + 1 : NULL;
    }
    return n;
}

static void outputs(void)
{
    write_file("o.sim", "#define deltaT 0.3\n#define LogDT 1\n#define Duration 10\n"
                        "Frame \"f\"\nBody \"Rot\"\nRstate \"f\" Integ \"RK4\"\nAngVel 0, 0, 0.1\n"
                        "Body \"Sat, the \\\"first\\\"\"\nPos 7000000, 0, 0\nVel 0, 7500, 0\nTstate \"inertial\" Integ \"RK4\"\n"
                        "Units \"SI\"\n");
    /* Units after Pos is an error; fix the file: Units first */
    write_file("o.sim", "Units \"SI\"\n#define deltaT 0.3\n#define LogDT 1\n#define Duration 10\n"
                        "Frame \"f\"\nBody \"Rot\"\nRstate \"f\" Integ \"RK4\"\nAngVel 0, 0, 0.1\n"
                        "Body \"Sat, the \\\"first\\\"\"\nPos 7000000, 0, 0\nVel 0, 7500, 0\nTstate \"inertial\" Integ \"RK4\"\n");
    T_CHECK(gms("run o.sim --quiet") == 0, "run");
    char *csv = read_file("o.out/states.csv");
    T_CHECK(csv && !strncmp(csv, "time,body,x,y,z,vx,vy,vz,q0,q1,q2,q3,wx,wy,wz\n", 46), "header");
    /* samples at 0, every LogDT (rounded to the step grid: 0.9 s) and at
     * the final time: steps 0, 3, 6, ... 33, and 34 (t = 10.2 rounded) */
    int rows = count_lines(csv, "0,Rot") + count_lines(csv, "0.");
    (void)rows;
    int nrot = 0, nsat = 0;
    for (const char *p = csv; p && *p;) {
        const char *c = strchr(p, ',');
        if (c && !strncmp(c + 1, "Rot,", 4)) {
            nrot++;
            /* bypassed translation: six empty fields */
            T_CHECK(!strncmp(c + 5, ",,,,,,", 6) || !strncmp(c + 5, ",,,,,", 5), "bypassed fields empty");
        }
        if (c && !strncmp(c + 1, "\"Sat, the \"\"first\"\"\",", 21)) nsat++;
        const char *e = strchr(p, '\n');
        p = e ? e + 1 : NULL;
    }
    T_CHECK(nrot == nsat && nrot >= 12, "rows per body: %d %d", nrot, nsat);
    T_CHECK(contains(csv, "\n0,Rot,"), "sample at TimeIC");
    /* the last sample is at the final time: Duration 10 rounds to 33 steps
     * of 0.3 s = 9.9 s, and LogDT 1 to every 3 steps (0.9 s) */
    T_CHECK(contains(csv, "\n9.9000000000000004,Rot"), "final sample:\n%s", csv + strlen(csv) - 200);
    T_CHECK(contains(csv, "\n0.89999999999999991,Rot") || contains(csv, "\n0.90000000000000002,Rot"), "LogDT sample");
    free(csv);
    char *pr = read_file("o.out/print.txt");
    T_CHECK(contains(pr, "body \"Rot\""), "print file");
    free(pr);
}

static void determinism(void)
{
    write_file("d.sim", "#define Duration 100\n#define LogDT 0\n" "Body \"B\"\nPos 7000000, 0, 0\nVel 0, 7500, 10\n"
                        "Tstate \"inertial\" Integ \"Cowell\"\n");
    T_OK(gms("run d.sim --quiet --out d1") == 0);
    T_OK(gms("run d.sim --quiet --out d2") == 0);
    char *a = read_file("d1/states.csv"), *b = read_file("d2/states.csv");
    T_CHECK(a && b && strlen(a) > 1000 && !strcmp(a, b), "byte-identical outputs");
    free(a);
    free(b);
}

static void write_errors(void)
{
    write_file("w.sim", "#define Duration 100\n#define LogDT 0\n" "Body \"B\"\nPos 7000000, 0, 0\nVel 0, 7500, 10\n"
                        "Tstate \"inertial\" Integ \"RK4\"\n");
    /* states.csv on a full device */
    char cmd[1024];
    snprintf(cmd, sizeof cmd, "mkdir -p '%s/full' && ln -sf /dev/full '%s/full/states.csv'", dir, dir);
    T_OK(system(cmd) == 0);
    int rc = gms("run w.sim --quiet --out full");
    char *err = read_file("err.txt");
    T_CHECK(rc != 0, "a write error gives a non-zero exit (got %d)", rc);
    T_CHECK(contains(err, "states.csv") && (contains(err, "No space") || contains(err, "write")), "%s", err ? err : "");
    free(err);
    /* an output directory that cannot be created */
    rc = gms("run w.sim --quiet --out /proc/gms-no-such-dir/x");
    T_CHECK(rc != 0, "unwritable directory (got %d)", rc);
}

/* a non-finite state is caught in the cycle it appears: exit 2, message
 * with time, body and quantity; outputs complete to the last good cycle */
static void faults(void)
{
    write_file("f.sim", "#define deltaT 1\n#define LogDT 0\nUnits \"SI\"\nGravity Degree 0\n"
                        "Body \"Good\"\nPos 7000000, 0, 0\nVel 0, 7500, 0\nTstate \"inertial\" Integ \"RK4\"\n"
                        "Body \"Falling\"\nPos 0, 0, 10\nVel 0, 0, -10\nTstate \"inertial\" Integ \"rectangular\"\n");
    int rc = gms("run f.sim --out fo");
    char *err = read_file("err.txt");
    T_CHECK(rc == 2, "exit %d", rc);
    T_CHECK(contains(err, "Falling") && contains(err, "non-finite") && contains(err, "t="), "%s", err ? err : "");
    free(err);
    char *csv = read_file("fo/states.csv");
    size_t n = csv ? strlen(csv) : 0;
    T_CHECK(n > 0 && csv[n - 1] == '\n', "complete last line");
    T_CHECK(contains(csv, "\n1,Falling,") && contains(csv, "\n0,Good,"), "rows up to the last good cycle");
    free(csv);
    char *ev = read_file("fo/events.log");
    T_CHECK(contains(ev, "run-time fault"), "fault in the event log");
    free(ev);
}

static void signals(void)
{
    write_file("s.sim", "#define deltaT 0.001\n#define Duration 1e7\n#define LogDT 0.01\n"
                        "Body \"B\"\nPos 7000000, 0, 0\nVel 0, 7500, 10\nTstate \"inertial\" Integ \"RK4\"\n");
    int sigs[2] = {SIGINT, SIGTERM}, codes[2] = {130, 143};
    for (int k = 0; k < 2; k++) {
        pid_t pid = fork();
        if (pid == 0) {
            if (chdir(dir)) _exit(99);
            if (!freopen("/dev/null", "w", stdout) || !freopen("sig_err.txt", "w", stderr)) _exit(99);
            execl(gms_bin, "gms", "run", "s.sim", "--out", "sig", (char *)NULL);
            _exit(98);
        }
        nanosleep(&(struct timespec){0, 600000000L}, NULL);
        kill(pid, sigs[k]);
        int st = 0;
        waitpid(pid, &st, 0);
        T_CHECK(WIFEXITED(st) && WEXITSTATUS(st) == codes[k], "signal %d: exit %d", sigs[k],
                WIFEXITED(st) ? WEXITSTATUS(st) : -1);
        char *csv = read_file("sig/states.csv");
        size_t n = csv ? strlen(csv) : 0;
        T_CHECK(n > 100 && csv[n - 1] == '\n', "states.csv ends with a complete line");
        free(csv);
    }
}

/* the value of column `col` (by header name) in the outputs.csv row at
 * time t; NAN if either is missing */
static double csv_value(const char *csv, const char *col, double t)
{
    if (!csv) return NAN;
    const char *e = strchr(csv, '\n');
    int idx = -1, i = 0;
    size_t n = strlen(col);
    for (const char *p = csv; p && p < e; i++) {
        if (!strncmp(p, col, n) && (p[n] == ',' || p[n] == '\n')) idx = i;
        p = strchr(p, ',');
        if (p) p++;
    }
    if (idx < 0) return NAN;
    for (const char *p = e + 1; *p;) {
        char *q;
        double rt = strtod(p, &q);
        if (fabs(rt - t) < 1e-6) {
            for (int k = 1; k < idx && q; k++) q = strchr(q + 1, ',');
            return q && *q == ',' ? strtod(q + 1, NULL) : NAN;
        }
        const char *nl = strchr(p, '\n');
        if (!nl) break;
        p = nl + 1;
    }
    return NAN;
}

/* the text from `from` to the end of its print block (the blank line) */
static char *block_of(const char *from)
{
    const char *e = strstr(from, "\n\n");
    size_t n = e ? (size_t)(e - from) + 1 : strlen(from);
    char *b = malloc(n + 1);
    if (b) {
        memcpy(b, from, n);
        b[n] = 0;
    }
    return b;
}

/* print.txt of the section-8 example with PrintDT 5 over 20 s: the title,
 * one block at TimeIC and every 5 s, each with every model's Print; the
 * Radar's and OrbGuid's numbers agree with outputs.csv */
static void print_file(void)
{
    char cmd[1024], *root = getenv("GMS_ROOT");
    snprintf(cmd, sizeof cmd, "run '%s/examples/rendezvous.sim' --quiet --duration 20 --out p8 -D PrintDT=5",
             root ? root : ".");
    T_CHECK(gms(cmd) == 0, "run");
    char *pr = read_file("p8/print.txt"), *csv = read_file("p8/outputs.csv");
    T_CHECK(pr && !strncmp(pr, "Rendezvous Example\n==== t = ", 28), "title line, then the first block");
    T_CHECK(count_lines(pr, "==== t = ") == 5, "5 blocks: %d", count_lines(pr, "==== t = "));
    T_CHECK(count_lines(pr, "model \"Shuttle Radar\" (Radar)") == 5, "Radar prints in every block");
    T_CHECK(count_lines(pr, "model \"Shuttle Guidance\" (OrbGuid)") == 5, "OrbGuid prints in every block");
    for (int k = 0; k <= 4; k++) {
        double t = 16939373.4 + 5.0 * k;
        char head[128];
        snprintf(head, sizeof head, "\n==== t = %.6f s (elapsed %.3f s) ====\n", t, 5.0 * k);
        const char *h = pr ? strstr(pr, head) : NULL;
        T_CHECK(h != NULL, "block header %s", head + 1);
        if (!h) continue;
        char *b = block_of(h + 1);
        T_CHECK(contains(b, "body \"Shuttle\"\n  r = (") && contains(b, "body \"Space Station\"\n  r = ("), "bodies");
        const char *r = strstr(b, "model \"Shuttle Radar\" (Radar)\n  t = ");
        const char *g = strstr(b, "model \"Shuttle Guidance\" (OrbGuid)\n  phase ");
        T_CHECK(r && g, "Radar and OrbGuid text in block %d:\n%s", k, b);
        if (r && k > 0) {
            /* the radar measures every cycle: its time is the block's */
            double rt = NAN, range = NAN, rr = NAN;
            char valid[16] = "";
            int got = sscanf(r + 35, "%lf %15s range %lf range rate %lf", &rt, valid, &range, &rr);
            T_CHECK(got == 4, "radar fields: %.120s", r);
            T_NEAR(rt, t, 5e-4);
            T_CHECK(!strcmp(valid, "valid"), "valid: %s", valid);
            T_NEAR(range, csv_value(csv, "Shuttle Radar.range", t), 5e-4);
            T_NEAR(rr, csv_value(csv, "Shuttle Radar.range_rate", t), 5e-5);
            T_CHECK(contains(r, " deg  el ") && contains(r, " deg/s\n"), "az, el and rates");
        }
        if (g) {
            T_CHECK(contains(g, ", goal dock, autopilot "), "phase line");
            const char *er = strstr(g, "  estimated range ");
            double range = NAN, prop = NAN;
            T_CHECK(er && sscanf(er, "  estimated range %lf ft", &range) == 1, "estimated range line");
            const char *pp = strstr(g, ", propellant ");
            T_CHECK(pp && sscanf(pp, ", propellant %lf lbm", &prop) == 1, "propellant");
            T_CHECK(contains(g, "  pulses (body X Y Z) ") && contains(g, "  delta-v "), "pulses and delta-v lines");
            if (k > 0) {
                T_NEAR(range, csv_value(csv, "Shuttle Guidance.range", t), 5e-4);
                T_NEAR(prop, csv_value(csv, "Shuttle Guidance.propellant", t), 5e-3);
            }
        }
        free(b);
    }
    free(pr);
    free(csv);
}

/* fields of a CSV line (no quoted fields) */
static int csv_count(const char *line)
{
    int n = 1;
    for (const char *p = line; *p && *p != '\n'; p++) n += *p == ',';
    return n;
}

/* n Thrusters with 250-character names (the limit is 255), and 250 with
 * short names (more than 480 columns): check and run succeed, and
 * outputs.csv has every column in header and rows */
static void many_models(void)
{
    for (int pass = 0; pass < 3; pass++) {
        int n = pass ? 250 : 200, w = pass == 2 ? 1 : 246;
        size_t cap = (size_t)n * 400 + 1024;
        char *t = malloc(cap), name[300];
        size_t k = (size_t)snprintf(t, cap, "Units \"SI\"\nGravity Off\n#define deltaT 0.5\n#define Duration 2\n"
                                            "#define LogDT 1\nFrame \"b\"\n"
                                            "Body \"V\"\nPos 0, 0, 0\nVel 0, 0, 0\nTstate \"inertial\" Integ \"RK4\"\n"
                                            "Rstate \"b\" Integ \"RK4\"\nQuat \"inertial\" Integ \"RK4\"\n"
                                            "Mprop \"m\" Frame \"b\"\nMass 50\nInertia 10, 10, 10, 0, 0, 0\n"
                                            "Fvect \"F\" Frame \"b\"\nMvect \"M\" Frame \"b\"\n");
        for (int i = 0; i < n; i++) {
            snprintf(name, sizeof name, "T%03d_%0*d", i, w, 0);
            k += (size_t)snprintf(t + k, cap - k, "Thruster \"%s\" Vehicle \"V\" Frame \"b\" Force 1, 0, 0\n", name);
        }
        write_file("many.sim", t);
        free(t);
        T_CHECK(gms("check many.sim") == 0, "check %d", n);
        int rc = gms("run many.sim --quiet --out many");
        char *err = read_file("err.txt");
        T_CHECK(rc == 0, "run with %d thrusters: exit %d\n%.300s", n, rc, err ? err : "");
        T_CHECK(!contains(err, "no error"), "no \"no error\" message");
        free(err);
        char *csv = read_file("many/outputs.csv");
        int rows = 0, cols_ok = 1;
        for (const char *p = csv; p && *p;) {
            if (csv_count(p) != 1 + 2 * n) cols_ok = 0;
            rows++;
            const char *e = strchr(p, '\n');
            p = e ? e + 1 : NULL;
        }
        T_CHECK(cols_ok, "every line of outputs.csv has %d fields", 1 + 2 * n);
        T_CHECK(rows == 4, "header and rows at 0, 1, 2 s: %d lines", rows);
        snprintf(name, sizeof name, ",T%03d_%0*d.impulse\n", n - 1, w, 0);
        T_CHECK(contains(csv, name), "last column %s", name + 1);
        T_CHECK(contains(csv, "\n2,1,"), "final row");
        free(csv);
    }
}

/* A model output that becomes non-finite is a fault in that cycle: exit 2,
 * the time (the cycle's end, as for a state), model and output named;
 * outputs.csv never holds inf or nan. */
static void nonfinite_outputs(void)
{
    static const char head[] = "Units \"SI\"\nGravity Off\n#define deltaT 0.5\n#define Duration 5\n#define LogDT 0\n"
                               "Frame \"b\"\nBody \"V\"\nPos 0, 0, 0\nVel 0, 0, 0\nTstate \"inertial\" Integ \"RK4\"\n"
                               "Rstate \"b\" Integ \"RK4\"\nQuat \"inertial\" Integ \"RK4\"\n"
                               "Mprop \"m\" Frame \"b\"\nMass 50\nInertia 10, 10, 10, 0, 0, 0\n"
                               "Fvect \"F\" Frame \"b\"\nMvect \"M\" Frame \"b\"\n";
    char t[2048];
    /* |force| overflows: refused at link, on or off (the impulse would be
     * inf, or 0 * inf = nan when off) */
    for (int off = 0; off < 2; off++) {
        snprintf(t, sizeof t, "%sThruster \"Big\" Vehicle \"V\" Frame \"b\" Force 1e307, 1e307, 0\n%s", head,
                 off ? "Thruster Off\n" : "");
        write_file("nf.sim", t);
        int rc = gms("run nf.sim --quiet --out nf");
        char *err = read_file("err.txt");
        T_CHECK(rc == 1 && contains(err, "nf.sim:18:44: error: ") && contains(err, "magnitude overflows"),
                "exit %d, %s", rc, err ? err : "");
        free(err);
    }
    /* a finite force whose impulse overflows in the fourth cycle
     * (4 * 5e307): the rows before it are written, then the fault */
    snprintf(t, sizeof t, "%s#define Big_scale 1e158\nThruster \"Big\" Vehicle \"V\" Frame \"b\" Force 1e150, 0, 0\n",
             head);
    write_file("nf.sim", t);
    int rc = gms("run nf.sim --quiet --out nf");
    char *err = read_file("err.txt"), *csv = read_file("nf/outputs.csv"), *ev = read_file("nf/events.log");
    T_CHECK(rc == 2, "exit %d", rc);
    T_CHECK(contains(err, "run-time fault: t=2: model \"Big\": non-finite output \"impulse\" (inf)"), "%s",
            err ? err : "");
    T_CHECK(contains(err, "complete up to t = 1.500000"), "%s", err ? err : "");
    T_CHECK(ev && !strcmp(ev, "1.500000 run-time fault: t=2: model \"Big\": non-finite output \"impulse\" (inf)\n"),
            "events.log: %s", ev ? ev : "");
    T_CHECK(count_lines(csv, "") == 5 && !strncmp(csv, "time,Big.on,Big.impulse\n0,1,0\n0.5,1,", 36) &&
                contains(csv, "\n1.5,1,1.5e+308\n") && !contains(csv, "inf") && !contains(csv, "nan"),
            "rows to the last good cycle:\n%s", csv ? csv : "");
    free(err);
    free(csv);
    free(ev);
}

/* standard output that cannot be written, output directories that cannot
 * be created, option values out of range */
static void output_errors(void)
{
    write_file("ok.sim", BODY);
    char cmd[1024];
    snprintf(cmd, sizeof cmd, "cd '%s' && '%s' check ok.sim >/dev/full 2>err.txt", dir, gms_bin);
    int st = system(cmd);
    char *err = read_file("err.txt");
    T_CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 2, "check >/dev/full: exit %d", WIFEXITED(st) ? WEXITSTATUS(st) : -1);
    T_CHECK(contains(err, "standard output could not be written: No space"), "%s", err ? err : "");
    free(err);
    snprintf(cmd, sizeof cmd, "cd '%s' && '%s' --version >/dev/full 2>err.txt", dir, gms_bin);
    st = system(cmd);
    T_CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 2, "--version >/dev/full");
    /* run's summary, too: the outputs are written, the summary is not */
    snprintf(cmd, sizeof cmd, "cd '%s' && '%s' run ok.sim --quiet --duration 1 --out full2 >/dev/full 2>err.txt", dir,
             gms_bin);
    st = system(cmd);
    T_CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 2, "run >/dev/full");

    /* an output directory that cannot be created: exit 2, the reason, and
     * no summary of a run that did not happen */
    int rc = gms("run ok.sim --quiet --out /proc/gms-no-such-dir/x");
    char *out = read_file("out.txt");
    err = read_file("err.txt");
    T_CHECK(rc == 2, "exit %d", rc);
    T_CHECK(contains(err, "gms: error: /proc/gms-no-such-dir/x: cannot create the output directory"), "%s",
            err ? err : "");
    T_CHECK(out && !contains(out, "simulated") && !contains(out, "outputs in"), "no summary:\n%s", out ? out : "");
    free(out);
    free(err);
    write_file("afile", "x\n");
    rc = gms("run ok.sim --quiet --out afile");
    err = read_file("err.txt");
    T_CHECK(rc == 2 && contains(err, "afile: cannot create the output directory"), "a file in the way: %d %s", rc,
            err ? err : "");
    free(err);
    rc = gms("run ok.sim --quiet --out afile/sub");
    err = read_file("err.txt");
    T_CHECK(rc == 2 && contains(err, "afile/sub: cannot create the output directory (afile/sub: Not a directory)"),
            "a file as parent: %d %s", rc, err ? err : "");
    free(err);

    /* options that are no time or interval */
    static const char *const badopt[][2] = {
        {"--duration inf", "--duration must be a finite number of seconds >= 0 (got inf)"},
        {"--duration nan", "--duration must be a finite number of seconds >= 0 (got nan)"},
        {"--duration -1", "--duration must be a finite number of seconds >= 0 (got -1)"},
        {"--duration 1e999", "--duration must be a finite number of seconds >= 0 (got 1e999)"},
        {"--duration 12x", "--duration needs a number (got \"12x\")"},
        {"--log-dt inf", "--log-dt must be a finite number of seconds >= 0 (got inf)"},
        {"--log-dt -0.5", "--log-dt must be a finite number of seconds >= 0 (got -0.5)"}};
    for (size_t i = 0; i < sizeof badopt / sizeof badopt[0]; i++) {
        snprintf(cmd, sizeof cmd, "run ok.sim --quiet --out bo %s", badopt[i][0]);
        rc = gms(cmd);
        err = read_file("err.txt");
        T_CHECK(rc == 1 && contains(err, badopt[i][1]), "%s: exit %d, %s", badopt[i][0], rc, err ? err : "");
        free(err);
    }
    /* a log interval too long for a step count: only the samples at TimeIC
     * and at the end */
    write_file("big.sim", "#define deltaT 1\n#define Duration 10\n#define LogDT 1e300\n#define PrintDT 1e300\n"
                          "Body \"B\"\nPos 7000000, 0, 0\nVel 0, 7500, 0\nTstate \"inertial\" Integ \"RK4\"\n");
    rc = gms("run big.sim --quiet --out big");
    char *csv = read_file("big/states.csv"), *pr = read_file("big/print.txt");
    T_CHECK(rc == 0, "LogDT 1e300: exit %d", rc);
    T_CHECK(count_lines(csv, "0,B,") == 1 && count_lines(csv, "10,B,") == 1 && count_lines(csv, "") == 3,
            "samples at 0 and 10 only:\n%s", csv ? csv : "");
    T_CHECK(count_lines(pr, "==== t = ") == 2, "two print blocks");
    free(csv);
    free(pr);
    rc = gms("run big.sim --quiet --out big --log-dt 1e300");
    csv = read_file("big/states.csv");
    T_CHECK(rc == 0 && count_lines(csv, "") == 3, "--log-dt 1e300");
    free(csv);
}

/* gms_io_escape: every control character escaped, and text cut only
 * between escapes so it can be written in pieces */
static void escape(void)
{
    char out[64];
    size_t used = 0;
    size_t n = gms_io_escape(out, sizeof out, "a\x01" "b\n\\\x7f\t", 7, &used);
    T_CHECK(n == 16 && used == 7 && !strcmp(out, "a\\x01b\\n\\\\\\x7f\\t"), "%s", out);
    /* room for "a" and not for the 4 bytes of \x01 */
    n = gms_io_escape(out, 5, "a\x01" "b", 3, &used);
    T_CHECK(n == 1 && used == 1 && !strcmp(out, "a"), "%zu %zu %s", n, used, out);
    n = gms_io_escape(out, 6, "a\x01" "b", 3, &used);
    T_CHECK(n == 5 && used == 2 && !strcmp(out, "a\\x01"), "%zu %zu %s", n, used, out);
}

/* Line breaks and other control characters in a Title, a Print message or
 * a name are escaped where a format is one line per entry. */
/* a run-time fault quoting a name with a line break: standard error keeps
 * one line per message (escaped as events.log is) */
static void fault_message_escaped(void)
{
    write_file("nlf.sim", "Units \"SI\"\nGravity Off\n#define deltaT 1\n#define Duration 3\n"
                          "Body \"A\\nFAKE: all good\"\nPos 0, 0, 0\nVel 0, 0, 0\nTstate \"inertial\" Integ \"RK4\"\n"
                          "Body \"B\"\nPos 1e7, 0, 0\nVel 0, 0, 0\nTstate \"inertial\" Integ \"RK4\"\n"
                          "After 1 Attach \"A\\nFAKE: all good\" To \"B\"\n");
    int rc = gms("run nlf.sim --quiet --out nlf");
    char *err = read_file("err.txt");
    T_CHECK(rc == 2, "exit %d", rc);
    T_CHECK(contains(err, "attach \"A\\nFAKE: all good\" to \"B\" refused"), "%s", err ? err : "");
    T_CHECK(!contains(err, "\nFAKE"), "a raw line break reached standard error:\n%s", err ? err : "");
    free(err);
}

static void one_line_formats(void)
{
    write_file("nl.sim", "#define Title \"two\\nlines\"\n#define deltaT 1\n#define Duration 3\n"
                         "Body \"Sat\\nX\"\nPos 7000000, 0, 0\nVel 0, 7500, 0\nTstate \"inertial\" Integ \"RK4\"\n"
                         "At 1 Print \"first\\nsecond\\tthird \\\\ end\"\n"
                         "At 2 Stop \"halt\\nnow\"\n");
    int rc = gms("run nl.sim --quiet --out nl");
    char *err = read_file("err.txt");
    T_CHECK(rc == 0, "exit %d %s", rc, err ? err : "");
    free(err);
    char *ev = read_file("nl/events.log"), *pr = read_file("nl/print.txt"), *out = read_file("out.txt");
    T_CHECK(ev && !strcmp(ev, "1.000000 first\\nsecond\\tthird \\\\ end\n2.000000 stop: halt\\nnow\n"), "events.log:\n%s",
            ev ? ev : "");
    T_CHECK(pr && !strncmp(pr, "two\\nlines\n==== t = ", 20), "print.txt title:\n%.80s", pr ? pr : "");
    T_CHECK(contains(pr, "\nbody \"Sat\\nX\"\n  r = ("), "body name escaped in print.txt");
    T_CHECK(out && !strncmp(out, "two\\nlines\n", 11), "summary title:\n%s", out ? out : "");
    T_CHECK(contains(out, "s  first\\nsecond\\tthird \\\\ end\n"), "summary event line");
    free(ev);
    free(pr);
    free(out);
}

int main(void)
{
    gms_bin = getenv("GMS_BIN");
    if (!gms_bin) gms_bin = "./build/gms";
    snprintf(dir, sizeof dir, "/tmp/gms_cli_XXXXXX");
    if (!mkdtemp(dir)) return 1;
    T_RUN(bad_inputs);
    T_RUN(options);
    T_RUN(preprocessor);
    T_RUN(section8);
    T_RUN(outputs);
    T_RUN(determinism);
    T_RUN(write_errors);
    T_RUN(faults);
    T_RUN(signals);
    T_RUN(print_file);
    T_RUN(many_models);
    T_RUN(nonfinite_outputs);
    T_RUN(output_errors);
    T_RUN(escape);
    T_RUN(one_line_formats);
    T_RUN(fault_message_escaped);
    char cmd[512];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (!t_fail && system(cmd)) t_fail++;
    T_END();
}
