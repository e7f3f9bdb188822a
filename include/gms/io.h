/* gms output task: files written by a separate I/O thread from fixed-size
 * buffers the computation fills (see src/exec/io.c). */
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
int  gms_io_start(gms_io *io);
int  gms_io_text(gms_io *io, int ch, const char *s, size_t n);
int  gms_io_record(gms_io *io, int ch, const void *rec, size_t n);
/* wait until all queued output is written and flushed; -1 on a write error */
int  gms_io_flush(gms_io *io);
/* flush, stop the thread, close the files; on failure the message goes to
 * msg (may be NULL) */
int  gms_io_close(gms_io *io, char *msg, size_t msgn);
const char *gms_io_error(const gms_io *io);
#endif
