/* The time scaling s(tau) and the rates in time (timing.c). */
#ifndef SM_TIMING_H
#define SM_TIMING_H

#include <selfmotion/selfmotion.h>

/* s(τ) and its first three derivatives. */
void sm_time_scaling(sm_timing timing, double tau, double s[4]);
/* Bounds on |s′|, |s″|, |s‴|, |s⁗| over [tau_a, tau_b]. */
void sm_time_scaling_bounds(sm_timing timing, double tau_a, double tau_b, double sup[4]);
/* q̇ and q̈ from the r-derivatives q_d, q_dd, where s = sm_time_scaling(τ). */
void sm_rates_in_time(const double s[4], double duration, int joints, const double *q_d, const double *q_dd,
                      double *qd, double *qdd);

/* One end of a stretch of motion: its τ and the joints' r-derivatives. */
typedef struct {
    double tau;
    double q_d[3], q_dd[3];
} sm_rate_end;

/* Bounds over [a.tau, b.tau] on |q̇| and |q̈| times T and T² (so for a
 * duration of 1), given sup_q[k][j], bounds on the (k+1)-th r-derivative
 * of q_j across the stretch (sup_q[3]: INFINITY where unknown). */
void sm_span_rate_bounds(sm_timing timing, const sm_rate_end *a, const sm_rate_end *b, const double sup_q[4][3],
                         double vel[3], double acc[3]);

#endif /* SM_TIMING_H */
