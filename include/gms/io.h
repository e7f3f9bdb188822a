/* gms output task: files written by a separate I/O thread from ring
 * buffers the computation fills, sized when a file is added (see
 * src/run/io.c). */
#ifndef GMS_IO_H
#define GMS_IO_H
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#define GMS_IO_MAX_CHANNELS 16
typedef struct gms_io gms_io;
/* formats one binary record into text (in the I/O thread); returns the
 * number of bytes written to out, or <0 */
typedef int (*gms_io_format_fn)(void *ctx, const void *rec, size_t n, char *out, size_t cap);

gms_io *gms_io_open(gms_io_format_fn fmt, void *ctx);
/* a file and its ring; returns the channel id or -1 (gms_io_error) */
int  gms_io_add_file(gms_io *io, const char *path, size_t ring_bytes);
/* before gms_io_start: the largest binary record the channel will take and
 * the largest text the format function makes of one (a new channel takes
 * none); -1 (gms_io_error) if the record cannot fit the ring */
int  gms_io_reserve(gms_io *io, int ch, size_t rec_max, size_t line_max);
int  gms_io_start(gms_io *io);
int  gms_io_text(gms_io *io, int ch, const char *s, size_t n);
int  gms_io_record(gms_io *io, int ch, const void *rec, size_t n);
/* wait until all queued output is written and flushed; -1 on a write error */
int  gms_io_flush(gms_io *io);
/* flush, then the number of bytes written to the channel's file so far (a
 * checkpoint records where each output stands); -1 on a write error */
int  gms_io_position(gms_io *io, int ch, uint64_t *bytes);
/* flush, stop the thread, close the files; on failure the message goes to
 * msg (may be NULL) */
int  gms_io_close(gms_io *io, char *msg, size_t msgn);
/* the message of the first failure (every failure records one) */
const char *gms_io_error(const gms_io *io);
/* Escape s[0..n) for a one-line text format: \n \r \t \\ and \xHH for
 * other control characters.  Writes at most cap-1 bytes and a NUL, never
 * splitting an escape; returns the length written, *used (may be NULL) the
 * input bytes it covers, so long text can be escaped in pieces. */
size_t gms_io_escape(char *out, size_t cap, const char *s, size_t n, size_t *used);
#endif
