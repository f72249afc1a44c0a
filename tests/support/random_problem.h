/* Random planning problems for the quality benchmark and the tests. */
#ifndef SM_RANDOM_PROBLEM_H
#define SM_RANDOM_PROBLEM_H

#include "sm_internal.h"

typedef struct {
    sm_request req; /* its obstacles point into obstacles[] */
    sm_obstacle obstacles[4];
} sm_random_problem_t;

/* The next problem from rng: the same seed gives the same sequence. */
void sm_random_problem(sm_rng *rng, sm_random_problem_t *pr);

#endif
