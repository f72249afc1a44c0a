/* Timing: how the path parameter r runs in time t (SPEC §4a).
 *
 * linear (the paper's): r = τ = t / T, so the path parameter moves at a
 * constant speed and the joints start and stop at full speed.
 * rest to rest (the default): r = s(τ), s(τ) = 10τ³ − 15τ⁴ + 6τ⁵, whose
 * first two derivatives vanish at both ends, so q̇ = q′ s′ / T and
 * q̈ = (q″ s′² + q′ s″) / T² do too, for every a6.
 *
 * The joints' derivatives in r (′) come from the kinematics; this file
 * turns them into time, and bounds what they can reach over a stretch of
 * τ from their values at its ends and bounds on them across it. */
#include <math.h>
#include <string.h>

#include "sm_internal.h"

const char *sm_timing_name(sm_timing timing) { return timing == SM_TIMING_LINEAR ? "linear" : "rest_to_rest"; }

int sm_timing_from_name(const char *name, sm_timing *out)
{
    if (!name)
        return 0;
    if (!strcmp(name, "rest_to_rest"))
        *out = SM_TIMING_REST_TO_REST;
    else if (!strcmp(name, "linear"))
        *out = SM_TIMING_LINEAR;
    else
        return 0;
    return 1;
}

void sm_time_scaling(sm_timing timing, double tau, double s[4])
{
    if (timing == SM_TIMING_LINEAR) {
        s[0] = tau, s[1] = 1.0, s[2] = 0.0, s[3] = 0.0;
        return;
    }
    double u = 1.0 - tau;
    s[0] = tau * tau * tau * (10.0 - tau * (15.0 - 6.0 * tau));
    s[1] = 30.0 * tau * tau * u * u;
    s[2] = 60.0 * tau * u * (1.0 - 2.0 * tau);
    s[3] = 60.0 * (1.0 - 6.0 * tau * u);
}

/* s′ rises on [0, ½] and falls on [½, 1]; |s″| ≤ 10/√3 (at τ = ½ ± √3/6)
 * and |s‴| ≤ 60 (at the ends) bound the rest. */
void sm_time_scaling_bounds(sm_timing timing, double tau_a, double tau_b, double sup[3])
{
    if (timing == SM_TIMING_LINEAR) {
        sup[0] = 1.0, sup[1] = 0.0, sup[2] = 0.0;
        return;
    }
    double peak = tau_a > 0.5 ? tau_a : tau_b < 0.5 ? tau_b : 0.5, s[4];
    sm_time_scaling(timing, peak, s);
    sup[0] = SM_BOUND_SLACK * s[1];
    sup[1] = SM_BOUND_SLACK * 10.0 / sqrt(3.0);
    sup[2] = 60.0;
}

void sm_rates_in_time(const double s[4], double duration, const double q_d[3], const double q_dd[3],
                      double qd[3], double qdd[3])
{
    double inv_t = 1.0 / duration;
    for (int j = 0; j < 3; j++) {
        qd[j] = q_d[j] * s[1] * inv_t;
        qdd[j] = (q_dd[j] * s[1] * s[1] + q_d[j] * s[2]) * inv_t * inv_t;
    }
}

/* A function f of τ with |f′| ≤ m on [τa, τb] keeps |f| below the mean of
 * its ends' |f| plus m h / 2. */
static double lipschitz_max(double fa, double fb, double m, double h) { return 0.5 * (fabs(fa) + fabs(fb) + m * h); }

void sm_span_rate_bounds(sm_timing timing, const sm_rate_end *a, const sm_rate_end *b,
                         const double sup_d[3], const double sup_dd[3],
                         const double sup_ddd[3], double vel[3], double acc[3])
{
    double ss[3], sa[4], sb[4], h = b->tau - a->tau;
    sm_time_scaling_bounds(timing, a->tau, b->tau, ss);
    sm_time_scaling(timing, a->tau, sa);
    sm_time_scaling(timing, b->tau, sb);
    for (int j = 0; j < 3; j++) {
        double d1 = sup_d[j], d2 = sup_dd[j], d3 = sup_ddd[j];
        /* V = q′ s′ and A = dV/dτ = q″ s′² + q′ s″; dA/dτ = q‴ s′³ + 3 q″ s′ s″ + q′ s‴ */
        double va = a->q_d[j] * sa[1], vb = b->q_d[j] * sb[1];
        double aa = a->q_dd[j] * sa[1] * sa[1] + a->q_d[j] * sa[2];
        double ab = b->q_dd[j] * sb[1] * sb[1] + b->q_d[j] * sb[2];
        double m_v = d2 * ss[0] * ss[0] + d1 * ss[1];
        double m_a = d3 * ss[0] * ss[0] * ss[0] + 3.0 * d2 * ss[0] * ss[1] + d1 * ss[2];
        vel[j] = SM_BOUND_SLACK * lipschitz_max(va, vb, m_v, h);
        acc[j] = SM_BOUND_SLACK * lipschitz_max(aa, ab, m_a, h);
    }
}
