#include "sil_rng.h"

#include <math.h>

void sil_rng_init(sil_rng_t *r, uint64_t seed)
{
    r->s = seed;
    r->have_spare = false;
    r->spare = 0.0;
}

uint64_t sil_rng_u64(sil_rng_t *r)
{
    uint64_t z = (r->s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

double sil_rng_uniform(sil_rng_t *r)
{
    /* 53 random bits -> (0, 1] */
    return ((double)(sil_rng_u64(r) >> 11) + 1.0) * (1.0 / 9007199254740992.0);
}

double sil_rng_gauss(sil_rng_t *r)
{
    const double two_pi = 6.283185307179586;
    double u1, u2, rad;
    if (r->have_spare) {
        r->have_spare = false;
        return r->spare;
    }
    u1 = sil_rng_uniform(r);
    u2 = sil_rng_uniform(r);
    rad = sqrt(-2.0 * log(u1));
    r->spare = rad * sin(two_pi * u2);
    r->have_spare = true;
    return rad * cos(two_pi * u2);
}
