/* Expressions (language.md, "Expressions"): a recursive-descent parser with
 * a depth cap that emits postfix code; constant sub-expressions are folded
 * as they are emitted (so init-time values are computed, and their errors
 * reported, during the parse).  What remains (references to named
 * quantities) is a gms_expr evaluated on a value stack at run time.
 *
 * Macro regions: a PP_MBEGIN..PP_MEND region that parses as a complete
 * expression is one operand, as if parenthesized ("#define X 1+2" then
 * "X*3" is 9); any other region is transparent (its tokens stand in place).
 * At an operator position a region starting with '+' or '-' that is a
 * complete expression also binds as an operand, so it ends the expression
 * before it ("#define N -1" then "2 N" is two numbers, 2 and -1). */
#include "pp_impl.h"
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

enum { OP_CONST, OP_REF, OP_NEG, OP_NOT, OP_BOOL, OP_ADD, OP_SUB, OP_MUL, OP_DIV,
       OP_POW, OP_LT, OP_LE, OP_GT, OP_GE, OP_EQ, OP_NE, OP_JF, OP_JT, OP_FN1, OP_FN2 };

typedef struct eop {
    unsigned char code, fn;
    int target;                             /* OP_JF / OP_JT */
    union { double v; const double *ref; } u;
    gms_loc loc;
} eop;

struct gms_expr { eop *ops; int n; double *stack; gms_loc loc; };

enum { F_SIN, F_COS, F_TAN, F_ASIN, F_ACOS, F_ATAN, F_SQRT, F_EXP, F_LOG, F_LOG10,
       F_ABS, F_FLOOR, F_CEIL, F_ATAN2, F_POW, F_HYPOT, F_MIN, F_MAX, F_COUNT };
/* nargs: 1, 2, or -2 = two or more */
static const struct { const char *name; int nargs; } funcs[F_COUNT] = {
    { "sin", 1 }, { "cos", 1 }, { "tan", 1 }, { "asin", 1 }, { "acos", 1 }, { "atan", 1 },
    { "sqrt", 1 }, { "exp", 1 }, { "log", 1 }, { "log10", 1 }, { "abs", 1 },
    { "floor", 1 }, { "ceil", 1 }, { "atan2", 2 }, { "pow", 2 }, { "hypot", 2 },
    { "min", -2 }, { "max", -2 }
};

enum { MAX_DEPTH = 256 };

/* ---- evaluation of one operation; msg is static text ---- */
static int apply(int code, int fn, double a, double b, double *r, const char **msg)
{
    double x = 0;
    switch (code) {
    case OP_NEG: x = -a; break;
    case OP_NOT: x = a == 0; break;
    case OP_BOOL: x = a != 0; break;
    case OP_ADD: x = a + b; break;
    case OP_SUB: x = a - b; break;
    case OP_MUL: x = a * b; break;
    case OP_DIV:
        if (b == 0) { *msg = "division by zero"; return -1; }
        x = a / b; break;
    case OP_LT: x = a < b; break;
    case OP_LE: x = a <= b; break;
    case OP_GT: x = a > b; break;
    case OP_GE: x = a >= b; break;
    case OP_EQ: x = a == b; break;
    case OP_NE: x = a != b; break;
    case OP_POW: fn = F_POW; /* fall through */
    case OP_FN2:
        switch (fn) {
        case F_ATAN2: x = atan2(a, b); break;
        case F_HYPOT: x = hypot(a, b); break;
        case F_MIN: x = a < b ? a : b; break;
        case F_MAX: x = a > b ? a : b; break;
        default:
            if (a == 0 && b < 0) { *msg = "division by zero (zero to a negative power)"; return -1; }
            if (a < 0 && b != floor(b)) { *msg = "negative number to a non-integer power"; return -1; }
            x = pow(a, b);
        }
        break;
    case OP_FN1:
        switch (fn) {
        case F_SIN: x = sin(a); break;
        case F_COS: x = cos(a); break;
        case F_TAN: x = tan(a); break;
        case F_ASIN: case F_ACOS:
            if (a < -1 || a > 1) {
                *msg = fn == F_ASIN ? "argument of asin outside [-1, 1]" : "argument of acos outside [-1, 1]";
                return -1;
            }
            x = fn == F_ASIN ? asin(a) : acos(a); break;
        case F_ATAN: x = atan(a); break;
        case F_SQRT:
            if (a < 0) { *msg = "square root of a negative number"; return -1; }
            x = sqrt(a); break;
        case F_EXP: x = exp(a); break;
        case F_LOG: case F_LOG10:
            if (a == 0) { *msg = "logarithm of zero"; return -1; }
            if (a < 0) { *msg = "logarithm of a negative number"; return -1; }
            x = fn == F_LOG ? log(a) : log10(a); break;
        case F_ABS: x = fabs(a); break;
        case F_FLOOR: x = floor(a); break;
        default: x = ceil(a); break;
        }
        break;
    default: break;
    }
    if (!isfinite(x)) { *msg = "result is not finite (overflow)"; return -1; }
    *r = x;
    return 0;
}

static int arity(int code)
{
    return code == OP_NEG || code == OP_NOT || code == OP_BOOL || code == OP_FN1 ? 1 : 2;
}

/* run postfix code; on error *bad = the failing op */
static int run(const eop *ops, int n, double *st, double *out, int *bad, const char **msg)
{
    int sp = 0;
    for (int pc = 0; pc < n; pc++) {
        const eop *o = &ops[pc];
        double a, b;
        switch (o->code) {
        case OP_CONST: st[sp++] = o->u.v; break;
        case OP_REF:
            a = *o->u.ref;
            if (!isfinite(a)) { *bad = pc; *msg = "value of a named quantity is not finite"; return -1; }
            st[sp++] = a; break;
        case OP_JF:
            a = st[--sp];
            if (a == 0) { st[sp++] = 0; pc = o->target - 1; }
            break;
        case OP_JT:
            a = st[--sp];
            if (a != 0) { st[sp++] = 1; pc = o->target - 1; }
            break;
        default:
            if (arity(o->code) == 1) { a = st[sp - 1]; b = 0; }
            else { b = st[--sp]; a = st[sp - 1]; }
            if (apply(o->code, o->fn, a, b, &st[sp - 1], msg)) { *bad = pc; return -1; }
        }
    }
    *out = st[0];
    return 0;
}

static int stack_need(const eop *ops, int n)
{
    int sp = 0, mx = 1;
    for (int i = 0; i < n; i++) {
        int c = ops[i].code;
        if (c == OP_CONST || c == OP_REF) sp++;
        else if (c == OP_JF || c == OP_JT || arity(c) == 2) sp--;
        if (sp > mx) mx = sp;
    }
    return mx;
}

/* ---- the parser ---- */
typedef struct ep {
    gms_scan *s; pp_tok *t;
    int pos, fence;
    int check, failed, depth;
    gms_expr_resolver res; void *rctx;
    eop *ops; int nops, cap;
    eop local[32];
} ep;

static void eerr(ep *p, gms_loc loc, const char *fmt, ...) GMS_PRINTF(3, 4);
static void eerr(ep *p, gms_loc loc, const char *fmt, ...)
{
    if (p->failed) return;
    p->failed = 1;
    if (p->check) return;
    va_list ap;
    va_start(ap, fmt);
    gms_diag_vadd(p->s->d, GMS_DIAG_ERROR, loc, fmt, ap);
    va_end(ap);
}

static int is_punct(const pp_tok *t, int op) { return t->kind == PP_PUNCT && t->op == op; }
static int is_marker(const pp_tok *t) { return t->kind == PP_MBEGIN || t->kind == PP_MEND; }

/* first non-marker index at or after i, or the fence */
static int sig(const ep *p, int i)
{
    while (i < p->fence && is_marker(&p->t[i])) i++;
    return i < p->fence ? i : p->fence;
}

static eop *emit(ep *p, int code, int fn, gms_loc loc)
{
    if (p->check || p->failed) return NULL;
    if (p->nops == p->cap) {
        int nc = p->cap * 2;
        eop *o = p->ops == p->local ? malloc((size_t)nc * sizeof *o)
                                    : realloc(p->ops, (size_t)nc * sizeof *o);
        if (!o) { gms_diags_oom(p->s->d); p->failed = 1; return NULL; }
        if (p->ops == p->local) memcpy(o, p->local, sizeof p->local);
        p->ops = o; p->cap = nc;
    }
    eop *o = &p->ops[p->nops++];
    memset(o, 0, sizeof *o);
    o->code = (unsigned char)code; o->fn = (unsigned char)fn; o->loc = loc;
    return o;
}

static void emit_const(ep *p, double v, gms_loc loc)
{
    eop *o = emit(p, OP_CONST, 0, loc);
    if (o) o->u.v = v;
}

/* emit an operation, folding it when its operands are constants */
static void emit_op(ep *p, int code, int fn, gms_loc loc)
{
    if (p->check || p->failed) return;
    int ar = arity(code), n = p->nops;
    if (n >= ar && p->ops[n - 1].code == OP_CONST && (ar == 1 || p->ops[n - 2].code == OP_CONST)) {
        double a = p->ops[n - ar].u.v, b = ar == 2 ? p->ops[n - 1].u.v : 0, r;
        const char *msg = "";
        if (apply(code, fn, a, b, &r, &msg)) { eerr(p, loc, "%s", msg); return; }
        p->nops = n - ar + 1;
        p->ops[p->nops - 1].u.v = r;
        return;
    }
    emit(p, code, fn, loc);
}

static void parse_level(ep *p, int lv);
static void parse_unary(ep *p);

/* does the region opened by the PP_MBEGIN at i parse as one complete
 * expression?  (syntax only; memoized in the token) */
static int region_ok(ep *p, int i)
{
    pp_tok *t = &p->t[i];
    if (t->memo) return t->memo == 1;
    int pos = p->pos, fence = p->fence, check = p->check, failed = p->failed;
    p->pos = i + 1; p->fence = t->u.match; p->check = 1; p->failed = 0;
    parse_level(p, 0);
    int ok = !p->failed && sig(p, p->pos) == p->fence;
    p->pos = pos; p->fence = fence; p->check = check; p->failed = failed;
    t->memo = ok ? 1 : 2;
    return ok;
}

/* index of the operator at an operator position, or -1 */
static int peek_op(ep *p, int *op)
{
    int i = p->pos;
    while (i < p->fence) {
        pp_tok *t = &p->t[i];
        if (t->kind == PP_MEND) { i++; continue; }
        if (t->kind == PP_MBEGIN) {
            int f = i + 1;
            while (f < t->u.match && is_marker(&p->t[f])) f++;
            if (f < t->u.match && (is_punct(&p->t[f], OPC_PLUS) || is_punct(&p->t[f], OPC_MINUS)) &&
                region_ok(p, i))
                return -1;
            i++;
            continue;
        }
        if (t->kind == PP_PUNCT) { *op = t->op; return i; }
        return -1;
    }
    return -1;
}

static int level_of(int op)
{
    switch (op) {
    case OPC_OR: return 0;
    case OPC_AND: return 1;
    case OPC_EQ: case OPC_NE: return 2;
    case OPC_LT: case OPC_LE: case OPC_GT: case OPC_GE: return 3;
    case OPC_PLUS: case OPC_MINUS: return 4;
    case OPC_STAR: case OPC_SLASH: return 5;
    default: return -1;
    }
}

static int code_of(int op)
{
    switch (op) {
    case OPC_EQ: return OP_EQ;
    case OPC_NE: return OP_NE;
    case OPC_LT: return OP_LT;
    case OPC_LE: return OP_LE;
    case OPC_GT: return OP_GT;
    case OPC_GE: return OP_GE;
    case OPC_PLUS: return OP_ADD;
    case OPC_MINUS: return OP_SUB;
    case OPC_STAR: return OP_MUL;
    default: return OP_DIV;
    }
}

static void parse_level(ep *p, int lv)
{
    if (lv == 6) { parse_unary(p); return; }
    int start = p->nops;
    parse_level(p, lv + 1);
    while (!p->failed) {
        int op = 0, i = peek_op(p, &op);
        if (i < 0 || level_of(op) != lv) break;
        p->pos = i + 1;
        gms_loc loc = p->t[i].loc;
        if (lv <= 1) {
            /* short circuit: left JF/JT right BOOL */
            int lconst = !p->check && p->nops == start + 1 && p->ops[start].code == OP_CONST;
            int j = p->nops;
            emit(p, lv == 1 ? OP_JF : OP_JT, 0, loc);
            parse_level(p, lv + 1);
            if (p->failed || p->check) continue;
            if (lconst && p->nops == j + 2 && p->ops[j + 1].code == OP_CONST) {
                double a = p->ops[start].u.v, b = p->ops[j + 1].u.v;
                p->ops[start].u.v = lv == 1 ? (a != 0 && b != 0) : (a != 0 || b != 0);
                p->nops = start + 1;
            } else {
                emit(p, OP_BOOL, 0, loc);
                if (!p->failed) p->ops[j].target = p->nops;
            }
        } else {
            parse_level(p, lv + 1);
            emit_op(p, code_of(op), 0, loc);
        }
    }
}

static void describe_unexpected(ep *p, int i, const char *what)
{
    pp_tok *t = &p->t[i];
    if (i >= p->fence || t->kind == PP_EOL) eerr(p, t->loc, "%s at end of line", what);
    else if (t->kind == PP_STR) eerr(p, t->loc, "%s, not a string", what);
    else eerr(p, t->loc, "%s before '%.*s'", what, t->len > 40 ? 40 : t->len, t->p);
}

static int find_func(const pp_tok *t)
{
    for (int f = 0; f < F_COUNT; f++) {
        size_t n = strlen(funcs[f].name);
        if ((size_t)t->len != n) continue;
        size_t k = 0;
        while (k < n) {
            int c = (unsigned char)t->p[k];
            if (c >= 'A' && c <= 'Z') c += 32;
            if (c != funcs[f].name[k]) break;
            k++;
        }
        if (k == n) return f;
    }
    return -1;
}

/* a symbol or a named quantity: IDENT or STRING, then ('.' IDENT)* */
static void parse_ref(ep *p, int i)
{
    pp_tok *t = &p->t[i];
    int k = i + 1, j, nfield = 0;
    size_t flen = 0;
    while ((j = sig(p, k)) < p->fence && is_punct(&p->t[j], OPC_DOT)) {
        int j2 = sig(p, j + 1);
        if (j2 >= p->fence || p->t[j2].kind != PP_IDENT) {
            describe_unexpected(p, j2, "expected a field name after '.'");
            return;
        }
        flen += (size_t)p->t[j2].len + 1; nfield++;
        k = j2 + 1;
    }
    p->pos = k;
    if (p->check) return;
    int quoted = t->kind == PP_STR;
    char small[128], *name;
    size_t nlen = quoted ? gms_tok_decode(t, NULL, 0) : (size_t)t->len;
    size_t need = nlen + 1 + flen + 1;
    name = need <= sizeof small ? small : malloc(need);
    if (!name) { gms_diags_oom(p->s->d); p->failed = 1; return; }
    if (quoted) gms_tok_decode(t, name, nlen + 1);
    else { memcpy(name, t->p, nlen); name[nlen] = 0; }
    char *field = name + nlen + 1;
    size_t fo = 0;
    for (int q = i + 1; q < k; q++) {
        if (p->t[q].kind != PP_IDENT) continue;
        if (fo) field[fo++] = '.';
        memcpy(field + fo, p->t[q].p, (size_t)p->t[q].len); fo += (size_t)p->t[q].len;
    }
    field[fo] = 0;
    int named = quoted || nfield > 0;
    if (!p->res) {
        if (named) eerr(p, t->loc, "named quantity not allowed here");
        else {
            const char *hint = gms_pp_nearest_symbol(p->s->pp, name);
            if (hint) eerr(p, t->loc, "undefined symbol '%s'; did you mean '%s'?", name, hint);
            else eerr(p, t->loc, "undefined symbol '%s'", name);
        }
    } else {
        gms_expr_ref ref = { name, quoted, field, t->loc };
        int save = p->s->pos, before = gms_diags_errors(p->s->d);
        p->s->pos = i;
        const double *v = p->res(p->rctx, p->s, &ref);
        p->s->pos = save;
        if (v) {
            eop *o = emit(p, OP_REF, 0, t->loc);
            if (o) o->u.ref = v;
        } else if (gms_diags_errors(p->s->d) != before) p->failed = 1;
        else if (named) {
            if (*field) eerr(p, t->loc, "unknown named quantity %s%s%s.%s", quoted ? "\"" : "", name,
                             quoted ? "\"" : "", field);
            else eerr(p, t->loc, "unknown named quantity \"%s\"", name);
        } else {
            const char *hint = gms_pp_nearest_symbol(p->s->pp, name);
            if (hint) eerr(p, t->loc, "undefined symbol '%s'; did you mean '%s'?", name, hint);
            else eerr(p, t->loc, "undefined symbol '%s'", name);
        }
    }
    if (name != small) free(name);
}

static void parse_call(ep *p, int i, int f, int lp)
{
    pp_tok *t = &p->t[i];
    int want = funcs[f].nargs, argc = 0;
    p->pos = lp + 1;
    int k = sig(p, p->pos);
    if (k < p->fence && is_punct(&p->t[k], OPC_RP)) p->pos = k + 1;
    else for (;;) {
        argc++;
        if (want > 0 && argc > want) {
            eerr(p, p->t[sig(p, p->pos)].loc, "too many arguments to '%s' (it takes %d)", funcs[f].name, want);
            return;
        }
        parse_level(p, 0);
        if (p->failed) return;
        if (want < 0 && argc >= 2) emit_op(p, OP_FN2, f, t->loc);
        k = sig(p, p->pos);
        if (k < p->fence && is_punct(&p->t[k], OPC_COMMA)) { p->pos = k + 1; continue; }
        if (k < p->fence && is_punct(&p->t[k], OPC_RP)) { p->pos = k + 1; break; }
        describe_unexpected(p, k, "expected ',' or ')' in the arguments");
        return;
    }
    if (want > 0 && argc != want) {
        eerr(p, t->loc, "'%s' takes %d argument%s, got %d", funcs[f].name, want, want > 1 ? "s" : "", argc);
        return;
    }
    if (want < 0 && argc < 2) {
        eerr(p, t->loc, "'%s' takes at least 2 arguments, got %d", funcs[f].name, argc);
        return;
    }
    if (want == 1) emit_op(p, OP_FN1, f, t->loc);
    else if (want == 2) emit_op(p, OP_FN2, f, t->loc);
}

static void parse_primary(ep *p)
{
    int i = p->pos;
    for (;;) {
        if (i >= p->fence) { describe_unexpected(p, p->fence, "expected an expression"); return; }
        pp_tok *t = &p->t[i];
        if (t->kind == PP_MEND) { i++; continue; }
        if (t->kind != PP_MBEGIN) break;
        if (!region_ok(p, i)) { i++; continue; }
        /* one operand, as if parenthesized */
        int fence = p->fence;
        p->fence = t->u.match; p->pos = i + 1;
        parse_level(p, 0);
        p->fence = fence; p->pos = t->u.match + 1;
        return;
    }
    pp_tok *t = &p->t[i];
    p->pos = i;
    switch (t->kind) {
    case PP_NUM:
        p->pos = i + 1;
        if (t->flags & TF_BAD) { p->failed = 1; return; }   /* already reported */
        emit_const(p, t->u.num, t->loc);
        return;
    case PP_PUNCT:
        if (t->op == OPC_LP) {
            p->pos = i + 1;
            parse_level(p, 0);
            if (p->failed) return;
            int k = sig(p, p->pos);
            if (k < p->fence && is_punct(&p->t[k], OPC_RP)) { p->pos = k + 1; return; }
            describe_unexpected(p, k, "expected ')'");
            if (!p->check) gms_diag_note_at(p->s->d, t->loc, "to match this '('");
            return;
        }
        describe_unexpected(p, i, "expected an expression");
        return;
    case PP_IDENT: {
        int k = sig(p, i + 1), f = find_func(t);
        if (k < p->fence && is_punct(&p->t[k], OPC_LP)) {
            if (f >= 0) { parse_call(p, i, f, k); return; }
            if (p->check) { p->failed = 1; return; }
            const char *names[F_COUNT];
            for (int q = 0; q < F_COUNT; q++) names[q] = funcs[q].name;
            char nm[64];
            snprintf(nm, sizeof nm, "%.*s", t->len > 60 ? 60 : t->len, t->p);
            const char *hint = gms_diag_nearest(nm, names, F_COUNT);
            if (hint) eerr(p, t->loc, "unknown function '%s'; did you mean '%s'?", nm, hint);
            else eerr(p, t->loc, "unknown function '%s'", nm);
            return;
        }
        if (f >= 0) { eerr(p, t->loc, "function '%s' needs its arguments in parentheses", funcs[f].name); return; }
        parse_ref(p, i);
        return;
    }
    case PP_STR: {
        int k = sig(p, i + 1);
        if (k < p->fence && is_punct(&p->t[k], OPC_DOT)) { parse_ref(p, i); return; }
        describe_unexpected(p, i, "expected an expression");
        return;
    }
    default:
        describe_unexpected(p, i, "expected an expression");
        return;
    }
}

static void parse_power(ep *p)
{
    parse_primary(p);
    if (p->failed) return;
    int op = 0, i = peek_op(p, &op);
    if (i >= 0 && op == OPC_CARET) {
        p->pos = i + 1;
        parse_unary(p);                      /* right-associative, may carry a sign */
        emit_op(p, OP_POW, 0, p->t[i].loc);
    }
}

static void parse_unary(ep *p)
{
    if (p->failed) return;
    int i = p->pos;
    while (i < p->fence) {
        pp_tok *t = &p->t[i];
        if (t->kind == PP_MEND) { i++; continue; }
        if (t->kind == PP_MBEGIN && !region_ok(p, i)) { i++; continue; }
        break;
    }
    if (p->depth >= MAX_DEPTH) {
        eerr(p, p->t[i].loc, "expression nested too deeply (limit %d)", MAX_DEPTH);
        return;
    }
    p->depth++;
    p->pos = i;
    pp_tok *t = &p->t[i];
    if (i < p->fence && t->kind == PP_PUNCT &&
        (t->op == OPC_MINUS || t->op == OPC_PLUS || t->op == OPC_NOT)) {
        p->pos = i + 1;
        parse_unary(p);
        if (t->op == OPC_MINUS) emit_op(p, OP_NEG, 0, t->loc);
        else if (t->op == OPC_NOT) emit_op(p, OP_NOT, 0, t->loc);
    } else parse_power(p);
    p->depth--;
}

/* ---- entry points ---- */
int gms_expr_parse(gms_scan *s, gms_expr_resolver res, void *rctx, gms_expr **out, double *val)
{
    int i = gms_scan_sig(s, s->pos);
    pp_tok *t = &s->t[i];
    int present = t->kind == PP_NUM || t->kind == PP_IDENT ||
        (t->kind == PP_PUNCT && (t->op == OPC_LP || t->op == OPC_MINUS || t->op == OPC_PLUS ||
                                 t->op == OPC_NOT));
    if (t->kind == PP_STR) {
        int k = gms_scan_sig(s, i + 1);
        present = is_punct(&s->t[k], OPC_DOT);
    }
    if (!present) return 0;
    ep P;
    memset(&P, 0, sizeof P);
    P.s = s; P.t = s->t; P.pos = s->pos; P.fence = s->n - 1;
    P.res = res; P.rctx = rctx;
    P.ops = P.local; P.cap = (int)(sizeof P.local / sizeof P.local[0]);
    parse_level(&P, 0);
    int r = P.failed ? -1 : 1;
    if (r > 0 && out) {
        gms_expr *e = malloc(sizeof *e);
        int need = stack_need(P.ops, P.nops);
        if (e) {
            e->ops = malloc((size_t)P.nops * sizeof *e->ops);
            e->stack = malloc((size_t)need * sizeof *e->stack);
            if (!e->ops || !e->stack) { free(e->ops); free(e->stack); free(e); e = NULL; }
        }
        if (!e) { gms_diags_oom(s->d); r = -1; }
        else {
            memcpy(e->ops, P.ops, (size_t)P.nops * sizeof *e->ops);
            e->n = P.nops; e->loc = t->loc;
            *out = e;
        }
    } else if (r > 0) {
        if (P.nops == 1 && P.ops[0].code == OP_CONST) *val = P.ops[0].u.v;
        else {
            int need = stack_need(P.ops, P.nops), bad = 0;
            double small[64], *st = need <= 64 ? small : malloc((size_t)need * sizeof *st);
            const char *msg = "";
            if (!st) { gms_diags_oom(s->d); r = -1; }
            else if (run(P.ops, P.nops, st, val, &bad, &msg)) {
                gms_diag_error_at(s->d, P.ops[bad].loc, "%s", msg);
                r = -1;
            }
            if (st && st != small) free(st);
        }
    }
    if (P.ops != P.local) free(P.ops);
    if (r > 0) {
        int k = P.pos - 1;
        while (k > 0 && is_marker(&s->t[k])) k--;
        s->prev = k;
        s->pos = P.pos;
    }
    return r;
}

double gms_expr_eval(const gms_expr *e)
{
    double v;
    if (gms_expr_eval_checked(e, &v, NULL, NULL)) return NAN;
    return v;
}

int gms_expr_eval_checked(const gms_expr *e, double *v, gms_loc *loc, const char **msg)
{
    int bad = 0;
    const char *m = "";
    if (run(e->ops, e->n, e->stack, v, &bad, &m)) {
        if (loc) *loc = e->ops[bad].loc;
        if (msg) *msg = m;
        return -1;
    }
    return 0;
}

int gms_expr_is_const(const gms_expr *e) { return e->n == 1 && e->ops[0].code == OP_CONST; }
gms_loc gms_expr_loc(const gms_expr *e) { return e->loc; }

void gms_expr_free(gms_expr *e)
{
    if (!e) return;
    free(e->ops); free(e->stack); free(e);
}
