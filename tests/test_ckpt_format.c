/* The checkpoint file format (include/gms/ckpt.h): SHA-256 against FIPS
 * 180-4's examples, bit-exact round trips of every item kind, and the
 * refusal, with its message, of truncated, corrupted, foreign, future and
 * mismatched files. */
#include "gms/ckpt.h"
#include "t.h"
#include <float.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static int has(const char *msg, const char *want)
{
    return msg && strstr(msg, want) != NULL;
}
#define T_MSG(msg, want) T_CHECK(has((msg), (want)), "message \"%s\", expected \"%s\"", \
                                 (msg) ? (msg) : "(none)", (want))

static uint64_t bits(double x)
{
    uint64_t u;
    memcpy(&u, &x, 8);
    return u;
}

static double from_bits(uint64_t u)
{
    double x;
    memcpy(&x, &u, 8);
    return x;
}

static void hex_of(const void *data, size_t n, char out[65])
{
    uint8_t h[GMS_HASH_SIZE];
    gms_hash_bytes(data, n, h);
    gms_hash_hex(h, out);
}

static void test_sha256_fips(void)
{
    char hx[65];
    hex_of("abc", 3, hx);
    T_CHECK(!strcmp(hx, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"), "%s", hx);
    const char *m448 = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
    hex_of(m448, strlen(m448), hx);
    T_CHECK(!strcmp(hx, "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1"), "%s", hx);
    hex_of("", 0, hx);
    T_CHECK(!strcmp(hx, "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"), "%s", hx);
    /* one million 'a', fed in uneven pieces so the block buffering is exercised */
    static char a[1000];
    memset(a, 'a', sizeof a);
    gms_hash c;
    gms_hash_init(&c);
    size_t left = 1000000, piece = 1;
    while (left) {
        size_t k = piece < left ? piece : left;
        gms_hash_update(&c, a, k);
        left -= k;
        piece = piece % 987 + 13;   /* at most 999, within a */
    }
    uint8_t h[GMS_HASH_SIZE];
    gms_hash_final(&c, h);
    gms_hash_hex(h, hx);
    T_CHECK(!strcmp(hx, "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0"), "%s", hx);
}

/* every split of a message into two updates gives the one-shot hash, for
 * lengths around the 55/56/64-byte padding boundaries */
static void test_sha256_incremental(void)
{
    uint8_t msg[200];
    for (size_t i = 0; i < sizeof msg; i++) msg[i] = (uint8_t)(i * 37 + 11);
    int bad = 0;
    for (size_t n = 0; n <= 130; n++) {
        uint8_t one[GMS_HASH_SIZE];
        gms_hash_bytes(msg, n, one);
        for (size_t cut = 0; cut <= n; cut++) {
            gms_hash c;
            uint8_t two[GMS_HASH_SIZE];
            gms_hash_init(&c);
            gms_hash_update(&c, msg, cut);
            gms_hash_update(&c, msg + cut, n - cut);
            gms_hash_final(&c, two);
            bad += memcmp(one, two, sizeof one) != 0;
        }
    }
    T_CHECK(bad == 0, "%d splits differ", bad);
}

static void test_hash_parts(void)
{
    gms_hash c;
    uint8_t h1[GMS_HASH_SIZE], h2[GMS_HASH_SIZE], h3[GMS_HASH_SIZE];
    gms_hash_init(&c);
    gms_hash_part(&c, "text", "a", 1);
    gms_hash_part(&c, "text", "bc", 2);
    gms_hash_final(&c, h1);
    gms_hash_init(&c);
    gms_hash_part(&c, "text", "ab", 2);
    gms_hash_part(&c, "text", "c", 1);
    gms_hash_final(&c, h2);
    gms_hash_init(&c);
    gms_hash_part(&c, "define", "a", 1);
    gms_hash_part(&c, "text", "bc", 2);
    gms_hash_final(&c, h3);
    T_CHECK(memcmp(h1, h2, sizeof h1) != 0, "part boundaries must count");
    T_CHECK(memcmp(h1, h3, sizeof h1) != 0, "labels must count");
    /* the framing is as documented: u64 label length, label, u64 n, data */
    uint8_t raw[] = {4, 0, 0, 0, 0, 0, 0, 0, 't', 'e', 'x', 't', 1, 0, 0, 0, 0, 0, 0, 0, 'a'};
    gms_hash_init(&c);
    gms_hash_part(&c, "text", "a", 1);
    gms_hash_final(&c, h1);
    gms_hash_bytes(raw, sizeof raw, h2);
    T_CHECK(memcmp(h1, h2, sizeof h1) == 0, "gms_hash_part framing");
}

static const uint64_t F64_PATTERNS[] = {
    0x0000000000000000u, 0x8000000000000000u,   /* +0, -0 */
    0x7ff8000000000123u, 0xfff8dead0000beefu,   /* quiet NaNs with payloads, one negative */
    0x7ff0000000000001u,                        /* signalling NaN */
    0x0000000000000001u, 0x800fffffffffffffu,   /* smallest and largest-magnitude negative subnormal */
    0x7ff0000000000000u, 0xfff0000000000000u,   /* +-inf */
    0x7fefffffffffffffu, 0x3ff0000000000001u,   /* DBL_MAX, 1 + ulp */
};
#define NPAT (sizeof F64_PATTERNS / sizeof F64_PATTERNS[0])

/* a sample file with every kind of item, nested sections and metadata */
static gms_ckpt_writer *sample(void)
{
    gms_ckpt_writer *w = gms_ckpt_writer_new();
    gms_ckpt_header *h = gms_ckpt_writer_header(w);
    for (int i = 0; i < GMS_HASH_SIZE; i++) h->config_hash[i] = (uint8_t)(0xa0 + i);
    h->step = 123456789012345u;
    h->time = from_bits(0x40c3880000000001u);
    gms_ckpt_writer_set_meta(w, "gms_version", "0.9");
    gms_ckpt_writer_set_meta(w, "scenario", "examples/rendezvous.sim");
    gms_ckpt_writer_set_meta(w, "gms_version", "1.0");   /* replaces */

    gms_ckpt_begin(w, "SCAL", 3);
    gms_ckpt_put_u8(w, 0);
    gms_ckpt_put_u8(w, 255);
    gms_ckpt_put_i32(w, INT32_MIN);
    gms_ckpt_put_i32(w, -1);
    gms_ckpt_put_u32(w, UINT32_MAX);
    gms_ckpt_put_i64(w, INT64_MIN);
    gms_ckpt_put_i64(w, INT64_MAX);
    gms_ckpt_put_u64(w, UINT64_MAX);
    for (size_t i = 0; i < NPAT; i++) gms_ckpt_put_f64(w, from_bits(F64_PATTERNS[i]));
    gms_ckpt_put_f64(w, DBL_MIN / 2);
    gms_ckpt_end(w);

    gms_ckpt_begin(w, "ARRS", 1);
    double f[NPAT];
    for (size_t i = 0; i < NPAT; i++) f[i] = from_bits(F64_PATTERNS[i]);
    gms_ckpt_put_f64s(w, f, NPAT);
    int32_t i32[] = {INT32_MIN, -1, 0, 1, INT32_MAX};
    gms_ckpt_put_i32s(w, i32, 5);
    int64_t i64[] = {INT64_MIN, -1, 0, INT64_MAX};
    gms_ckpt_put_i64s(w, i64, 4);
    uint64_t u64[] = {0, 1, UINT64_MAX, 0x0123456789abcdefu};
    gms_ckpt_put_u64s(w, u64, 4);
    gms_ckpt_put_f64s(w, NULL, 0);
    gms_ckpt_put_bytes(w, "a\0b\xff", 4);
    gms_ckpt_put_bytes(w, NULL, 0);
    gms_ckpt_put_str(w, "Shuttle Radar");
    gms_ckpt_put_str(w, "");
    gms_ckpt_put_strn(w, "RCS jets", 3);
    gms_ckpt_end(w);

    gms_ckpt_begin(w, "MODL", 2);
    gms_ckpt_begin(w, "RDR1", 1);
    gms_ckpt_put_f64(w, 1.5);
    gms_ckpt_end(w);
    gms_ckpt_begin(w, "EMPT", 7);
    gms_ckpt_end(w);
    gms_ckpt_put_u64(w, 2);            /* a count, then two things */
    gms_ckpt_put_u8(w, 1);
    gms_ckpt_put_u8(w, 2);
    gms_ckpt_end(w);
    return w;
}

static void test_round_trip(void)
{
    gms_ckpt_writer *w = sample();
    const uint8_t *data;
    size_t size;
    T_CHECK(gms_ckpt_writer_finish(w, &data, &size) == 0, "%s", gms_ckpt_writer_error(w));
    T_CHECK(gms_ckpt_writer_error(w) == NULL, "%s", gms_ckpt_writer_error(w));

    gms_ckpt_reader *r = gms_ckpt_reader_open(data, size);
    T_CHECK(gms_ckpt_reader_error(r) == NULL, "%s", gms_ckpt_reader_error(r));
    T_OK(gms_ckpt_reader_format_version(r) == GMS_CKPT_FORMAT_VERSION);
    const gms_ckpt_header *h = gms_ckpt_reader_header(r);
    int hash_ok = 1;
    for (int i = 0; i < GMS_HASH_SIZE; i++) hash_ok &= h->config_hash[i] == (uint8_t)(0xa0 + i);
    T_OK(hash_ok);
    T_OK(h->step == 123456789012345u);
    T_OK(bits(h->time) == 0x40c3880000000001u);
    T_OK(gms_ckpt_reader_meta_count(r) == 2);
    T_CHECK(!strcmp(gms_ckpt_reader_meta(r, "gms_version"), "1.0"), "replaced value");
    T_CHECK(!strcmp(gms_ckpt_reader_meta(r, "scenario"), "examples/rendezvous.sim"), "meta");
    T_OK(gms_ckpt_reader_meta(r, "absent") == NULL);
    const char *k, *v;
    T_OK(gms_ckpt_reader_meta_at(r, 1, &k, &v) == 0 && !strcmp(k, "scenario"));
    T_OK(gms_ckpt_reader_meta_at(r, 2, &k, &v) == -1 && k == NULL);

    uint32_t ver;
    T_OK(gms_ckpt_open_section(r, "SCAL", 3, &ver) == 0 && ver == 3);
    uint8_t u8;
    int32_t i32;
    uint32_t u32;
    int64_t i64;
    uint64_t u64;
    double d;
    T_OK(gms_ckpt_get_u8(r, &u8) == 0 && u8 == 0);
    T_OK(gms_ckpt_get_u8(r, &u8) == 0 && u8 == 255);
    T_OK(gms_ckpt_get_i32(r, &i32) == 0 && i32 == INT32_MIN);
    T_OK(gms_ckpt_get_i32(r, &i32) == 0 && i32 == -1);
    T_OK(gms_ckpt_get_u32(r, &u32) == 0 && u32 == UINT32_MAX);
    T_OK(gms_ckpt_get_i64(r, &i64) == 0 && i64 == INT64_MIN);
    T_OK(gms_ckpt_get_i64(r, &i64) == 0 && i64 == INT64_MAX);
    T_OK(gms_ckpt_get_u64(r, &u64) == 0 && u64 == UINT64_MAX);
    for (size_t i = 0; i < NPAT; i++) {
        T_OK(gms_ckpt_get_f64(r, &d) == 0);
        T_CHECK(bits(d) == F64_PATTERNS[i], "pattern %zu: %016llx", i, (unsigned long long)bits(d));
    }
    T_OK(gms_ckpt_get_f64(r, &d) == 0 && d == DBL_MIN / 2 && bits(d) == bits(DBL_MIN / 2));
    T_CHECK(gms_ckpt_close_section(r) == 0, "%s", gms_ckpt_reader_error(r));

    T_OK(gms_ckpt_open_section(r, "ARRS", 1, NULL) == 0);
    double f[NPAT];
    T_OK(gms_ckpt_get_f64s(r, f, NPAT) == 0);
    int same = 1;
    for (size_t i = 0; i < NPAT; i++) same &= bits(f[i]) == F64_PATTERNS[i];
    T_CHECK(same, "f64 array bits");
    int32_t ai[5];
    T_OK(gms_ckpt_get_i32s(r, ai, 5) == 0 && ai[0] == INT32_MIN && ai[1] == -1 && ai[4] == INT32_MAX);
    int64_t al[4];
    T_OK(gms_ckpt_get_i64s(r, al, 4) == 0 && al[0] == INT64_MIN && al[1] == -1 && al[3] == INT64_MAX);
    uint64_t au[4];
    T_OK(gms_ckpt_get_u64s(r, au, 4) == 0 && au[2] == UINT64_MAX && au[3] == 0x0123456789abcdefu);
    T_OK(gms_ckpt_get_f64s(r, NULL, 0) == 0);
    uint8_t b4[4];
    T_OK(gms_ckpt_get_bytes(r, b4, 4) == 0 && !memcmp(b4, "a\0b\xff", 4));
    const void *bp;
    size_t bn;
    T_OK(gms_ckpt_get_bytes_ref(r, &bp, &bn) == 0 && bn == 0);
    char s[32];
    T_OK(gms_ckpt_get_str(r, s, sizeof s) == 0 && !strcmp(s, "Shuttle Radar"));
    T_OK(gms_ckpt_get_str(r, s, sizeof s) == 0 && s[0] == '\0');
    const char *sp;
    size_t sn;
    T_OK(gms_ckpt_get_str_ref(r, &sp, &sn) == 0 && sn == 3 && !memcmp(sp, "RCS", 3));
    T_OK(gms_ckpt_close_section(r) == 0);

    gms_ckpt_item it;
    T_OK(gms_ckpt_peek(r, &it) == 0 && it.kind == GMS_CKPT_SECTION && !strcmp(it.tag, "MODL") &&
         it.version == 2);
    T_OK(gms_ckpt_open_section(r, NULL, 9, &ver) == 0 && ver == 2);   /* any tag */
    T_OK(gms_ckpt_open_section(r, "RDR1", 1, NULL) == 0);
    T_OK(gms_ckpt_get_f64(r, &d) == 0 && d == 1.5);
    T_OK(gms_ckpt_peek(r, &it) == 0 && it.kind == GMS_CKPT_END);
    T_OK(gms_ckpt_close_section(r) == 0);
    T_OK(gms_ckpt_open_section(r, "EMPT", 7, NULL) == 0 && gms_ckpt_close_section(r) == 0);
    size_t n;
    T_OK(gms_ckpt_get_count(r, 10, &n) == 0 && n == 2);
    T_OK(gms_ckpt_get_u8(r, &u8) == 0 && u8 == 1);
    T_OK(gms_ckpt_get_u8(r, &u8) == 0 && u8 == 2);
    T_OK(gms_ckpt_close_section(r) == 0);
    T_CHECK(gms_ckpt_reader_finish(r) == 0, "%s", gms_ckpt_reader_error(r));
    T_CHECK(gms_ckpt_reader_error(r) == NULL, "%s", gms_ckpt_reader_error(r));
    gms_ckpt_reader_free(r);

    /* the same writes give the same bytes, also from a reset writer */
    gms_ckpt_writer *w2 = sample();
    const uint8_t *d2;
    size_t n2;
    T_OK(gms_ckpt_writer_finish(w2, &d2, &n2) == 0 && n2 == size && !memcmp(d2, data, size));
    gms_ckpt_writer_reset(w2);
    T_OK(gms_ckpt_writer_finish(w2, &d2, &n2) == 0 && n2 == 72 + 32);   /* empty */
    gms_ckpt_writer_free(w2);
    gms_ckpt_writer_free(w);
}

/* the bytes on disk are those the header comment documents */
static void test_layout(void)
{
    gms_ckpt_writer *w = gms_ckpt_writer_new();
    gms_ckpt_writer_header(w)->step = 7;
    gms_ckpt_writer_header(w)->time = -0.0;
    gms_ckpt_writer_set_meta(w, "k", "vv");
    gms_ckpt_begin(w, "AB C", 5);
    gms_ckpt_put_i32(w, -2);
    gms_ckpt_end(w);
    const uint8_t *d;
    size_t n;
    T_OK(gms_ckpt_writer_finish(w, &d, &n) == 0);
    static const uint8_t head[20] = {0x89, 'G', 'M', 'S', 'C', 'K', '\r', '\n', 1, 0, 0, 0,
                                     72 + 19 + 22 + 32, 0, 0, 0, 0, 0, 0, 0};
    T_OK(n == 72 + 19 + 22 + 32);
    T_OK(!memcmp(d, head, 20));
    T_OK(d[52] == 7 && d[53] == 0 && d[67] == 0x80 && d[60] == 0);   /* step; -0.0 sign bit */
    T_OK(d[68] == 1 && d[72] == 1 && d[80] == 'k' && d[81] == 2 && d[89] == 'v');
    static const uint8_t body[22] = {0x40, 'A', 'B', ' ', 'C', 5, 0, 0, 0, 5, 0, 0, 0, 0, 0, 0, 0,
                                     0x02, 0xfe, 0xff, 0xff, 0xff};
    T_OK(!memcmp(d + 91, body, 22));
    uint8_t sum[GMS_HASH_SIZE];
    gms_hash_bytes(d, n - 32, sum);
    T_OK(!memcmp(sum, d + n - 32, 32));
    gms_ckpt_writer_free(w);
}

static void test_truncation(void)
{
    gms_ckpt_writer *w = sample();
    const uint8_t *data;
    size_t size;
    gms_ckpt_writer_finish(w, &data, &size);
    uint8_t *copy = malloc(size + 1);
    int accepted = 0, unclear = 0;
    for (size_t len = 0; len < size; len++) {
        memcpy(copy, data, len);   /* a copy of exactly len bytes, so ASan sees any overread */
        uint8_t *exact = malloc(len ? len : 1);
        memcpy(exact, data, len);
        gms_ckpt_reader *r = gms_ckpt_reader_open(exact, len);
        const char *e = gms_ckpt_reader_error(r);
        if (!e) accepted++;
        else if (!(len == 0 ? has(e, "empty") : has(e, "truncated"))) {
            if (!unclear) fprintf(stderr, "  length %zu: %s\n", len, e);
            unclear++;
        }
        gms_ckpt_reader_free(r);
        free(exact);
    }
    T_CHECK(accepted == 0, "%d truncations accepted", accepted);
    T_CHECK(unclear == 0, "%d truncations refused without saying so", unclear);
    /* one byte more */
    memcpy(copy, data, size);
    copy[size] = 0;
    gms_ckpt_reader *r = gms_ckpt_reader_open(copy, size + 1);
    T_MSG(gms_ckpt_reader_error(r), "trailing data");
    gms_ckpt_reader_free(r);
    free(copy);
    gms_ckpt_writer_free(w);
}

static void test_bit_flips(void)
{
    gms_ckpt_writer *w = sample();
    const uint8_t *data;
    size_t size;
    gms_ckpt_writer_finish(w, &data, &size);
    uint8_t *copy = malloc(size);
    int accepted = 0, wrong = 0;
    for (size_t i = 0; i < size; i++)
        for (int b = 0; b < 8; b++) {
            memcpy(copy, data, size);
            copy[i] ^= (uint8_t)(1u << b);
            gms_ckpt_reader *r = gms_ckpt_reader_open(copy, size);
            const char *e = gms_ckpt_reader_error(r);
            const char *want = i < 8 ? "bad magic"
                             : i < 12 ? (i == 8 && b == 0 ? "version 0 is invalid" : "newer than")
                             : i < 20 ? "the header says"
                             : "checksum mismatch";
            if (!e) accepted++;
            else if (!has(e, want)) {
                if (!wrong) fprintf(stderr, "  byte %zu bit %d: %s (expected %s)\n", i, b, e, want);
                wrong++;
            }
            gms_ckpt_reader_free(r);
        }
    T_CHECK(accepted == 0, "%d bit flips accepted", accepted);
    T_CHECK(wrong == 0, "%d bit flips refused with an unexpected message", wrong);
    T_CHECK(size * 8 > 4000, "the sample has %zu bytes", size);
    free(copy);
    gms_ckpt_writer_free(w);
}

/* a file with the given body and a valid checksum, as only a faulty or
 * hostile writer makes */
static size_t forge(uint8_t *out, uint32_t version, const uint8_t *body, size_t n)
{
    if (72 + n + 32 > 1024) abort();   /* the callers' buffers */
    memset(out, 0, 72);
    memcpy(out, "\x89GMSCK\r\n", 8);
    out[8] = (uint8_t)version;
    out[9] = (uint8_t)(version >> 8);
    out[10] = (uint8_t)(version >> 16);
    out[11] = (uint8_t)(version >> 24);
    size_t len = 72 + n + 32;
    for (int i = 0; i < 8; i++) out[12 + i] = (uint8_t)((uint64_t)len >> (8 * i));
    if (n) memcpy(out + 72, body, n);
    gms_hash_bytes(out, 72 + n, out + 72 + n);
    return len;
}

static const char *open_err(const uint8_t *d, size_t n, char *buf, size_t cap)
{
    gms_ckpt_reader *r = gms_ckpt_reader_open(d, n);
    const char *e = gms_ckpt_reader_error(r);
    snprintf(buf, cap, "%s", e ? e : "");
    gms_ckpt_reader_free(r);
    return buf;
}

static void test_foreign_and_future(void)
{
    char msg[512];
    uint8_t f[1024];
    T_MSG(open_err((const uint8_t *)"PK\3\4 this is a zip file, or some other thing", 44, msg,
                   sizeof msg), "not a gms checkpoint (bad magic)");
    T_MSG(open_err((const uint8_t *)"", 0, msg, sizeof msg), "empty file");
    size_t n = forge(f, 2, NULL, 0);
    T_MSG(open_err(f, n, msg, sizeof msg), "format version 2 is newer than this gms reads (1)");
    n = forge(f, 1, NULL, 0);
    T_MSG(open_err(f, n, msg, sizeof msg), "");
    T_CHECK(msg[0] == '\0', "a forged empty v1 file is valid: %s", msg);

    /* the reader refuses malformed items without reading past them or
     * allocating by their lengths */
    static const uint8_t huge_array[] = {0x16, 0, 0, 0, 0, 0, 0, 0, 0x40};   /* 2^62 f64 */
    n = forge(f, 1, huge_array, sizeof huge_array);
    gms_ckpt_reader *r = gms_ckpt_reader_open(f, n);
    double d[1];
    T_OK(gms_ckpt_get_f64s(r, d, 1) == -1);
    T_MSG(gms_ckpt_reader_error(r), "byte 72: f64 array of 4611686018427387904 elements runs past the end");
    gms_ckpt_reader_free(r);

    static const uint8_t unknown[] = {0x7f, 1, 2, 3};
    n = forge(f, 1, unknown, sizeof unknown);
    r = gms_ckpt_reader_open(f, n);
    gms_ckpt_item it;
    T_OK(gms_ckpt_peek(r, &it) == -1);
    T_MSG(gms_ckpt_reader_error(r), "unknown item kind 0x7f");
    gms_ckpt_reader_free(r);

    /* a nested section longer than its parent */
    static const uint8_t nest[] = {0x40, 'O', 'U', 'T', 'R', 1, 0, 0, 0, 18, 0, 0, 0, 0, 0, 0, 0,
                                   0x40, 'I', 'N', 'N', 'R', 1, 0, 0, 0, 2, 0, 0, 0, 0, 0, 0, 0, 0};
    n = forge(f, 1, nest, sizeof nest);
    r = gms_ckpt_reader_open(f, n);
    T_OK(gms_ckpt_open_section(r, "OUTR", 1, NULL) == 0);
    T_OK(gms_ckpt_open_section(r, "INNR", 1, NULL) == -1);
    T_MSG(gms_ckpt_reader_error(r), "section OUTR, byte 89: section INNR of 2 bytes runs past the end of the section");
    gms_ckpt_reader_free(r);

    static const uint8_t nul_str[] = {0x21, 3, 0, 0, 0, 0, 0, 0, 0, 'a', 0, 'b'};
    n = forge(f, 1, nul_str, sizeof nul_str);
    r = gms_ckpt_reader_open(f, n);
    char s[8];
    T_OK(gms_ckpt_get_str(r, s, sizeof s) == -1 && s[0] == '\0');
    T_MSG(gms_ckpt_reader_error(r), "string holds a NUL byte");
    gms_ckpt_reader_free(r);

    /* metadata: an empty key, a key given twice */
    static const uint8_t empty_key[] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 'v'};
    n = forge(f, 1, empty_key, sizeof empty_key);
    f[68] = 1;
    gms_hash_bytes(f, n - 32, f + n - 32);
    T_MSG(open_err(f, n, msg, sizeof msg), "corrupted header: an empty metadata key");
    static const uint8_t twice[] = {1, 0, 0, 0, 0, 0, 0, 0, 'k', 0, 0, 0, 0, 0, 0, 0, 0,
                                    1, 0, 0, 0, 0, 0, 0, 0, 'k', 0, 0, 0, 0, 0, 0, 0, 0};
    n = forge(f, 1, twice, sizeof twice);
    f[68] = 2;
    gms_hash_bytes(f, n - 32, f + n - 32);
    T_MSG(open_err(f, n, msg, sizeof msg), "corrupted header: metadata key k appears twice");
    f[68] = 3;
    gms_hash_bytes(f, n - 32, f + n - 32);
    T_MSG(open_err(f, n, msg, sizeof msg), "corrupted header: 3 metadata entries");

    /* nesting deeper than the reader's stack */
    uint8_t deep[17 * (GMS_CKPT_MAX_DEPTH + 1)];
    size_t per = sizeof deep / (GMS_CKPT_MAX_DEPTH + 1);
    for (int i = 0; i <= GMS_CKPT_MAX_DEPTH; i++) {
        uint8_t *p = deep + per * (size_t)i;
        size_t inner = sizeof deep - per * (size_t)(i + 1);
        memcpy(p, "\x40" "DEEP" "\1\0\0\0", 9);
        for (int k = 0; k < 8; k++) p[9 + k] = (uint8_t)((uint64_t)inner >> (8 * k));
    }
    n = forge(f, 1, deep, sizeof deep);
    r = gms_ckpt_reader_open(f, n);
    int opened = 0;
    while (gms_ckpt_open_section(r, "DEEP", 1, NULL) == 0) opened++;
    T_OK(opened == GMS_CKPT_MAX_DEPTH);
    T_MSG(gms_ckpt_reader_error(r), "nested deeper than 16");
    gms_ckpt_reader_free(r);
}

/* a reader over a file of one section BODY v2 holding two f64 */
static gms_ckpt_reader *body_reader(gms_ckpt_writer **wp)
{
    gms_ckpt_writer *w = gms_ckpt_writer_new();
    gms_ckpt_begin(w, "BODY", 2);
    gms_ckpt_put_f64(w, 1.0);
    gms_ckpt_put_f64(w, 2.0);
    gms_ckpt_end(w);
    gms_ckpt_begin(w, "XTRA", 1);
    gms_ckpt_end(w);
    const uint8_t *d;
    size_t n;
    gms_ckpt_writer_finish(w, &d, &n);
    *wp = w;
    return gms_ckpt_reader_open(d, n);
}

static void test_section_refusals(void)
{
    gms_ckpt_writer *w;
    double d;
    int32_t i;

    gms_ckpt_reader *r = body_reader(&w);
    T_OK(gms_ckpt_open_section(r, "BODY", 2, NULL) == 0);
    T_OK(gms_ckpt_get_f64(r, &d) == 0 && d == 1.0);
    T_OK(gms_ckpt_close_section(r) == -1);
    T_MSG(gms_ckpt_reader_error(r), "section BODY, byte 98: 9 bytes left unread at the end of the section (next: f64)");
    /* sticky: later calls fail and keep the first message */
    T_OK(gms_ckpt_get_f64(r, &d) == -1 && d == 0);
    T_MSG(gms_ckpt_reader_error(r), "9 bytes left unread");
    gms_ckpt_reader_free(r);
    gms_ckpt_writer_free(w);

    r = body_reader(&w);
    gms_ckpt_open_section(r, "BODY", 2, NULL);
    gms_ckpt_get_f64(r, &d);
    gms_ckpt_get_f64(r, &d);
    T_OK(gms_ckpt_get_f64(r, &d) == -1);
    T_MSG(gms_ckpt_reader_error(r), "section BODY, byte 107: expected f64, found the end of the section");
    gms_ckpt_reader_free(r);
    gms_ckpt_writer_free(w);

    r = body_reader(&w);
    T_OK(gms_ckpt_open_section(r, "RING", 2, NULL) == -1);
    T_MSG(gms_ckpt_reader_error(r), "byte 72: expected section RING, found section BODY");
    gms_ckpt_reader_free(r);
    gms_ckpt_writer_free(w);

    r = body_reader(&w);
    T_OK(gms_ckpt_open_section(r, "BODY", 1, NULL) == -1);
    T_MSG(gms_ckpt_reader_error(r), "section BODY version 2 is newer than this gms reads (1)");
    gms_ckpt_reader_free(r);
    gms_ckpt_writer_free(w);

    r = body_reader(&w);
    gms_ckpt_open_section(r, "BODY", 2, NULL);
    T_OK(gms_ckpt_get_i32(r, &i) == -1);
    T_MSG(gms_ckpt_reader_error(r), "expected i32, found f64");
    gms_ckpt_reader_free(r);
    gms_ckpt_writer_free(w);

    r = body_reader(&w);
    T_OK(gms_ckpt_get_f64(r, &d) == -1);
    T_MSG(gms_ckpt_reader_error(r), "byte 72: expected f64, found section BODY");
    gms_ckpt_reader_free(r);
    gms_ckpt_writer_free(w);

    r = body_reader(&w);
    gms_ckpt_open_section(r, "BODY", 2, NULL);
    gms_ckpt_skip(r);
    gms_ckpt_skip(r);
    gms_ckpt_close_section(r);
    T_OK(gms_ckpt_reader_finish(r) == -1);
    T_MSG(gms_ckpt_reader_error(r), "17 bytes left unread after the last item read (next: section XTRA)");
    gms_ckpt_reader_free(r);
    gms_ckpt_writer_free(w);

    r = body_reader(&w);
    gms_ckpt_open_section(r, "BODY", 2, NULL);
    T_OK(gms_ckpt_reader_finish(r) == -1);
    T_MSG(gms_ckpt_reader_error(r), "section BODY not closed");
    gms_ckpt_reader_free(r);
    gms_ckpt_writer_free(w);

    r = body_reader(&w);
    T_OK(gms_ckpt_skip(r) == 0 && gms_ckpt_skip(r) == 0);
    T_OK(gms_ckpt_close_section(r) == -1);
    T_MSG(gms_ckpt_reader_error(r), "without an open section");
    gms_ckpt_reader_free(r);
    gms_ckpt_writer_free(w);
}

static void test_shape_refusals(void)
{
    gms_ckpt_writer *w = gms_ckpt_writer_new();
    double three[3] = {1, 2, 3};
    gms_ckpt_put_f64s(w, three, 3);
    gms_ckpt_put_str(w, "a long model name");
    gms_ckpt_put_u64(w, 1000);
    gms_ckpt_put_u64(w, 5);
    gms_ckpt_put_bytes(w, "xyz", 3);
    const uint8_t *d;
    size_t n;
    gms_ckpt_writer_finish(w, &d, &n);

    double four[4];
    gms_ckpt_reader *r = gms_ckpt_reader_open(d, n);
    T_OK(gms_ckpt_get_f64s(r, four, 4) == -1);
    T_MSG(gms_ckpt_reader_error(r), "f64 array of 3 elements, expected 4");
    gms_ckpt_reader_free(r);

    r = gms_ckpt_reader_open(d, n);
    gms_ckpt_skip(r);
    char s[8];
    T_OK(gms_ckpt_get_str(r, s, sizeof s) == -1);
    T_MSG(gms_ckpt_reader_error(r), "string of 17 bytes exceeds the reader's buffer of 8");
    gms_ckpt_reader_free(r);

    r = gms_ckpt_reader_open(d, n);
    gms_ckpt_skip(r);
    gms_ckpt_skip(r);
    size_t c;
    T_OK(gms_ckpt_get_count(r, 100, &c) == -1 && c == 0);
    T_MSG(gms_ckpt_reader_error(r), "count 1000 exceeds the limit 100");
    gms_ckpt_reader_free(r);

    r = gms_ckpt_reader_open(d, n);
    gms_ckpt_skip(r);
    gms_ckpt_skip(r);
    T_OK(gms_ckpt_get_count(r, 100000, &c) == -1);
    T_MSG(gms_ckpt_reader_error(r), "count 1000 exceeds the 21 bytes left in the checkpoint");
    gms_ckpt_reader_free(r);

    r = gms_ckpt_reader_open(d, n);
    gms_ckpt_skip(r);
    gms_ckpt_skip(r);
    gms_ckpt_skip(r);
    T_OK(gms_ckpt_get_count(r, 5, &c) == 0 && c == 5);
    uint8_t b[2];
    T_OK(gms_ckpt_get_bytes(r, b, 2) == -1);
    T_MSG(gms_ckpt_reader_error(r), "byte string of 3 bytes, expected 2");
    gms_ckpt_reader_free(r);
    gms_ckpt_writer_free(w);
}

static void test_config_mismatch(void)
{
    gms_ckpt_writer *w = gms_ckpt_writer_new();
    gms_hash_bytes("scenario A", 10, gms_ckpt_writer_header(w)->config_hash);
    const uint8_t *d;
    size_t n;
    gms_ckpt_writer_finish(w, &d, &n);
    uint8_t a[GMS_HASH_SIZE], b[GMS_HASH_SIZE];
    gms_hash_bytes("scenario A", 10, a);
    gms_hash_bytes("scenario B", 10, b);
    gms_ckpt_reader *r = gms_ckpt_reader_open(d, n);
    T_OK(gms_ckpt_reader_check_config(r, a) == 0);
    T_OK(gms_ckpt_reader_check_config(r, b) == -1);
    char ha[65], hb[65], want[200];
    snprintf(want, sizeof want, "written for configuration %s, but this one hashes to %s",
             gms_hash_hex(a, ha), gms_hash_hex(b, hb));
    T_MSG(gms_ckpt_reader_error(r), want);
    gms_ckpt_reader_free(r);
    gms_ckpt_writer_free(w);
}

static void test_writer_refusals(void)
{
    gms_ckpt_writer *w = gms_ckpt_writer_new();
    T_OK(gms_ckpt_begin(w, "BOD", 1) == -1);
    T_MSG(gms_ckpt_writer_error(w), "a section tag is 4 characters");
    gms_ckpt_writer_reset(w);
    T_OK(gms_ckpt_writer_error(w) == NULL);
    T_OK(gms_ckpt_begin(w, "BOD\n", 1) == -1);
    gms_ckpt_writer_reset(w);
    T_OK(gms_ckpt_end(w) == -1);
    T_MSG(gms_ckpt_writer_error(w), "gms_ckpt_end without an open section");
    gms_ckpt_writer_reset(w);
    gms_ckpt_begin(w, "BODY", 1);
    gms_ckpt_begin(w, "RING", 1);
    T_OK(gms_ckpt_writer_finish(w, NULL, NULL) == -1);
    T_MSG(gms_ckpt_writer_error(w), "section BODY/RING not ended");
    gms_ckpt_writer_reset(w);
    T_OK(gms_ckpt_put_strn(w, "a\0b", 3) == -1);
    T_MSG(gms_ckpt_writer_error(w), "holds no NUL byte");
    gms_ckpt_writer_reset(w);
    T_OK(gms_ckpt_writer_finish(w, NULL, NULL) == 0);
    T_OK(gms_ckpt_put_u8(w, 1) == -1);
    T_MSG(gms_ckpt_writer_error(w), "finished");
    gms_ckpt_writer_reset(w);
    int ok = 0;
    for (int i = 0; i < GMS_CKPT_MAX_DEPTH + 1; i++) ok += gms_ckpt_begin(w, "DEEP", 1) == 0;
    T_OK(ok == GMS_CKPT_MAX_DEPTH);
    T_MSG(gms_ckpt_writer_error(w), "nested deeper than 16");
    gms_ckpt_writer_free(w);
}

static void test_files(void)
{
    char dir[] = "/tmp/gms-ckpt-XXXXXX";
    if (!mkdtemp(dir)) {
        T_CHECK(0, "mkdtemp");
        return;
    }
    char path[256], tmp[300];
    snprintf(path, sizeof path, "%s/checkpoint-100.gmsck", dir);
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    gms_ckpt_writer *w = sample();
    T_CHECK(gms_ckpt_writer_write_file(w, path) == 0, "%s", gms_ckpt_writer_error(w));
    T_OK(access(tmp, F_OK) != 0);   /* renamed into place */
    const uint8_t *d;
    size_t n;
    gms_ckpt_writer_finish(w, &d, &n);

    gms_ckpt_reader *r = gms_ckpt_reader_open_file(path, 0);
    T_CHECK(gms_ckpt_reader_error(r) == NULL, "%s", gms_ckpt_reader_error(r));
    T_OK(gms_ckpt_reader_header(r)->step == 123456789012345u);
    T_OK(gms_ckpt_open_section(r, "SCAL", 3, NULL) == 0);
    gms_ckpt_reader_free(r);

    r = gms_ckpt_reader_open_file(path, n - 1);
    T_MSG(gms_ckpt_reader_error(r), "larger than the limit");
    gms_ckpt_reader_free(r);
    r = gms_ckpt_reader_open_file(path, n);
    T_OK(gms_ckpt_reader_error(r) == NULL);
    gms_ckpt_reader_free(r);

    char missing[300];
    snprintf(missing, sizeof missing, "%s/none.gmsck", dir);
    r = gms_ckpt_reader_open_file(missing, 0);
    T_MSG(gms_ckpt_reader_error(r), "cannot open: ");
    gms_ckpt_reader_free(r);

    char baddir[300];
    snprintf(baddir, sizeof baddir, "%s/no/such/dir.gmsck", dir);
    T_OK(gms_ckpt_writer_write_file(w, baddir) == -1);
    T_MSG(gms_ckpt_writer_error(w), "cannot create the temporary file");
    gms_ckpt_writer_free(w);
    remove(path);
    rmdir(dir);
}

int main(void)
{
    T_RUN(test_sha256_fips);
    T_RUN(test_sha256_incremental);
    T_RUN(test_hash_parts);
    T_RUN(test_round_trip);
    T_RUN(test_layout);
    T_RUN(test_truncation);
    T_RUN(test_bit_flips);
    T_RUN(test_foreign_and_future);
    T_RUN(test_section_refusals);
    T_RUN(test_shape_refusals);
    T_RUN(test_config_mismatch);
    T_RUN(test_writer_refusals);
    T_RUN(test_files);
    T_END();
}
