/* Preprocessor, lexer and diagnostics: every directive, command-line
 * precedence, includes and cycles, the section-8 example, error locations
 * and rendering, and the bounds. */
#include "gms/pp.h"
#include "t.h"
#include <signal.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

/* the three code blocks of the paper's section 8, verbatim */
static const char section8[] =
    "#define Title \"Rendezvous Example\"\n"
    "\n"
    "#define PI 3.14159265358979\n"
    "#define DEG_to_RAD PI/180.\n"
    "\n"
    "#define TimeIC 16939373.400 ; seconds since Jan. 0\n"
    "#define deltaT 0.040 ; integration time step (sec)\n"
    "\n"
    "; DEFINE REFERENCE FRAMES\n"
    "\n"
    "; Note : \"inertial\" and \"geographic\" are predefined frames\n"
    "Frame \"mean 1950\" ; Aries mean of 1950\n"
    "Frame \"orbiter body\" ; vehicle rotational frame\n"
    "Frame \"orbiter vehicle\" ; vehicle structural frame\n"
    "Frame \"rendezvous radar\" ; radar sensor frame\n"
    "\n"
    "; DEFINE COORDINATE TRANSFORMATIONS\n"
    "\n"
    "; constant transformation\n"
    "#define Tepoch 16934400.000 ; midnight GMT 7/15/85\n"
    "Transform \"[I:M50]\" To \"inertial\" From \"mean 1950\"\n"
    "Construct \"constant\" Matrix \\\n"
    "  0.683481810691 , -.729963786754 , -.00233360053191 , \\\n"
    "  0.729959452662 , 0.683485794199 , -.00251551851639 , \\\n"
    "  0.003431220390 , 0.000015877300 , 0.999994113200\n"
    "\n"
    "; radar location in vehicle structural frame\n"
    "#define psiR 67.0*DEG_to_RAD\n"
    "Transform \"[R:OV]\" To \"rendezvous radar\" From \"orbiter vehicle\"\n"
    "Construct \"constant\" \\\n"
    "  Matrix -cos(psiR) , sin(psiR) , 0.0 , \\\n"
    "          sin(psiR) , cos(psiR) , 0.0 , \\\n"
    "          0.0 , 0.0 , -1.0 , \\\n"
    "  Vector 565.841/12 , -134.365/12 , 443.875/12\n"
    "; primary transformations - updated from rotational quaternion\n"
    "Transform \"[G:I]\" To \"geographic\" From \"inertial\"\n"
    "Transform \"[B:I]\" To \"orbiter body\" From \"inertial\"\n"
    "\n"
    "; structural to body transformation\n"
    "Transform \"[B:OV]\" To \"orbiter body\" From \"orbiter vehicle\"\n"
    "Construct \"static\" \\\n"
    "  Matrix -1.0 , 0.0 , 0.0 , \\\n"
    "          0.0 , 1.0 , 0.0 , \\\n"
    "          0.0 , 0.0 , -1.0 , \\\n"
    "  Vector 0.0 , 0.0 , 0.0 ; updated from vehicle CG\n"
    "\n"
    "; composite transformation\n"
    "Transform \"[R:B]\" To \"rendezvous radar\" From \"orbiter body\"\n"
    "Construct Using \"[R:OV]\" \"[B:OV]\"\n"
    "\n"
    "; INITIALIZE EARTH - rotational dynamics only\n"
    "\n"
    "#define omegaE 7.29211514647e-5 ; earth rate (radians/sec)\n"
    "Body \"Earth\" ; default parent is Root\n"
    "State \"Earth's Rotation\"\n"
    "; rotational state frame and integration method\n"
    "Rstate \"geographic\" Integ \"rectangular\"\n"
    "AngVel 0.0, 0.0, omegaE\n"
    "Euler \"Yaw-Pitch-Roll\" omegaE*(TimeIC - Tepoch), 0.0, 0.0\n"
    "; quaternion reference frame and integration method\n"
    "Quat \"inertial\" Integ \"rectangular\"\n"
    "\n"
    "; INITIALIZE SHUTTLE - translational and rotational dynamics\n"
    "\n"
    "Body \"Shuttle\" Parent \"Earth\"\n"
    "State \"Vehicle\" Frame \"mean 1950\" ; initialization frame\n"
    "Pos 11915001.5369 , 8086863.11685 , -16878413.7981 ; ft\n"
    "Vel -12956.2421875 , 21558.2304687 , 1171.98974609 ; ft/sec\n"
    "; translational state frame and integration method\n"
    "Tstate \"inertial\" Integ \"trapezoidal\"\n"
    "; rotational state frame and integration method\n"
    "Rstate \"orbiter body\" Integ \"Cowell\"\n"
    "AngVel 0.0, 0.0, 0.0\n"
    "Euler \"Pitch-Yaw-Roll\" 1.43620392, 0.69847930, 0.27676572 ; rad\n"
    "; quaternion reference frame and integration method\n"
    "Quat \"inertial\" Integ \"Cowell\"\n"
    "\n"
    "; constant mass properties\n"
    "Mprop \"Shuttle Body\" Frame \"orbiter body\"\n"
    "Mass 7000. , CG 92.48 , 0. , 31.6 , \"orbiter vehicle\"\n"
    "Inertia 1005670. , 7419840. , 7760100. , \\\n"
    "        -3545. , 1030. , -260180.\n"
    "\n"
    "; summation elements for forces and moments\n"
    "Fvect \"total body force\" Frame \"orbiter body\"\n"
    "Mvect \"total body moment\" Frame \"orbiter body\"\n"
    "; INITIALIZE SPACE STATION - translational dynamics only\n"
    "\n"
    "Body \"Space Station\" Parent \"Earth\"\n"
    "State \"Target\" Frame \"mean 1950\" ; initialization frame\n"
    "Pos 11912409.98 , 8091174.56 , -16878178.96 ; ft\n"
    "Vel -12959.3049 , 21556.1509 , 1176.3413 ; ft/sec\n"
    "; translational state frame and integration method\n"
    "Tstate \"inertial\" Integ \"trapezoidal\"\n"
    "\n"
    "; INITIALIZE ENVIRONMENT SENSOR AND CONTROLLER MODELS\n"
    "\n"
    "OrbRCS \"Shuttle RCS\" Vehicle \"Shuttle\"\n"
    "\n"
    "Radar \"Shuttle Radar\" Vehicle \"Shuttle\" Target \"Space Station\"\n"
    "Radar Frame \"rendezvous radar\"\n"
    "\n"
    "#define LOW 0 ; table selection index\n"
    "#define DAP_gain LOW ; low gain\n"
    "#define DAP_limit LOW ; low rate limit\n"
    "#define DAP_dband LOW ; low deadband\n"
    "OrbDAP \"Shuttle DAP\" Vehicle \"Shuttle\" OrbRCS \"Shuttle RCS\"\n"
    "\n"
    "OrbGuid \"Shuttle Guidance\" Vehicle \"Shuttle\" Target \"Space Station\"\n"
    "OrbGuid OrbDAP \"Shuttle DAP\" Radar \"Shuttle Radar\"\n";

/* ---- helpers ---- */
typedef struct run {
    gms_diags *d; gms_pp *pp;
    char lines[64][512];   /* each delivered line, tokens as text */
    int nlines, last;      /* gms_pp_next's last return */
} run;

static const char *const keywords[] = {
    "Frame", "Transform", "To", "From", "Construct", "Matrix", "Vector", "Using", "Body",
    "Parent", "State", "Rstate", "Integ", "AngVel", "Euler", "Quat", "Pos", "Vel", "Tstate",
    "Mprop", "Mass", "CG", "Inertia", "Fvect", "Mvect", "OrbRCS", "Radar", "Vehicle",
    "Target", "OrbDAP", "OrbGuid", "Cmd", "Title"
};
enum { NKW = sizeof keywords / sizeof keywords[0] };

/* a generic line walker: keywords, strings, numbers -> "K s:"x" 1.5 " */
static void walk(gms_scan *s, char *out, size_t n)
{
    size_t o = 0;
    out[0] = 0;
    while (!gms_scan_at_end(s) && o + 80 < n) {
        int w; char buf[256]; double v;
        if (gms_scan_keyword_in(s, keywords, NKW, &w) == 1)
            o += (size_t)snprintf(out + o, n - o, "%s ", keywords[w]);
        else if (gms_scan_string(s, buf, sizeof buf) == 1)
            o += (size_t)snprintf(out + o, n - o, "\"%s\" ", buf);
        else if (gms_scan_number(s, &v) == 1)
            o += (size_t)snprintf(out + o, n - o, "%.17g ", v);
        else if (gms_scan_comma(s) == 1)
            continue;
        else { o += (size_t)snprintf(out + o, n - o, "?"); break; }
    }
    if (o && out[o - 1] == ' ') out[o - 1] = 0;
}

static void run_open(run *r) { memset(r, 0, sizeof *r); r->d = gms_diags_new(); r->pp = gms_pp_new(r->d); }

static void run_lines(run *r)
{
    gms_scan *s;
    while ((r->last = gms_pp_next(r->pp, &s)) > 0) {
        if (r->nlines < 64) walk(s, r->lines[r->nlines], sizeof r->lines[0]);
        r->nlines++;
    }
}

static void run_text(run *r, const char *text)
{
    run_open(r);
    gms_pp_open_string(r->pp, "t.sim", text, strlen(text));
    run_lines(r);
}

static void run_close(run *r) { gms_pp_free(r->pp); gms_diags_free(r->d); }

/* the first diagnostic of severity sev as "FILE:LINE:COL: msg" */
static const char *diag(run *r, int sev)
{
    static char b[1024];
    b[0] = 0;
    for (int i = 0; i < gms_diags_count(r->d); i++) {
        int sv; gms_loc l; const char *m;
        gms_diags_get(r->d, i, &sv, &l, &m);
        if (sv != sev) continue;
        snprintf(b, sizeof b, "%s:%d:%d: %s", gms_diags_file_name(r->d, l.file), l.line, l.col, m);
        break;
    }
    return b;
}
static const char *first_error(run *r) { return diag(r, GMS_DIAG_ERROR); }

static int starts(const char *s, const char *p)
{
    int ok = strncmp(s, p, strlen(p)) == 0;
    if (!ok) fprintf(stderr, "  got  '%s'\n  want '%s...'\n", s, p);
    return ok;
}

/* expect exactly one line, equal to want */
static int one_line(const char *text, const char *want)
{
    run r;
    run_text(&r, text);
    int ok = r.nlines == 1 && strcmp(r.lines[0], want) == 0 && gms_diags_errors(r.d) == 0;
    if (!ok) fprintf(stderr, "  '%s': %d lines, '%s' (want '%s'), %s\n", text, r.nlines,
                     r.nlines ? r.lines[0] : "", want, first_error(&r));
    run_close(&r);
    return ok;
}

/* expect an error starting with want (FILE:LINE:COL: msg) */
static int error_is(const char *text, const char *want)
{
    run r;
    run_text(&r, text);
    int ok = starts(first_error(&r), want);
    run_close(&r);
    return ok;
}

static char tmpdir[64];
static char written[128][64];   /* files to remove at the end */
static int nwritten;

static void write_file(const char *rel, const char *text)
{
    char p[512];
    snprintf(p, sizeof p, "%s/%s", tmpdir, rel);
    FILE *f = fopen(p, "w");
    if (!f) { perror(p); return; }
    fputs(text, f);
    fclose(f);
    if (nwritten < 128) snprintf(written[nwritten++], sizeof written[0], "%s", rel);
}

static void write_bytes(const char *rel, const char *data, size_t n)
{
    char p[512];
    snprintf(p, sizeof p, "%s/%s", tmpdir, rel);
    FILE *f = fopen(p, "wb");
    if (!f) { perror(p); return; }
    fwrite(data, 1, n, f);
    fclose(f);
    if (nwritten < 128) snprintf(written[nwritten++], sizeof written[0], "%s", rel);
}

/* every byte of s is printable ASCII, a newline, a tab, or part of valid
 * UTF-8 above U+009F: nothing a terminal takes as a control sequence */
static int terminal_safe(const char *s)
{
    for (const unsigned char *u = (const unsigned char *)s; *u; u++) {
        if (*u == '\n' || *u == '\t' || (*u >= 32 && *u < 127)) continue;
        if (*u == 0xC2 && u[1] >= 0xA0 && u[1] <= 0xBF) { u++; continue; }
        if (*u >= 0xC3 && *u <= 0xDF && (u[1] & 0xC0) == 0x80) { u++; continue; }
        fprintf(stderr, "  unsafe byte 0x%02X at offset %d\n", *u, (int)(u - (const unsigned char *)s));
        return 0;
    }
    return 1;
}

/* ---- lexical rules ---- */
static void test_lexer(void)
{
    T_OK(one_line("Frame \"mean 1950\" ; Aries mean of 1950", "Frame \"mean 1950\""));
    T_OK(one_line("Frame \"a;b\" ; c", "Frame \"a;b\""));
    T_OK(one_line("Frame \"say \\\"hi\\\" \\\\ ok\"", "Frame \"say \"hi\" \\ ok\""));
    T_OK(one_line("Frame \"Earth's Rotation\"", "Frame \"Earth's Rotation\""));
    T_OK(one_line("Pos 1, \\\n  2, \\\n  3", "Pos 1 2 3"));
    T_OK(one_line("Pos 1, \\ ; comment after the backslash\n 2, 3", "Pos 1 2 3"));
    T_OK(one_line("Pos 1, 2, 3 ; no continuation \\\n", "Pos 1 2 3"));
    T_OK(one_line("\tPos 1,\t2,3\r\n", "Pos 1 2 3"));
    T_OK(one_line("FRAME \"x\"", "Frame \"x\""));           /* keywords ignore case */
    T_OK(one_line("\xEF\xBB\xBFPos 1,2,3", "Pos 1 2 3"));      /* UTF-8 BOM */
    T_OK(one_line("Frame \"\xC3\xA9t\xC3\xA9\"", "Frame \"\xC3\xA9t\xC3\xA9\""));
    T_OK(one_line("\n\n; only comments\n   \nPos 1,2,3\n\n", "Pos 1 2 3"));
    T_OK(error_is("Frame \"abc", "t.sim:1:7: unterminated string"));
    T_OK(error_is("Frame \"a\\qb\"", "t.sim:1:9: unknown escape sequence '\\q'"));
    T_OK(error_is("Pos 1 \\ 2", "t.sim:1:7: stray '\\'"));
    T_OK(error_is("Pos 1 @ 2", "t.sim:1:7: unexpected character '@'"));
    T_OK(error_is("\n\nPos 1 \x01", "t.sim:3:7: unexpected character (byte 0x01)"));
    T_OK(error_is("Pos 1, 2\nPos 1 & 2", "t.sim:2:7: unexpected '&'; did you mean '&&'?"));
    T_OK(error_is("Pos 1,\\\n  2.5.1", "t.sim:2:3: malformed number '2.5.1'"));
    T_OK(error_is("Pos \xC3\xA9", "t.sim:1:5: unexpected character (byte 0xC3)"));
    /* a line with a lexical error is not delivered; the next ones are */
    run r;
    run_text(&r, "Pos 1 @\nPos 4,5,6\n");
    T_OK(r.nlines == 1 && strcmp(r.lines[0], "Pos 4 5 6") == 0 && gms_diags_errors(r.d) == 1);
    run_close(&r);
    /* one lexical error per line: a line of foreign text is quoted once,
     * not once per bad character */
    run_text(&r, "root:x:0:0:root:/root:/bin/bash\nPos 1 @ $ % \"open\nPos 2\n");
    T_OK(r.nlines == 1 && strcmp(r.lines[0], "Pos 2") == 0);
    T_CHECK(gms_diags_errors(r.d) == 2, "%d errors", gms_diags_errors(r.d));
    T_OK(starts(first_error(&r), "t.sim:1:5: unexpected character ':'"));
    run_close(&r);
    /* scanner calls on a line */
    run_open(&r);
    const char *t = "Cmd abc \"s\" ( . ) 3";
    gms_pp_open_string(r.pp, "t.sim", t, strlen(t));
    gms_scan *s;
    char buf[8];
    T_OK(gms_pp_next(r.pp, &s) == 1);
    T_OK(gms_scan_peek(s) == GMS_TOK_IDENT);
    int m = gms_scan_tell(s);
    T_OK(gms_scan_ident(s, buf, sizeof buf) == 1 && strcmp(buf, "Cmd") == 0);
    gms_scan_seek(s, m);
    T_OK(gms_scan_keyword(s, "cmd") == 1);
    T_OK(gms_scan_keyword(s, "abcd") == 0);
    T_OK(gms_scan_ident(s, buf, 3) == -1);                   /* truncation */
    T_OK(starts(first_error(&r), "t.sim:1:5: name too long"));
    T_OK(gms_scan_ident(s, buf, sizeof buf) == 1);
    T_OK(gms_scan_peek(s) == GMS_TOK_STRING);
    char *dup = NULL;
    T_OK(gms_scan_string_dup(s, &dup) == 1 && dup && strcmp(dup, "s") == 0);
    free(dup);
    T_OK(gms_scan_punct(s, "(") == 1 && gms_scan_punct(s, ")") == 0 && gms_scan_punct(s, ".") == 1);
    gms_loc pl = gms_scan_prev_loc(s);
    T_OK(pl.line == 1 && pl.col == 15);
    T_OK(gms_scan_expect_end(s) == -1);
    T_OK(starts(first_error(&r), "t.sim:1:5: name too long"));
    T_OK(gms_diags_errors(r.d) == 2 && gms_diags_count(r.d) == 2);
    {
        gms_loc l; const char *msg;
        gms_diags_get(r.d, 1, NULL, &l, &msg);
        T_OK(l.col == 17 && strcmp(msg, "unexpected ')' at end of command") == 0);
    }
    T_OK(gms_scan_punct(s, ")") == 1);
    T_OK(gms_scan_peek(s) == GMS_TOK_NUMBER);
    double v;
    T_OK(gms_scan_number(s, &v) == 1 && v == 3 && gms_scan_at_end(s));
    T_OK(gms_scan_peek(s) == GMS_TOK_END && gms_scan_expect_end(s) == 1);
    T_OK(gms_pp_next(r.pp, &s) == 0);
    run_close(&r);
}

/* ---- #define / #undef ---- */
static void test_define(void)
{
    T_OK(one_line("#define X 1+2\nPos X*3, X, -X", "Pos 9 3 -3"));
    T_OK(one_line("#define P 1, 2, 3\nPos P", "Pos 1 2 3"));
    T_OK(one_line("#define P 1, 2, 3\nPos P*2", "Pos 1 2 6"));
    T_OK(one_line("#define Title \"Rendezvous Example\"\nFrame Title", "Frame \"Rendezvous Example\""));
    T_OK(one_line("#define K Frame\nK \"x\"", "Frame \"x\""));
    T_OK(one_line("#define X 5\nFrame \"X\"", "Frame \"X\""));         /* not inside strings */
    T_OK(one_line("#define A B\n#define B C\n#define C 7\nPos A", "Pos 7"));
    T_OK(error_is("#define A B\nPos A\n#define B 1", "t.sim:2:5: undefined symbol 'B'"));  /* not yet */
    T_OK(one_line("#define E\nPos E 1 E, E 2", "Pos 1 2"));
    T_OK(one_line("#define X 1\n#undef X\n#define X 2\nPos X", "Pos 2"));
    T_OK(one_line("#  define   X   4   ; comment\nPos X", "Pos 4"));
    T_OK(one_line("#define LONG 1 + \\\n   2\nPos LONG*2", "Pos 6"));
    T_OK(one_line("#define x 1\n#define X 2\nPos x, X", "Pos 1 2"));  /* case-sensitive */
    T_OK(one_line("#define N -1\nPos 2 N", "Pos 2 -1"));
    T_OK(one_line("#define F (1+2)\nPos F", "Pos 3"));
    /* redefinition: the later stands, with a warning and a note */
    run r;
    run_text(&r, "#define X 1\n#define X 1\n#define X 2\nPos X");
    T_OK(r.nlines == 1 && strcmp(r.lines[0], "Pos 2") == 0);
    T_OK(gms_diags_warnings(r.d) == 1 && starts(diag(&r, GMS_DIAG_WARNING), "t.sim:3:9: 'X' redefined"));
    T_OK(starts(diag(&r, GMS_DIAG_NOTE), "t.sim:2:9: previous definition of 'X' was here"));
    run_close(&r);
    /* cycles: an error at the point of use */
    T_OK(error_is("#define A A\n\nPos 1, A", "t.sim:3:8: macro 'A' is defined in terms of itself (A -> A)"));
    T_OK(error_is("#define A B\n#define B A\nPos A", "t.sim:3:5: macro 'A' is defined in terms of itself (A -> B -> A)"));
    T_OK(error_is("#define A 1 + B\n#define B 2 * C\n#define C B\n Pos A",
                  "t.sim:4:6: macro 'B' is defined in terms of itself (B -> C -> B)"));
    T_OK(error_is("#define F(x) x", "t.sim:1:10: function-like macros are not supported"));
    T_OK(error_is("#define", "t.sim:1:8: #define expects a symbol name"));
    T_OK(error_is("#define 3 4", "t.sim:1:9: #define expects a symbol name"));
    T_OK(error_is("#define defined 1", "t.sim:1:9: 'defined' cannot be a symbol name"));
    T_OK(error_is("#undef X Y", "t.sim:1:10: extra tokens after #undef"));
    /* exponential expansion is bounded */
    {
        char text[4096]; size_t o = 0;
        o += (size_t)snprintf(text + o, sizeof text - o, "#define A0 1\n");
        for (int i = 1; i <= 30; i++)
            o += (size_t)snprintf(text + o, sizeof text - o, "#define A%d A%d A%d\n", i, i - 1, i - 1);
        snprintf(text + o, sizeof text - o, "Pos A30\n");
        T_OK(error_is(text, "t.sim:32:5: line too long after macro expansion"));
    }
    /* deep (non-cyclic) chains are bounded too */
    {
        size_t cap = 200 * 32, o = 0;
        char *text = malloc(cap);
        for (int i = 0; i < 199; i++) o += (size_t)snprintf(text + o, cap - o, "#define M%d M%d\n", i, i + 1);
        snprintf(text + o, cap - o, "#define M199 1\nPos M0\n");
        T_OK(error_is(text, "t.sim:201:5: macro expansion nested too deeply (limit 128)"));
        free(text);
    }
}

/* ---- the symbol table ---- */
static void test_symbols(void)
{
    run r;
    run_text(&r, "#define TimeIC 16939373.400 ; seconds since Jan. 0\n"
                 "#define Title \"Rendezvous Example\"\n"
                 "#define Sum 1 + \\\n  2 ; three\n"
                 "#define Empty\n"
                 "#define Word Frame\n"
                 "#define Bad 1/0\n"
                 "#define Gone 1\n#undef Gone\n"
                 "#define Two 1, 2\n"
                 "Cmd\n");
    T_OK(r.nlines == 1);
    T_OK(strcmp(gms_pp_symbol_text(r.pp, "TimeIC"), "16939373.400") == 0);
    T_OK(strcmp(gms_pp_symbol_text(r.pp, "Sum"), "1 + 2") == 0);
    T_OK(strcmp(gms_pp_symbol_text(r.pp, "Empty"), "") == 0);
    T_OK(gms_pp_symbol_text(r.pp, "Gone") == NULL);
    T_OK(gms_pp_symbol_text(r.pp, "timeic") == NULL);
    double v = 0; char buf[64];
    T_OK(gms_pp_param(r.pp, "TimeIC", &v) == 1 && v == 16939373.4);
    T_OK(gms_pp_param(r.pp, "Sum", &v) == 1 && v == 3);
    T_OK(gms_pp_param(r.pp, "Nope", &v) == 0);
    T_OK(gms_pp_param_string(r.pp, "Title", buf, sizeof buf) == 1 && strcmp(buf, "Rendezvous Example") == 0);
    T_OK(gms_pp_param_string(r.pp, "Sum", buf, sizeof buf) == 1 && strcmp(buf, "1 + 2") == 0);
    T_OK(gms_pp_param_string(r.pp, "Title", buf, 5) == -1);
    T_OK(gms_diags_errors(r.d) == 1);
    T_OK(gms_pp_param(r.pp, "Bad", &v) == -1);
    T_OK(starts(first_error(&r), "t.sim:2:9: value of symbol 'Title' is too long"));
    T_OK(gms_pp_param(r.pp, "Word", &v) == -1);
    T_OK(gms_pp_param(r.pp, "Two", &v) == -1);
    T_OK(gms_pp_param(r.pp, "Empty", &v) == -1);
    T_OK(gms_pp_param(r.pp, "Title", &v) == -1);
    {
        /* each error is located at the definition, in expansion of the macro */
        char out[4096];
        gms_diags_render_str(r.d, out, sizeof out);
        T_OK(strstr(out, "t.sim:7:9: error: division by zero\n#define Bad 1/0\n        ^\n"
                         "  in expansion of macro Bad defined at t.sim:7:9\n") != NULL);
        T_OK(strstr(out, "t.sim:6:9: error: undefined symbol 'Frame'") != NULL);
        T_OK(strstr(out, "error: symbol 'Two' is not a single number (its value is '1, 2')") != NULL);
        T_OK(strstr(out, "error: symbol 'Empty' is not a number") != NULL);
        T_OK(strstr(out, "error: symbol 'Title' is not a number") != NULL);
    }
    /* iteration in definition order */
    int it = 0, n = 0; gms_pp_sym sym;
    const char *order[] = { "TimeIC", "Title", "Sum", "Empty", "Word", "Bad", "Two" };
    while (gms_pp_symbol_iter(r.pp, &it, &sym)) {
        T_OK(n < 7 && strcmp(sym.name, order[n]) == 0 && !sym.cmdline);
        n++;
    }
    T_OK(n == 7);
    run_close(&r);
    /* parameters through a line's scanner: errors at the use */
    run_open(&r);
    const char *t = "#define DAP_gain LOW\n#define LOW 0\n#define DAP_limit 1/0\nOrbDAP \"x\"\n";
    gms_pp_open_string(r.pp, "t.sim", t, strlen(t));
    gms_scan *s;
    T_OK(gms_pp_next(r.pp, &s) == 1);
    T_OK(gms_scan_param(s, "DAP_gain", &v) == 1 && v == 0);
    T_OK(gms_scan_param(s, "DAP_dband", &v) == 0);
    T_OK(gms_scan_param(s, "DAP_limit", &v) == -1);
    T_OK(starts(first_error(&r), "t.sim:4:1: division by zero"));
    T_OK(gms_scan_param_string(s, "DAP_gain", buf, sizeof buf) == 1 && strcmp(buf, "LOW") == 0);
    run_close(&r);
}

/* ---- command-line definitions ---- */
static void test_cmdline(void)
{
    run r;
    run_open(&r);
    T_OK(gms_pp_define_arg(r.pp, "deltaT=0.01*2") == 0);
    T_OK(gms_pp_define_arg(r.pp, "FLAG") == 0);
    T_OK(gms_pp_define(r.pp, "Title", "\"Sweep 7\"") == 0);
    T_OK(gms_pp_define_arg(r.pp, "Keep=5") == 0);
    T_OK(gms_pp_define_arg(r.pp, "Empty=") == 0);
    const char *t = "#define deltaT 0.040 ; file value\n"
                    "#define Title \"Rendezvous Example\"\n"
                    "#undef Keep\n"
                    "#ifdef FLAG\nPos deltaT, FLAG, Keep\n#endif\n"
                    "Frame Title\nPos 1 Empty\n";
    gms_pp_open_string(r.pp, "t.sim", t, strlen(t));
    run_lines(&r);
    T_OK(r.nlines == 3 && strcmp(r.lines[0], "Pos 0.02 1 5") == 0);
    T_OK(strcmp(r.lines[1], "Frame \"Sweep 7\"") == 0);
    T_OK(strcmp(r.lines[2], "Pos 1") == 0);
    T_OK(gms_diags_errors(r.d) == 0 && gms_diags_warnings(r.d) == 0);
    double v;
    T_OK(gms_pp_param(r.pp, "deltaT", &v) == 1 && v == 0.02);
    int it = 0, cmd = 0; gms_pp_sym sym;
    while (gms_pp_symbol_iter(r.pp, &it, &sym)) cmd += sym.cmdline;
    T_OK(cmd == 5);
    run_close(&r);
    /* invalid names and values */
    run_open(&r);
    T_OK(gms_pp_define_arg(r.pp, "1X=2") == -1);
    T_OK(starts(first_error(&r), ":0:0: -D: invalid symbol name '1X'"));
    T_OK(gms_pp_define_arg(r.pp, "=2") == -1);
    T_OK(gms_pp_define_arg(r.pp, "X=\"open") == -1);
    T_OK(gms_pp_define_arg(r.pp, "X=1\n2") == -1);
    T_OK(gms_diags_errors(r.d) == 4);
    /* an error in a -D value points at the command line */
    T_OK(gms_pp_define_arg(r.pp, "Z=1/0") == 0);
    gms_pp_open_string(r.pp, "t.sim", "Pos Z", 5);
    run_lines(&r);
    char out[2048];
    gms_diags_render_str(r.d, out, sizeof out);
    T_OK(strstr(out, "t.sim:1:5: error: division by zero\nPos Z\n    ^\n"
                     "  in expansion of macro Z defined at <command line>:1:1\n") != NULL);
    T_OK(strstr(out, "gms: error: -D: invalid symbol name '1X'\n") != NULL);
    run_close(&r);
}

/* ---- conditionals ---- */
static void test_conditionals(void)
{
    T_OK(one_line("#if 1\nPos 1\n#else\nPos 2\n#endif", "Pos 1"));
    T_OK(one_line("#if 0\nPos 1\n#else\nPos 2\n#endif", "Pos 2"));
    T_OK(one_line("#if 0\nPos 1\n#elif 2 > 1\nPos 2\n#elif 1\nPos 3\n#else\nPos 4\n#endif", "Pos 2"));
    T_OK(one_line("#if 0\n#elif 0\n#elif 0\n#else\nPos 4\n#endif", "Pos 4"));
    T_OK(one_line("#define A 1\n#if defined(A) && !defined B\nPos 1\n#endif", "Pos 1"));
    T_OK(one_line("#define A 3\n#if A*2 == 6\nPos 6\n#endif", "Pos 6"));
    T_OK(one_line("#define X 1+2\n#if X*3 == 9\nPos 9\n#endif", "Pos 9"));
    T_OK(one_line("#ifdef A\nPos 1\n#endif\n#ifndef A\nPos 2\n#endif", "Pos 2"));
    T_OK(one_line("#define A\n#ifdef A\nPos 1\n#endif\n#ifndef A\nPos 2\n#endif", "Pos 1"));
    T_OK(one_line("#if 1\n #if 0\nPos 1\n #elif 1\n  #if 1\nPos 2\n  #endif\n #endif\n#else\nPos 3\n#endif",
                  "Pos 2"));
    T_OK(one_line("#if 0\n #if 1\nPos 1\n #else\nPos 2\n #endif\n#endif\nPos 3", "Pos 3"));
    /* skipped groups are not checked (except for nesting) */
    T_OK(one_line("#if 0\nFrame \"open\n#foo bar\n#define X 1 @\n#endif\nPos 3", "Pos 3"));
    T_OK(error_is("#if 0\n#elif 1/0\n#endif", "t.sim:2:8: division by zero"));
    T_OK(one_line("#if 1\nPos 1\n#elif 1/0\n#endif", "Pos 1"));
    T_OK(one_line("#if 0 ; comment\n#endif ; comment\nPos 1", "Pos 1"));
    T_OK(error_is("Pos 1\n#endif", "t.sim:2:1: #endif without #if"));
    T_OK(error_is("#else", "t.sim:1:1: #else without #if"));
    T_OK(error_is("#if 1\n#else\n#else\n#endif", "t.sim:3:1: #else after #else"));
    T_OK(error_is("#if 1\n#else\n#elif 1\n#endif", "t.sim:3:1: #elif after #else"));
    T_OK(error_is("Pos 1\n  #if 1\nPos 2", "t.sim:2:3: unterminated #if"));
    T_OK(error_is("#if\n#endif", "t.sim:1:1: #if with no expression"));
    T_OK(error_is("#if UNDEF\n#endif", "t.sim:1:5: undefined symbol 'UNDEF'"));
    T_OK(error_is("#define DEBUG 1\n#if DEBUGG\n#endif", "t.sim:2:5: undefined symbol 'DEBUGG'; did you mean 'DEBUG'?"));
    T_OK(error_is("#if 1 2\n#endif", "t.sim:1:7: unexpected '2' in #if expression"));
    T_OK(error_is("#if defined(\n#endif", "t.sim:1:5: 'defined' expects a symbol name"));
    T_OK(error_is("#if defined(X\n#endif", "t.sim:1:13: expected ')' after 'defined(X'"));
    T_OK(error_is("#ifdef\n#endif", "t.sim:1:7: #ifdef expects a symbol name"));
    T_OK(error_is("#ifdef A B\n#endif", "t.sim:1:10: extra tokens after #ifdef"));
    T_OK(error_is("#if 1\n#endif X", "t.sim:2:8: extra tokens after #endif"));
    T_OK(error_is("#if 0\n#elif\n#endif", "t.sim:2:1: #if with no expression"));
    T_OK(error_is("#if 0\n#elif 1 +\n#endif", "t.sim:2:10: expected an expression at end of line"));
    T_OK(error_is("#iff 1", "t.sim:1:2: unknown directive '#iff'; did you mean '#if'?"));
    T_OK(error_is("#Define X 1", "t.sim:1:2: unknown directive '#Define'; did you mean '#define'?"));
    T_OK(error_is("#pragma once", "t.sim:1:2: unknown directive '#pragma'"));
    T_OK(error_is("# 3", "t.sim:1:3: expected a directive name after '#'"));
    T_OK(one_line("#\nPos 1", "Pos 1"));
    /* 10^5 nested #if: an error, no recursion */
    {
        size_t n = 100000, o = 0;
        char *t = malloc(n * 7 + 64);
        for (size_t i = 0; i < n; i++) { memcpy(t + o, "#if 1\n", 6); o += 6; }
        t[o] = 0;
        run r;
        run_text(&r, t);
        T_OK(r.last == -1 && starts(first_error(&r), "t.sim:4097:1: #if nested too deeply (limit 4096)"));
        run_close(&r);
        /* 4000 nested (skipped) groups are fine */
        o = 0;
        memcpy(t + o, "#if 0\n", 6); o += 6;
        for (size_t i = 0; i < 3999; i++) { memcpy(t + o, "#if 1\n", 6); o += 6; }
        for (size_t i = 0; i < 4000; i++) { memcpy(t + o, "#endif\n", 7); o += 7; }
        memcpy(t + o, "Pos 1\n", 7);
        T_OK(one_line(t, "Pos 1"));
        free(t);
    }
}

/* ---- #error, #warning ---- */
static void test_error_warning(void)
{
    run r;
    run_text(&r, "Pos 1\n  #warning \"check the gains\"\nPos 2\n#error \"unsupported configuration\"\nPos 3");
    T_OK(r.nlines == 2 && r.last == -1);
    T_OK(starts(diag(&r, GMS_DIAG_WARNING), "t.sim:2:3: check the gains"));
    T_OK(starts(first_error(&r), "t.sim:4:1: unsupported configuration"));
    run_close(&r);
    T_OK(error_is("#error two words here ; comment", "t.sim:1:1: two words here"));
    T_OK(error_is("#if 0\n#error no\n#endif\n#ifndef X\n#error need X\n#endif", "t.sim:5:1: need X"));
}

/* ---- #include ---- */
static void test_include(void)
{
    char p[512];
    write_file("main.sim", "#define ROOT 1\n#include \"sub/a.sim\"\nPos A, B\n#include \"sub/bad.sim\"\n");
    write_file("sub/a.sim", "#define A 10\n#include \"b.sim\"\nPos ROOT\n");   /* b.sim is sub/b.sim */
    write_file("sub/b.sim", "#define B 20\n");
    write_file("sub/bad.sim", "\nPos 1, 2/0\n");
    snprintf(p, sizeof p, "%s/main.sim", tmpdir);
    run r;
    run_open(&r);
    T_OK(gms_pp_open_file(r.pp, p) == 0);
    run_lines(&r);
    T_OK(r.nlines == 3 && strcmp(r.lines[0], "Pos 1") == 0 && strcmp(r.lines[1], "Pos 10 20") == 0);
    {
        char out[4096], want[2048];
        gms_diags_render_str(r.d, out, sizeof out);
        snprintf(want, sizeof want, "%s/sub/bad.sim:2:9: error: division by zero\nPos 1, 2/0\n        ^\n"
                 "  included from %s/main.sim:4\n", tmpdir, tmpdir);
        T_CHECK(strcmp(out, want) == 0, "%s", out);
    }
    run_close(&r);
    /* errors */
    write_file("self.sim", "Pos 1\n#include \"self.sim\"\n");
    write_file("c1.sim", "#include \"c2.sim\"\n");
    write_file("c2.sim", "\n#include \"c1.sim\"\n");
    write_file("missing.sim", "#include \"nothere.sim\"\n#include\n#include nothere\n#include \"x\" 2\n"
                              "#include \"sub\"\n#if 0\n#include \"nothere.sim\"\n#endif\n");
    snprintf(p, sizeof p, "%s/self.sim", tmpdir);
    run_open(&r);
    gms_pp_open_file(r.pp, p);
    run_lines(&r);
    {
        char want[1024];
        snprintf(want, sizeof want, "%s/self.sim:2:10: #include cycle: %s/self.sim -> %s/self.sim",
                 tmpdir, tmpdir, tmpdir);
        T_OK(r.nlines == 1 && starts(first_error(&r), want));
    }
    run_close(&r);
    snprintf(p, sizeof p, "%s/c1.sim", tmpdir);
    run_open(&r);
    gms_pp_open_file(r.pp, p);
    run_lines(&r);
    {
        char want[1024];
        snprintf(want, sizeof want, "%s/c2.sim:2:10: #include cycle: %s/c1.sim -> %s/c2.sim -> %s/c1.sim",
                 tmpdir, tmpdir, tmpdir, tmpdir);
        T_OK(starts(first_error(&r), want));
    }
    run_close(&r);
    snprintf(p, sizeof p, "%s/missing.sim", tmpdir);
    run_open(&r);
    gms_pp_open_file(r.pp, p);
    run_lines(&r);
    T_OK(gms_diags_errors(r.d) == 5);
    {
        char out[8192];
        gms_diags_render_str(r.d, out, sizeof out);
        T_OK(strstr(out, "missing.sim:1:10: error: cannot open '") != NULL);
        T_OK(strstr(out, "/nothere.sim': No such file or directory") != NULL);
        T_OK(strstr(out, "missing.sim:2:1: error: #include expects a \"file name\"") != NULL);
        T_OK(strstr(out, "missing.sim:3:1: error: #include expects a \"file name\"") != NULL);
        T_OK(strstr(out, "missing.sim:4:14: error: extra tokens after #include") != NULL);
        T_OK(strstr(out, "missing.sim:5:10: error: cannot read '") != NULL);
    }
    run_close(&r);
    /* include depth: a chain of 70 distinct files */
    for (int i = 0; i < 70; i++) {
        char name[32], text[64];
        snprintf(name, sizeof name, "d%d.sim", i);
        snprintf(text, sizeof text, "#include \"d%d.sim\"\n", i + 1);
        write_file(name, text);
    }
    write_file("d70.sim", "Pos 70\n");
    snprintf(p, sizeof p, "%s/d0.sim", tmpdir);
    run_open(&r);
    gms_pp_open_file(r.pp, p);
    run_lines(&r);
    {
        char want[512];
        snprintf(want, sizeof want, "%s/d63.sim:1:1: #include nested too deeply (limit 64): %s/d0.sim -> ",
                 tmpdir, tmpdir);
        T_OK(r.nlines == 0 && starts(first_error(&r), want));
    }
    run_close(&r);
    /* missing top-level file, file size bound */
    run_open(&r);
    snprintf(p, sizeof p, "%s/none.sim", tmpdir);
    T_OK(gms_pp_open_file(r.pp, p) == -1);
    T_OK(strstr(first_error(&r), "none.sim': No such file or directory") != NULL);
    gms_pp_limits lim;
    gms_pp_get_limits(r.pp, &lim);
    lim.max_file = 100;
    gms_pp_set_limits(r.pp, &lim);
    write_file("big.sim", "; 0123456789012345678901234567890123456789012345678901234567890123456789\n"
                          "; 0123456789012345678901234567890123456789012345678901234567890123456789\n");
    snprintf(p, sizeof p, "%s/big.sim", tmpdir);
    T_OK(gms_pp_open_file(r.pp, p) == -1);
    T_OK(strstr(diag(&r, GMS_DIAG_ERROR), "none.sim") != NULL);
    T_OK(gms_diags_errors(r.d) == 2);
    {
        char out[2048];
        gms_diags_render_str(r.d, out, sizeof out);
        T_OK(strstr(out, "big.sim: file too large (limit 100 bytes)") != NULL);
    }
    T_OK(gms_pp_open_string(r.pp, "s.sim", "0123456789", 200) == -1);
    run_close(&r);
}

/* ---- what #include may read, and how much of it a message may show ---- */

/* In a child (so that a regression that blocks fails rather than hangs the
 * suite; the alarm is only that guard): read main.sim, which includes a
 * FIFO, then the FIFO as the top-level file.  The first errors come back
 * through a pipe. */
static void fifo_child(int wfd, const char *mainp, const char *fifo)
{
    alarm(60);
    char msg[2048];
    run r;
    run_open(&r);
    int rc = gms_pp_open_file(r.pp, mainp);
    run_lines(&r);
    int n = snprintf(msg, sizeof msg, "%d %d %d|%s|", rc, r.nlines, gms_diags_errors(r.d), first_error(&r));
    run_close(&r);
    run_open(&r);
    rc = gms_pp_open_file(r.pp, fifo);
    snprintf(msg + n, sizeof msg - (size_t)n, "%d|%s", rc, first_error(&r));
    run_close(&r);
    if (write(wfd, msg, strlen(msg)) < 0) _exit(3);
    _exit(0);
}

static void test_include_files(void)
{
    char p[512], fifo[512], want[4096];
    /* a FIFO: refused at once, never opened for a blocking read */
    snprintf(fifo, sizeof fifo, "%s/fifo.sim", tmpdir);
    T_OK(mkfifo(fifo, 0600) == 0);
    if (nwritten < 128) snprintf(written[nwritten++], sizeof written[0], "fifo.sim");
    write_file("fifo_main.sim", "#include \"fifo.sim\"\nPos 1\n");
    snprintf(p, sizeof p, "%s/fifo_main.sim", tmpdir);
    int fds[2];
    T_OK(pipe(fds) == 0);
    fflush(NULL);
    pid_t pid = fork();
    if (pid == 0) { close(fds[0]); fifo_child(fds[1], p, fifo); }
    close(fds[1]);
    char got[2048];
    size_t k = 0;
    ssize_t m;
    while (k < sizeof got - 1 && (m = read(fds[0], got + k, sizeof got - 1 - k)) > 0) k += (size_t)m;
    got[k] = 0;
    close(fds[0]);
    int status = 0;
    T_OK(pid > 0 && waitpid(pid, &status, 0) == pid);
    T_CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0, "child %s %d",
            WIFSIGNALED(status) ? "killed by signal" : "exit", WIFSIGNALED(status) ? WTERMSIG(status)
            : WEXITSTATUS(status));
    snprintf(want, sizeof want, "0 1 1|%s:1:10: cannot read '%s': it is not a regular file (it is a FIFO)|"
             "-1|:0:0: cannot read '%s': it is not a regular file (it is a FIFO)", p, fifo, fifo);
    T_CHECK(strcmp(got, want) == 0, "\n  got  '%s'\n  want '%s'", got, want);
    /* a device: refused, not read (/dev/zero would be read to the size bound) */
    write_file("dev.sim", "#include \"/dev/null\"\n#include \"/dev/zero\"\nPos 1\n");
    snprintf(p, sizeof p, "%s/dev.sim", tmpdir);
    run r;
    run_open(&r);
    gms_pp_open_file(r.pp, p);
    run_lines(&r);
    T_OK(r.nlines == 1 && gms_diags_errors(r.d) == 2);
    snprintf(want, sizeof want, "%s:1:10: cannot read '/dev/null': it is not a regular file "
             "(it is a character device)", p);
    T_OK(starts(first_error(&r), want));
    run_close(&r);

    /* a text file that is not a scenario: one error, one line quoted, the
     * rest not read (a note says so); the including file goes on */
    write_file("passwd", "root:x:0:0:root:/root:/bin/bash\n"
                         "daemon:x:1:1:daemon:/usr/sbin:/usr/sbin/nologin\n"
                         "bin:x:2:2:bin:/bin:/usr/sbin/nologin\n");
    write_file("pw.sim", "#include \"passwd\"\nPos 1\n");
    snprintf(p, sizeof p, "%s/pw.sim", tmpdir);
    run_open(&r);
    gms_pp_open_file(r.pp, p);
    run_lines(&r);
    {
        char out[8192];
        gms_diags_render_str(r.d, out, sizeof out);
        T_CHECK(gms_diags_errors(r.d) == 1 && r.nlines == 1 && strcmp(r.lines[0], "Pos 1") == 0, "%s", out);
        snprintf(want, sizeof want,
                 "%s/passwd:1:5: error: unexpected character ':'\n"
                 "root:x:0:0:root:/root:/bin/bash\n"
                 "    ^\n"
                 "  included from %s:1\n"
                 "%s:1:10: note: the rest of '%s/passwd' was not read "
                 "(an included file is read up to its first error)\n"
                 "#include \"passwd\"\n"
                 "         ^\n", tmpdir, p, p, tmpdir);
        T_CHECK(strcmp(out, want) == 0, "\n%s", out);
    }
    run_close(&r);
    /* the same when the first error is the executive's: lines that lex
     * (a key's base64) are not delivered after it */
    write_file("key", "b3BlbnNzaC1rZXktdjEAAAAABG5vbmUAAAAEbm9uZQ\n"
                      "AAAAAAAAABAAABlwAAAAdzc2gtcnNhAAAAAwEAAQAAAYEA\n"
                      "; a comment\n"
                      "xYzSECRET\n");
    write_file("key.sim", "#include \"key\"\nPos 1\n");
    snprintf(p, sizeof p, "%s/key.sim", tmpdir);
    run_open(&r);
    gms_pp_open_file(r.pp, p);
    {
        gms_scan *s;
        int n = 0, pos = 0;
        while (gms_pp_next(r.pp, &s) > 0) {
            n++;
            if (gms_scan_keyword(s, "Pos")) pos++;
            else gms_scan_error(s, "expected a command keyword");
        }
        char out[8192];
        gms_diags_render_str(r.d, out, sizeof out);
        T_CHECK(n == 2 && pos == 1 && gms_diags_errors(r.d) == 1, "%d lines\n%s", n, out);
        T_OK(strstr(out, "b3Blbn") != NULL && strstr(out, "AAAAAAAAAB") == NULL && strstr(out, "SECRET") == NULL);
        T_OK(strstr(out, "note: the rest of '") != NULL);
    }
    run_close(&r);
    /* an error on the last line: nothing is left, so no note; an unterminated
     * #if in an abandoned file is not reported (its #endif was not read) */
    write_file("last.sim", "Pos 1\nPos @\n; only a comment\n\n");
    write_file("ifs.sim", "#if 1\nPos @\nPos 2\n#endif\n");
    write_file("li.sim", "#include \"last.sim\"\n#include \"ifs.sim\"\n#if 1\nPos 1\n");
    snprintf(p, sizeof p, "%s/li.sim", tmpdir);
    run_open(&r);
    gms_pp_open_file(r.pp, p);
    run_lines(&r);
    {
        char out[8192];
        gms_diags_render_str(r.d, out, sizeof out);
        int notes = 0;
        for (const char *q = out; (q = strstr(q, "note: the rest of")) != NULL; q++) notes++;
        T_CHECK(gms_diags_errors(r.d) == 3 && notes == 1 && r.nlines == 2, "%s", out);
        T_OK(strstr(out, "ifs.sim' was not read") != NULL);
        snprintf(want, sizeof want, "%s:3:1: error: unterminated #if", p);   /* the top file's own */
        T_OK(strstr(out, want) != NULL);
    }
    run_close(&r);
    /* a binary file (NUL bytes), or UTF-16: refused before any of it is shown */
    write_bytes("bin.dat", "\x7f" "ELF\x02\x01\x01\0\0\0secret\n\x1b[2Jmore\n", 26);
    write_bytes("u16.sim", "\xff\xfeP\0o\0s\0 \0" "1\0\n\0", 14);
    write_file("bin.sim", "#include \"bin.dat\"\n#include \"u16.sim\"\nPos 1\n");
    snprintf(p, sizeof p, "%s/bin.sim", tmpdir);
    run_open(&r);
    gms_pp_open_file(r.pp, p);
    run_lines(&r);
    {
        char out[8192];
        gms_diags_render_str(r.d, out, sizeof out);
        T_CHECK(gms_diags_errors(r.d) == 2 && r.nlines == 1, "%s", out);
        snprintf(want, sizeof want, "%s:1:10: cannot read '%s/bin.dat': it is not a text file "
                 "(it contains NUL bytes)", p, tmpdir);
        T_OK(starts(first_error(&r), want));
        T_OK(strstr(out, "secret") == NULL && strstr(out, "ELF") == NULL);
        T_OK(strstr(out, "u16.sim': it is not a text file (it contains NUL bytes; it looks like "
                         "UTF-16: save it as UTF-8)") != NULL);
    }
    run_close(&r);
    /* the top-level file is read the same way */
    run_open(&r);
    snprintf(p, sizeof p, "%s/bin.dat", tmpdir);
    T_OK(gms_pp_open_file(r.pp, p) == -1 && gms_diags_errors(r.d) == 1);
    T_OK(gms_pp_open_file(r.pp, "/dev/null") == -1 && gms_diags_errors(r.d) == 2);
    run_close(&r);
}

/* ---- the section-8 example, exactly as printed ---- */
static void test_section8(void)
{
    run r;
    run_text(&r, section8);
    T_CHECK(gms_diags_errors(r.d) == 0 && gms_diags_warnings(r.d) == 0, "%s", first_error(&r));
    T_CHECK(r.nlines == 45, "%d lines", r.nlines);
    T_OK(r.last == 0);
    static const struct { int i; const char *want; } L[] = {
        { 0, "Frame \"mean 1950\"" },
        { 3, "Frame \"rendezvous radar\"" },
        { 4, "Transform \"[I:M50]\" To \"inertial\" From \"mean 1950\"" },
        { 13, "Construct Using \"[R:OV]\" \"[B:OV]\"" },
        { 14, "Body \"Earth\"" },
        { 15, "State \"Earth's Rotation\"" },
        { 16, "Rstate \"geographic\" Integ \"rectangular\"" },
        { 20, "Body \"Shuttle\" Parent \"Earth\"" },
        { 25, "Rstate \"orbiter body\" Integ \"Cowell\"" },
        { 31, "Inertia 1005670 7419840 7760100 -3545 1030 -260180" },
        { 33, "Mvect \"total body moment\" Frame \"orbiter body\"" },
        { 34, "Body \"Space Station\" Parent \"Earth\"" },
        { 39, "OrbRCS \"Shuttle RCS\" Vehicle \"Shuttle\"" },
        { 41, "Radar Frame \"rendezvous radar\"" },
        { 42, "OrbDAP \"Shuttle DAP\" Vehicle \"Shuttle\" OrbRCS \"Shuttle RCS\"" },
        { 44, "OrbGuid OrbDAP \"Shuttle DAP\" Radar \"Shuttle Radar\"" },
    };
    for (size_t k = 0; k < sizeof L / sizeof L[0]; k++)
        T_CHECK(strcmp(r.lines[L[k].i], L[k].want) == 0, "line %d: '%s'", L[k].i, r.lines[L[k].i]);
    /* the computed values, against the same arithmetic done here */
    double psiR = 67.0 * (3.14159265358979 / 180.);
    char want[512];
    snprintf(want, sizeof want, "Construct \"constant\" Matrix %.17g %.17g 0 %.17g %.17g 0 0 0 -1 "
             "Vector %.17g %.17g %.17g", -cos(psiR), sin(psiR), sin(psiR), cos(psiR),
             565.841 / 12, -134.365 / 12, 443.875 / 12);
    T_CHECK(strcmp(r.lines[7], want) == 0, "'%s'\n  want '%s'", r.lines[7], want);
    snprintf(want, sizeof want, "Euler \"Yaw-Pitch-Roll\" %.17g 0 0",
             7.29211514647e-5 * (16939373.400 - 16934400.000));
    T_CHECK(strcmp(r.lines[18], want) == 0, "'%s'", r.lines[18]);
    snprintf(want, sizeof want, "Construct \"constant\" Matrix %.17g %.17g %.17g %.17g %.17g %.17g "
             "%.17g %.17g %.17g", 0.683481810691, -.729963786754, -.00233360053191, 0.729959452662,
             0.683485794199, -.00251551851639, 0.003431220390, 0.000015877300, 0.999994113200);
    T_CHECK(strcmp(r.lines[5], want) == 0, "'%s'", r.lines[5]);
    snprintf(want, sizeof want, "AngVel 0 0 %.17g", 7.29211514647e-5);
    T_OK(strcmp(r.lines[17], want) == 0);
    snprintf(want, sizeof want, "Pos %.17g %.17g %.17g", 11915001.5369, 8086863.11685, -16878413.7981);
    T_OK(strcmp(r.lines[22], want) == 0);
    snprintf(want, sizeof want, "Vel %.17g %.17g %.17g", -12959.3049, 21556.1509, 1176.3413);
    T_OK(strcmp(r.lines[37], want) == 0);
    snprintf(want, sizeof want, "Euler \"Pitch-Yaw-Roll\" %.17g %.17g %.17g", 1.43620392, 0.69847930, 0.27676572);
    T_OK(strcmp(r.lines[27], want) == 0);
    snprintf(want, sizeof want, "Mass 7000 CG %.17g 0 %.17g \"orbiter vehicle\"", 92.48, 31.6);
    T_OK(strcmp(r.lines[30], want) == 0);
    T_OK(strcmp(r.lines[11], "Construct \"static\" Matrix -1 0 0 0 1 0 0 0 -1 Vector 0 0 0") == 0);
    /* run parameters read from symbols */
    double v; char buf[64];
    T_OK(gms_pp_param(r.pp, "TimeIC", &v) == 1 && v == 16939373.400);
    T_OK(gms_pp_param(r.pp, "deltaT", &v) == 1 && v == 0.040);
    T_OK(gms_pp_param_string(r.pp, "Title", buf, sizeof buf) == 1 && strcmp(buf, "Rendezvous Example") == 0);
    T_OK(gms_pp_param(r.pp, "DAP_gain", &v) == 1 && v == 0);
    T_OK(gms_pp_param(r.pp, "DAP_limit", &v) == 1 && v == 0);
    T_OK(gms_pp_param(r.pp, "DAP_dband", &v) == 1 && v == 0);
    T_OK(gms_pp_param(r.pp, "Duration", &v) == 0);
    run_close(&r);
    /* the same file with -D overrides */
    run_open(&r);
    gms_pp_define_arg(r.pp, "deltaT=0.02");
    gms_pp_define_arg(r.pp, "omegaE=0");
    gms_pp_open_string(r.pp, "sec8.sim", section8, strlen(section8));
    run_lines(&r);
    T_OK(r.nlines == 45 && gms_diags_errors(r.d) == 0 && gms_diags_warnings(r.d) == 0);
    T_OK(strcmp(r.lines[18], "Euler \"Yaw-Pitch-Roll\" 0 0 0") == 0);
    T_OK(gms_pp_param(r.pp, "deltaT", &v) == 1 && v == 0.02);
    run_close(&r);
}

/* ---- rendering ---- */
static void test_render(void)
{
    run r;
    run_open(&r);
    const char *t = "#define PI 3.14159265358979\n"
                    "#define DEG PI/ONE80\n"
                    "#define psiR 67.0*DEG\n"
                    "Matrix\t-cos(psiR) , 1\n"
                    "Frame \"orbiter bdy\"\n";
    gms_pp_open_string(r.pp, "ex.sim", t, strlen(t));
    gms_scan *s;
    double v;
    T_OK(gms_pp_next(r.pp, &s) == 1);
    T_OK(gms_scan_keyword(s, "Matrix") == 1 && gms_scan_number(s, &v) == -1);
    T_OK(gms_pp_next(r.pp, &s) == 1);
    char name[64];
    T_OK(gms_scan_keyword(s, "Frame") == 1 && gms_scan_string(s, name, sizeof name) == 1);
    {
        const char *frames[] = { "inertial", "geographic", "orbiter body", "orbiter vehicle" };
        const char *hint = gms_diag_nearest(name, frames, 4);
        T_OK(hint && strcmp(hint, "orbiter body") == 0);
        gms_scan_error_at(s, gms_scan_prev_loc(s), "unknown frame \"%s\"; did you mean \"%s\"?", name, hint);
    }
    gms_scan_warn(s, "just a warning");
    gms_loc none = { 0, 0, 0, 0 };
    gms_diag_note_at(r.d, none, "a note without a place");
    T_OK(gms_pp_next(r.pp, &s) == 0);
    const char *want =
        "ex.sim:4:13: error: undefined symbol 'ONE80'\n"
        "Matrix\t-cos(psiR) , 1\n"
        "      \t     ^\n"
        "  in expansion of macro DEG defined at ex.sim:2:9\n"
        "  in expansion of macro psiR defined at ex.sim:3:9\n"
        "ex.sim:5:7: error: unknown frame \"orbiter bdy\"; did you mean \"orbiter body\"?\n"
        "Frame \"orbiter bdy\"\n"
        "      ^\n"
        "ex.sim:5:20: warning: just a warning\n"
        "Frame \"orbiter bdy\"\n"
        "                   ^\n"
        "gms: note: a note without a place\n";
    char out[2048];
    size_t n = gms_diags_render_str(r.d, out, sizeof out);
    T_CHECK(strcmp(out, want) == 0, "\n%s", out);
    T_OK(n == strlen(want));
    char tiny[10];
    T_OK(gms_diags_render_str(r.d, tiny, sizeof tiny) == n && strcmp(tiny, "ex.sim:4:") == 0);
    T_OK(gms_diags_render_str(r.d, NULL, 0) == n);
    /* through a FILE* */
    FILE *f = tmpfile();
    T_OK(f && gms_diags_render(r.d, f) == 0);
    if (f) {
        rewind(f);
        size_t k = fread(out, 1, sizeof out - 1, f);
        out[k] = 0;
        T_OK(strcmp(out, want) == 0);
        rewind(f);
        T_OK(gms_diags_render_one(r.d, 2, f) == 0);
        fclose(f);
    }
    T_OK(strcmp(gms_diags_file_name(r.d, 1), "ex.sim") == 0 && strcmp(gms_diags_file_name(r.d, 9), "") == 0);
    run_close(&r);
    /* a long line is shown as a window around the column */
    {
        size_t len = 5000;
        char *text = malloc(len + 16);
        memcpy(text, "Pos ", 4);
        for (size_t i = 4; i < len; i += 2) { text[i] = '1'; text[i + 1] = '+'; }
        memcpy(text + len, "1 @\n", 5);
        run_text(&r, text);
        char o2[4096];
        gms_diags_render_str(r.d, o2, sizeof o2);
        T_OK(starts(o2, "t.sim:1:5003: error: unexpected character '@'\n...1+1+"));
        char *l2 = strchr(o2, '\n') + 1, *l3 = strchr(l2, '\n') + 1;
        T_OK(strlen(l2) < 200 && strchr(l3, '^') - l3 == (strchr(l2, '@') - l2));
        run_close(&r);
        free(text);
    }
}

/* bytes a terminal acts on are shown escaped, in quoted lines, messages and
 * file names; the caret stays under its column */
static void test_render_escapes(void)
{
    run r;
    run_open(&r);
    /* ESC in a string, C1 CSI (U+009B), an invalid byte, a bidi override,
     * a valid accented letter, then the error */
    const char *t = "Frame \"a\x1b[2Jb\xc2\x9b\xff\xe2\x80\xae\xc3\xa9\" @\n";
    gms_pp_open_string(r.pp, "x\x1b]0;t\x07.sim", t, strlen(t));
    run_lines(&r);
    gms_loc l = { 1, 1, 7, 0 };
    gms_diag_error_at(r.d, l, "unknown frame \"%s\"", "a\x1b[2Jb\nc");
    char out[2048];
    gms_diags_render_str(r.d, out, sizeof out);
    const char *want =
        "x\\x1B]0;t\\x07.sim:1:24: error: unexpected character '@'\n"
        "Frame \"a\\x1B[2Jb\\xC2\\x9B\\xFF\\xE2\\x80\\xAE\xc3\xa9\" @\n"
        "                                           ^\n"   /* 43 columns: the accent is one */
        "x\\x1B]0;t\\x07.sim:1:7: error: unknown frame \"a\\x1B[2Jb\\x0Ac\"\n"
        "Frame \"a\\x1B[2Jb\\xC2\\x9B\\xFF\\xE2\\x80\\xAE\xc3\xa9\" @\n"
        "      ^\n";
    T_CHECK(strcmp(out, want) == 0, "\n%s", out);
    T_OK(terminal_safe(out));
    run_close(&r);
    /* a tab in the line stays a tab under it; a control byte before the caret widens it */
    run_text(&r, "Pos\t1 \x01 @\n");
    gms_diags_render_str(r.d, out, sizeof out);
    T_CHECK(strcmp(out, "t.sim:1:7: error: unexpected character (byte 0x01)\nPos\t1 \\x01 @\n   \t  ^\n") == 0,
            "\n%s", out);
    run_close(&r);
}

static void test_nearest(void)
{
    const char *c[] = { "Frame", "Transform", "Construct", "Body", "orbiter body" };
    T_OK(strcmp(gms_diag_nearest("Fram", c, 5), "Frame") == 0);
    T_OK(strcmp(gms_diag_nearest("FRAME", c, 5), "Frame") == 0);
    T_OK(strcmp(gms_diag_nearest("Transfrom", c, 5), "Transform") == 0);
    T_OK(strcmp(gms_diag_nearest("Orbiter Body", c, 5), "orbiter body") == 0);
    T_OK(gms_diag_nearest("Frame", c, 5) == NULL);       /* exact: no hint */
    T_OK(gms_diag_nearest("xyz", c, 5) == NULL);
    T_OK(gms_diag_nearest("B", c, 5) == NULL);
    T_OK(gms_diag_nearest("", c, 5) == NULL);
    T_OK(gms_diag_nearest("Fram", c, 0) == NULL);
}

/* ---- bounds ---- */
static void test_limits(void)
{
    /* a 100 MB line: a located error, then the next line is read */
    {
        size_t n = (size_t)100 << 20;
        char *text = malloc(n + 32);
        memcpy(text, "Pos 1\nCmd ", 10);
        memset(text + 10, '1', n);
        memcpy(text + 10 + n, "\nPos 2\n", 8);
        run r;
        run_text(&r, text);
        free(text);
        T_OK(r.nlines == 2 && strcmp(r.lines[1], "Pos 2") == 0);
        T_OK(starts(first_error(&r), "t.sim:2:1: line too long (more than 1048576 characters)"));
        char out[2048];
        gms_diags_render_str(r.d, out, sizeof out);
        T_OK(strlen(out) < 400);
        run_close(&r);
    }
    /* continuation lines count toward the bound */
    {
        run r;
        run_open(&r);
        gms_pp_limits lim;
        gms_pp_get_limits(r.pp, &lim);
        lim.max_line = 20;
        gms_pp_set_limits(r.pp, &lim);
        const char *t = "Pos 1, \\\n 2, \\\n 3, 4, 5, 6\nPos 7";
        gms_pp_open_string(r.pp, "t.sim", t, strlen(t));
        run_lines(&r);
        T_OK(r.nlines == 1 && strcmp(r.lines[0], "Pos 7") == 0);
        T_OK(starts(first_error(&r), "t.sim:3:1: line too long (more than 20 characters)"));
        run_close(&r);
    }
    /* an over-long line with continuations after it: one error, and its
     * continuation lines are not read as new lines; continuation is judged
     * as the lexer does (a '\\' or ';' inside a string does not count) */
    {
        run r;
        run_open(&r);
        gms_pp_limits lim;
        gms_pp_get_limits(r.pp, &lim);
        lim.max_line = 20;
        gms_pp_set_limits(r.pp, &lim);
        const char *t = "Pos 1, \\\n 2, 3, 4, 5, 6, 7, 8, 9, \\\n 10, \\ ; comment\n 11\n"   /* 1-4 */
                        "Pos 7\n"                                                          /* 5 */
                        "Frame \"a;b\\\\\" 33333333333333333 \\\n Pos 8\n"                /* 6-7 */
                        "Frame \"a;b\\\" 33333333333333333 \\\nPos 9\n"                   /* 8-9 */
                        "Pos 10";
        gms_pp_open_string(r.pp, "t.sim", t, strlen(t));
        run_lines(&r);
        char out[4096];
        gms_diags_render_str(r.d, out, sizeof out);
        T_CHECK(r.nlines == 3 && strcmp(r.lines[0], "Pos 7") == 0 && strcmp(r.lines[1], "Pos 9") == 0 &&
                strcmp(r.lines[2], "Pos 10") == 0, "%d lines\n%s", r.nlines, out);
        T_CHECK(gms_diags_errors(r.d) == 3, "%s", out);
        T_OK(starts(first_error(&r), "t.sim:2:1: line too long (more than 20 characters)"));
        T_OK(strstr(out, "t.sim:6:1: error: line too long") && strstr(out, "t.sim:8:1: error: line too long"));
        run_close(&r);
    }
    /* tokens per line */
    {
        run r;
        run_open(&r);
        gms_pp_limits lim;
        gms_pp_get_limits(r.pp, &lim);
        lim.max_tokens = 16;
        gms_pp_set_limits(r.pp, &lim);
        const char *t = "Pos 1,2,3,4,5,6,7,8,9\n#define X 1,2,3,4,5,6,7\nPos X, X\nPos 1";
        gms_pp_open_string(r.pp, "t.sim", t, strlen(t));
        run_lines(&r);
        T_OK(r.nlines == 1 && gms_diags_errors(r.d) == 2);
        T_OK(starts(first_error(&r), "t.sim:1:20: too many tokens on one line (limit 16)"));
        run_close(&r);
    }
    /* the error limit */
    {
        char text[4096]; size_t o = 0;
        for (int i = 0; i < 80; i++) o += (size_t)snprintf(text + o, sizeof text - o, "Pos @\n");
        run r;
        run_text(&r, text);
        T_OK(r.last == -1 && gms_diags_stopped(r.d));
        T_OK(gms_diags_errors(r.d) == 50 && gms_diags_count(r.d) == 51);
        int sev; gms_loc l; const char *m;
        T_OK(gms_diags_get(r.d, 50, &sev, &l, &m) && sev == GMS_DIAG_NOTE &&
             strcmp(m, "too many errors; stopping") == 0);
        gms_diag_error_at(r.d, l, "dropped");
        T_OK(gms_diags_errors(r.d) == 51 && gms_diags_count(r.d) == 51);
        run_close(&r);
        run_open(&r);
        gms_diags_set_max_errors(r.d, 3);
        gms_pp_open_string(r.pp, "t.sim", text, strlen(text));
        run_lines(&r);
        T_OK(gms_diags_count(r.d) == 4);
        run_close(&r);
    }
    /* garbage in: no crash (every byte value, unbalanced everything) */
    {
        char text[2048];
        for (int i = 0; i < 2048; i++) text[i] = (char)((i * 37 + 11) & 0xFF);
        run r;
        run_open(&r);
        gms_pp_open_string(r.pp, "g.sim", text, sizeof text);
        run_lines(&r);
        T_OK(gms_diags_errors(r.d) > 0);
        char out[1 << 14];
        gms_diags_render_str(r.d, out, sizeof out);
        /* every error is located, one per line at most, and the quoted
         * lines escape the bytes a terminal would act on */
        int lines = 1, located = 0, nerr = gms_diags_errors(r.d);
        for (int i = 0; i < 2048; i++) lines += text[i] == '\n';
        for (int k = 0; k < gms_diags_count(r.d); k++) {
            int sev; gms_loc l;
            gms_diags_get(r.d, k, &sev, &l, NULL);
            located += sev == GMS_DIAG_ERROR && l.file == 1 && l.line >= 1 && l.line <= lines && l.col >= 1;
        }
        run_close(&r);
        T_CHECK(nerr <= lines && located == nerr && terminal_safe(out), "%d errors, %d located, %d lines",
                nerr, located, lines);
        /* each input ends normally (or fatally) with exactly the expected first error */
        static const struct { const char *text; int errors, lines; const char *first; } bad[] = {
            { "#if", 2, 0, "t.sim:1:1: #if with no expression" },   /* and unterminated */
            { "#if (", 2, 0, "t.sim:1:6: expected an expression" },
            { "#elif", 1, 0, "t.sim:1:1: #elif without #if" },
            { "#define", 1, 0, "t.sim:1:8: #define expects a symbol name" },
            { "#include \"", 1, 0, "t.sim:1:10: unterminated string" },
            { "\"", 1, 0, "t.sim:1:1: unterminated string" },
            { "\\", 0, 0, "" },
            { "(((", 1, 1, "t.sim:1:4: expected an expression" },
            { "#if 1\n#if 0\n#else\n#elif 1", 2, 0, "t.sim:4:1: #elif after #else" },
            { "#define A \"x\"\nA.y", 0, 1, "" },
            { "#define A ,\nPos A A", 0, 1, "" },
            { "#define M (\nPos M M M 1", 1, 1, "t.sim:2:12: expected ')'" },
            { "#define M )\nPos 1 M M", 0, 1, "" },
            { "#define E\n#if E\n#endif", 1, 0, "t.sim:2:6: expected an expression after #if" },
        };
        for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
            run_text(&r, bad[i].text);
            gms_diags_render_str(r.d, out, sizeof out);
            T_CHECK(gms_diags_errors(r.d) == bad[i].errors && r.nlines == bad[i].lines && r.last == 0 &&
                    starts(first_error(&r), bad[i].first),
                    "'%s': %d errors, %d lines, last %d:\n%s", bad[i].text, gms_diags_errors(r.d),
                    r.nlines, r.last, out);
            for (int k = 0; k < gms_diags_count(r.d); k++) {
                int sev; gms_loc l; const char *m;
                gms_diags_get(r.d, k, &sev, &l, &m);
                T_CHECK(l.file == 1 && l.line >= 1 && l.col >= 1, "'%s': '%s' unlocated", bad[i].text, m);
            }
            run_close(&r);
        }
    }
}

/* two preprocessors in one process, interleaved */
static void test_two(void)
{
    run a, b;
    run_open(&a); run_open(&b);
    gms_pp_open_string(a.pp, "a.sim", "#define X 1\nPos X\nPos X", 23);
    gms_pp_open_string(b.pp, "b.sim", "#define X 2\nPos X\nPos X", 23);
    gms_scan *sa, *sb;
    double va, vb;
    for (int i = 0; i < 2; i++) {
        T_OK(gms_pp_next(a.pp, &sa) == 1 && gms_pp_next(b.pp, &sb) == 1);
        T_OK(gms_scan_keyword(sa, "Pos") && gms_scan_keyword(sb, "Pos"));
        T_OK(gms_scan_number(sa, &va) == 1 && gms_scan_number(sb, &vb) == 1 && va == 1 && vb == 2);
    }
    T_OK(gms_pp_next(a.pp, &sa) == 0 && gms_pp_next(b.pp, &sb) == 0);
    /* diagnostics outlive their preprocessor */
    gms_pp_free(a.pp);
    gms_diags *d = a.d;
    gms_loc l = { 1, 2, 5, 0 };
    gms_diag_error_at(d, l, "late error");
    char out[256];
    gms_diags_render_str(d, out, sizeof out);
    T_OK(strcmp(out, "a.sim:2:5: error: late error\nPos X\n    ^\n") == 0);
    gms_diags_free(d);
    run_close(&b);
}

int main(void)
{
    snprintf(tmpdir, sizeof tmpdir, "/tmp/gms_test_pp_XXXXXX");
    if (!mkdtemp(tmpdir)) { perror("mkdtemp"); return 1; }
    char sub[100];
    snprintf(sub, sizeof sub, "%s/sub", tmpdir);
    if (mkdir(sub, 0700) != 0) perror(sub);
    T_RUN(test_lexer);
    T_RUN(test_define);
    T_RUN(test_symbols);
    T_RUN(test_cmdline);
    T_RUN(test_conditionals);
    T_RUN(test_error_warning);
    T_RUN(test_include);
    T_RUN(test_include_files);
    T_RUN(test_section8);
    T_RUN(test_render);
    T_RUN(test_render_escapes);
    T_RUN(test_nearest);
    T_RUN(test_limits);
    T_RUN(test_two);
    /* clean up the temporary files */
    for (int i = 0; i < nwritten; i++) {
        char p[512];
        snprintf(p, sizeof p, "%s/%.63s", tmpdir, written[i]);
        unlink(p);
    }
    rmdir(sub);
    rmdir(tmpdir);
    T_END();
}
