/* The SRS arm's kinematics (srs.c) against references of the test's own:
 * forward kinematics as a product of 4x4 DH matrices with the twists'
 * cosines and sines computed, and the arm angle from its geometric meaning
 * (the elbow's turn about the shoulder-wrist axis away from the vertical
 * plane through the shoulder and the wrist).  FK(IK(T, psi)) = T on every
 * global configuration, the arm angle of IK(T, psi) is psi, and IK at a
 * configuration's own arm angle gives it back. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "sm_internal.h"
#include "support.h"
#include "srs_reference.h"

static double wrap(double a) { return remainder(a, SM_TWO_PI); }

/* A configuration with global configuration gc, its paired joints clear of
 * the singular set (|q2|, |q4|, |q6| in [0.05, 2]), the others within the
 * iiwa's limits. */
static void random_configuration(sm_srs_config gc, double q[7])
{
    const int sign[7] = {1, gc.gc2, 1, gc.gc4, 1, gc.gc6, 1};
    for (int j = 0; j < 7; j++)
        q[j] = j % 2 ? sign[j] * uniform(0.05, 2.0) : uniform(-2.96, 2.96);
}

/* In three statements: an initializer list does not order its rand()s. */
static sm_srs_config random_signs(void)
{
    int g2 = rand() % 2 ? 1 : -1, g4 = rand() % 2 ? 1 : -1, g6 = rand() % 2 ? 1 : -1;
    return (sm_srs_config){g2, g4, g6};
}

static const sm_srs *const arms[] = {&SM_IIWA14, &SM_IIWA7};

static void test_fk_is_the_dh_product(void **state)
{
    (void)state;
    srand(21);
    for (int k = 0; k < 5000; k++) {
        const sm_srs *arm = arms[k % 2];
        double q[7];
        for (int j = 0; j < 7; j++)
            q[j] = uniform(-SM_PI, SM_PI);
        mat4 f[7];
        reference_fk(arm, q, f);
        sm_srs_skeleton sk;
        sm_srs_fk(arm, q, &sk);
        const sm_vec3 got[4] = {sk.shoulder, sk.elbow, sk.wrist, sk.flange.p};
        const int frame[4] = {0, 2, 4, 6};
        for (int i = 0; i < 4; i++) {
            sm_vec3 want = origin(f[frame[i]]), diff = minus(got[i], want);
            assert_true(sqrt(dot3(diff, diff)) < 1e-14);
        }
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                assert_true(fabs(sk.flange.R.m[i][j] - f[6][i][j]) < 1e-14);
    }
}

/* back is an IK's answer for the flange of frames f at arm angle psi in
 * global configuration gc: FK(back) is that flange, back has gc's signs
 * and the arm angle psi. */
static void assert_ik_answer(const sm_srs *arm, mat4 f[7], sm_srs_config gc, double psi, const double back[7])
{
    mat4 again[7];
    sm_srs_config got = sm_srs_config_of(back);
    assert_true(got.gc2 == gc.gc2 && got.gc4 == gc.gc4 && got.gc6 == gc.gc6);
    reference_fk(arm, back, again);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 4; j++)
            assert_true(fabs(again[6][i][j] - f[6][i][j]) < 1e-12);
    assert_true(fabs(wrap(reference_arm_angle(arm, back) - psi)) < 1e-10);
}

/* FK(IK(T, psi)) = T, in T's global configuration, with arm angle psi: the
 * core's IK, and the plan tests' reference_ik, which must hold of itself. */
static void test_ik_round_trip_every_configuration(void **state)
{
    (void)state;
    srand(22);
    for (int g = 0; g < 8; g++) {
        sm_srs_config gc = {g & 1 ? -1 : 1, g & 2 ? -1 : 1, g & 4 ? -1 : 1};
        const int signs[3] = {gc.gc2, gc.gc4, gc.gc6};
        for (int k = 0; k < 3000; k++) {
            const sm_srs *arm = arms[k % 2];
            double q[7], back[7];
            random_configuration(gc, q);
            mat4 f[7];
            reference_fk(arm, q, f);
            sm_pose3 target = pose_of(f[6]);
            double psi = uniform(-SM_PI, SM_PI);
            assert_true(fabs(sm_srs_ik(arm, &target, psi, gc, back)) <= 1.0);
            assert_ik_answer(arm, f, gc, psi, back);
            assert_true(fabs(wrap(sm_srs_arm_angle(arm, back) - psi)) < 1e-10);
            assert_true(fabs(reference_ik(arm, &target, psi, signs, back)) <= 1.0);
            assert_ik_answer(arm, f, gc, psi, back);
        }
    }
}

/* IK at a configuration's own arm angle and global configuration is that
 * configuration: the two are its coordinates on the self-motion manifold. */
static void test_ik_at_own_arm_angle(void **state)
{
    (void)state;
    srand(23);
    for (int k = 0; k < 20000; k++) {
        const sm_srs *arm = arms[k % 2];
        sm_srs_config gc = random_signs();
        double q[7], back[7];
        random_configuration(gc, q);
        sm_pose3 target = reference_flange(arm, q);
        double psi = reference_arm_angle(arm, q);
        assert_true(fabs(wrap(sm_srs_arm_angle(arm, q) - psi)) < 1e-10);
        sm_srs_ik(arm, &target, psi, sm_srs_config_of(q), back);
        for (int j = 0; j < 7; j++)
            assert_true(fabs(wrap(back[j] - q[j])) < 1e-9);
    }
}

/* Reach depends on the shoulder-wrist distance alone: |c4| > 1 exactly when
 * it is outside [|d_se - d_ew|, d_se + d_ew], whatever psi. */
static void test_reach(void **state)
{
    (void)state;
    srand(24);
    const sm_srs *arm = &SM_IIWA14;
    double lo = fabs(arm->d_se - arm->d_ew), hi = arm->d_se + arm->d_ew;
    for (int k = 0; k < 20000; k++) {
        double theta = uniform(0, SM_PI), phi = uniform(-SM_PI, SM_PI), L = uniform(0.001, 1.2);
        sm_vec3 dir = {sin(theta) * cos(phi), sin(theta) * sin(phi), cos(theta)};
        sm_pose3 target = {{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}},
                           {L * dir.x, L * dir.y, arm->d_bs + L * dir.z + arm->d_wf}};
        double q[7], c4 = sm_srs_ik(arm, &target, uniform(-SM_PI, SM_PI), (sm_srs_config){1, 1, 1}, q);
        if (L < lo - 1e-9 || L > hi + 1e-9)
            assert_true(fabs(c4) > 1.0);
        else if (L > lo + 1e-9 && L < hi - 1e-9)
            assert_true(fabs(c4) < 1.0);
    }
}

/* ---- rotations and the orientation path ---- */

/* exp([w]x) by its power series, to 40 terms: a reference that shares
 * nothing with Rodrigues' formula. */
static sm_mat3 series_exp(sm_vec3 w)
{
    const double k[3][3] = {{0, -w.z, w.y}, {w.z, 0, -w.x}, {-w.y, w.x, 0}};
    double term[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, sum[3][3];
    memcpy(sum, term, sizeof sum);
    for (int n = 1; n < 40; n++) {
        double next[3][3];
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                next[i][j] = (term[i][0] * k[0][j] + term[i][1] * k[1][j] + term[i][2] * k[2][j]) / n;
        memcpy(term, next, sizeof term);
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                sum[i][j] += term[i][j];
    }
    sm_mat3 out;
    memcpy(out.m, sum, sizeof sum);
    return out;
}

static sm_vec3 random_axis(void)
{
    double z = uniform(-1, 1), phi = uniform(-SM_PI, SM_PI), rho = sqrt(1 - z * z);
    return (sm_vec3){rho * cos(phi), rho * sin(phi), z};
}

static double max_diff(const sm_mat3 *a, const sm_mat3 *b)
{
    double d = 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            d = fmax(d, fabs(a->m[i][j] - b->m[i][j]));
    return d;
}

/* The angle of the rotation from a to b, from the trace alone. */
static double angle_between(const sm_mat3 *a, const sm_mat3 *b)
{
    double tr = 0;
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++)
            tr += a->m[k][i] * b->m[k][i];
    return acos(fmax(-1.0, fmin(1.0, 0.5 * (tr - 1.0))));
}

/* Angles from 1e-12 to pi, the ends (near 0 and near pi) most of all. */
static double test_angle(int k)
{
    static const double special[] = {0.0, 1e-12, 1e-8, 1e-4, 2e-4, SM_PI - 1e-9, SM_PI - 1e-6, SM_PI - 1e-3,
                                     SM_PI};
    int n = sizeof special / sizeof *special;
    return k % 3 == 0 ? special[(k / 3) % n] : uniform(0, SM_PI);
}

static void test_rotations(void **state)
{
    (void)state;
    srand(26);
    for (int k = 0; k < 30000; k++) {
        double t = test_angle(k);
        sm_vec3 a = random_axis(), w = {t * a.x, t * a.y, t * a.z};
        sm_mat3 R = sm_so3_exp(w), want = series_exp(w);
        assert_true(max_diff(&R, &want) < 1e-14);
        sm_vec3 back = sm_so3_log(&R);
        if (t < SM_PI - 1e-6) /* at pi, w and -w are one rotation */
            assert_true(fabs(back.x - w.x) + fabs(back.y - w.y) + fabs(back.z - w.z) < 1e-9);
        sm_mat3 again = sm_so3_exp(back);
        assert_true(max_diff(&again, &R) < 1e-13);
        assert_true(fabs(sqrt(back.x * back.x + back.y * back.y + back.z * back.z) - t) < 1e-9);
    }
}

/* From Ri to Rf at a constant rate, the shortest way: each of 20 steps
 * turns by a twentieth of the angle between them. */
static void test_orientation_path(void **state)
{
    (void)state;
    srand(27);
    for (int k = 0; k < 3000; k++) {
        sm_vec3 a = random_axis();
        double ta = uniform(0, SM_PI), tb = test_angle(k);
        sm_mat3 Ri = sm_so3_exp((sm_vec3){ta * a.x, ta * a.y, ta * a.z});
        sm_vec3 c = random_axis();
        sm_mat3 turn = sm_so3_exp((sm_vec3){tb * c.x, tb * c.y, tb * c.z}), Rf;
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                Rf.m[i][j] = Ri.m[i][0] * turn.m[0][j] + Ri.m[i][1] * turn.m[1][j] + Ri.m[i][2] * turn.m[2][j];
        sm_mat3 r0 = sm_orientation_at(&Ri, &Rf, 0.0), r1 = sm_orientation_at(&Ri, &Rf, 1.0);
        assert_true(max_diff(&r0, &Ri) < 1e-14);
        assert_true(max_diff(&r1, &Rf) < 1e-12);
        sm_mat3 prev = r0;
        for (int s = 1; s <= 20; s++) {
            sm_mat3 cur = sm_orientation_at(&Ri, &Rf, s / 20.0);
            if (tb > 1e-3) /* acos of the trace is too coarse for the smallest turns */
                assert_true(fabs(angle_between(&prev, &cur) - tb / 20.0) < 1e-9);
            prev = cur;
        }
    }
}

/* The plan tests' reference_orientation starts at Ri, ends at Rf, and is a
 * geodesic: its midpoint, turned by Ri^T and again, is Rf. */
static void test_reference_orientation(void **state)
{
    (void)state;
    srand(28);
    for (int k = 0; k < 8000; k++) {
        const sm_srs *arm = arms[k % 2];
        double qa[7], qb[7];
        random_configuration(random_signs(), qa);
        random_configuration(random_signs(), qb);
        sm_mat3 Ri = reference_flange(arm, qa).R, Rf = reference_flange(arm, qb).R;
        sm_mat3 r0 = reference_orientation(&Ri, &Rf, 0.0), r1 = reference_orientation(&Ri, &Rf, 1.0),
                mid = reference_orientation(&Ri, &Rf, 0.5), twice;
        mat3 a, b, m, out;
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                a[i][j] = Ri.m[i][j], b[i][j] = mid.m[i][j];
        mul3(a, b, 1, m);   /* Ri^T mid: half the turn */
        mul3(b, m, 0, out); /* mid, turned by it again */
        memcpy(twice.m, out, sizeof out);
        if (angle_between(&Ri, &Rf) < SM_PI - 1e-3) /* clear of the half turn, where the axis is lost */
            assert_true(max_diff(&r0, &Ri) < 1e-14 && max_diff(&r1, &Rf) < 1e-12 && max_diff(&twice, &Rf) < 1e-12);
    }
}

/* ---- joint limits as arm-angle intervals, against a scan and bisection ---- */

static int inside_limits(const double q[7], const double lo[7], const double hi[7])
{
    for (int j = 0; j < 7; j++)
        if (q[j] < lo[j] || q[j] > hi[j])
            return 0;
    return 1;
}

static int psi_feasible(const sm_srs *arm, const sm_pose3 *target, sm_srs_config gc, const double lo[7],
                       const double hi[7], double psi)
{
    double q[7];
    return fabs(sm_srs_ik(arm, target, psi, gc, q)) <= 1.0 && inside_limits(q, lo, hi);
}

#define SCAN 20000


/* The feasible arm angles by a scan of [-pi, pi] and bisection of every
 * change to 1e-13: what the closed form must find, where nothing is
 * narrower than the scan's step.  An isolated feasible point (a singular
 * configuration at its own arm angle) is no interval. */
static int scanned_intervals(const sm_srs *arm, const sm_pose3 *target, sm_srs_config gc, const double lo[7],
                             const double hi[7], sm_interval *out, int max)
{
    int count = 0, prev = psi_feasible(arm, target, gc, lo, hi, -SM_PI);
    double start = -SM_PI, step = SM_TWO_PI / SCAN;
    for (int k = 1; k <= SCAN; k++) {
        double b = k == SCAN ? SM_PI : -SM_PI + k * step;
        int now = psi_feasible(arm, target, gc, lo, hi, b);
        if (now == prev)
            continue;
        double x0 = b - step, x1 = b; /* x0 has prev, x1 has now */
        while (x1 - x0 > 1e-13) {
            double mid = 0.5 * (x0 + x1);
            *(psi_feasible(arm, target, gc, lo, hi, mid) == prev ? &x0 : &x1) = mid;
        }
        if (prev && count < max && x0 - start > 1e-9) /* not an isolated point */
            out[count++] = (sm_interval){start, x0};
        start = x1;
        prev = now;
    }
    if (prev && count < max && SM_PI - start > 1e-9)
        out[count++] = (sm_interval){start, SM_PI};
    return count;
}

static double narrowest(const sm_interval *v, int n)
{
    double w = INFINITY;
    for (int i = 0; i < n; i++) {
        w = fmin(w, v[i].hi - v[i].lo);
        if (i > 0)
            w = fmin(w, v[i].lo - v[i - 1].hi);
    }
    if (n > 0)
        w = fmin(w, fmin(v[0].lo + SM_PI > 0 ? v[0].lo + SM_PI : INFINITY,
                         SM_PI - v[n - 1].hi > 0 ? SM_PI - v[n - 1].hi : INFINITY));
    return w;
}

/* The closed form's n intervals are the scan's, every end within 1e-9. */
static void assert_same_as_scan(const sm_srs *arm, const sm_pose3 *target, sm_srs_config gc, const double lo[7],
                                const double hi[7], const sm_interval *got, int n)
{
    sm_interval want[SM_SRS_MAX_LIMIT_INTERVALS];
    int m = scanned_intervals(arm, target, gc, lo, hi, want, SM_SRS_MAX_LIMIT_INTERVALS);
    assert_int_equal(n, m);
    for (int i = 0; i < n; i++) {
        assert_true(fabs(got[i].lo - want[i].lo) < 1e-9);
        assert_true(fabs(got[i].hi - want[i].hi) < 1e-9);
    }
}

/* Limits about a configuration, so that its own arm angle is feasible,
 * each from 0.05 to 1.5 rad away on either side: several intervals.  Within
 * +-3.1, as a robot's are (the iiwa's: 175 degrees at most). */
static void limits_about(const double q[7], double lo[7], double hi[7])
{
    for (int j = 0; j < 7; j++) {
        lo[j] = fmax(-3.1, q[j] - uniform(0.05, 1.5));
        hi[j] = fmin(3.1, q[j] + uniform(0.05, 1.5));
    }
}

static void test_limit_intervals_against_bisection(void **state)
{
    (void)state;
    srand(25);
    int compared = 0, narrow = 0, many = 0;
    for (int k = 0; k < 400; k++) {
        const sm_srs *arm = arms[k % 2];
        sm_srs_config gc = random_signs();
        double q[7], lo[7], hi[7];
        random_configuration(gc, q);
        if (k % 4 == 0) /* the iiwa's own limits */
            for (int j = 0; j < 7; j++) {
                lo[j] = -(j % 2 ? 120.0 : j == 6 ? 175.0 : 170.0) * SM_PI / 180.0;
                hi[j] = -lo[j];
            }
        else
            limits_about(q, lo, hi);
        sm_pose3 target = reference_flange(arm, q);
        sm_interval got[SM_SRS_MAX_LIMIT_INTERVALS];
        int truncated, n = sm_srs_limit_intervals(arm, &target, gc, lo, hi, got, SM_SRS_MAX_LIMIT_INTERVALS,
                                                  &truncated);
        assert_false(truncated);
        if (inside_limits(q, lo, hi)) { /* its own arm angle is in one of them */
            double psi = reference_arm_angle(arm, q);
            int in = 0;
            for (int i = 0; i < n; i++)
                in |= psi >= got[i].lo - 1e-12 && psi <= got[i].hi + 1e-12;
            assert_true(in);
        }
        if (narrowest(got, n) < 1e-3) {
            narrow++;
            continue;
        }
        assert_same_as_scan(arm, &target, gc, lo, hi, got, n);
        compared++;
        many += n > 1;
    }
    printf("limit intervals: %d compared (%d with more than one), %d with a stretch under 1e-3\n", compared,
           many, narrow);
    assert_true(compared >= 350 && many >= 50);
}

/* Poses with q2 or q6 at 0 at their own arm angle: there q1 and q3 (or q5
 * and q7) are undefined, several cuts meet, and the joints read between
 * them are rounding noise.  No sliver of an interval or of a gap may come
 * of it, and the intervals still agree with the scan. */
static void test_limit_intervals_at_singular_poses(void **state)
{
    (void)state;
    srand(28);
    int compared = 0;
    for (int k = 0; k < 300; k++) {
        const sm_srs *arm = arms[k % 2];
        sm_srs_config gc = random_signs();
        double q[7], lo[7], hi[7];
        random_configuration(gc, q);
        q[k % 2 ? 5 : 1] = 0.0;
        gc = sm_srs_config_of(q);
        limits_about(q, lo, hi);
        sm_pose3 target = reference_flange(arm, q);
        sm_interval got[SM_SRS_MAX_LIMIT_INTERVALS];
        int truncated, n = sm_srs_limit_intervals(arm, &target, gc, lo, hi, got, SM_SRS_MAX_LIMIT_INTERVALS,
                                                  &truncated);
        assert_true(narrowest(got, n) > 1e-9);
        if (narrowest(got, n) < 1e-3)
            continue;
        assert_same_as_scan(arm, &target, gc, lo, hi, got, n);
        compared++;
    }
    printf("limit intervals at singular poses: %d of 300 compared\n", compared);
    assert_true(compared >= 250);
}

/* Out of reach, or q4 (which psi does not move) past its limits: no arm
 * angle is feasible. */
static void test_limit_intervals_empty(void **state)
{
    (void)state;
    srand(29);
    for (int k = 0; k < 2000; k++) {
        double q[7], lo[7], hi[7];
        random_configuration((sm_srs_config){1, 1, 1}, q);
        limits_about(q, lo, hi);
        mat4 f[7];
        reference_fk(&SM_IIWA14, q, f);
        sm_pose3 target = pose_of(f[6]);
        sm_interval got[SM_SRS_MAX_LIMIT_INTERVALS];
        int truncated;
        if (k % 2) { /* the flange moved out past the arm's reach */
            sm_vec3 w = minus(origin(f[4]), origin(f[0]));
            double L = sqrt(dot3(w, w)), grow = (SM_IIWA14.d_se + SM_IIWA14.d_ew + 0.01) / L;
            target.p.x += (grow - 1) * w.x, target.p.y += (grow - 1) * w.y, target.p.z += (grow - 1) * w.z;
        } else { /* q4 just outside its range */
            hi[3] = q[3] - 1e-6;
        }
        assert_int_equal(sm_srs_limit_intervals(&SM_IIWA14, &target, (sm_srs_config){1, 1, 1}, lo, hi, got,
                                                SM_SRS_MAX_LIMIT_INTERVALS, &truncated), 0);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fk_is_the_dh_product),
        cmocka_unit_test(test_ik_round_trip_every_configuration),
        cmocka_unit_test(test_ik_at_own_arm_angle),
        cmocka_unit_test(test_reference_orientation),
        cmocka_unit_test(test_reach),
        cmocka_unit_test(test_limit_intervals_against_bisection),
        cmocka_unit_test(test_limit_intervals_at_singular_poses),
        cmocka_unit_test(test_limit_intervals_empty),
        cmocka_unit_test(test_rotations),
        cmocka_unit_test(test_orientation_path),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
