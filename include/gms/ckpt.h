/* gms checkpoint files and the configuration hash (src/base/ckpt.c,
 * src/base/sha256.c; libc only, no global state, errors are values).
 *
 * A producer (the engine, each model) appends typed items and nested
 * sections to a writer's growable memory buffer; the run driver fills the
 * header and writes the file.  A reader checks a whole file held in memory
 * (magic, version, length, checksum, header) when it is opened, then hands
 * the items back in the order they were written: every get names the kind
 * it expects, every section is opened by its tag and closed only when its
 * payload has been read exactly.  Any failure is sticky: later calls do
 * nothing and return -1, the first message stays (gms_ckpt_writer_error,
 * gms_ckpt_reader_error).  Messages never name the file; the caller
 * prefixes the path.
 *
 * FILE FORMAT, version 1.  All integers are little-endian, fixed width;
 * an f64 is the 64-bit IEEE 754 pattern of the double, stored as a u64
 * (so -0.0, NaN payloads and subnormals come back bit for bit).
 *
 *   offset  size  field
 *   0       8     magic: 89 47 4D 53 43 4B 0D 0A  ("\x89GMSCK\r\n"; the high
 *                 bit and the CR LF catch 7-bit and newline-converting copies)
 *   8       4     u32 format version (GMS_CKPT_FORMAT_VERSION)
 *   12      8     u64 total length L of the file in bytes, trailer included
 *   20      32    configuration hash (SHA-256, see gms_hash_* below)
 *   52      8     u64 step: the cycle count at which the state was saved
 *   60      8     f64 time of that cycle
 *   68      4     u32 M: number of metadata entries
 *   72      ...   M entries: u64 key length, key bytes, u64 value length,
 *                 value bytes (no NUL bytes, no terminator; keys unique)
 *   ...     ...   body: a sequence of items, up to byte L-32
 *   L-32    32    trailer: SHA-256 of bytes [0, L-32)
 *
 * An item is a u8 kind followed by its data:
 *   0x01 u8    1 byte          0x04 i64  8 bytes (two's complement)
 *   0x02 i32   4 bytes         0x05 u64  8 bytes
 *   0x03 u32   4 bytes         0x06 f64  8 bytes
 *   0x12 i32 array, 0x14 i64 array, 0x15 u64 array, 0x16 f64 array:
 *              u64 element count n, then n elements of that width
 *   0x20 bytes, 0x21 string: u64 length n, then n bytes (a string holds no
 *              NUL byte and has no terminator)
 *   0x40 section: 4-byte tag (ASCII 0x20..0x7E), u32 section version,
 *              u64 payload length n, then n bytes of payload, which is
 *              itself a sequence of items (sections nest, at most
 *              GMS_CKPT_MAX_DEPTH deep)
 * The body usually holds only sections, one per producer.  Each section
 * has its own version: a reader accepts versions up to the one it knows
 * and reads older layouts as it chooses.
 *
 * A reader refuses, with a message: a file shorter than its header says
 * (truncated) or longer (trailing data); a bad magic (not a checkpoint); a
 * format version above GMS_CKPT_FORMAT_VERSION (written by a newer gms); a
 * trailer that does not match (corrupted); a malformed header; an item of
 * another kind than the one asked for; an item running past the end of its
 * section; a section with another tag, a newer version, or payload left
 * unread when it is closed; and an array, byte string or string whose
 * stored length differs from the one asked for or exceeds the buffer.  No
 * read goes past the buffer and no allocation is sized by a length field
 * (lengths are checked against the bytes that remain first). */
#ifndef GMS_CKPT_H
#define GMS_CKPT_H
#include <stddef.h>
#include <stdint.h>

#define GMS_CKPT_FORMAT_VERSION 1u
#define GMS_CKPT_MAX_DEPTH 16
/* largest file gms_ckpt_reader_open_file accepts when given max_bytes 0 */
#define GMS_CKPT_DEFAULT_MAX_BYTES ((size_t)1 << 30)
#define GMS_HASH_SIZE 32

/* ---------------------------------------------------------------- hash */

/* SHA-256 (FIPS 180-4), incremental.  The configuration hash of a run is
 * taken over the preprocessed scenario text, every included file, every -D
 * each added with gms_hash_part so that the
 * boundaries between parts count. */
typedef struct gms_hash {
    uint32_t h[8];
    uint64_t nbytes;      /* message bytes so far */
    uint8_t  block[64];   /* pending partial block */
} gms_hash;

void gms_hash_init(gms_hash *c);
void gms_hash_update(gms_hash *c, const void *data, size_t n);
/* out receives GMS_HASH_SIZE bytes; c must be initialized again to reuse */
void gms_hash_final(gms_hash *c, uint8_t out[GMS_HASH_SIZE]);
/* one-shot SHA-256 of data[0..n) */
void gms_hash_bytes(const void *data, size_t n, uint8_t out[GMS_HASH_SIZE]);
/* a labelled part: hashes u64 strlen(label), label, u64 n, data (lengths
 * little-endian), so ("a","bc") and ("ab","c") differ.  Labels name what
 * the part is, e.g. "text", "include:orbit.inc", "define:N=3", "data:x.csv". */
void gms_hash_part(gms_hash *c, const char *label, const void *data, size_t n);
/* lower-case hex of a hash, NUL-terminated (65 bytes); returns out */
char *gms_hash_hex(const uint8_t h[GMS_HASH_SIZE], char out[2 * GMS_HASH_SIZE + 1]);

/* -------------------------------------------------------------- header */

typedef struct gms_ckpt_header {
    uint8_t  config_hash[GMS_HASH_SIZE];
    uint64_t step;        /* cycle count at the save */
    double   time;        /* time of that cycle */
} gms_ckpt_header;

/* item kinds (the u8 before every item) */
typedef enum gms_ckpt_kind {
    GMS_CKPT_END     = 0,    /* from gms_ckpt_peek: no more items in this section */
    GMS_CKPT_U8      = 0x01,
    GMS_CKPT_I32     = 0x02,
    GMS_CKPT_U32     = 0x03,
    GMS_CKPT_I64     = 0x04,
    GMS_CKPT_U64     = 0x05,
    GMS_CKPT_F64     = 0x06,
    GMS_CKPT_I32S    = 0x12,
    GMS_CKPT_I64S    = 0x14,
    GMS_CKPT_U64S    = 0x15,
    GMS_CKPT_F64S    = 0x16,
    GMS_CKPT_BYTES   = 0x20,
    GMS_CKPT_STR     = 0x21,
    GMS_CKPT_SECTION = 0x40
} gms_ckpt_kind;

/* -------------------------------------------------------------- writer */

typedef struct gms_ckpt_writer gms_ckpt_writer;

/* NULL only when out of memory */
gms_ckpt_writer *gms_ckpt_writer_new(void);
void gms_ckpt_writer_free(gms_ckpt_writer *w);
/* empties the writer (items, header, metadata, error) and keeps its
 * memory, so periodic checkpoints reuse one buffer */
void gms_ckpt_writer_reset(gms_ckpt_writer *w);
/* the header to be written; fill it any time before finish */
gms_ckpt_header *gms_ckpt_writer_header(gms_ckpt_writer *w);
/* a metadata entry (e.g. "gms_version", "scenario"); setting a key again
 * replaces its value */
int gms_ckpt_writer_set_meta(gms_ckpt_writer *w, const char *key, const char *value);
/* NULL while no call has failed */
const char *gms_ckpt_writer_error(const gms_ckpt_writer *w);

/* sections: tag is exactly 4 characters 0x20..0x7E; begin/end pairs nest */
int gms_ckpt_begin(gms_ckpt_writer *w, const char *tag, uint32_t version);
int gms_ckpt_end(gms_ckpt_writer *w);

int gms_ckpt_put_u8(gms_ckpt_writer *w, uint8_t v);
int gms_ckpt_put_i32(gms_ckpt_writer *w, int32_t v);
int gms_ckpt_put_u32(gms_ckpt_writer *w, uint32_t v);
int gms_ckpt_put_i64(gms_ckpt_writer *w, int64_t v);
int gms_ckpt_put_u64(gms_ckpt_writer *w, uint64_t v);
int gms_ckpt_put_f64(gms_ckpt_writer *w, double v);
int gms_ckpt_put_i32s(gms_ckpt_writer *w, const int32_t *a, size_t n);
int gms_ckpt_put_i64s(gms_ckpt_writer *w, const int64_t *a, size_t n);
int gms_ckpt_put_u64s(gms_ckpt_writer *w, const uint64_t *a, size_t n);
int gms_ckpt_put_f64s(gms_ckpt_writer *w, const double *a, size_t n);
int gms_ckpt_put_bytes(gms_ckpt_writer *w, const void *p, size_t n);
/* a string: s[0..n) must hold no NUL byte; put_str takes strlen(s) */
int gms_ckpt_put_strn(gms_ckpt_writer *w, const char *s, size_t n);
int gms_ckpt_put_str(gms_ckpt_writer *w, const char *s);

/* closes the file: every section must be ended.  After it the writer
 * takes no more items; *data (valid until reset or free) and *size are the
 * complete file.  Either pointer may be NULL. */
int gms_ckpt_writer_finish(gms_ckpt_writer *w, const uint8_t **data, size_t *size);
/* finishes if needed, then writes the file to path through path.tmp and a
 * rename, so a crash never leaves a half-written checkpoint under path */
int gms_ckpt_writer_write_file(gms_ckpt_writer *w, const char *path);

/* -------------------------------------------------------------- reader */

typedef struct gms_ckpt_reader gms_ckpt_reader;

/* what gms_ckpt_peek reports of the next item */
typedef struct gms_ckpt_item {
    gms_ckpt_kind kind;   /* GMS_CKPT_END at the end of the current section */
    uint64_t count;       /* array elements; bytes of a byte string or string;
                             payload bytes of a section; 1 for a scalar */
    char     tag[5];      /* a section's tag, NUL-terminated ("" otherwise) */
    uint32_t version;     /* a section's version (0 otherwise) */
    size_t   offset;      /* byte offset of the item in the file */
} gms_ckpt_item;

/* Checks data[0..size) and parses its header.  The reader borrows data,
 * which must outlive it.  Returns NULL only when out of memory; a refused
 * file gives a reader whose gms_ckpt_reader_error is set. */
gms_ckpt_reader *gms_ckpt_reader_open(const void *data, size_t size);
/* reads the whole file into memory the reader owns, refusing files larger
 * than max_bytes (0: GMS_CKPT_DEFAULT_MAX_BYTES), then as reader_open */
gms_ckpt_reader *gms_ckpt_reader_open_file(const char *path, size_t max_bytes);
void gms_ckpt_reader_free(gms_ckpt_reader *r);
/* NULL while nothing has been refused */
const char *gms_ckpt_reader_error(const gms_ckpt_reader *r);
/* after every section: refuses unread items and open sections */
int gms_ckpt_reader_finish(gms_ckpt_reader *r);

uint32_t gms_ckpt_reader_format_version(const gms_ckpt_reader *r);
const gms_ckpt_header *gms_ckpt_reader_header(const gms_ckpt_reader *r);
/* refuses (and records why, both hashes in hex) a checkpoint written for
 * another configuration than the one hashed to expected */
int gms_ckpt_reader_check_config(gms_ckpt_reader *r, const uint8_t expected[GMS_HASH_SIZE]);
/* the value of a metadata key, NUL-terminated; NULL if absent */
const char *gms_ckpt_reader_meta(const gms_ckpt_reader *r, const char *key);
size_t gms_ckpt_reader_meta_count(const gms_ckpt_reader *r);
/* entry i in file order; -1 if i is out of range */
int gms_ckpt_reader_meta_at(const gms_ckpt_reader *r, size_t i, const char **key, const char **value);

/* the next item of the current section, without consuming it; a
 * malformed item is refused here */
int gms_ckpt_peek(gms_ckpt_reader *r, gms_ckpt_item *it);
/* consumes the next item whatever its kind (a section with its payload) */
int gms_ckpt_skip(gms_ckpt_reader *r);

/* The next item must be a section tagged tag (NULL: any tag) whose version
 * is at most max_version; *version (may be NULL) receives it. */
int gms_ckpt_open_section(gms_ckpt_reader *r, const char *tag, uint32_t max_version,
                          uint32_t *version);
/* refuses a section whose payload was not read exactly */
int gms_ckpt_close_section(gms_ckpt_reader *r);

/* On failure every getter stores 0 (or an empty string) in its output. */
int gms_ckpt_get_u8(gms_ckpt_reader *r, uint8_t *v);
int gms_ckpt_get_i32(gms_ckpt_reader *r, int32_t *v);
int gms_ckpt_get_u32(gms_ckpt_reader *r, uint32_t *v);
int gms_ckpt_get_i64(gms_ckpt_reader *r, int64_t *v);
int gms_ckpt_get_u64(gms_ckpt_reader *r, uint64_t *v);
int gms_ckpt_get_f64(gms_ckpt_reader *r, double *v);
/* a u64 item used as a count of things that follow: refused above max or
 * above the bytes left in the section (each counted thing must take at
 * least one byte), so it can size an allocation safely */
int gms_ckpt_get_count(gms_ckpt_reader *r, uint64_t max, size_t *n);
/* arrays: the stored count must be exactly n */
int gms_ckpt_get_i32s(gms_ckpt_reader *r, int32_t *a, size_t n);
int gms_ckpt_get_i64s(gms_ckpt_reader *r, int64_t *a, size_t n);
int gms_ckpt_get_u64s(gms_ckpt_reader *r, uint64_t *a, size_t n);
int gms_ckpt_get_f64s(gms_ckpt_reader *r, double *a, size_t n);
/* a byte string of exactly n bytes */
int gms_ckpt_get_bytes(gms_ckpt_reader *r, void *p, size_t n);
/* a byte string of any length, as a view into the file's buffer */
int gms_ckpt_get_bytes_ref(gms_ckpt_reader *r, const void **p, size_t *n);
/* a string copied NUL-terminated into out[cap]; refused if it needs more */
int gms_ckpt_get_str(gms_ckpt_reader *r, char *out, size_t cap);
/* a string as a view into the buffer (not NUL-terminated) */
int gms_ckpt_get_str_ref(gms_ckpt_reader *r, const char **s, size_t *n);
#endif
