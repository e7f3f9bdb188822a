/* Expressions: precedence, functions, macro operands, errors with their
 * locations, compiled run-time expressions with named quantities. */
#include "gms/pp.h"
#include "t.h"
#include <stdlib.h>

#define DEG (3.14159265358979 / 180.)

static char first_msg[512];   /* "LINE:COL: error: msg" of the first diagnostic */
static int nerr;

static void record(gms_diags *d)
{
    first_msg[0] = 0;
    nerr = gms_diags_errors(d);
    for (int i = 0; i < gms_diags_count(d); i++) {
        int sev; gms_loc l; const char *m;
        gms_diags_get(d, i, &sev, &l, &m);
        if (sev != GMS_DIAG_ERROR) continue;
        snprintf(first_msg, sizeof first_msg, "%d:%d: %s", l.line, l.col, m);
        break;
    }
}

/* src: text; the last command line is scanned as one number (then end) */
static int num(const char *src, double *v)
{
    gms_diags *d = gms_diags_new();
    gms_pp *pp = gms_pp_new(d);
    gms_pp_open_string(pp, "t.sim", src, strlen(src));
    gms_scan *s, *last = NULL;
    int r = 0, k;
    /* keep scanning each line; the result is the last line's number */
    while ((k = gms_pp_next(pp, &s)) > 0) {
        last = s;
        r = gms_scan_number(s, v);
        if (r > 0 && !gms_scan_at_end(s)) r = gms_scan_expect_end(s);
    }
    if (k < 0) r = -1;
    (void)last;
    record(d);
    if (nerr) r = -1;      /* e.g. a lexical error: the line is not delivered */
    gms_pp_free(pp);
    gms_diags_free(d);
    return r;
}

static double val(const char *src)
{
    double v = NAN;
    int r = num(src, &v);
    if (r != 1) fprintf(stderr, "  '%s' -> r=%d %s\n", src, r, first_msg);
    return r == 1 ? v : NAN;
}

/* expect an error whose "LINE:COL: message" starts with want */
static int err(const char *src, const char *want)
{
    double v;
    int r = num(src, &v);
    int ok = r < 0 && strncmp(first_msg, want, strlen(want)) == 0;
    if (!ok) fprintf(stderr, "  '%s': r=%d got '%s' want '%s'\n", src, r, first_msg, want);
    return ok;
}

static void test_precedence(void)
{
    T_NEAR(val("1+2*3"), 7, 0);
    T_NEAR(val("(1+2)*3"), 9, 0);
    T_NEAR(val("-2^2"), -4, 0);
    T_NEAR(val("2^-1"), 0.5, 0);
    T_NEAR(val("2^3^2"), 512, 0);
    T_NEAR(val("-2^-2"), -0.25, 0);
    T_NEAR(val("2^3*4"), 32, 0);
    T_NEAR(val("1 -2"), -1, 0);
    T_NEAR(val("10/4/5"), 0.5, 0);
    T_NEAR(val("10-4-5"), 1, 0);
    T_NEAR(val("--3"), 3, 0);
    T_NEAR(val("+3"), 3, 0);
    T_NEAR(val("!0"), 1, 0);
    T_NEAR(val("!3"), 0, 0);
    T_NEAR(val("!2^0"), 0, 0);
    T_NEAR(val("1 < 2"), 1, 0);
    T_NEAR(val("2 <= 2"), 1, 0);
    T_NEAR(val("3 > 4"), 0, 0);
    T_NEAR(val("4 >= 5"), 0, 0);
    T_NEAR(val("1 == 1"), 1, 0);
    T_NEAR(val("1 != 1"), 0, 0);
    T_NEAR(val("1 < 2 == 1"), 1, 0);      /* < binds tighter than == */
    T_NEAR(val("1 + 1 < 3"), 1, 0);
    T_NEAR(val("2 && 3"), 1, 0);
    T_NEAR(val("0 && 3"), 0, 0);
    T_NEAR(val("0 || 0.5"), 1, 0);
    T_NEAR(val("1 || 0 && 0"), 1, 0);     /* && binds tighter than || */
    T_NEAR(val("(1 || 0) && 0"), 0, 0);
    T_NEAR(val("7000."), 7000, 0);
    T_NEAR(val(".5"), 0.5, 0);
    T_NEAR(val("1e-5"), 1e-5, 0);
    T_NEAR(val("-.729963786754"), -.729963786754, 0);
    T_NEAR(val("16939373.400"), 16939373.4, 0);
    T_NEAR(val("2E+3"), 2000, 0);
}

static void test_functions(void)
{
    T_NEAR(val("sin(0.5)"), sin(0.5), 0);
    T_NEAR(val("cos(0.5)"), cos(0.5), 0);
    T_NEAR(val("tan(0.5)"), tan(0.5), 0);
    T_NEAR(val("asin(0.5)"), asin(0.5), 0);
    T_NEAR(val("acos(0.5)"), acos(0.5), 0);
    T_NEAR(val("atan(2)"), atan(2), 0);
    T_NEAR(val("atan2(1, -1)"), atan2(1, -1), 0);
    T_NEAR(val("sqrt(2)"), sqrt(2), 0);
    T_NEAR(val("exp(1)"), exp(1), 0);
    T_NEAR(val("log(10)"), log(10), 0);
    T_NEAR(val("log10(1000)"), 3, 0);
    T_NEAR(val("abs(-3)"), 3, 0);
    T_NEAR(val("floor(-2.5)"), -3, 0);
    T_NEAR(val("ceil(2.1)"), 3, 0);
    T_NEAR(val("min(3, 1, 2)"), 1, 0);
    T_NEAR(val("max(3, 1, 2, 7, -1)"), 7, 0);
    T_NEAR(val("min(4,5)"), 4, 0);
    T_NEAR(val("pow(2, 10)"), 1024, 0);
    T_NEAR(val("hypot(3, 4)"), 5, 0);
    T_NEAR(val("SQRT(4)"), 2, 0);          /* function names ignore case */
    T_NEAR(val("pow(-8, 3)"), -512, 0);
    T_NEAR(val("max(1,2)*-min(1,2)"), -2, 0);
}

static void test_macros(void)
{
    T_NEAR(val("#define X 1+2\nX*3"), 9, 0);
    T_NEAR(val("#define X 1+2\n3*X"), 9, 0);
    T_NEAR(val("#define X 1+2\n-X"), -3, 0);
    T_NEAR(val("#define X 1+2\n2^X"), 8, 0);
    T_NEAR(val("#define X 1+2\n#define Y X*X\nY"), 9, 0);
    T_NEAR(val("#define PI 3.14159265358979\n#define DEG_to_RAD PI/180.\n"
               "#define psiR 67.0*DEG_to_RAD\ncos(psiR)"), cos(67.0 * DEG), 1e-15);
    T_NEAR(val("#define T 16939373.400 ; s\n#define E 16934400.000\n#define w 7.29211514647e-5\n"
               "w*(T - E)"), 7.29211514647e-5 * (16939373.400 - 16934400.000), 0);
    /* an operator inside a region that is not an expression stands in place */
    T_NEAR(val("#define TIMES3 *3\n2 TIMES3"), 6, 0);
    T_NEAR(val("#define ARGS 3, 4\nhypot(ARGS)"), 5, 0);
    T_NEAR(val("#define L (\n#define R )\nL 1+2 R*2"), 6, 0);
    T_NEAR(val("#define F sqrt\nF(16)"), 4, 0);
    T_NEAR(val("#define N -1\nN^2"), 1, 0);     /* (-1)^2: one operand */
    T_NEAR(val("#define E\n2 E + E 3"), 5, 0);  /* empty macros vanish */
    T_NEAR(val("#define LOW 0\n#define DAP_gain LOW\nDAP_gain"), 0, 0);
    /* a leading sign: the region is an operand, so `2 N` is two numbers */
    {
        const char *src = "#define N -1\nPos 2 N, 3";
        gms_diags *d = gms_diags_new();
        gms_pp *pp = gms_pp_new(d);
        gms_pp_open_string(pp, "t.sim", src, strlen(src));
        gms_scan *s;
        double v[3] = { 0, 0, 0 };
        T_OK(gms_pp_next(pp, &s) == 1);
        T_OK(gms_scan_keyword(s, "pos") == 1);
        T_OK(gms_scan_numbers(s, v, 3) == 1);
        T_NEAR(v[0], 2, 0); T_NEAR(v[1], -1, 0); T_NEAR(v[2], 3, 0);
        T_OK(gms_scan_at_end(s));
        gms_pp_free(pp); gms_diags_free(d);
    }
}

static void test_errors(void)
{
    T_OK(err("1/0", "1:2: division by zero"));
    T_OK(err("\n  2 * (3 / (1-1))", "2:10: division by zero"));
    T_OK(err("sqrt(-1)", "1:1: square root of a negative number"));
    T_OK(err("log(0)", "1:1: logarithm of zero"));
    T_OK(err("log10(-2)", "1:1: logarithm of a negative number"));
    T_OK(err("asin(2)", "1:1: argument of asin outside [-1, 1]"));
    T_OK(err("acos(-1.5)", "1:1: argument of acos outside [-1, 1]"));
    T_OK(err("exp(1000)", "1:1: result is not finite"));
    T_OK(err("1e300*1e300", "1:6: result is not finite"));
    T_OK(err("(-8)^0.5", "1:5: negative number to a non-integer power"));
    T_OK(err("0^-1", "1:2: division by zero"));
    T_OK(err("#define PI 3.14\n2*PJ", "2:3: undefined symbol 'PJ'; did you mean 'PI'?"));
    T_OK(err("2*zork", "1:3: undefined symbol 'zork'"));
    T_OK(err("1.2.3", "1:1: malformed number '1.2.3'"));
    T_OK(err("3 + 1e", "1:5: malformed number '1e'"));
    T_OK(err("1e999", "1:1: number out of range"));
    T_OK(err("atan2(1)", "1:1: 'atan2' takes 2 arguments, got 1"));
    T_OK(err("sin(1, 2)", "1:8: too many arguments to 'sin'"));
    T_OK(err("sin()", "1:1: 'sin' takes 1 argument, got 0"));
    T_OK(err("min(1)", "1:1: 'min' takes at least 2 arguments, got 1"));
    T_OK(err("sine(1)", "1:1: unknown function 'sine'; did you mean 'sin'?"));
    T_OK(err("sqrt 2", "1:1: function 'sqrt' needs its arguments"));
    T_OK(err("(1+2", "1:5: expected ')' at end of line"));
    T_OK(err("1+", "1:3: expected an expression at end of line"));
    T_OK(err("1+*2", "1:3: expected an expression before '*'"));
    T_OK(err("1 + \"s\"", "1:5: expected an expression, not a string"));
    T_OK(err("1 = 2", "1:3: unexpected '='; did you mean '=='?"));
    T_OK(err("\"Shuttle\".x + 1", "1:1: named quantity not allowed here"));
    T_OK(err("\"a\". + 1", "1:6: expected a field name after '.' before '+'"));
    T_OK(err("1 2", "1:3: unexpected '2' at end of command"));
    /* errors inside a macro are located at the use */
    T_OK(err("#define BAD 1/0\n\n   BAD", "3:4: division by zero"));
    T_OK(err("#define A (1\nA + 2", "2:6: expected ')' at end of line"));
}

static void test_nesting(void)
{
    /* 10^6 nested parentheses: a located error, no stack overflow */
    size_t n = 1000000;
    char *s = malloc(2 * n + 2);
    memset(s, '(', n); s[n] = '1'; memset(s + n + 1, ')', n); s[2 * n + 1] = 0;
    double v;
    T_OK(num(s, &v) == -1);
    T_OK(strncmp(first_msg, "1:1: line too long", 18) == 0);
    /* 10^5 (fits the line bound): the depth cap reports at the 257th level */
    n = 100000;
    memset(s, '(', n); s[n] = '1'; memset(s + n + 1, ')', n); s[2 * n + 1] = 0;
    T_OK(num(s, &v) == -1);
    T_CHECK(strcmp(first_msg, "1:257: expression nested too deeply (limit 256)") == 0, "%s", first_msg);
    /* the same with unary minus and power chains */
    memset(s, '-', n); s[n] = '1'; s[n + 1] = 0;
    T_OK(num(s, &v) == -1);
    T_OK(strstr(first_msg, "nested too deeply") != NULL);
    for (size_t i = 0; i < n; i++) { s[2 * i] = '2'; s[2 * i + 1] = '^'; }
    s[2 * n] = '1'; s[2 * n + 1] = 0;
    T_OK(num(s, &v) == -1);
    T_OK(strstr(first_msg, "nested too deeply") != NULL);
    /* 256 levels are fine */
    n = 255;
    memset(s, '(', n); s[n] = '1'; memset(s + n + 1, ')', n); s[2 * n + 1] = 0;
    T_NEAR(val(s), 1, 0);
    /* long flat expressions are not nesting */
    n = 100000;
    for (size_t i = 0; i < n; i++) { s[2 * i] = '1'; s[2 * i + 1] = '+'; }
    s[2 * n] = '1'; s[2 * n + 1] = 0;
    T_NEAR(val(s), (double)n + 1, 0);
    free(s);
}

/* ---- compiled expressions with named quantities ---- */
typedef struct world { double range, x, time; int calls; } world;

static const double *resolve(void *ctx, gms_scan *s, const gms_expr_ref *r)
{
    world *w = ctx;
    w->calls++;
    if (r->quoted && strcmp(r->name, "Shuttle Radar") == 0 && strcmp(r->field, "range") == 0) return &w->range;
    if (r->quoted && strcmp(r->name, "Shuttle") == 0 && strcmp(r->field, "x") == 0) return &w->x;
    if (!r->quoted && strcmp(r->name, "time") == 0 && !*r->field) return &w->time;
    if (r->quoted && strcmp(r->name, "Shuttle") == 0) {
        gms_scan_error(s, "body \"Shuttle\" has no quantity '%s'", r->field);
        return NULL;
    }
    return NULL;
}

static gms_expr *compile(const char *src, world *w, gms_diags **dd, gms_pp **ppp)
{
    gms_diags *d = gms_diags_new();
    gms_pp *pp = gms_pp_new(d);
    gms_pp_open_string(pp, "ev.sim", src, strlen(src));
    gms_scan *s;
    gms_expr *e = NULL;
    if (gms_pp_next(pp, &s) == 1) {
        gms_scan_keyword(s, "When");
        e = gms_scan_expr_compile(s, resolve, w);
        if (e && !gms_scan_at_end(s)) { gms_scan_expect_end(s); gms_expr_free(e); e = NULL; }
    }
    record(d);
    *dd = d; *ppp = pp;
    return e;
}

static void test_compiled(void)
{
    world w = { 5000, 1, 0, 0 };
    gms_diags *d; gms_pp *pp;
    gms_expr *e = compile("#define LIMIT 2*1000\n"
                          "When \"Shuttle Radar\".range < LIMIT && \"Shuttle\".x > 0", &w, &d, &pp);
    T_OK(e != NULL);
    T_OK(w.calls == 2);
    if (e) {
        T_OK(!gms_expr_is_const(e));
        T_OK(gms_expr_loc(e).line == 2 && gms_expr_loc(e).col == 6);
        T_NEAR(gms_expr_eval(e), 0, 0);
        w.range = 1500;
        T_NEAR(gms_expr_eval(e), 1, 0);
        w.x = -1;
        T_NEAR(gms_expr_eval(e), 0, 0);
        gms_expr_free(e);
    }
    gms_pp_free(pp); gms_diags_free(d);

    /* run-time domain error: reported by the checked evaluation */
    e = compile("When 100 / time > 2", &w, &d, &pp);
    T_OK(e != NULL);
    if (e) {
        double v; gms_loc l; const char *m;
        w.time = 10;
        T_OK(gms_expr_eval_checked(e, &v, &l, &m) == 0);
        T_NEAR(v, 1, 0);
        w.time = 0;
        T_OK(gms_expr_eval_checked(e, &v, &l, &m) == -1);
        T_OK(strcmp(m, "division by zero") == 0 && l.col == 10);
        T_OK(isnan(gms_expr_eval(e)));
        w.time = NAN;
        T_OK(gms_expr_eval_checked(e, &v, &l, &m) == -1);
        gms_expr_free(e);
    }
    gms_pp_free(pp); gms_diags_free(d);

    /* constants fold, and their errors are compile-time errors */
    e = compile("When 1 + 2*3", &w, &d, &pp);
    T_OK(e && gms_expr_is_const(e) && gms_expr_eval(e) == 7);
    gms_expr_free(e); gms_pp_free(pp); gms_diags_free(d);
    e = compile("When time > 1/0", &w, &d, &pp);
    T_OK(!e && strcmp(first_msg, "1:14: division by zero") == 0);
    gms_pp_free(pp); gms_diags_free(d);
    /* short circuit at run time */
    e = compile("When time != 0 && 1/time > 0.5", &w, &d, &pp);
    T_OK(e != NULL);
    if (e) {
        double v;
        w.time = 0;
        T_OK(gms_expr_eval_checked(e, &v, NULL, NULL) == 0 && v == 0);
        w.time = 1;
        T_OK(gms_expr_eval_checked(e, &v, NULL, NULL) == 0 && v == 1);
        gms_expr_free(e);
    }
    gms_pp_free(pp); gms_diags_free(d);
    e = compile("When time == 0 || 1/time > 0.5", &w, &d, &pp);
    if (e) {
        double v;
        w.time = 0;
        T_OK(gms_expr_eval_checked(e, &v, NULL, NULL) == 0 && v == 1);
        w.time = 4;
        T_OK(gms_expr_eval_checked(e, &v, NULL, NULL) == 0 && v == 0);
        gms_expr_free(e);
    } else T_OK(0);
    gms_pp_free(pp); gms_diags_free(d);

    /* resolver's own error, and the default message */
    e = compile("When \"Shuttle\".vz > 0", &w, &d, &pp);
    T_OK(!e && strcmp(first_msg, "1:6: body \"Shuttle\" has no quantity 'vz'") == 0);
    gms_pp_free(pp); gms_diags_free(d);
    e = compile("When  \"Station\".x > 0", &w, &d, &pp);
    T_OK(!e && strcmp(first_msg, "1:7: unknown named quantity \"Station\".x") == 0);
    gms_pp_free(pp); gms_diags_free(d);
    e = compile("When tme > 0", &w, &d, &pp);
    T_OK(!e && strcmp(first_msg, "1:6: undefined symbol 'tme'") == 0);
    gms_pp_free(pp); gms_diags_free(d);
    e = compile("When ", &w, &d, &pp);
    T_OK(!e && strncmp(first_msg, "1:5: expected an expression", 26) == 0);
    gms_pp_free(pp); gms_diags_free(d);

    /* gms_scan_number with a resolver installed: the value now */
    {
        const char *src = "x \"Shuttle\".x * 2, time";
        gms_diags *d2 = gms_diags_new();
        gms_pp *pp2 = gms_pp_new(d2);
        gms_pp_set_resolver(pp2, resolve, &w);
        gms_pp_open_string(pp2, "t.sim", src, strlen(src));
        gms_scan *s;
        double v[2];
        w.x = 21; w.time = 3;
        T_OK(gms_pp_next(pp2, &s) == 1);
        T_OK(gms_scan_keyword(s, "X") == 1);
        T_OK(gms_scan_numbers(s, v, 2) == 1);
        T_NEAR(v[0], 42, 0); T_NEAR(v[1], 3, 0);
        gms_pp_free(pp2); gms_diags_free(d2);
    }
}

static void test_scan_calls(void)
{
    const char *src = "Mass 7000. , CG 92.48 , 0. , 31.6 , \"orbiter vehicle\"\n"
                      "Pos 1, 2\n"
                      "Flag 1 < 2, 0\n";
    gms_diags *d = gms_diags_new();
    gms_pp *pp = gms_pp_new(d);
    gms_pp_open_string(pp, "t.sim", src, strlen(src));
    gms_scan *s;
    double m, cg[3], p[3];
    char buf[64];
    T_OK(gms_pp_next(pp, &s) == 1);
    T_OK(gms_scan_keyword(s, "MASS") == 1);
    T_OK(gms_scan_number(s, &m) == 1 && m == 7000);
    T_OK(gms_scan_keyword(s, "CG") == 1);
    T_OK(gms_scan_numbers(s, cg, 3) == 1);
    T_NEAR(cg[0], 92.48, 0); T_NEAR(cg[2], 31.6, 0);
    T_OK(gms_scan_number(s, &m) == 0);          /* a string is not a number */
    T_OK(gms_scan_string(s, buf, sizeof buf) == 1 && strcmp(buf, "orbiter vehicle") == 0);
    T_OK(gms_scan_expect_end(s) == 1);
    T_OK(gms_pp_next(pp, &s) == 1);
    T_OK(gms_scan_keyword(s, "Pos") == 1);
    T_OK(gms_scan_numbers(s, p, 3) == -1);
    record(d);
    T_CHECK(strcmp(first_msg, "2:9: expected 3 numbers, got 2") == 0, "%s", first_msg);
    T_OK(gms_pp_next(pp, &s) == 1);
    int b1, b2;
    T_OK(gms_scan_keyword(s, "flag") == 1);
    T_OK(gms_scan_bool(s, &b1) == 1 && gms_scan_bool(s, &b2) == 1 && b1 == 1 && b2 == 0);
    T_OK(gms_pp_next(pp, &s) == 0);
    gms_pp_free(pp); gms_diags_free(d);
}

int main(void)
{
    T_RUN(test_precedence);
    T_RUN(test_functions);
    T_RUN(test_macros);
    T_RUN(test_errors);
    T_RUN(test_nesting);
    T_RUN(test_compiled);
    T_RUN(test_scan_calls);
    T_END();
}
