/* The syntax scanner (paper, section 7, level 4): a cursor over one logical
 * command line.  Macro marker tokens are invisible here; only the
 * expression parser (expr.c) gives them meaning. */
#include "pp_impl.h"
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

int gms_scan_sig(const gms_scan *s, int i)
{
    while (i < s->n - 1 && (s->t[i].kind == PP_MBEGIN || s->t[i].kind == PP_MEND)) i++;
    return i;
}

/* the significant token under the cursor (markers before it are not
 * consumed: the expression parser needs them) */
static pp_tok *cur(gms_scan *s) { return &s->t[gms_scan_sig(s, s->pos)]; }

/* consume the significant token under the cursor */
static void take(gms_scan *s)
{
    int i = gms_scan_sig(s, s->pos);
    s->prev = i;
    s->pos = i < s->n - 1 ? i + 1 : i;
}

gms_diags *gms_scan_diags(gms_scan *s) { return s->d; }

int gms_scan_at_end(gms_scan *s) { return cur(s)->kind == PP_EOL; }

gms_loc gms_scan_loc(const gms_scan *s) { return s->t[gms_scan_sig(s, s->pos)].loc; }

gms_loc gms_scan_prev_loc(const gms_scan *s)
{
    return s->prev >= 0 ? s->t[s->prev].loc : s->t[gms_scan_sig(s, 0)].loc;
}

int gms_scan_tell(const gms_scan *s) { return s->pos; }

void gms_scan_seek(gms_scan *s, int mark)
{
    if (mark >= 0 && mark < s->n) s->pos = mark;
}

void gms_scan_set_resolver(gms_scan *s, gms_expr_resolver fn, void *ctx) { s->res = fn; s->rctx = ctx; }

static int word_eq(const pp_tok *t, const char *kw)
{
    size_t n = strlen(kw);
    if (t->kind != PP_IDENT || (size_t)t->len != n) return 0;
    for (size_t i = 0; i < n; i++) {
        int a = (unsigned char)t->p[i], b = (unsigned char)kw[i];
        if (a >= 'A' && a <= 'Z') a += 32;
        if (b >= 'A' && b <= 'Z') b += 32;
        if (a != b) return 0;
    }
    return 1;
}

int gms_scan_keyword(gms_scan *s, const char *kw)
{
    pp_tok *t = cur(s);
    if (word_eq(t, kw)) { take(s); return 1; }
    return 0;
}

int gms_scan_keyword_in(gms_scan *s, const char *const *kws, int n, int *which)
{
    pp_tok *t = cur(s);
    for (int i = 0; i < n; i++)
        if (word_eq(t, kws[i])) { if (which) *which = i; take(s); return 1; }
    return 0;
}

/* A name as written, before macro replacement: a parameter name such as
 * DAP_dband in `Set "Shuttle DAP" DAP_dband 1` may also be a #define. */
int gms_scan_name_raw(gms_scan *s, char *buf, size_t n)
{
    int i = s->pos;
    while (i < s->n - 1 && s->t[i].kind == PP_MEND) i++;
    const pp_tok *t = &s->t[i];
    if (t->kind == PP_MBEGIN) {
        size_t len = (size_t)t->len;
        if (len >= n) return gms_scan_error(s, "name too long (limit %zu characters)", n ? n - 1 : 0);
        memcpy(buf, t->p, len);
        buf[len] = 0;
        /* skip the whole expansion */
        int j = t->u.match;
        s->prev = i;
        s->pos = j < s->n - 1 ? j + 1 : j;
        return 1;
    }
    return gms_scan_ident(s, buf, n);
}

int gms_scan_ident(gms_scan *s, char *buf, size_t n)
{
    pp_tok *t = cur(s);
    if (t->kind != PP_IDENT) return 0;
    if ((size_t)t->len >= n)
        return gms_scan_error(s, "name too long (limit %zu characters)", n ? n - 1 : 0);
    memcpy(buf, t->p, (size_t)t->len); buf[t->len] = 0;
    take(s);
    return 1;
}

int gms_scan_string(gms_scan *s, char *buf, size_t n)
{
    pp_tok *t = cur(s);
    if (t->kind != PP_STR) return 0;
    if (gms_tok_decode(t, buf, n) >= n)
        return gms_scan_error(s, "string too long (limit %zu characters)", n ? n - 1 : 0);
    take(s);
    return 1;
}

int gms_scan_string_dup(gms_scan *s, char **out)
{
    pp_tok *t = cur(s);
    *out = NULL;
    if (t->kind != PP_STR) return 0;
    size_t len = gms_tok_decode(t, NULL, 0);
    char *b = malloc(len + 1);
    if (!b) { gms_diags_oom(s->d); return -1; }
    gms_tok_decode(t, b, len + 1);
    *out = b;
    take(s);
    return 1;
}

int gms_scan_comma(gms_scan *s)
{
    pp_tok *t = cur(s);
    if (t->kind == PP_PUNCT && t->op == OPC_COMMA) { take(s); return 1; }
    return 0;
}

int gms_scan_punct(gms_scan *s, const char *p)
{
    pp_tok *t = cur(s);
    if (t->kind == PP_PUNCT && strcmp(gms_opc_text(t->op), p) == 0) { take(s); return 1; }
    return 0;
}

int gms_scan_peek(const gms_scan *s)
{
    switch (s->t[gms_scan_sig(s, s->pos)].kind) {
    case PP_IDENT: return GMS_TOK_IDENT;
    case PP_STR: return GMS_TOK_STRING;
    case PP_NUM: return GMS_TOK_NUMBER;
    case PP_PUNCT: return GMS_TOK_PUNCT;
    default: return GMS_TOK_END;
    }
}

int gms_scan_expect_end(gms_scan *s)
{
    pp_tok *t = cur(s);
    if (t->kind == PP_EOL) return 1;
    int n = t->len > 40 ? 40 : t->len;
    return gms_scan_error(s, "unexpected %s'%.*s'%s at end of command",
                          t->kind == PP_STR ? "string " : "", n, t->p, n < t->len ? "..." : "");
}

int gms_scan_number(gms_scan *s, double *v)
{
    double x;
    int r = gms_expr_parse(s, s->res, s->rctx, NULL, &x);
    if (r <= 0) return r;
    *v = x;
    gms_scan_comma(s);
    return 1;
}

int gms_scan_numbers(gms_scan *s, double *v, int n)
{
    for (int i = 0; i < n; i++) {
        int r = gms_scan_number(s, &v[i]);
        if (r < 0) return -1;
        if (r == 0) {
            if (i == 0) return 0;
            return gms_scan_error(s, "expected %d numbers, got %d", n, i);
        }
    }
    return 1;
}

int gms_scan_bool(gms_scan *s, int *v)
{
    double x;
    int r = gms_scan_number(s, &x);
    if (r > 0) *v = x != 0;
    return r;
}

int gms_scan_expr(gms_scan *s, gms_expr_resolver fn, void *ctx, gms_expr **out)
{
    *out = NULL;
    int r = gms_expr_parse(s, fn, ctx, out, NULL);
    if (r > 0) gms_scan_comma(s);
    return r;
}

gms_expr *gms_scan_expr_compile(gms_scan *s, gms_expr_resolver fn, void *ctx)
{
    gms_expr *e = NULL;
    int r = gms_scan_expr(s, fn, ctx, &e);
    if (r == 0) gms_scan_error(s, "expected an expression");
    return r > 0 ? e : NULL;
}

int gms_scan_error(gms_scan *s, const char *fmt, ...)
{
    va_list ap; va_start(ap, fmt); gms_diag_vadd(s->d, GMS_DIAG_ERROR, gms_scan_loc(s), fmt, ap); va_end(ap);
    return -1;
}

void gms_scan_warn(gms_scan *s, const char *fmt, ...)
{
    va_list ap; va_start(ap, fmt); gms_diag_vadd(s->d, GMS_DIAG_WARNING, gms_scan_loc(s), fmt, ap); va_end(ap);
}

int gms_scan_error_at(gms_scan *s, gms_loc loc, const char *fmt, ...)
{
    va_list ap; va_start(ap, fmt); gms_diag_vadd(s->d, GMS_DIAG_ERROR, loc, fmt, ap); va_end(ap);
    return -1;
}
