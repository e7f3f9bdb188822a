/* Reading a whole file in the tests. */
#ifndef GMS_TEST_TFILE_H
#define GMS_TEST_TFILE_H
#include <stdio.h>
#include <stdlib.h>

/* The file at path, NUL-terminated; *len (when len is not NULL) gets its
 * size, so binary files work too.  NULL when it cannot be read whole. */
static inline char *t_read_file(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    long n = -1;
    if (fseek(f, 0, SEEK_END) == 0) n = ftell(f);
    char *b = n >= 0 && fseek(f, 0, SEEK_SET) == 0 ? malloc((size_t)n + 1) : NULL;
    if (b && fread(b, 1, (size_t)n, f) != (size_t)n) {
        free(b);
        b = NULL;
    }
    fclose(f);
    if (!b) return NULL;
    b[n] = 0;
    if (len) *len = (size_t)n;
    return b;
}
#endif
