/* Errors, growable arrays and name tables: the utilities every layer uses. */
#include "base/base.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int gms_verr_(gms_sim *sim, int status, const char *fmt, va_list ap)
{
    if (sim) {
        vsnprintf(sim->err, sizeof sim->err, fmt, ap);
        sim->err_has_loc = 0;
    }
    return status;
}

int gms_err_(gms_sim *sim, int status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    gms_verr_(sim, status, fmt, ap);
    va_end(ap);
    return status;
}

int gms_finite_n_(const double *v, int n)
{
    double s = 0;
    for (int i = 0; i < n; i++) s += v[i] * 0.0;
    return s == 0.0;   /* NaN or Inf anywhere makes s NaN */
}

/* Grow an array to hold `need` elements; doubles capacity.  NULL on
 * failure with the old block intact. */
void *gms_grow_(void *p, int *cap, int need, size_t elem)
{
    if (need <= *cap) return p;
    size_t nc = *cap ? (size_t)*cap : 8;
    while (nc < (size_t)need) nc *= 2;
    if (nc > (size_t)0x7fffffff / 2 || nc * elem / elem != nc) return NULL;
    void *q = realloc(p, nc * elem);
    if (!q) return NULL;
    memset((char *)q + (size_t)*cap * elem, 0, (nc - (size_t)*cap) * elem);
    *cap = (int)nc;
    return q;
}

/* ---- name tables (FNV-1a, linear probing) ---- */
static uint32_t name_hash(const char *s)
{
    uint32_t h = 2166136261u;
    for (; *s; s++) h = (h ^ (unsigned char)*s) * 16777619u;
    return h;
}

int gms_names_find(const gms_names *t, const char *s)
{
    if (!t->hcap || !s) return -1;
    uint32_t m = (uint32_t)t->hcap - 1, i = name_hash(s) & m;
    for (;; i = (i + 1) & m) {
        int e = t->hash[i];
        if (!e) return -1;
        if (strcmp(t->name[e - 1], s) == 0) return e - 1;
    }
}

static int names_rehash(gms_names *t, int hcap)
{
    int *h = calloc((size_t)hcap, sizeof *h);
    if (!h) return -1;
    for (int k = 0; k < t->n; k++) {
        uint32_t m = (uint32_t)hcap - 1, i = name_hash(t->name[k]) & m;
        while (h[i]) i = (i + 1) & m;
        h[i] = k + 1;
    }
    free(t->hash);
    t->hash = h;
    t->hcap = hcap;
    return 0;
}

int gms_names_add(gms_names *t, const char *s)
{
    if (!s) return -1;
    if (gms_names_find(t, s) >= 0) return -2;
    if ((t->n + 1) * 2 > t->hcap && names_rehash(t, t->hcap ? t->hcap * 2 : 64)) return -1;
    char **nn = gms_grow_(t->name, &t->cap, t->n + 1, sizeof *t->name);
    if (!nn) return -1;
    t->name = nn;
    size_t len = strlen(s);
    char *c = malloc(len + 1);
    if (!c) return -1;
    memcpy(c, s, len + 1);
    t->name[t->n] = c;
    uint32_t m = (uint32_t)t->hcap - 1, i = name_hash(s) & m;
    while (t->hash[i]) i = (i + 1) & m;
    t->hash[i] = t->n + 1;
    return t->n++;
}

void gms_names_free(gms_names *t)
{
    for (int i = 0; i < t->n; i++) free(t->name[i]);
    free(t->name);
    free(t->hash);
    memset(t, 0, sizeof *t);
}
