/* Timing: how the path parameter r runs in time t (docs/method.md §8).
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

#include "core.h"
#include "timing.h"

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

/* s′ rises on [0, ½] and falls on [½, 1]; |s″| ≤ 10/√3 (at τ = ½ ± √3/6),
 * |s‴| ≤ 60 and |s⁗| = |720 τ − 360| ≤ 360 (at the ends) bound the rest. */
void sm_time_scaling_bounds(sm_timing timing, double tau_a, double tau_b, double sup[4])
{
    if (timing == SM_TIMING_LINEAR) {
        sup[0] = 1.0, sup[1] = 0.0, sup[2] = 0.0, sup[3] = 0.0;
        return;
    }
    double peak = tau_a > 0.5 ? tau_a : tau_b < 0.5 ? tau_b : 0.5, s[4];
    sm_time_scaling(timing, peak, s);
    sup[0] = SM_BOUND_SLACK * s[1];
    sup[1] = SM_BOUND_SLACK * 10.0 / sqrt(3.0);
    sup[2] = 60.0;
    sup[3] = 360.0;
}

void sm_rates_in_time(const double s[4], double duration, int joints, const double *q_d, const double *q_dd,
                      double *qd, double *qdd)
{
    double inv_t = 1.0 / duration;
    for (int j = 0; j < joints; j++) {
        qd[j] = q_d[j] * s[1] * inv_t;
        qdd[j] = (q_dd[j] * s[1] * s[1] + q_d[j] * s[2]) * inv_t * inv_t;
    }
}

/* A function f of τ on [0, h] with |f'| <= m1 keeps |f| below the mean of
 * its ends' |f| plus m1 h / 2; with |f''| <= m2 below the larger of them
 * plus m2 h^2 / 8, the chord's sag, which closes in on a smooth peak
 * twice as fast.  m2 is INFINITY where f' jumps. */
static double span_max(double fa, double fb, double m1, double m2, double h)
{
    double first = 0.5 * (fabs(fa) + fabs(fb) + m1 * h);
    double second = isfinite(m2) ? fmax(fabs(fa), fabs(fb)) + 0.125 * m2 * h * h : INFINITY;
    return second < first ? second : first;
}

void sm_span_rate_bounds(sm_timing timing, const sm_rate_end *a, const sm_rate_end *b, const double sup_q[4][3],
                         double vel[3], double acc[3])
{
    double ss[4], sa[4], sb[4], h = b->tau - a->tau;
    sm_time_scaling_bounds(timing, a->tau, b->tau, ss);
    sm_time_scaling(timing, a->tau, sa);
    sm_time_scaling(timing, b->tau, sb);
    double s1 = ss[0], s2 = ss[1], s3 = ss[2], s4 = ss[3];
    for (int j = 0; j < 3; j++) {
        double d1 = sup_q[0][j], d2 = sup_q[1][j], d3 = sup_q[2][j], d4 = sup_q[3][j];
        /* V = q' s' and A = dV/dτ = q'' s'^2 + q' s'';
         * dA/dτ = q''' s'^3 + 3 q'' s' s'' + q' s''';
         * d2A/dτ2 = q'''' s'^4 + 6 q''' s'^2 s'' + 3 q'' s''^2 + 4 q'' s' s''' + q' s'''' */
        double va = a->q_d[j] * sa[1], vb = b->q_d[j] * sb[1];
        double aa = a->q_dd[j] * sa[1] * sa[1] + a->q_d[j] * sa[2];
        double ab = b->q_dd[j] * sb[1] * sb[1] + b->q_d[j] * sb[2];
        double m_v = d2 * s1 * s1 + d1 * s2;
        double m_a = d3 * s1 * s1 * s1 + 3.0 * d2 * s1 * s2 + d1 * s3;
        double m_a2 = isfinite(d4) ? d4 * s1 * s1 * s1 * s1 + 6.0 * d3 * s1 * s1 * s2 + 3.0 * d2 * s2 * s2 +
                                         4.0 * d2 * s1 * s3 + d1 * s4
                                   : INFINITY;
        vel[j] = SM_BOUND_SLACK * span_max(va, vb, m_v, m_a, h);
        acc[j] = SM_BOUND_SLACK * span_max(aa, ab, m_a, m_a2, h);
    }
}
