/* Did-you-mean hints: the nearest of some candidate names by
 * case-insensitive edit distance (adjacent transpositions count one edit).
 * libc only; the front end, the executive and the models share it. */
#include "gms/scan.h"
#include <string.h>

static int lower(int c) { return c >= 'A' && c <= 'Z' ? c + 32 : c; }

enum { NEAR_MAX = 128 };

/* case-insensitive edit distance with adjacent transpositions ("Frmae"
 * is one edit from "Frame"), giving up (returning limit+1) once every entry
 * of a row exceeds limit */
static int distance(const char *a, size_t la, const char *b, size_t lb, int limit)
{
    int r0[NEAR_MAX + 1], r1[NEAR_MAX + 1], r2[NEAR_MAX + 1];
    int *pp = r0, *prev = r1, *row = r2;
    for (size_t j = 0; j <= lb; j++) prev[j] = (int)j;
    for (size_t i = 1; i <= la; i++) {
        int best;
        row[0] = (int)i; best = row[0];
        for (size_t j = 1; j <= lb; j++) {
            int ca = lower((unsigned char)a[i - 1]), cb = lower((unsigned char)b[j - 1]);
            int v = prev[j - 1] + (ca != cb);
            if (prev[j] + 1 < v) v = prev[j] + 1;
            if (row[j - 1] + 1 < v) v = row[j - 1] + 1;
            if (i > 1 && j > 1 && ca == lower((unsigned char)b[j - 2]) &&
                lower((unsigned char)a[i - 2]) == cb && pp[j - 2] + 1 < v)
                v = pp[j - 2] + 1;
            row[j] = v;
            if (v < best) best = v;
        }
        if (best > limit) return limit + 1;
        int *t = pp; pp = prev; prev = row; row = t;
    }
    return prev[lb];
}

void gms_nearest_init(gms_nearest *nr, const char *name)
{
    nr->name = name; nr->best = NULL; nr->bestd = 1 << 30;
}

void gms_nearest_add(gms_nearest *nr, const char *cand)
{
    if (!cand) return;
    size_t la = strlen(nr->name), lb = strlen(cand);
    if (la > NEAR_MAX || lb > NEAR_MAX || la == 0 || lb == 0) return;
    if (la == lb && strcmp(nr->name, cand) == 0) return;   /* not a hint */
    size_t mx = la > lb ? la : lb;
    int limit = (int)(mx / 3); if (limit < 1) limit = 1;
    if ((size_t)limit >= mx) limit = (int)mx - 1;          /* not a rewrite */
    int dd = distance(nr->name, la, cand, lb, limit);
    if (dd <= limit && dd < nr->bestd) { nr->bestd = dd; nr->best = cand; }
}

const char *gms_diag_nearest(const char *name, const char *const *cands, int n)
{
    gms_nearest nr;
    if (!name) return NULL;
    gms_nearest_init(&nr, name);
    for (int i = 0; i < n; i++) if (cands[i]) gms_nearest_add(&nr, cands[i]);
    return nr.best;
}
