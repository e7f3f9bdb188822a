/* Private to src/integ: the stage bits, the multistep coefficients and the
 * layout of the ring entries, shared by the generic path (integ.c) and the
 * particle path (fast.c). */
#ifndef GMS_INTEG_RING_H
#define GMS_INTEG_RING_H
#include "integ/integ.h"

#define S0 1
#define S1 2
#define S2 4
#define S3 8

/* Adams-Bashforth / Adams-Moulton and Stoermer / Cowell coefficients for
 * GMS_COWELL_K = 6 points, exact rationals (derived from the moment
 * conditions; docs/conventions.md). ab, st: f_n ... f_{n-5};
 * am, co: f_{n+1} ... f_{n-4}. */
static const double AB[6] = {4277 / 1440., -2641 / 480., 4991 / 720., -3649 / 720., 959 / 480., -95 / 288.};
static const double AM[6] = {95 / 288., 1427 / 1440., -133 / 240., 241 / 720., -173 / 1440., 3 / 160.};
static const double ST[6] = {317 / 240., -133 / 120., 187 / 120., -23 / 20., 109 / 240., -3 / 40.};
static const double CO[6] = {3 / 40., 209 / 240., 1 / 60., 7 / 120., -1 / 40., 1 / 240.};

#define TR(sim, k, s) GMS_TR(sim, k, s)
#define RR(sim, k, s) GMS_RR(sim, k, s)

/* Producer tags of ring entry k: after the tslot_cap translational slots
 * of each ring array one tag per slot, after the rotational slots two (rate,
 * quaternion).  A tag is the order of the method whose step made the entry,
 * TAG_START for an entry of the backward start, 0 for none (calloc). */
#define TAG_START 100.0
#define TTAG_AT(sim, s) ((size_t)(sim)->st->tslot_cap * GMS_TS + (size_t)(s))
#define WTAG_AT(sim, s) ((size_t)(sim)->st->rslot_cap * GMS_RS + 2 * (size_t)(s))
#define TTAG(sim, k, s) ((sim)->st->tring[k][TTAG_AT(sim, s)])
#define WTAG(sim, k, s) ((sim)->st->rring[k][WTAG_AT(sim, s)])
#define QTAG(sim, k, s) ((sim)->st->rring[k][WTAG_AT(sim, s) + 1])
enum { G_T = 1, G_W = 2, G_Q = 4 };   /* state groups */

static const double C_STAGE[4] = {0.0, 0.5, 0.5, 1.0};

/* The K - 1 steps between a group's K newest entries were all taken by a
 * method of at least the given order, or made by the backward start. */
static inline int hist_at_least(double *const *ring, size_t tag, int K, int order)
{
    for (int j = 0; j + 1 < K; j++)
        if (ring[j][tag] < order) return 0;
    return 1;
}

static inline int hist_valid(double *const *ring, size_t tag, int m)
{
    return hist_at_least(ring, tag, gms_methods_[m].multistep, gms_methods_[m].order);
}

#endif
