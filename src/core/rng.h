/* The GA's seeded generator (rng.c). */
#ifndef SM_RNG_H
#define SM_RNG_H

#include <stdint.h>

/* The seeded generator behind the GA: xoshiro256** seeded by splitmix64. */
typedef struct {
    uint64_t s[4];
} sm_rng;

void sm_rng_seed(sm_rng *rng, uint64_t seed);
uint64_t sm_rng_next(sm_rng *rng);
double sm_rng_uniform(sm_rng *rng); /* [0, 1) with 53 random bits */

#endif /* SM_RNG_H */
