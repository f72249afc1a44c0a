/* The arm interface: the robot registry (which model plans a robot) and
 * the entry points through which the solvers, the map and the final plan
 * ask an arm, so that the planar 3R arm and the seven-joint SRS arm share
 * every solver, the map, the deadline and the plan's summary. */
#include <math.h>

#include "arm.h"
#include "core.h"
#include "planar/planar.h"
#include "srs/srs_model.h"
#include "theta.h"

const sm_arm_model *sm_arm_model_of(sm_robot robot)
{
    switch (robot) {
    case SM_ROBOT_PLANAR3R: return &SM_PLANAR_MODEL;
    case SM_ROBOT_IIWA14:
    case SM_ROBOT_IIWA7:
    case SM_ROBOT_SRS: return &SM_SRS_MODEL;
    default: return NULL;
    }
}

const char *sm_robot_name(sm_robot robot)
{
    switch (robot) {
    case SM_ROBOT_PLANAR3R: return "planar3r";
    case SM_ROBOT_IIWA14: return "iiwa14";
    case SM_ROBOT_IIWA7: return "iiwa7";
    case SM_ROBOT_SRS: return "srs";
    default: return "unknown";
    }
}

int sm_robot_joints(sm_robot robot)
{
    const sm_arm_model *model = sm_arm_model_of(robot);
    return model ? model->joints : 0;
}

/* The arc length of the redundancy's polynomial: every arm minimises it. */
double sm_objective(const sm_problem *pb, double a6)
{
    sm_theta_poly poly = sm_theta_g_coeffs(a6, pb->theta_i, pb->theta_f);
    return sm_theta_g_arc_length(&poly);
}

double sm_nearest_turn(double target, double angle)
{
    return SM_TWO_PI * nearbyint((target - angle) / SM_TWO_PI);
}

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

double sm_sample_violation(const sm_problem *pb, int i, double a6) { return pb->model->sample_violation(pb, i, a6); }

int sm_sample_ball(const sm_problem *pb, int i, double a6, double rho) { return pb->model->sample_ball(pb, i, a6, rho); }
int sm_span_ball(const sm_problem *pb, int i, double a6, double rho) { return pb->model->span_ball(pb, i, a6, rho); }

double sm_sample_radius(const sm_problem *pb, int i, double a6, double rho_max)
{
    return pb->model->sample_radius(pb, i, a6, rho_max);
}

double sm_span_radius(const sm_problem *pb, int i, double a6, double rho_max)
{
    return pb->model->span_radius(pb, i, a6, rho_max);
}

double sm_sample_blocked(const sm_problem *pb, int i, double a6) { return pb->model->sample_blocked(pb, i, a6); }
