/* The arm interface's entry points: the solvers and the final plan ask an
 * arm only through these, so that the planar 3R arm and the seven-joint
 * SRS arm share every solver, the deadline and the plan's summary. */
#include "sm_internal.h"

int sm_trajectory_evaluate(const sm_problem *pb, double a6, sm_sample *samples, int give_up_after,
                           unsigned *flags)
{
    return pb->model->evaluate(pb, a6, samples, give_up_after, flags, pb->swept);
}

int sm_samples_evaluate(const sm_problem *pb, double a6, sm_sample *samples, int give_up_after, unsigned *flags)
{
    return pb->model->evaluate(pb, a6, samples, give_up_after, flags, 0);
}

double sm_trajectory_violation(const sm_problem *pb, double a6) { return pb->model->violation(pb, a6); }
