/* The exact solver over a6 and the feasible band (exact.c). */
#ifndef SM_EXACT_H
#define SM_EXACT_H

#include "arm.h"

typedef struct {
    double a6, unconstrained;
    int feasible;
    long evaluations;
} sm_exact_outcome;

void sm_exact_minimize(const sm_problem *prob, double lo, double hi, double resolution,
                       sm_exact_outcome *out);

/* The feasible intervals of a6 over [lo, hi] at the given grid resolution;
 * returns their number (at most max, *truncated set when there were more). */
int sm_feasible_band(const sm_problem *prob, double lo, double hi, double resolution,
                     sm_interval *intervals, int max, long *evaluations, int *truncated);

#endif /* SM_EXACT_H */
