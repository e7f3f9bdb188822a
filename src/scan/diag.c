/* Diagnostics: a list of located errors, warnings and notes, the source
 * texts they point into, and the include / macro chains of locations.
 * Rendering in compiler form happens only when the program asks. */
#include "pp_impl.h"
#include <stdarg.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

typedef struct diag_file {
    char *name;
    char *text; size_t len;
    int cline; size_t coff;     /* cached position for line look-up */
    int nerr;                   /* errors located in this file */
} diag_file;

typedef struct diag_chain {
    int kind; gms_loc at; char *name; int parent;
} diag_chain;

typedef struct diag_entry { int sev; gms_loc loc; char *msg; } diag_entry;

struct gms_diags {
    diag_entry *e; int ne, cape;
    int nerr, nwarn, max_err, stopped, oom, nstored_warn;
    diag_file *f; int nf, capf;           /* f[0] unused: file 0 = none */
    diag_chain *c; int nc, capc;          /* c[0] unused: chain 0 = none */
    int *ch; int chcap;                   /* hash of chain entries */
};

enum { MAX_STORED_WARNINGS = 500 };

/* the front end's growable arrays (pp_impl.h) */
int gms_scan_grow_(void **p, int *cap, int need, size_t elem)
{
    if (need <= *cap) return 0;
    int nc = *cap ? *cap : 8;
    while (nc < need) {
        if (nc > INT32_MAX / 2) return -1;
        nc *= 2;
    }
    void *q = realloc(*p, (size_t)nc * elem);
    if (!q) return -1;
    *p = q; *cap = nc;
    return 0;
}

gms_diags *gms_diags_new(void)
{
    gms_diags *d = calloc(1, sizeof *d);
    if (!d) return NULL;
    d->max_err = 50;
    d->nf = 1; d->nc = 1;
    if (gms_scan_grow_((void **)&d->f, &d->capf, 1, sizeof *d->f) ||
        gms_scan_grow_((void **)&d->c, &d->capc, 1, sizeof *d->c)) {
        free(d->f); free(d->c); free(d);
        return NULL;
    }
    memset(&d->f[0], 0, sizeof d->f[0]);
    memset(&d->c[0], 0, sizeof d->c[0]);
    return d;
}

void gms_diags_free(gms_diags *d)
{
    if (!d) return;
    for (int i = 0; i < d->ne; i++) free(d->e[i].msg);
    for (int i = 1; i < d->nf; i++) { free(d->f[i].name); free(d->f[i].text); }
    for (int i = 1; i < d->nc; i++) free(d->c[i].name);
    free(d->e); free(d->f); free(d->c); free(d->ch);
    free(d);
}

void gms_diags_oom(gms_diags *d) { if (d) { d->oom = 1; d->nerr++; } }

/* ---- files ---- */
int gms_diags_add_file(gms_diags *d, const char *name, char *text, size_t len)
{
    char *nm = malloc(strlen(name) + 1);
    if (!nm || gms_scan_grow_((void **)&d->f, &d->capf, d->nf + 1, sizeof *d->f)) {
        free(nm); free(text); gms_diags_oom(d);
        return -1;
    }
    strcpy(nm, name);
    diag_file *f = &d->f[d->nf];
    f->name = nm; f->text = text; f->len = len; f->cline = 1; f->coff = 0; f->nerr = 0;
    return d->nf++;
}

const char *gms_diags_file_text(const gms_diags *d, int file, size_t *len)
{
    if (file <= 0 || file >= d->nf) { if (len) *len = 0; return NULL; }
    if (len) *len = d->f[file].len;
    return d->f[file].text;
}

int gms_diags_file_errors(const gms_diags *d, int file)
{
    return file > 0 && file < d->nf ? d->f[file].nerr : 0;
}

const char *gms_diags_file_name(const gms_diags *d, int file)
{
    if (!d || file <= 0 || file >= d->nf) return "";
    return d->f[file].name;
}

/* ---- chains ---- */
static unsigned chain_hash(int kind, gms_loc at, int parent)
{
    unsigned h = 2166136261u;
    int v[6] = { kind, at.file, at.line, at.col, at.chain, parent };
    for (int i = 0; i < 6; i++) { h ^= (unsigned)v[i]; h *= 16777619u; }
    return h;
}

static int chain_eq(const diag_chain *c, int kind, gms_loc at, int parent)
{
    return c->kind == kind && c->at.file == at.file && c->at.line == at.line &&
           c->at.col == at.col && c->at.chain == at.chain && c->parent == parent;
}

static int chain_rehash(gms_diags *d, int cap)
{
    int *h = malloc((size_t)cap * sizeof *h);
    if (!h) return -1;
    for (int i = 0; i < cap; i++) h[i] = 0;
    for (int i = 1; i < d->nc; i++) {
        unsigned k = chain_hash(d->c[i].kind, d->c[i].at, d->c[i].parent) & (unsigned)(cap - 1);
        while (h[k]) k = (k + 1) & (unsigned)(cap - 1);
        h[k] = i;
    }
    free(d->ch); d->ch = h; d->chcap = cap;
    return 0;
}

int gms_diags_chain(gms_diags *d, int kind, gms_loc at, const char *name,
                    int namelen, int parent)
{
    if (kind == GMS_CHAIN_INCLUDE) parent = at.chain;
    if ((d->nc + 1) * 2 > d->chcap &&
        chain_rehash(d, d->chcap ? d->chcap * 2 : 64)) { gms_diags_oom(d); return 0; }
    unsigned m = (unsigned)(d->chcap - 1);
    unsigned k = chain_hash(kind, at, parent) & m;
    while (d->ch[k]) {
        if (chain_eq(&d->c[d->ch[k]], kind, at, parent)) return d->ch[k];
        k = (k + 1) & m;
    }
    if (gms_scan_grow_((void **)&d->c, &d->capc, d->nc + 1, sizeof *d->c)) { gms_diags_oom(d); return 0; }
    char *nm = NULL;
    if (name) {
        nm = malloc((size_t)namelen + 1);
        if (!nm) { gms_diags_oom(d); return 0; }
        memcpy(nm, name, (size_t)namelen); nm[namelen] = 0;
    }
    diag_chain *c = &d->c[d->nc];
    c->kind = kind; c->at = at; c->name = nm; c->parent = parent;
    d->ch[k] = d->nc;
    return d->nc++;
}

/* ---- recording ---- */
void gms_diag_vadd(gms_diags *d, int sev, gms_loc loc, const char *fmt, va_list ap)
{
    if (!d) return;
    if (sev == GMS_DIAG_ERROR) {
        d->nerr++;
        if (loc.file > 0 && loc.file < d->nf) d->f[loc.file].nerr++;
        if (d->stopped) return;
    } else if (sev == GMS_DIAG_WARNING) {
        d->nwarn++;
        if (d->stopped || ++d->nstored_warn > MAX_STORED_WARNINGS) return;
    } else if (d->stopped) return;
    va_list aq;
    va_copy(aq, ap);
    int n = vsnprintf(NULL, 0, fmt, aq);
    va_end(aq);
    if (n < 0) n = 0;
    char *msg = malloc((size_t)n + 1);
    if (!msg || gms_scan_grow_((void **)&d->e, &d->cape, d->ne + 2, sizeof *d->e)) {
        free(msg); d->oom = 1;
        return;
    }
    vsnprintf(msg, (size_t)n + 1, fmt, ap);
    d->e[d->ne].sev = sev; d->e[d->ne].loc = loc; d->e[d->ne].msg = msg;
    d->ne++;
    if (sev == GMS_DIAG_ERROR && d->nerr >= d->max_err) {
        static const char note[] = "too many errors; stopping";
        char *m2 = malloc(sizeof note);
        d->stopped = 1;
        if (!m2) { d->oom = 1; return; }
        memcpy(m2, note, sizeof note);
        gms_loc none = { 0, 0, 0, 0 };
        d->e[d->ne].sev = GMS_DIAG_NOTE; d->e[d->ne].loc = none; d->e[d->ne].msg = m2;
        d->ne++;
    }
}

void gms_diag_error_at(gms_diags *d, gms_loc loc, const char *fmt, ...)
{
    va_list ap; va_start(ap, fmt); gms_diag_vadd(d, GMS_DIAG_ERROR, loc, fmt, ap); va_end(ap);
}
void gms_diag_warn_at(gms_diags *d, gms_loc loc, const char *fmt, ...)
{
    va_list ap; va_start(ap, fmt); gms_diag_vadd(d, GMS_DIAG_WARNING, loc, fmt, ap); va_end(ap);
}
void gms_diag_note_at(gms_diags *d, gms_loc loc, const char *fmt, ...)
{
    va_list ap; va_start(ap, fmt); gms_diag_vadd(d, GMS_DIAG_NOTE, loc, fmt, ap); va_end(ap);
}

int gms_diags_errors(const gms_diags *d) { return d ? d->nerr : 0; }
int gms_diags_warnings(const gms_diags *d) { return d ? d->nwarn : 0; }
void gms_diags_set_max_errors(gms_diags *d, int n) { d->max_err = n < 1 ? 1 : n; }
int gms_diags_stopped(const gms_diags *d) { return d->stopped || d->oom; }
int gms_diags_count(const gms_diags *d) { return d->ne; }

int gms_diags_get(const gms_diags *d, int i, int *severity, gms_loc *loc, const char **msg)
{
    if (i < 0 || i >= d->ne) return 0;
    if (severity) *severity = d->e[i].sev;
    if (loc) *loc = d->e[i].loc;
    if (msg) *msg = d->e[i].msg;
    return 1;
}

/* ---- rendering ---- */
typedef struct sink { FILE *f; char *buf; size_t n, len; int err; } sink;

static void sput(sink *s, const char *p, size_t k)
{
    if (s->f) {
        if (k && fwrite(p, 1, k, s->f) != k) s->err = 1;
    } else {
        if (s->len < s->n) {
            size_t room = s->n - 1 - s->len;
            memcpy(s->buf + s->len, p, k < room ? k : room);
        }
        s->len += k;
    }
}

static void sprint(sink *s, const char *fmt, ...) GMS_PRINTF(2, 3);
static void sprint(sink *s, const char *fmt, ...)
{
    char small[512];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(small, sizeof small, fmt, ap);
    va_end(ap);
    if (n < 0) return;
    if ((size_t)n < sizeof small) { sput(s, small, (size_t)n); return; }
    char *big = malloc((size_t)n + 1);
    if (!big) { s->err = 1; return; }
    va_start(ap, fmt);
    vsnprintf(big, (size_t)n + 1, fmt, ap);
    va_end(ap);
    sput(s, big, (size_t)n);
    free(big);
}

/* start of line `line` of file f, or NULL */
static const char *find_line(diag_file *f, int line, size_t *llen)
{
    if (line < 1 || !f->text) return NULL;
    if (line < f->cline) { f->cline = 1; f->coff = 0; }
    size_t off = f->coff; int ln = f->cline;
    while (ln < line) {
        const char *nl = memchr(f->text + off, '\n', f->len - off);
        if (!nl) return NULL;
        off = (size_t)(nl - f->text) + 1; ln++;
    }
    f->cline = ln; f->coff = off;
    const char *p = f->text + off;
    const char *nl = memchr(p, '\n', f->len - off);
    size_t k = nl ? (size_t)(nl - p) : f->len - off;
    if (k && p[k - 1] == '\r') k--;
    *llen = k;
    return p;
}

/* Text from the input (source lines, names, file names) may hold any byte:
 * control characters, C1 controls, invalid UTF-8 and bidirectional
 * overrides are shown as \xNN so that nothing reaches the terminal as a
 * control sequence.  One character at p[i] (i < n): its bytes go to out
 * (room for 4 * 4), *w is its width in columns; returns the bytes consumed. */
static size_t clean_char(const char *p, size_t i, size_t n, int keep_tab, char *out,
                         size_t *olen, size_t *w)
{
    static const char hex[] = "0123456789ABCDEF";
    const unsigned char *u = (const unsigned char *)p + i;
    size_t avail = n - i, len = 0;
    unsigned cp = 0;
    if (u[0] < 0x80) {
        if ((u[0] >= 32 && u[0] != 127) || (u[0] == '\t' && keep_tab)) {
            out[0] = (char)u[0]; *olen = 1; *w = 1;
            return 1;
        }
    } else if (u[0] >= 0xC2 && u[0] <= 0xF4) {
        len = u[0] < 0xE0 ? 2 : u[0] < 0xF0 ? 3 : 4;
        cp = u[0] & (0x7Fu >> len);
        if (len > avail) len = 0;
        for (size_t k = 1; k < len; k++) {
            if ((u[k] & 0xC0) != 0x80) { len = 0; break; }
            cp = cp << 6 | (u[k] & 0x3Fu);
        }
        /* overlong forms, surrogates, beyond U+10FFFF; C1 controls, bidi controls */
        if (len && ((len == 3 && cp < 0x800) || (len == 4 && (cp < 0x10000 || cp > 0x10FFFF)) ||
                    (cp >= 0xD800 && cp <= 0xDFFF) || cp <= 0x9F || cp == 0x200E ||
                    cp == 0x200F || (cp >= 0x202A && cp <= 0x202E) || (cp >= 0x2066 && cp <= 0x2069)))
            len = 0;
        if (len) {
            memcpy(out, u, len); *olen = len; *w = 1;
            return len;
        }
    }
    /* escape the bytes of a rejected sequence together, so one character is one unit */
    size_t k = 1;
    if (u[0] >= 0xC2 && u[0] <= 0xF4) {
        size_t want = u[0] < 0xE0 ? 2 : u[0] < 0xF0 ? 3 : 4;
        while (k < want && k < avail && (u[k] & 0xC0) == 0x80) k++;
    }
    for (size_t j = 0; j < k; j++) {
        out[4 * j] = '\\'; out[4 * j + 1] = 'x';
        out[4 * j + 2] = hex[u[j] >> 4]; out[4 * j + 3] = hex[u[j] & 15];
    }
    *olen = 4 * k; *w = 4 * k;
    return k;
}

static void sput_clean(sink *s, const char *p, size_t n)
{
    char buf[256];
    size_t k = 0;
    for (size_t i = 0; i < n;) {
        size_t ol, w;
        if (k + 16 > sizeof buf) { sput(s, buf, k); k = 0; }
        i += clean_char(p, i, n, 0, buf + k, &ol, &w);
        k += ol;
    }
    sput(s, buf, k);
}

static void sput_cleans(sink *s, const char *p) { sput_clean(s, p, strlen(p)); }

static void render_source(sink *s, gms_diags *d, gms_loc loc)
{
    size_t len;
    const char *p = find_line(&d->f[loc.file], loc.line, &len);
    if (!p) return;
    size_t col = loc.col > 0 ? (size_t)loc.col - 1 : 0;
    if (col > len) col = len;
    /* long lines: a window around the column */
    size_t a = 0, b = len;
    enum { WIN = 160, BEFORE = 80 };
    if (len > WIN) {
        a = col > BEFORE ? col - BEFORE : 0;
        b = a + WIN < len ? a + WIN : len;
    }
    /* the quoted line and the caret line, character by character, so the
     * caret stays under its column when characters are escaped */
    char buf[4 * (WIN + 4) + 16], cbuf[4 * (WIN + 4) + 16];
    size_t k = 0, ck = 0, i = a;
    if (a > 0) { memcpy(buf, "...", 3); k = 3; memcpy(cbuf, "   ", 3); ck = 3; }
    while (i < b) {
        size_t ol, w, at = i;
        i += clean_char(p, i, len, 1, buf + k, &ol, &w);
        k += ol;
        if (at < col) {
            if (ol == 1 && buf[k - 1] == '\t') cbuf[ck++] = '\t';
            else for (size_t j = 0; j < w; j++) cbuf[ck++] = ' ';
        }
    }
    if (b < len) { memcpy(buf + k, "...", 3); k += 3; }
    buf[k++] = '\n';
    sput(s, buf, k);
    cbuf[ck++] = '^'; cbuf[ck++] = '\n';
    sput(s, cbuf, ck);
}

static const char *sev_name(int sev)
{
    return sev == GMS_DIAG_ERROR ? "error" : sev == GMS_DIAG_WARNING ? "warning" : "note";
}

static void render_entry(sink *s, gms_diags *d, const diag_entry *e)
{
    gms_loc loc = e->loc;
    if (loc.file <= 0 || loc.file >= d->nf) {
        sprint(s, "gms: %s: ", sev_name(e->sev));
        sput_cleans(s, e->msg);
        sput(s, "\n", 1);
        return;
    }
    sput_cleans(s, d->f[loc.file].name);
    sprint(s, ":%d:%d: %s: ", loc.line, loc.col, sev_name(e->sev));
    sput_cleans(s, e->msg);
    sput(s, "\n", 1);
    render_source(s, d, loc);
    int c = loc.chain, guard = 0;
    while (c > 0 && c < d->nc && guard++ < 1000) {
        const diag_chain *ch = &d->c[c];
        const char *fn = gms_diags_file_name(d, ch->at.file);
        if (ch->kind == GMS_CHAIN_MACRO) {
            sput_cleans(s, "  in expansion of macro ");
            sput_cleans(s, ch->name ? ch->name : "?");
            sput_cleans(s, " defined at ");
            sput_cleans(s, fn);
            sprint(s, ":%d:%d\n", ch->at.line, ch->at.col);
        } else {
            sput_cleans(s, "  included from ");
            sput_cleans(s, fn);
            sprint(s, ":%d\n", ch->at.line);
        }
        c = ch->parent;
    }
}

static void render_all(sink *s, gms_diags *d)
{
    for (int i = 0; i < d->ne; i++) render_entry(s, d, &d->e[i]);
    if (d->oom) sprint(s, "gms: error: out of memory\n");
}

int gms_diags_render(gms_diags *d, FILE *f)
{
    sink s = { f, NULL, 0, 0, 0 };
    render_all(&s, d);
    if (fflush(f)) s.err = 1;
    return s.err ? -1 : 0;
}

int gms_diags_render_one(gms_diags *d, int i, FILE *f)
{
    if (i < 0 || i >= d->ne) return -1;
    sink s = { f, NULL, 0, 0, 0 };
    render_entry(&s, d, &d->e[i]);
    return s.err ? -1 : 0;
}

size_t gms_diags_render_str(gms_diags *d, char *buf, size_t n)
{
    sink s = { NULL, buf, n, 0, 0 };
    render_all(&s, d);
    if (n) buf[s.len < n ? s.len : n - 1] = 0;
    return s.len;
}

/* ---- did you mean ---- */
static int lower(int c) { return c >= 'A' && c <= 'Z' ? c + 32 : c; }

int gms_ascii_casecmp(const char *a, const char *b)
{
    for (;; a++, b++) {
        int x = lower((unsigned char)*a), y = lower((unsigned char)*b);
        if (x != y) return x - y;
        if (!x) return 0;
    }
}

