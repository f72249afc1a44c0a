/* The local refinement with NLopt's COBYLA (refine.c). */
#ifndef SM_REFINE_H
#define SM_REFINE_H

#include "arm.h"
#include "deadline.h"
#include "ga.h"

/* The refinement engine: COBYLA over space from given points, keeping the
 * best point the flag check confirms.  cost is what is minimised;
 * violation is continuous, <= 0 where feasible (a guide: feasible decides,
 * counting its checks in *evaluations).  A plain struct: fill the first
 * six fields and the best so far (have_best 0: none), then consider and
 * run COBYLA as often as wanted; evaluations counts COBYLA's and
 * consider's. */
typedef struct {
    sm_ga_space space;
    double (*cost)(void *ctx, const double *x);
    double (*violation)(void *ctx, const double *x);
    int (*feasible)(void *ctx, const double *x, long *evaluations);
    void *ctx;
    int maxeval; /* per COBYLA run */
    sm_deadline *deadline; /* COBYLA stops once it has passed (NULL: never) */
    int have_best;
    double best_x[SM_GA_MAX_GENES], best_f;
    long evaluations;
    void *opt; /* the NLopt run under way: its force stop, for the deadline */
} sm_refiner;

/* x becomes the best when it costs less and is feasible. */
void sm_refiner_consider(sm_refiner *refiner, const double *x);
/* One COBYLA run from `from` (clamped to the space); 0 when NLopt failed. */
int sm_refiner_cobyla(sm_refiner *refiner, const double *from);

typedef struct {
    double a6;
    int feasible, nlopt_ok;
    long evaluations;
} sm_refine_outcome;

/* Refines the GA's answer locally: its best (ga->best_x), and the best
 * feasible finalist on the other side of the unconstrained optimum, since
 * the optimum may be the boundary on either side.  Never returns a worse
 * point than the GA's best when that one is feasible. */
void sm_refine(const sm_problem *prob, double lo, double hi, const sm_ga_outcome *ga,
               sm_refine_outcome *out);

#endif /* SM_REFINE_H */
