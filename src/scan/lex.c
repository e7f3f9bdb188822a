/* Lexer: one logical line at a time (language.md, "Lexical rules").
 * ';' starts a comment (not inside a string); after the comment is removed
 * a trailing '\' joins the next physical line; '#' first is a directive. */
#include "pp_impl.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

int gms_toks_push(pp_toks *t, const pp_tok *tok)
{
    if (t->n == t->cap) {
        int nc = t->cap ? t->cap * 2 : 64;
        if (nc < t->cap) return -1;
        pp_tok *v = realloc(t->v, (size_t)nc * sizeof *v);
        if (!v) return -1;
        t->v = v; t->cap = nc;
    }
    t->v[t->n++] = *tok;
    return 0;
}

void gms_toks_free(pp_toks *t) { free(t->v); t->v = NULL; t->n = t->cap = 0; }

size_t gms_tok_decode(const pp_tok *t, char *buf, size_t n)
{
    /* spelling is "..." (or "... up to the line end when unterminated) */
    const char *p = t->p + 1, *e = t->p + t->len;
    if (e > p && e[-1] == '"' && !(t->flags & TF_BAD)) e--;
    size_t k = 0;
    while (p < e) {
        char c = *p++;
        if (c == '\\' && p < e) {
            c = *p++;
            if (c == 'n') c = '\n';
            else if (c == 't') c = '\t';
        }
        if (k + 1 < n) buf[k] = c;
        k++;
    }
    if (n) buf[k < n ? k : n - 1] = 0;
    return k;
}

const char *gms_opc_text(int op)
{
    static const char *const s[] = { "", ",", "(", ")", "+", "-", "*", "/", "^",
        "!", "<", "<=", ">", ">=", "==", "!=", "&&", "||", "." };
    return op >= 0 && op <= OPC_DOT ? s[op] : "?";
}

static int is_ident0(int c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }
static int is_digit(int c) { return c >= '0' && c <= '9'; }
static int is_ident1(int c) { return is_ident0(c) || is_digit(c); }
static int is_blank(int c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

/* C floating syntax, decimal: digits [. digits] [e [+-] digits], at least one
 * mantissa digit; the whole span must match */
static int valid_number(const char *p, size_t n)
{
    size_t i = 0, dig = 0;
    while (i < n && is_digit((unsigned char)p[i])) { i++; dig++; }
    if (i < n && p[i] == '.') {
        i++;
        while (i < n && is_digit((unsigned char)p[i])) { i++; dig++; }
    }
    if (!dig) return 0;
    if (i < n && (p[i] == 'e' || p[i] == 'E')) {
        i++;
        if (i < n && (p[i] == '+' || p[i] == '-')) i++;
        size_t ed = 0;
        while (i < n && is_digit((unsigned char)p[i])) { i++; ed++; }
        if (!ed) return 0;
    }
    return i == n;
}

typedef struct lexer {
    gms_src *src; gms_diags *d; const gms_pp_limits *lim;
    pp_toks *out; gms_lexed *info; int quiet;
    size_t ls; int lineno;      /* current physical line start and number */
    int full;                   /* token limit reported */
    int oom;
} lexer;

static gms_loc lloc(const lexer *L, size_t i)
{
    gms_loc l = { L->src->file, L->lineno, (int)(i - L->ls + 1), L->src->chain };
    return l;
}

static void lerr(lexer *L, size_t i, const char *fmt, ...) GMS_PRINTF(3, 4);
static void lerr(lexer *L, size_t i, const char *fmt, ...)
{
    /* one error per line: the line is not delivered anyway, and a line of
     * foreign text (an included /etc/passwd) would otherwise be quoted
     * once per bad character */
    int first = !L->info->bad;
    L->info->bad = 1;
    if (L->quiet || !first) return;
    va_list ap;
    va_start(ap, fmt);
    gms_diag_vadd(L->d, GMS_DIAG_ERROR, lloc(L, i), fmt, ap);
    va_end(ap);
}

static void push(lexer *L, pp_tok *t)
{
    if (L->out->n >= L->lim->max_tokens) {
        if (!L->full)
            lerr(L, (size_t)(t->p - L->src->text),
                 "too many tokens on one line (limit %d)", L->lim->max_tokens);
        L->full = 1;
        return;
    }
    if (gms_toks_push(L->out, t)) L->oom = 1;
    L->info->end = t->loc; L->info->end.col += t->len;
}

/* Whether the physical line p[i, e) ends in a continuation: its last
 * character outside strings and before a comment is '\' (the rule the
 * tokenizer below applies, without making tokens). */
static int continues(const char *p, size_t i, size_t e)
{
    int cont = 0;
    while (i < e) {
        unsigned char c = (unsigned char)p[i];
        if (c == ';') break;
        if (is_blank(c)) { i++; continue; }
        cont = c == '\\';
        if (c == '"') {
            for (i++; i < e && p[i] != '"'; i++)
                if (p[i] == '\\') i++;
        }
        i++;
    }
    return cont;
}

int gms_lex_line(gms_src *src, gms_diags *d, const gms_pp_limits *lim,
                 pp_toks *out, gms_lexed *info, int quiet)
{
    const char *text = src->text;
    size_t len = src->len;
    lexer L = { src, d, lim, out, info, quiet, 0, 0, 0, 0 };
    out->n = 0;
    info->directive = 0; info->bad = 0;
    if (src->pos >= len) return 0;
    size_t total = 0;
    int first = 1;
    for (;;) {
        /* one physical line [ls, le) */
        size_t ls = src->pos;
        const char *nl = memchr(text + ls, '\n', len - ls);
        size_t le = nl ? (size_t)(nl - text) : len;
        L.ls = ls; L.lineno = src->line;
        src->pos = nl ? le + 1 : len;
        src->line++;
        if (first) { info->start = lloc(&L, ls); info->end = info->start; }
        total += le - ls;
        if (total > lim->max_line) {
            lerr(&L, ls, "line too long (more than %zu characters)", lim->max_line);
            out->n = 0; info->directive = 0;
            /* the rest of the logical line goes with it: its continuation
             * lines are not read as new lines (one error, not one per piece) */
            while (continues(text, ls, le) && src->pos < len) {
                ls = src->pos;
                nl = memchr(text + ls, '\n', len - ls);
                le = nl ? (size_t)(nl - text) : len;
                src->pos = nl ? le + 1 : len;
                src->line++;
            }
            return 1;
        }
        size_t i = ls;
        int space = 1, cont = 0;
        if (first) {
            while (i < le && is_blank((unsigned char)text[i])) i++;
            info->start = lloc(&L, i); info->end = info->start;
            if (i < le && text[i] == '#') { info->directive = 1; i++; }
            first = 0;
        }
        while (i < le) {
            unsigned char c = (unsigned char)text[i];
            if (is_blank(c)) { i++; space = 1; continue; }
            if (c == ';') break;
            pp_tok t;
            memset(&t, 0, sizeof t);
            t.p = text + i; t.loc = lloc(&L, i);
            t.flags = space ? TF_SPACE : 0;
            space = 0;
            if (c == '\\') {
                size_t j = i + 1;
                while (j < le && is_blank((unsigned char)text[j])) j++;
                if (j == le || text[j] == ';') { cont = 1; break; }
                lerr(&L, i, "stray '\\' (a line continuation must end the line)");
                i++;
                continue;
            }
            if (is_ident0(c)) {
                size_t j = i + 1;
                while (j < le && is_ident1((unsigned char)text[j])) j++;
                t.kind = PP_IDENT; t.len = (int)(j - i);
                push(&L, &t); i = j;
                continue;
            }
            if (is_digit(c) || (c == '.' && i + 1 < le && is_digit((unsigned char)text[i + 1]))) {
                size_t j = i + 1;
                while (j < le) {
                    unsigned char e = (unsigned char)text[j];
                    if (is_ident1(e) || e == '.') j++;
                    else if ((e == '+' || e == '-') && (text[j - 1] == 'e' || text[j - 1] == 'E')) j++;
                    else break;
                }
                t.kind = PP_NUM; t.len = (int)(j - i);
                if (!valid_number(text + i, j - i)) {
                    lerr(&L, i, "malformed number '%.*s'", t.len > 40 ? 40 : t.len, text + i);
                    t.flags |= TF_BAD;
                } else {
                    char small[64], *buf = small;
                    if (j - i >= sizeof small && !(buf = malloc(j - i + 1))) { L.oom = 1; break; }
                    memcpy(buf, text + i, j - i); buf[j - i] = 0;
                    t.u.num = strtod(buf, NULL);
                    if (buf != small) free(buf);
                    if (!isfinite(t.u.num)) {
                        lerr(&L, i, "number out of range '%.*s'", t.len > 40 ? 40 : t.len, text + i);
                        t.flags |= TF_BAD; t.u.num = 0;
                    }
                }
                push(&L, &t); i = j;
                continue;
            }
            if (c == '"') {
                size_t j = i + 1;
                int ok = 0;
                while (j < le) {
                    if (text[j] == '"') { ok = 1; j++; break; }
                    if (text[j] == '\\') {
                        t.flags |= TF_ESC;
                        if (j + 1 >= le) { j++; break; }
                        char e = text[j + 1];
                        if (e != '"' && e != '\\' && e != 'n' && e != 't')
                            lerr(&L, j, "unknown escape sequence '\\%c' in string "
                                 "(use \\\\ for a backslash)",
                                 (unsigned char)e >= 32 && (unsigned char)e < 127 ? e : '?');
                        j += 2;
                        continue;
                    }
                    j++;
                }
                t.kind = PP_STR; t.len = (int)(j - i);
                if (!ok) { lerr(&L, i, "unterminated string"); t.flags |= TF_BAD; }
                push(&L, &t); i = j;
                continue;
            }
            /* punctuation */
            int op = OPC_NONE, n = 1;
            char c2 = i + 1 < le ? text[i + 1] : 0;
            switch (c) {
            case ',': op = OPC_COMMA; break;
            case '(': op = OPC_LP; break;
            case ')': op = OPC_RP; break;
            case '+': op = OPC_PLUS; break;
            case '-': op = OPC_MINUS; break;
            case '*': op = OPC_STAR; break;
            case '/': op = OPC_SLASH; break;
            case '^': op = OPC_CARET; break;
            case '.': op = OPC_DOT; break;
            case '!': if (c2 == '=') { op = OPC_NE; n = 2; } else op = OPC_NOT; break;
            case '<': if (c2 == '=') { op = OPC_LE; n = 2; } else op = OPC_LT; break;
            case '>': if (c2 == '=') { op = OPC_GE; n = 2; } else op = OPC_GT; break;
            case '=': if (c2 == '=') { op = OPC_EQ; n = 2; } break;
            case '&': if (c2 == '&') { op = OPC_AND; n = 2; } break;
            case '|': if (c2 == '|') { op = OPC_OR; n = 2; } break;
            default: break;
            }
            if (op == OPC_NONE) {
                if (c == '=') lerr(&L, i, "unexpected '='; did you mean '=='?");
                else if (c == '&') lerr(&L, i, "unexpected '&'; did you mean '&&'?");
                else if (c == '|') lerr(&L, i, "unexpected '|'; did you mean '||'?");
                else if (c >= 33 && c < 127) lerr(&L, i, "unexpected character '%c'", c);
                else lerr(&L, i, "unexpected character (byte 0x%02X)", c);
                i++;
                if (c >= 0xC0) while (i < le && ((unsigned char)text[i] & 0xC0) == 0x80) i++;
                continue;
            }
            t.kind = PP_PUNCT; t.op = (unsigned char)op; t.len = n;
            push(&L, &t); i += (size_t)n;
        }
        if (L.oom) return -1;
        if (!cont || src->pos >= len) break;
    }
    return 1;
}
