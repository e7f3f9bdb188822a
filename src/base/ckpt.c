/* Checkpoint files: writer into a growable buffer, checking reader over a
 * buffer.  The format is described in include/gms/ckpt.h.  libc only. */
#include "gms/ckpt.h"
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const uint8_t MAGIC[8] = {0x89, 'G', 'M', 'S', 'C', 'K', '\r', '\n'};
enum {
    PREAMBLE = 20,              /* magic, version, length */
    HEADER_FIXED = 72,          /* preamble, hash, step, time, meta count */
    TRAILER = GMS_HASH_SIZE,
    SECTION_HEAD = 17,          /* kind, tag, version, length */
    MAX_META = 4096,            /* bounds the reader's duplicate-key check */
    ERRN = 400
};

static void le_put(uint8_t *p, uint64_t v, int n)
{
    for (int i = 0; i < n; i++) p[i] = (uint8_t)(v >> (8 * i));
}

static uint64_t le_get(const uint8_t *p, int n)
{
    uint64_t v = 0;
    for (int i = n - 1; i >= 0; i--) v = v << 8 | p[i];
    return v;
}

static const char *kind_name(int k)
{
    switch (k) {
    case GMS_CKPT_U8: return "u8";
    case GMS_CKPT_I32: return "i32";
    case GMS_CKPT_U32: return "u32";
    case GMS_CKPT_I64: return "i64";
    case GMS_CKPT_U64: return "u64";
    case GMS_CKPT_F64: return "f64";
    case GMS_CKPT_I32S: return "i32 array";
    case GMS_CKPT_I64S: return "i64 array";
    case GMS_CKPT_U64S: return "u64 array";
    case GMS_CKPT_F64S: return "f64 array";
    case GMS_CKPT_BYTES: return "byte string";
    case GMS_CKPT_STR: return "string";
    case GMS_CKPT_SECTION: return "section";
    default: return NULL;
    }
}

/* bytes of a scalar, or of one element of an array/string; 0 if not one */
static int elem_width(int k)
{
    switch (k) {
    case GMS_CKPT_U8: case GMS_CKPT_BYTES: case GMS_CKPT_STR: return 1;
    case GMS_CKPT_I32: case GMS_CKPT_U32: case GMS_CKPT_I32S: return 4;
    case GMS_CKPT_I64: case GMS_CKPT_U64: case GMS_CKPT_F64:
    case GMS_CKPT_I64S: case GMS_CKPT_U64S: case GMS_CKPT_F64S: return 8;
    default: return 0;
    }
}

static int is_scalar(int k) { return k >= GMS_CKPT_U8 && k <= GMS_CKPT_F64; }

static int tag_chars_ok(const uint8_t *t)
{
    for (int i = 0; i < 4; i++)
        if (t[i] < 0x20 || t[i] > 0x7e) return 0;
    return 1;
}

static int tag_ok(const char *tag)
{
    if (!tag) return 0;
    for (int i = 0; i < 4; i++)
        if (!tag[i]) return 0;
    return tag[4] == '\0' && tag_chars_ok((const uint8_t *)tag);
}

static char *dup_str(const char *s)
{
    size_t n = strlen(s) + 1;
    char *p = malloc(n);
    if (p) memcpy(p, s, n);
    return p;
}

/* ------------------------------------------------------------- writer */

struct meta { char *key, *value; };

struct gms_ckpt_writer {
    uint8_t *buf;       /* the body while writing; the whole file once finished */
    size_t len, cap;
    size_t open[GMS_CKPT_MAX_DEPTH];   /* offset of each open section's length */
    char tag[GMS_CKPT_MAX_DEPTH][5];
    int depth;
    gms_ckpt_header hdr;
    struct meta *meta;
    size_t nmeta, meta_cap;
    int finished, failed;
    char err[ERRN];
};

static int wfail(gms_ckpt_writer *w, const char *fmt, ...)
{
    if (!w->failed) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(w->err, sizeof w->err, fmt, ap);
        va_end(ap);
        w->failed = 1;
    }
    return -1;
}

static int wready(gms_ckpt_writer *w)
{
    if (!w || w->failed) return -1;
    if (w->finished) return wfail(w, "the checkpoint is finished: no more items");
    return 0;
}

/* room for n more bytes */
static int wgrow(gms_ckpt_writer *w, size_t n)
{
    if (n > SIZE_MAX - w->len) return wfail(w, "checkpoint larger than memory can hold");
    size_t need = w->len + n;
    if (need <= w->cap) return 0;
    size_t cap = w->cap ? w->cap : 4096;
    while (cap < need) cap = cap > SIZE_MAX / 2 ? need : cap * 2;
    uint8_t *p = realloc(w->buf, cap);
    if (!p) return wfail(w, "out of memory (checkpoint of %zu bytes)", need);
    w->buf = p;
    w->cap = cap;
    return 0;
}

gms_ckpt_writer *gms_ckpt_writer_new(void)
{
    return calloc(1, sizeof(gms_ckpt_writer));
}

static void free_meta(gms_ckpt_writer *w)
{
    for (size_t i = 0; i < w->nmeta; i++) {
        free(w->meta[i].key);
        free(w->meta[i].value);
    }
    w->nmeta = 0;
}

void gms_ckpt_writer_free(gms_ckpt_writer *w)
{
    if (!w) return;
    free_meta(w);
    free(w->meta);
    free(w->buf);
    free(w);
}

void gms_ckpt_writer_reset(gms_ckpt_writer *w)
{
    if (!w) return;
    free_meta(w);
    w->len = 0;
    w->depth = 0;
    memset(&w->hdr, 0, sizeof w->hdr);
    w->finished = w->failed = 0;
    w->err[0] = '\0';
}

gms_ckpt_header *gms_ckpt_writer_header(gms_ckpt_writer *w) { return w ? &w->hdr : NULL; }

const char *gms_ckpt_writer_error(const gms_ckpt_writer *w)
{
    if (!w) return "no checkpoint writer (out of memory)";
    return w->failed ? w->err : NULL;
}

int gms_ckpt_writer_set_meta(gms_ckpt_writer *w, const char *key, const char *value)
{
    if (wready(w)) return -1;
    if (!key || !*key || !value) return wfail(w, "metadata needs a non-empty key and a value");
    for (size_t i = 0; i < w->nmeta; i++)
        if (!strcmp(w->meta[i].key, key)) {
            char *v = dup_str(value);
            if (!v) return wfail(w, "out of memory");
            free(w->meta[i].value);
            w->meta[i].value = v;
            return 0;
        }
    if (w->nmeta >= MAX_META) return wfail(w, "more than %d metadata entries", MAX_META);
    if (w->nmeta == w->meta_cap) {
        size_t cap = w->meta_cap ? 2 * w->meta_cap : 8;
        struct meta *m = realloc(w->meta, cap * sizeof *m);
        if (!m) return wfail(w, "out of memory");
        w->meta = m;
        w->meta_cap = cap;
    }
    char *k = dup_str(key), *v = dup_str(value);
    if (!k || !v) {
        free(k);
        free(v);
        return wfail(w, "out of memory");
    }
    w->meta[w->nmeta].key = k;
    w->meta[w->nmeta].value = v;
    w->nmeta++;
    return 0;
}

static int wscalar(gms_ckpt_writer *w, int kind, uint64_t bits)
{
    int width = elem_width(kind);
    if (wready(w) || wgrow(w, 1 + (size_t)width)) return -1;
    w->buf[w->len] = (uint8_t)kind;
    le_put(w->buf + w->len + 1, bits, width);
    w->len += 1 + (size_t)width;
    return 0;
}

int gms_ckpt_put_u8(gms_ckpt_writer *w, uint8_t v) { return wscalar(w, GMS_CKPT_U8, v); }
int gms_ckpt_put_u32(gms_ckpt_writer *w, uint32_t v) { return wscalar(w, GMS_CKPT_U32, v); }
int gms_ckpt_put_u64(gms_ckpt_writer *w, uint64_t v) { return wscalar(w, GMS_CKPT_U64, v); }

int gms_ckpt_put_i32(gms_ckpt_writer *w, int32_t v)
{
    uint32_t u;
    memcpy(&u, &v, sizeof u);   /* two's complement bits, no implementation-defined cast */
    return wscalar(w, GMS_CKPT_I32, u);
}

int gms_ckpt_put_i64(gms_ckpt_writer *w, int64_t v)
{
    uint64_t u;
    memcpy(&u, &v, sizeof u);
    return wscalar(w, GMS_CKPT_I64, u);
}

int gms_ckpt_put_f64(gms_ckpt_writer *w, double v)
{
    uint64_t u;
    memcpy(&u, &v, sizeof u);   /* the exact IEEE pattern: NaN payloads, -0.0 */
    return wscalar(w, GMS_CKPT_F64, u);
}

/* kind, count, and room for the elements; returns where they go */
static uint8_t *warray(gms_ckpt_writer *w, int kind, const void *a, size_t n)
{
    size_t width = (size_t)elem_width(kind);
    if (wready(w)) return NULL;
    if (n && !a) {
        wfail(w, "%s of %zu elements from a null pointer", kind_name(kind), n);
        return NULL;
    }
    if (n > (SIZE_MAX - 9) / width) {
        wfail(w, "%s of %zu elements is too large", kind_name(kind), n);
        return NULL;
    }
    if (wgrow(w, 9 + n * width)) return NULL;
    uint8_t *p = w->buf + w->len;
    p[0] = (uint8_t)kind;
    le_put(p + 1, n, 8);
    w->len += 9 + n * width;
    return p + 9;
}

int gms_ckpt_put_i32s(gms_ckpt_writer *w, const int32_t *a, size_t n)
{
    uint8_t *p = warray(w, GMS_CKPT_I32S, a, n);
    if (!p) return -1;
    for (size_t i = 0; i < n; i++) {
        uint32_t u;
        memcpy(&u, a + i, 4);
        le_put(p + 4 * i, u, 4);
    }
    return 0;
}

int gms_ckpt_put_i64s(gms_ckpt_writer *w, const int64_t *a, size_t n)
{
    uint8_t *p = warray(w, GMS_CKPT_I64S, a, n);
    if (!p) return -1;
    for (size_t i = 0; i < n; i++) {
        uint64_t u;
        memcpy(&u, a + i, 8);
        le_put(p + 8 * i, u, 8);
    }
    return 0;
}

int gms_ckpt_put_u64s(gms_ckpt_writer *w, const uint64_t *a, size_t n)
{
    uint8_t *p = warray(w, GMS_CKPT_U64S, a, n);
    if (!p) return -1;
    for (size_t i = 0; i < n; i++) le_put(p + 8 * i, a[i], 8);
    return 0;
}

int gms_ckpt_put_f64s(gms_ckpt_writer *w, const double *a, size_t n)
{
    uint8_t *p = warray(w, GMS_CKPT_F64S, a, n);
    if (!p) return -1;
    for (size_t i = 0; i < n; i++) {
        uint64_t u;
        memcpy(&u, a + i, 8);
        le_put(p + 8 * i, u, 8);
    }
    return 0;
}

int gms_ckpt_put_bytes(gms_ckpt_writer *w, const void *b, size_t n)
{
    uint8_t *p = warray(w, GMS_CKPT_BYTES, b, n);
    if (!p) return -1;
    if (n) memcpy(p, b, n);
    return 0;
}

int gms_ckpt_put_strn(gms_ckpt_writer *w, const char *s, size_t n)
{
    if (wready(w)) return -1;
    if (n && s && memchr(s, 0, n)) return wfail(w, "a checkpoint string holds no NUL byte");
    uint8_t *p = warray(w, GMS_CKPT_STR, s, n);
    if (!p) return -1;
    if (n) memcpy(p, s, n);
    return 0;
}

int gms_ckpt_put_str(gms_ckpt_writer *w, const char *s)
{
    if (wready(w)) return -1;
    if (!s) return wfail(w, "string from a null pointer");
    return gms_ckpt_put_strn(w, s, strlen(s));
}

int gms_ckpt_begin(gms_ckpt_writer *w, const char *tag, uint32_t version)
{
    if (wready(w)) return -1;
    if (!tag_ok(tag)) return wfail(w, "a section tag is 4 characters 0x20..0x7E");
    if (w->depth >= GMS_CKPT_MAX_DEPTH)
        return wfail(w, "sections nested deeper than %d", GMS_CKPT_MAX_DEPTH);
    if (wgrow(w, SECTION_HEAD)) return -1;
    uint8_t *p = w->buf + w->len;
    p[0] = GMS_CKPT_SECTION;
    memcpy(p + 1, tag, 4);
    le_put(p + 5, version, 4);
    le_put(p + 9, 0, 8);            /* the payload length, set by gms_ckpt_end */
    w->open[w->depth] = w->len + 9;
    memcpy(w->tag[w->depth], tag, 5);
    w->depth++;
    w->len += SECTION_HEAD;
    return 0;
}

int gms_ckpt_end(gms_ckpt_writer *w)
{
    if (wready(w)) return -1;
    if (w->depth == 0) return wfail(w, "gms_ckpt_end without an open section");
    w->depth--;
    size_t at = w->open[w->depth];
    le_put(w->buf + at, w->len - (at + 8), 8);
    return 0;
}

int gms_ckpt_writer_finish(gms_ckpt_writer *w, const uint8_t **data, size_t *size)
{
    if (data) *data = NULL;
    if (size) *size = 0;
    if (!w || w->failed) return -1;
    if (!w->finished) {
        if (w->depth) {
            char path[GMS_CKPT_MAX_DEPTH * 5 + 1] = "";
            for (int i = 0; i < w->depth; i++) {
                if (i) strcat(path, "/");
                strcat(path, w->tag[i]);
            }
            return wfail(w, "section %s not ended", path);
        }
        size_t hs = HEADER_FIXED;
        for (size_t i = 0; i < w->nmeta; i++)
            hs += 16 + strlen(w->meta[i].key) + strlen(w->meta[i].value);
        if (wgrow(w, hs + TRAILER)) return -1;
        size_t body = w->len;
        uint8_t *b = w->buf;
        memmove(b + hs, b, body);
        memcpy(b, MAGIC, 8);
        le_put(b + 8, GMS_CKPT_FORMAT_VERSION, 4);
        le_put(b + 12, hs + body + TRAILER, 8);
        memcpy(b + 20, w->hdr.config_hash, GMS_HASH_SIZE);
        le_put(b + 52, w->hdr.step, 8);
        uint64_t t;
        memcpy(&t, &w->hdr.time, 8);
        le_put(b + 60, t, 8);
        le_put(b + 68, w->nmeta, 4);
        size_t p = HEADER_FIXED;
        for (size_t i = 0; i < w->nmeta; i++) {
            const char *s[2] = {w->meta[i].key, w->meta[i].value};
            for (int j = 0; j < 2; j++) {
                size_t n = strlen(s[j]);
                le_put(b + p, n, 8);
                memcpy(b + p + 8, s[j], n);
                p += 8 + n;
            }
        }
        gms_hash_bytes(b, hs + body, b + hs + body);
        w->len = hs + body + TRAILER;
        w->finished = 1;
    }
    if (data) *data = w->buf;
    if (size) *size = w->len;
    return 0;
}

int gms_ckpt_writer_write_file(gms_ckpt_writer *w, const char *path)
{
    const uint8_t *data;
    size_t size;
    if (gms_ckpt_writer_finish(w, &data, &size)) return -1;
    if (!path || !*path) return wfail(w, "no file name");
    size_t n = strlen(path);
    char *tmp = malloc(n + 5);
    if (!tmp) return wfail(w, "out of memory");
    memcpy(tmp, path, n);
    memcpy(tmp + n, ".tmp", 5);
    FILE *f = fopen(tmp, "wb");
    if (!f) {
        int e = errno;
        free(tmp);
        return wfail(w, "cannot create the temporary file beside it: %s", strerror(e));
    }
    int bad = fwrite(data, 1, size, f) != size;
    int e = errno;
    if (fclose(f) != 0 && !bad) {
        bad = 1;
        e = errno;
    }
    if (!bad && rename(tmp, path) != 0) {
        e = errno;
        remove(tmp);
        free(tmp);
        return wfail(w, "cannot rename the temporary file onto it: %s", strerror(e));
    }
    if (bad) {
        remove(tmp);
        free(tmp);
        return wfail(w, "cannot write: %s", strerror(e));
    }
    free(tmp);
    return 0;
}

/* ------------------------------------------------------------- reader */

struct gms_ckpt_reader {
    const uint8_t *d;
    size_t size;
    uint8_t *owned;         /* the file's bytes, from reader_open_file */
    size_t pos;             /* next item */
    int depth;              /* open sections */
    size_t end[GMS_CKPT_MAX_DEPTH + 1];   /* end[0] the body's, end[i] section i's */
    char tag[GMS_CKPT_MAX_DEPTH][5];
    uint32_t format;
    gms_ckpt_header hdr;
    char **meta;            /* key, value, key, value ... into one block */
    size_t nmeta;
    int failed;
    char err[ERRN];
};

/* an item as parsed: where its data starts, where the next item starts */
typedef struct { gms_ckpt_item it; size_t data, next; } item_t;

static int vrfail(gms_ckpt_reader *r, int located, size_t at, const char *fmt, va_list ap)
{
    if (r->failed) return -1;
    r->failed = 1;
    size_t k = 0;
    if (located) {
        if (r->depth == 0)
            k = (size_t)snprintf(r->err, sizeof r->err, "byte %zu: ", at);
        else {
            k = (size_t)snprintf(r->err, sizeof r->err, "section ");
            for (int i = 0; i < r->depth; i++)
                k += (size_t)snprintf(r->err + k, sizeof r->err - k, "%s%s", i ? "/" : "", r->tag[i]);
            k += (size_t)snprintf(r->err + k, sizeof r->err - k, ", byte %zu: ", at);
        }
    }
    if (k < sizeof r->err) vsnprintf(r->err + k, sizeof r->err - k, fmt, ap);
    return -1;
}

/* a refusal of the file as a whole */
static int rfail(gms_ckpt_reader *r, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vrfail(r, 0, 0, fmt, ap);
    va_end(ap);
    return -1;
}

/* a refusal at byte `at`, naming the open sections */
static int rfail_at(gms_ckpt_reader *r, size_t at, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vrfail(r, 1, at, fmt, ap);
    va_end(ap);
    return -1;
}

static const char *where_end(const gms_ckpt_reader *r)
{
    return r->depth ? "the end of the section" : "the end of the checkpoint";
}

/* parses the item at r->pos without consuming it; every length is checked
 * against the bytes left in the enclosing section before it is used */
static int rhead(gms_ckpt_reader *r, item_t *x)
{
    memset(x, 0, sizeof *x);
    size_t p = r->pos, e = r->end[r->depth];
    x->it.offset = p;
    if (r->failed) return -1;
    if (p >= e) {
        x->it.kind = GMS_CKPT_END;
        x->data = x->next = p;
        return 0;
    }
    int k = r->d[p];
    const char *name = kind_name(k);
    size_t avail = e - p - 1;
    if (!name)
        return rfail_at(r, p, "unknown item kind 0x%02x (corrupted, or written by a newer gms)", k);
    if (is_scalar(k)) {
        size_t wd = (size_t)elem_width(k);
        if (avail < wd) return rfail_at(r, p, "%s runs past %s", name, where_end(r));
        x->it.count = 1;
        x->data = p + 1;
        x->next = p + 1 + wd;
    } else if (k == GMS_CKPT_SECTION) {
        if (avail < SECTION_HEAD - 1)
            return rfail_at(r, p, "section header runs past %s", where_end(r));
        if (!tag_chars_ok(r->d + p + 1))
            return rfail_at(r, p, "section with an invalid tag (corrupted)");
        memcpy(x->it.tag, r->d + p + 1, 4);
        x->it.version = (uint32_t)le_get(r->d + p + 5, 4);
        uint64_t n = le_get(r->d + p + 9, 8);
        if (n > avail - (SECTION_HEAD - 1))
            return rfail_at(r, p, "section %s of %llu bytes runs past %s", x->it.tag,
                            (unsigned long long)n, where_end(r));
        x->it.count = n;
        x->data = p + SECTION_HEAD;
        x->next = x->data + (size_t)n;
    } else {
        size_t wd = (size_t)elem_width(k);
        if (avail < 8) return rfail_at(r, p, "%s length runs past %s", name, where_end(r));
        uint64_t n = le_get(r->d + p + 1, 8);
        if (n > (avail - 8) / wd)
            return rfail_at(r, p, "%s of %llu %s runs past %s", name, (unsigned long long)n,
                            wd == 1 ? "bytes" : "elements", where_end(r));
        x->it.count = n;
        x->data = p + 9;
        x->next = x->data + (size_t)n * wd;
        if (k == GMS_CKPT_STR && n && memchr(r->d + x->data, 0, (size_t)n))
            return rfail_at(r, p, "string holds a NUL byte (corrupted)");
    }
    x->it.kind = (gms_ckpt_kind)k;
    return 0;
}

static void describe(const item_t *x, char *out, size_t n)
{
    if (x->it.kind == GMS_CKPT_SECTION) snprintf(out, n, "section %s", x->it.tag);
    else snprintf(out, n, "%s", kind_name(x->it.kind));
}

/* the next item, which must be of kind k */
static int rtake(gms_ckpt_reader *r, int k, item_t *x)
{
    if (!r || rhead(r, x)) return -1;
    if ((int)x->it.kind == k) return 0;
    if (x->it.kind == GMS_CKPT_END)
        return rfail_at(r, x->it.offset, "expected %s, found %s", kind_name(k), where_end(r));
    char found[32];
    describe(x, found, sizeof found);
    return rfail_at(r, x->it.offset, "expected %s, found %s", kind_name(k), found);
}

static void ropen(gms_ckpt_reader *r)
{
    const uint8_t *d = r->d;
    size_t n = r->size;
    if (n == 0) { rfail(r, "empty file, not a gms checkpoint"); return; }
    if (memcmp(d, MAGIC, n < 8 ? n : 8) != 0) { rfail(r, "not a gms checkpoint (bad magic)"); return; }
    if (n < PREAMBLE) {
        rfail(r, "truncated: %zu bytes, shorter than the %d-byte preamble", n, PREAMBLE);
        return;
    }
    uint32_t ver = (uint32_t)le_get(d + 8, 4);
    if (ver == 0) { rfail(r, "format version 0 is invalid (corrupted)"); return; }
    if (ver > GMS_CKPT_FORMAT_VERSION) {
        rfail(r, "format version %u is newer than this gms reads (%u)", ver, GMS_CKPT_FORMAT_VERSION);
        return;
    }
    r->format = ver;
    uint64_t len = le_get(d + 12, 8);
    if (len > n) {
        rfail(r, "truncated: %zu bytes, the header says %llu", n, (unsigned long long)len);
        return;
    }
    if (len < n) {
        rfail(r, "%zu bytes, the header says %llu (trailing data or a corrupted length)", n,
              (unsigned long long)len);
        return;
    }
    if (n < HEADER_FIXED + TRAILER) {
        rfail(r, "corrupted: %zu bytes is less than the smallest checkpoint (%d)", n,
              HEADER_FIXED + TRAILER);
        return;
    }
    uint8_t sum[GMS_HASH_SIZE];
    gms_hash_bytes(d, n - TRAILER, sum);
    if (memcmp(sum, d + n - TRAILER, TRAILER) != 0) {
        rfail(r, "checksum mismatch: the file is corrupted");
        return;
    }
    /* past the checksum only a faulty writer can make a malformed header,
     * but it is checked as carefully as the items */
    memcpy(r->hdr.config_hash, d + 20, GMS_HASH_SIZE);
    r->hdr.step = le_get(d + 52, 8);
    uint64_t t = le_get(d + 60, 8);
    memcpy(&r->hdr.time, &t, 8);
    uint32_t m = (uint32_t)le_get(d + 68, 4);
    size_t body_end = n - TRAILER, p = HEADER_FIXED;
    if (m > MAX_META || m > (body_end - p) / 16) {
        rfail(r, "corrupted header: %u metadata entries", m);
        return;
    }
    /* first pass: check every length, add up the strings */
    size_t q = p, total = 0;
    for (uint32_t i = 0; i < 2 * m; i++) {
        if (body_end - q < 8) { rfail(r, "corrupted header: metadata runs past the body"); return; }
        uint64_t sl = le_get(d + q, 8);
        if (sl > body_end - q - 8) { rfail(r, "corrupted header: metadata runs past the body"); return; }
        if (sl == 0 && i % 2 == 0) { rfail(r, "corrupted header: an empty metadata key"); return; }
        if (sl && memchr(d + q + 8, 0, (size_t)sl)) {
            rfail(r, "corrupted header: metadata holds a NUL byte");
            return;
        }
        total += (size_t)sl + 1;
        q += 8 + (size_t)sl;
    }
    if (m) {
        r->meta = malloc(2 * (size_t)m * sizeof(char *) + total);
        if (!r->meta) { rfail(r, "out of memory"); return; }
        char *blk = (char *)(r->meta + 2 * (size_t)m);
        for (uint32_t i = 0; i < 2 * m; i++) {
            size_t sl = (size_t)le_get(d + p, 8);
            memcpy(blk, d + p + 8, sl);
            blk[sl] = '\0';
            r->meta[i] = blk;
            blk += sl + 1;
            p += 8 + sl;
        }
        r->nmeta = m;
        for (size_t i = 0; i < m; i++)
            for (size_t j = 0; j < i; j++)
                if (!strcmp(r->meta[2 * i], r->meta[2 * j])) {
                    rfail(r, "corrupted header: metadata key %.40s appears twice", r->meta[2 * i]);
                    return;
                }
    }
    r->pos = p;
    r->end[0] = body_end;
}

gms_ckpt_reader *gms_ckpt_reader_open(const void *data, size_t size)
{
    gms_ckpt_reader *r = calloc(1, sizeof *r);
    if (!r) return NULL;
    r->d = data;
    r->size = data ? size : 0;
    ropen(r);
    return r;
}

gms_ckpt_reader *gms_ckpt_reader_open_file(const char *path, size_t max_bytes)
{
    gms_ckpt_reader *r = calloc(1, sizeof *r);
    if (!r) return NULL;
    if (!max_bytes) max_bytes = GMS_CKPT_DEFAULT_MAX_BYTES;
    if (max_bytes > SIZE_MAX / 4) max_bytes = SIZE_MAX / 4;   /* max_bytes + 1 and doubling stay finite */
    FILE *f = path ? fopen(path, "rb") : NULL;
    if (!f) {
        rfail(r, "cannot open: %s", path ? strerror(errno) : "no file name");
        return r;
    }
    /* read in growing chunks: the size of a pipe or a changing file is not
     * known in advance, and the bound holds whatever the file claims */
    size_t len = 0, cap = 0;
    uint8_t *buf = NULL;
    for (;;) {
        if (len == cap) {
            if (cap > max_bytes) break;
            size_t nc = cap ? cap * 2 : 65536;
            if (nc > max_bytes + 1) nc = max_bytes + 1;
            uint8_t *nb = realloc(buf, nc);
            if (!nb) { rfail(r, "out of memory"); break; }
            buf = nb;
            cap = nc;
        }
        size_t got = fread(buf + len, 1, cap - len, f);
        len += got;
        if (got == 0) break;
    }
    if (!r->failed && ferror(f)) rfail(r, "read error: %s", strerror(errno));
    else if (!r->failed && len > max_bytes)
        rfail(r, "larger than the limit of %zu bytes", max_bytes);
    fclose(f);
    r->owned = buf;
    if (r->failed) return r;
    r->d = buf;
    r->size = buf ? len : 0;
    ropen(r);
    return r;
}

void gms_ckpt_reader_free(gms_ckpt_reader *r)
{
    if (!r) return;
    free(r->meta);
    free(r->owned);
    free(r);
}

const char *gms_ckpt_reader_error(const gms_ckpt_reader *r)
{
    if (!r) return "no checkpoint reader (out of memory)";
    return r->failed ? r->err : NULL;
}

uint32_t gms_ckpt_reader_format_version(const gms_ckpt_reader *r) { return r ? r->format : 0; }

const gms_ckpt_header *gms_ckpt_reader_header(const gms_ckpt_reader *r) { return r ? &r->hdr : NULL; }

int gms_ckpt_reader_check_config(gms_ckpt_reader *r, const uint8_t expected[GMS_HASH_SIZE])
{
    if (!r || r->failed) return -1;
    if (memcmp(r->hdr.config_hash, expected, GMS_HASH_SIZE) == 0) return 0;
    char a[2 * GMS_HASH_SIZE + 1], b[2 * GMS_HASH_SIZE + 1];
    return rfail(r, "written for configuration %s, but this one hashes to %s (the scenario, "
                    "an included file or a -D differs)",
                 gms_hash_hex(r->hdr.config_hash, a), gms_hash_hex(expected, b));
}

const char *gms_ckpt_reader_meta(const gms_ckpt_reader *r, const char *key)
{
    if (!r || !key) return NULL;
    for (size_t i = 0; i < r->nmeta; i++)
        if (!strcmp(r->meta[2 * i], key)) return r->meta[2 * i + 1];
    return NULL;
}

size_t gms_ckpt_reader_meta_count(const gms_ckpt_reader *r) { return r ? r->nmeta : 0; }

int gms_ckpt_reader_meta_at(const gms_ckpt_reader *r, size_t i, const char **key, const char **value)
{
    if (key) *key = NULL;
    if (value) *value = NULL;
    if (!r || i >= r->nmeta) return -1;
    if (key) *key = r->meta[2 * i];
    if (value) *value = r->meta[2 * i + 1];
    return 0;
}

int gms_ckpt_reader_finish(gms_ckpt_reader *r)
{
    if (!r || r->failed) return -1;
    if (r->depth) return rfail_at(r, r->pos, "section %s not closed", r->tag[r->depth - 1]);
    if (r->pos != r->end[0]) {
        item_t x;
        char next[32] = "?";
        if (rhead(r, &x) == 0) describe(&x, next, sizeof next);
        return rfail_at(r, r->pos, "%zu bytes left unread after the last item read (next: %s)",
                        r->end[0] - r->pos, next);
    }
    return 0;
}

int gms_ckpt_peek(gms_ckpt_reader *r, gms_ckpt_item *it)
{
    item_t x;
    if (it) memset(it, 0, sizeof *it);
    if (!r || rhead(r, &x)) return -1;
    if (it) *it = x.it;
    return 0;
}

int gms_ckpt_skip(gms_ckpt_reader *r)
{
    item_t x;
    if (!r || rhead(r, &x)) return -1;
    if (x.it.kind == GMS_CKPT_END) return rfail_at(r, r->pos, "nothing to skip at %s", where_end(r));
    r->pos = x.next;
    return 0;
}

int gms_ckpt_open_section(gms_ckpt_reader *r, const char *tag, uint32_t max_version,
                          uint32_t *version)
{
    item_t x;
    if (version) *version = 0;
    if (!r || r->failed) return -1;
    if (tag && !tag_ok(tag)) return rfail_at(r, r->pos, "a section tag is 4 characters 0x20..0x7E");
    const char *want = tag ? tag : "";
    if (rhead(r, &x)) return -1;
    if (x.it.kind == GMS_CKPT_END)
        return rfail_at(r, x.it.offset, "expected section %s, found %s", want, where_end(r));
    if (x.it.kind != GMS_CKPT_SECTION || (tag && memcmp(tag, x.it.tag, 4) != 0)) {
        char found[32];
        describe(&x, found, sizeof found);
        return rfail_at(r, x.it.offset, "expected section %s, found %s", want, found);
    }
    if (x.it.version > max_version)
        return rfail_at(r, x.it.offset, "section %s version %u is newer than this gms reads (%u)",
                        x.it.tag, x.it.version, max_version);
    if (r->depth >= GMS_CKPT_MAX_DEPTH)
        return rfail_at(r, x.it.offset, "sections nested deeper than %d", GMS_CKPT_MAX_DEPTH);
    memcpy(r->tag[r->depth], x.it.tag, 5);
    r->depth++;
    r->end[r->depth] = x.next;
    r->pos = x.data;
    if (version) *version = x.it.version;
    return 0;
}

int gms_ckpt_close_section(gms_ckpt_reader *r)
{
    if (!r || r->failed) return -1;
    if (r->depth == 0) return rfail_at(r, r->pos, "gms_ckpt_close_section without an open section");
    size_t e = r->end[r->depth];
    if (r->pos != e) {
        item_t x;
        char next[32] = "?";
        if (rhead(r, &x) == 0) describe(&x, next, sizeof next);
        if (r->failed) return -1;
        return rfail_at(r, r->pos, "%zu bytes left unread at the end of the section (next: %s)",
                        e - r->pos, next);
    }
    r->depth--;
    return 0;
}

int gms_ckpt_get_u8(gms_ckpt_reader *r, uint8_t *v)
{
    item_t x;
    *v = 0;
    if (rtake(r, GMS_CKPT_U8, &x)) return -1;
    *v = r->d[x.data];
    r->pos = x.next;
    return 0;
}

int gms_ckpt_get_u32(gms_ckpt_reader *r, uint32_t *v)
{
    item_t x;
    *v = 0;
    if (rtake(r, GMS_CKPT_U32, &x)) return -1;
    *v = (uint32_t)le_get(r->d + x.data, 4);
    r->pos = x.next;
    return 0;
}

int gms_ckpt_get_u64(gms_ckpt_reader *r, uint64_t *v)
{
    item_t x;
    *v = 0;
    if (rtake(r, GMS_CKPT_U64, &x)) return -1;
    *v = le_get(r->d + x.data, 8);
    r->pos = x.next;
    return 0;
}

int gms_ckpt_get_i32(gms_ckpt_reader *r, int32_t *v)
{
    item_t x;
    *v = 0;
    if (rtake(r, GMS_CKPT_I32, &x)) return -1;
    uint32_t u = (uint32_t)le_get(r->d + x.data, 4);
    memcpy(v, &u, 4);
    r->pos = x.next;
    return 0;
}

int gms_ckpt_get_i64(gms_ckpt_reader *r, int64_t *v)
{
    item_t x;
    *v = 0;
    if (rtake(r, GMS_CKPT_I64, &x)) return -1;
    uint64_t u = le_get(r->d + x.data, 8);
    memcpy(v, &u, 8);
    r->pos = x.next;
    return 0;
}

int gms_ckpt_get_f64(gms_ckpt_reader *r, double *v)
{
    item_t x;
    *v = 0;
    if (rtake(r, GMS_CKPT_F64, &x)) return -1;
    uint64_t u = le_get(r->d + x.data, 8);
    memcpy(v, &u, 8);
    r->pos = x.next;
    return 0;
}

int gms_ckpt_get_count(gms_ckpt_reader *r, uint64_t max, size_t *n)
{
    item_t x;
    *n = 0;
    if (rtake(r, GMS_CKPT_U64, &x)) return -1;
    uint64_t c = le_get(r->d + x.data, 8);
    size_t left = r->end[r->depth] - x.next;
    if (c > max)
        return rfail_at(r, x.it.offset, "count %llu exceeds the limit %llu", (unsigned long long)c,
                        (unsigned long long)max);
    if (c > left)
        return rfail_at(r, x.it.offset, "count %llu exceeds the %zu bytes left in %s",
                        (unsigned long long)c, left, r->depth ? "the section" : "the checkpoint");
    *n = (size_t)c;
    r->pos = x.next;
    return 0;
}

/* an array of kind k with exactly n elements */
static int rarray(gms_ckpt_reader *r, int k, size_t n, item_t *x)
{
    if (rtake(r, k, x)) return -1;
    if (x->it.count != n)
        return rfail_at(r, x->it.offset, "%s of %llu %s, expected %zu", kind_name(k),
                        (unsigned long long)x->it.count, k == GMS_CKPT_BYTES ? "bytes" : "elements", n);
    r->pos = x->next;
    return 0;
}

int gms_ckpt_get_i32s(gms_ckpt_reader *r, int32_t *a, size_t n)
{
    item_t x;
    if (n) memset(a, 0, n * sizeof *a);
    if (rarray(r, GMS_CKPT_I32S, n, &x)) return -1;
    for (size_t i = 0; i < n; i++) {
        uint32_t u = (uint32_t)le_get(r->d + x.data + 4 * i, 4);
        memcpy(a + i, &u, 4);
    }
    return 0;
}

int gms_ckpt_get_i64s(gms_ckpt_reader *r, int64_t *a, size_t n)
{
    item_t x;
    if (n) memset(a, 0, n * sizeof *a);
    if (rarray(r, GMS_CKPT_I64S, n, &x)) return -1;
    for (size_t i = 0; i < n; i++) {
        uint64_t u = le_get(r->d + x.data + 8 * i, 8);
        memcpy(a + i, &u, 8);
    }
    return 0;
}

int gms_ckpt_get_u64s(gms_ckpt_reader *r, uint64_t *a, size_t n)
{
    item_t x;
    if (n) memset(a, 0, n * sizeof *a);
    if (rarray(r, GMS_CKPT_U64S, n, &x)) return -1;
    for (size_t i = 0; i < n; i++) a[i] = le_get(r->d + x.data + 8 * i, 8);
    return 0;
}

int gms_ckpt_get_f64s(gms_ckpt_reader *r, double *a, size_t n)
{
    item_t x;
    if (n) memset(a, 0, n * sizeof *a);
    if (rarray(r, GMS_CKPT_F64S, n, &x)) return -1;
    for (size_t i = 0; i < n; i++) {
        uint64_t u = le_get(r->d + x.data + 8 * i, 8);
        memcpy(a + i, &u, 8);
    }
    return 0;
}

int gms_ckpt_get_bytes(gms_ckpt_reader *r, void *p, size_t n)
{
    item_t x;
    if (n) memset(p, 0, n);
    if (rarray(r, GMS_CKPT_BYTES, n, &x)) return -1;
    if (n) memcpy(p, r->d + x.data, n);
    return 0;
}

int gms_ckpt_get_bytes_ref(gms_ckpt_reader *r, const void **p, size_t *n)
{
    item_t x;
    *p = NULL;
    *n = 0;
    if (rtake(r, GMS_CKPT_BYTES, &x)) return -1;
    *p = r->d + x.data;
    *n = (size_t)x.it.count;
    r->pos = x.next;
    return 0;
}

int gms_ckpt_get_str(gms_ckpt_reader *r, char *out, size_t cap)
{
    item_t x;
    if (cap) out[0] = '\0';
    if (rtake(r, GMS_CKPT_STR, &x)) return -1;
    if (x.it.count >= cap)
        return rfail_at(r, x.it.offset, "string of %llu bytes exceeds the reader's buffer of %zu",
                        (unsigned long long)x.it.count, cap);
    memcpy(out, r->d + x.data, (size_t)x.it.count);
    out[x.it.count] = '\0';
    r->pos = x.next;
    return 0;
}

int gms_ckpt_get_str_ref(gms_ckpt_reader *r, const char **s, size_t *n)
{
    item_t x;
    *s = NULL;
    *n = 0;
    if (rtake(r, GMS_CKPT_STR, &x)) return -1;
    *s = (const char *)(r->d + x.data);
    *n = (size_t)x.it.count;
    r->pos = x.next;
    return 0;
}
