/* The real-coded genetic algorithm and the cost it ranks by (ga.c). */
#ifndef SM_GA_H
#define SM_GA_H

#include <selfmotion/selfmotion.h>

#include "deadline.h"

/* How good a candidate is: fewer flagged samples first, then a lower
 * objective. */
typedef struct {
    int violations;
    double objective;
} sm_cost;

int sm_cost_better(const sm_cost *a, const sm_cost *b);

/* Computes the cost of x (space.genes values).  bar (NULL: none) is a cost
 * that x must beat to be of any use: once its objective is known, more than
 * sm_give_up_after(bar, objective) flagged samples settle that it does not,
 * and any count above that will do (with -1, no count need be computed). */
typedef void (*sm_cost_fn)(void *ctx, const double *x, const sm_cost *bar, sm_cost *cost);
int sm_give_up_after(const sm_cost *bar, double objective);

#define SM_GA_FINALISTS 64
#define SM_GA_MAX_GENES 3

/* The box the GA searches: gene g in [lo[g], hi[g]]. */
typedef struct {
    int genes;
    double lo[SM_GA_MAX_GENES], hi[SM_GA_MAX_GENES];
} sm_ga_space;

typedef struct {
    double best_x[SM_GA_MAX_GENES];
    sm_cost best;
    long evaluations;
    /* The final population's best, in rank order (the first is best_x). */
    int finalists;
    double finalist_x[SM_GA_FINALISTS][SM_GA_MAX_GENES];
    int finalist_violations[SM_GA_FINALISTS];
} sm_ga_outcome;

/* Minimises cost over the space with params' population, rates and seed
 * (its a6 range is the caller's to put in space), calling progress (if not
 * NULL) after every generation; returns SM_OK or SM_INTERNAL (out of
 * memory).  With one gene it is the paper's GA over a6.  Once the deadline
 * (NULL for none) has passed, no individual is evaluated again: those not
 * yet evaluated rank last, and the run ends with that generation. */
sm_status sm_ga_minimize(const sm_ga_params *params, const sm_ga_space *space, sm_cost_fn cost,
                         void *ctx, sm_deadline *deadline, sm_progress_fn progress, void *progress_ctx,
                         sm_ga_outcome *out);

#endif /* SM_GA_H */
