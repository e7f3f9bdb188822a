/* libFuzzer target: the checkpoint reader (src/base/ckpt.c) on arbitrary
 * bytes.  Any input must be read or refused with a message: never a crash,
 * an overread, a leak, a sanitizer report or a huge allocation.
 *
 * Each input is read twice: as it is (almost always refused by the
 * preamble or the checksum), and repaired into a well-formed envelope
 * (magic, version 1, length and trailer set) so the header and item
 * parsers see the fuzzer's bytes.  A repaired input that reads completely
 * is written again item by item and must come out byte-identical: the
 * writer and the reader agree on the format. */
#include "gms/ckpt.h"
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* every item in file order through the generic getters, mirrored into w;
 * returns 0 when the whole file was read and finished */
static int walk_all(gms_ckpt_reader *r, gms_ckpt_writer *w)
{
    const gms_ckpt_header *h = gms_ckpt_reader_header(r);
    *gms_ckpt_writer_header(w) = *h;
    for (size_t i = 0; i < gms_ckpt_reader_meta_count(r); i++) {
        const char *k, *v;
        if (gms_ckpt_reader_meta_at(r, i, &k, &v)) abort();
        gms_ckpt_writer_set_meta(w, k, v);
        if (gms_ckpt_reader_meta(r, k) != v) abort();   /* keys are unique */
    }
    int depth = 0;
    for (;;) {
        gms_ckpt_item it;
        if (gms_ckpt_peek(r, &it)) return -1;
        switch (it.kind) {
        case GMS_CKPT_END:
            if (depth == 0) return gms_ckpt_reader_finish(r);
            if (gms_ckpt_close_section(r)) return -1;
            gms_ckpt_end(w);
            depth--;
            break;
        case GMS_CKPT_U8: { uint8_t v; if (gms_ckpt_get_u8(r, &v)) return -1; gms_ckpt_put_u8(w, v); break; }
        case GMS_CKPT_I32: { int32_t v; if (gms_ckpt_get_i32(r, &v)) return -1; gms_ckpt_put_i32(w, v); break; }
        case GMS_CKPT_U32: { uint32_t v; if (gms_ckpt_get_u32(r, &v)) return -1; gms_ckpt_put_u32(w, v); break; }
        case GMS_CKPT_I64: { int64_t v; if (gms_ckpt_get_i64(r, &v)) return -1; gms_ckpt_put_i64(w, v); break; }
        case GMS_CKPT_U64: { uint64_t v; if (gms_ckpt_get_u64(r, &v)) return -1; gms_ckpt_put_u64(w, v); break; }
        case GMS_CKPT_F64: { double v; if (gms_ckpt_get_f64(r, &v)) return -1; gms_ckpt_put_f64(w, v); break; }
        case GMS_CKPT_I32S: case GMS_CKPT_I64S: case GMS_CKPT_U64S: case GMS_CKPT_F64S: {
            /* peek checked the count against the bytes left, so this
             * allocation is bounded by the input's size */
            size_t n = (size_t)it.count;
            void *a = malloc(n ? n * 8 : 1);
            if (!a) return -1;
            int rc;
            if (it.kind == GMS_CKPT_I32S) rc = gms_ckpt_get_i32s(r, a, n) || gms_ckpt_put_i32s(w, a, n);
            else if (it.kind == GMS_CKPT_I64S) rc = gms_ckpt_get_i64s(r, a, n) || gms_ckpt_put_i64s(w, a, n);
            else if (it.kind == GMS_CKPT_U64S) rc = gms_ckpt_get_u64s(r, a, n) || gms_ckpt_put_u64s(w, a, n);
            else rc = gms_ckpt_get_f64s(r, a, n) || gms_ckpt_put_f64s(w, a, n);
            free(a);
            if (rc) return -1;
            break;
        }
        case GMS_CKPT_BYTES: {
            const void *p;
            size_t n;
            if (gms_ckpt_get_bytes_ref(r, &p, &n)) return -1;
            gms_ckpt_put_bytes(w, p, n);
            break;
        }
        case GMS_CKPT_STR: {
            const char *s;
            size_t n;
            if (gms_ckpt_get_str_ref(r, &s, &n)) return -1;
            gms_ckpt_put_strn(w, s, n);
            break;
        }
        case GMS_CKPT_SECTION: {
            uint32_t v;
            if (gms_ckpt_open_section(r, it.tag, it.version, &v) || v != it.version) return -1;
            gms_ckpt_begin(w, it.tag, v);
            depth++;
            break;
        }
        default:
            abort();   /* peek reports only known kinds */
        }
    }
}

/* the shape a simulation's checkpoint might have, read strictly: most
 * inputs fail somewhere in it, which exercises the mismatch paths */
static void walk_strict(gms_ckpt_reader *r)
{
    uint8_t hash[GMS_HASH_SIZE] = {0};
    uint32_t v;
    size_t n;
    char name[16];
    double st[13];
    if (gms_ckpt_open_section(r, "SIM ", 1, &v) == 0) {
        uint64_t step;
        double t;
        gms_ckpt_get_u64(r, &step);
        gms_ckpt_get_f64(r, &t);
        gms_ckpt_close_section(r);
    }
    if (gms_ckpt_open_section(r, "BODS", 1, &v) == 0) {
        if (gms_ckpt_get_count(r, 64, &n) == 0)
            for (size_t i = 0; i < n; i++) {
                if (gms_ckpt_open_section(r, "BODY", 2, &v)) break;
                gms_ckpt_get_str(r, name, sizeof name);
                gms_ckpt_get_f64s(r, st, 13);
                if (v >= 2) {
                    int32_t parent;
                    gms_ckpt_get_i32(r, &parent);
                }
                gms_ckpt_close_section(r);
            }
        gms_ckpt_close_section(r);
    }
    if (gms_ckpt_open_section(r, "MODL", 1, &v) == 0) {
        gms_ckpt_item it;
        while (gms_ckpt_peek(r, &it) == 0 && it.kind == GMS_CKPT_SECTION) gms_ckpt_skip(r);
        gms_ckpt_close_section(r);
    }
    gms_ckpt_reader_finish(r);
    gms_ckpt_reader_check_config(r, hash);
    (void)gms_ckpt_reader_error(r);
}

static void read_both(const uint8_t *d, size_t n)
{
    gms_ckpt_reader *r = gms_ckpt_reader_open(d, n);
    if (!r) return;
    if (!gms_ckpt_reader_error(r)) {
        gms_ckpt_writer *w = gms_ckpt_writer_new();
        if (w && walk_all(r, w) == 0) {
            const uint8_t *out;
            size_t on;
            if (gms_ckpt_writer_finish(w, &out, &on)) abort();
            if (on != n || memcmp(out, d, n) != 0) abort();   /* the writer disagrees */
        }
        if (gms_ckpt_reader_error(r) && !*gms_ckpt_reader_error(r)) abort();   /* a message, always */
        gms_ckpt_writer_free(w);
    }
    gms_ckpt_reader_free(r);
    r = gms_ckpt_reader_open(d, n);
    if (r) walk_strict(r);
    gms_ckpt_reader_free(r);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    read_both(data, size);
    /* the input as header and body: magic, version and length set, zeros
     * up to the fixed header, the trailer appended */
    size_t body = size < 72 ? 72 : size, n = body + GMS_HASH_SIZE;
    uint8_t *c = calloc(n, 1);
    if (!c) return 0;
    if (size) memcpy(c, data, size);
    memcpy(c, "\x89GMSCK\r\n\1\0\0\0", 12);
    for (int i = 0; i < 8; i++) c[12 + i] = (uint8_t)((uint64_t)n >> (8 * i));
    gms_hash_bytes(c, body, c + body);
    read_both(c, n);
    free(c);
    return 0;
}
