/* The seven-joint arm's shortest duration.
 *
 * The planar arm's is proven between the samples by bounds on its closed
 * form's derivatives; this IK has no compact derivative.  So the duration
 * is found on the motion itself, whatever the samples: the need (the
 * largest over the joints of |q̇| / v_max and √(|q̈| / a_max) at T = 1) on
 * a grid of DURATION_GRID instants and at the samples, then the
 * DURATION_PEAKS highest peaks of the grid refined by golden-section search
 * between their neighbours (a narrow one, near a singular pose, can rise
 * far above its grid points), with a margin of DURATION_TOL.  A close
 * estimate, not a proof: checks never say swept_rates. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "arm.h"
#include "path.h"
#include "srs.h"
#include "srs_model.h"
#include "theta.h"
#include "timing.h"

#define DURATION_GRID 2048
#define DURATION_PEAKS 64
#define DURATION_ITERATIONS 48
#define DURATION_TOL 1e-6

typedef struct {
    double need; /* the largest duration an instant needs so far */
    int joint;
    unsigned limit;
} duration_need;

/* The need at tau (0 where the path is out of reach: no rates, and the
 * plan is infeasible anyway); d, if not NULL, takes it if larger. */
static double need_at(const sm_problem *pb, const sm_theta_poly *poly, double tau, duration_need *d)
{
    const sm_srs_problem *sp = sm_srs_of(pb);
    double sc[4], q[7], q_d[7], q_dd[7], qd[7], qdd[7], most = 0.0;
    sm_time_scaling(pb->timing, tau, sc);
    sm_pose3 flange = {sm_orientation_at(&sp->R_i, &sp->R_f, sc[0]), sm_path3_eval(&sp->path, sc[0])};
    sm_srs_form f;
    sm_srs_form_of(&sp->arm, &flange, sp->gc.gc4, &f);
    if (!(fabs(f.c4) <= 1.0))
        return 0.0;
    sm_srs_joints_at(&f, sm_theta_g_eval(poly, sc[0], NULL, NULL), sp->gc, q);
    sm_srs_joint_derivs(pb, poly, sc[0], q, q_d, q_dd);
    sm_rates_in_time(sc, 1.0, 7, q_d, q_dd, qd, qdd);
    for (int j = 0; j < 7; j++) {
        double v = pb->has_velocity_limits ? fabs(qd[j]) / sp->velocity_max[j] : 0.0;
        double a = pb->has_acceleration_limits ? sqrt(fabs(qdd[j]) / sp->acceleration_max[j]) : 0.0;
        if (d && v > d->need)
            *d = (duration_need){v, j, SM_FLAG_VELOCITY_LIMIT};
        if (d && a > d->need)
            *d = (duration_need){a, j, SM_FLAG_ACCEL_LIMIT};
        most = fmax(most, fmax(v, a));
    }
    return most;
}

/* The highest need on [lo, hi] about a grid peak, by golden-section search. */
static void refine_peak(const sm_problem *pb, const sm_theta_poly *poly, double lo, double hi, duration_need *d)
{
    const double g = 0.5 * (sqrt(5.0) - 1.0);
    double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
    double fa = need_at(pb, poly, a, d), fb = need_at(pb, poly, b, d);
    for (int k = 0; k < DURATION_ITERATIONS; k++) {
        if (fa >= fb) {
            hi = b, b = a, fb = fa;
            a = hi - g * (hi - lo);
            fa = need_at(pb, poly, a, d);
        } else {
            lo = a, a = b, fa = fb;
            b = lo + g * (hi - lo);
            fb = need_at(pb, poly, b, d);
        }
    }
}

int sm_srs_shortest_duration(const sm_problem *pb, double a6, double *duration, double *lower, int *joint,
                             unsigned *limit)
{
    sm_theta_poly poly = sm_theta_g_coeffs(a6, pb->theta_i, pb->theta_f);
    duration_need d = {0.0, 0, SM_FLAG_VELOCITY_LIMIT};
    double grid[DURATION_GRID + 1];
    for (int i = 0; i < pb->num_samples; i++)
        need_at(pb, &poly, pb->tau[i], &d);
    for (int k = 0; k <= DURATION_GRID; k++)
        grid[k] = need_at(pb, &poly, (double)k / DURATION_GRID, &d);
    int peak[DURATION_PEAKS], peaks = 0;
    for (int k = 0; k <= DURATION_GRID; k++) { /* the highest local maxima, highest first */
        int up = k == 0 || grid[k] >= grid[k - 1], down = k == DURATION_GRID || grid[k] >= grid[k + 1];
        if (!(up && down) || (peaks == DURATION_PEAKS && grid[k] <= grid[peak[peaks - 1]]))
            continue;
        int at = peaks < DURATION_PEAKS ? peaks++ : peaks - 1;
        for (; at > 0 && grid[peak[at - 1]] < grid[k]; at--)
            peak[at] = peak[at - 1];
        peak[at] = k;
    }
    for (int p = 0; p < peaks; p++) {
        int k = peak[p];
        refine_peak(pb, &poly, (double)(k > 0 ? k - 1 : 0) / DURATION_GRID,
                    (double)(k < DURATION_GRID ? k + 1 : DURATION_GRID) / DURATION_GRID, &d);
    }
    *lower = d.need;
    *duration = d.need * (1.0 + DURATION_TOL);
    *joint = d.joint;
    *limit = d.limit;
    return 0;
}

