/* Seeded random streams (one per model instance, owned by the simulation):
 * splitmix64 to seed, xoshiro256** to draw: small, fast, reproducible, and
 * plain data (four words), so a checkpoint saves a stream's position. */
#include "base/base.h"
#include <math.h>

static uint64_t splitmix(uint64_t *x)
{
    uint64_t z = (*x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

void gms_rng_seed(gms_rng *r, uint64_t x)
{
    for (int i = 0; i < 4; i++) r->s[i] = splitmix(&x);
}

static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

uint64_t gms_rng_u64(gms_rng *r)
{
    uint64_t *s = r->s;
    uint64_t v = rotl(s[1] * 5, 7) * 9, t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return v;
}

double gms_rng_uniform(gms_rng *r)
{
    return (double)(gms_rng_u64(r) >> 11) * (1.0 / 9007199254740992.0);
}

double gms_rng_normal(gms_rng *r)
{
    double u1 = gms_rng_uniform(r), u2 = gms_rng_uniform(r);
    if (u1 < 1e-300) u1 = 1e-300;
    return sqrt(-2 * log(u1)) * cos(2 * GMS_PI * u2);
}
