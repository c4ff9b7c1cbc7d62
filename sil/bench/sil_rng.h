/* Seeded pseudo-random numbers for the bench's sensor noise: splitmix64 (Steele, Lea,
 * Flood 2014) for uniform 64-bit words, Box-Muller for standard normal deviates.
 * Own implementation so that a seed gives the same noise on every libc. */
#ifndef SIL_SIL_RNG_H
#define SIL_SIL_RNG_H

#include <stdbool.h>
#include <stdint.h>

typedef struct {
    uint64_t s;        /* splitmix64 state                                  */
    bool have_spare;   /* Box-Muller yields two deviates; the second is kept */
    double spare;
} sil_rng_t;

void sil_rng_init(sil_rng_t *r, uint64_t seed);
uint64_t sil_rng_u64(sil_rng_t *r);
/* Uniform in (0, 1]: never 0, so log() in Box-Muller is finite. */
double sil_rng_uniform(sil_rng_t *r);
/* Standard normal deviate (mean 0, variance 1). */
double sil_rng_gauss(sil_rng_t *r);

#endif /* SIL_SIL_RNG_H */
