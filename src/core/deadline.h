/* The deadline of one plan (deadline.c), shared by the planner, which sets
 * it, and by the solvers and the arms' evaluations, which look at it.  It
 * knows nothing of either, as NLopt's nlopt_stopping knows nothing of the
 * algorithms that test it. */
#ifndef SM_DEADLINE_H
#define SM_DEADLINE_H

#include <stdatomic.h>

/* When the plan must be answered by (sm_seconds_now's clock; 0: never) and
 * whether that time has come.  From then on every search evaluation
 * (sm_samples_evaluate and sm_trajectory_evaluate without samples or
 * flags) says "every sample flagged" at once.  The answer is pessimistic,
 * so whatever a solver calls feasible was evaluated in full before the
 * deadline; the solvers check it between steps and stop with the best
 * they had. */
typedef struct {
    double at;
    int passed;
    const atomic_int *stop; /* the planner's sm_planner_stop, or NULL */
} sm_deadline;

/* A deadline seconds from now (0: none), also passed once *stop is set. */
sm_deadline sm_deadline_in(double seconds, const atomic_int *stop);
int sm_deadline_passed(sm_deadline *deadline); /* 0 for NULL */
/* A search evaluation (no samples, no flags) looks at the clock every 64
 * samples too, so that the deadline cuts short the one under way: one
 * evaluation of a long path can take milliseconds. */
#define SM_DEADLINE_CHECK_DUE(i, samples, flags) (((i) & 63) == 63 && !(samples) && !(flags))

#endif
