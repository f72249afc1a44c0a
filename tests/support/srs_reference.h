/* The seven-joint arm's reference geometry for the tests, written apart
 * from the core: forward kinematics as a product of 4x4 DH matrices with
 * the twists' cosines and sines computed, the arm angle from its
 * geometric meaning (the elbow's turn about the shoulder-wrist axis away
 * from the vertical plane through the shoulder and the wrist), a 3-D Bézier
 * by its Bernstein sum, the arm-angle polynomial, and sphere distances by
 * projection. */
#ifndef SM_TEST_SRS_REFERENCE_H
#define SM_TEST_SRS_REFERENCE_H

#include <math.h>
#include <string.h>

#include "sm_internal.h"

typedef double mat4[4][4];

static inline void dh(double q, double d, double alpha, mat4 t)
{
    double c = cos(q), s = sin(q), ca = cos(alpha), sa = sin(alpha);
    mat4 m = {{c, -s * ca, s * sa, 0}, {s, c * ca, -c * sa, 0}, {0, sa, ca, d}, {0, 0, 0, 1}};
    memcpy(t, m, sizeof m);
}

static inline void mul4(mat4 a, mat4 b, mat4 out)
{
    mat4 c;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            c[i][j] = 0;
            for (int k = 0; k < 4; k++)
                c[i][j] += a[i][k] * b[k][j];
        }
    memcpy(out, c, sizeof c);
}

/* The DH table of docs/seven-joint.md §2: T = T1 ... T7; frames[i] is T1 ... T(i+1). */
static inline void reference_fk(const sm_srs *arm, const double q[7], mat4 frames[7])
{
    const double alpha[7] = {-SM_PI / 2, SM_PI / 2, SM_PI / 2, -SM_PI / 2, -SM_PI / 2, SM_PI / 2, 0};
    const double d[7] = {arm->d_bs, 0, arm->d_se, 0, arm->d_ew, 0, arm->d_wf};
    mat4 t = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}, ti;
    for (int i = 0; i < 7; i++) {
        dh(q[i], d[i], alpha[i], ti);
        mul4(t, ti, t);
        memcpy(frames[i], t, sizeof t);
    }
}

static inline sm_vec3 origin(mat4 t) { return (sm_vec3){t[0][3], t[1][3], t[2][3]}; }
static inline sm_vec3 minus(sm_vec3 a, sm_vec3 b) { return (sm_vec3){a.x - b.x, a.y - b.y, a.z - b.z}; }
static inline double dot3(sm_vec3 a, sm_vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline double dist3(sm_vec3 a, sm_vec3 b) { return sqrt(dot3(minus(a, b), minus(a, b))); }

static inline sm_pose3 pose_of(mat4 t)
{
    sm_pose3 p;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            p.R.m[i][j] = t[i][j];
    p.p = origin(t);
    return p;
}

/* The flange's pose at q, by the reference forward kinematics. */
static inline sm_pose3 reference_flange(const sm_srs *arm, const double q[7])
{
    mat4 f[7];
    reference_fk(arm, q, f);
    return pose_of(f[6]);
}

/* The skeleton's points: base, shoulder, elbow, wrist, flange. */
static inline void reference_points(const sm_srs *arm, const double q[7], sm_vec3 pts[5])
{
    mat4 f[7];
    reference_fk(arm, q, f);
    pts[0] = (sm_vec3){0, 0, 0};
    pts[1] = origin(f[0]);
    pts[2] = origin(f[2]);
    pts[3] = origin(f[4]);
    pts[4] = origin(f[6]);
}

static inline sm_vec3 unit_normal_part(sm_vec3 v, sm_vec3 u)
{
    double k = dot3(v, u);
    sm_vec3 n = {v.x - k * u.x, v.y - k * u.y, v.z - k * u.z};
    double len = sqrt(dot3(n, n));
    return (sm_vec3){n.x / len, n.y / len, n.z / len};
}

/* With q3 = 0 the upper arm and the forearm lie in the vertical plane
 * through S and W, the elbow on the side away from the vertical when q4 > 0
 * (q2 then exceeds the wrist's angle from the vertical) and toward it when
 * q4 < 0.  The arm angle is the elbow's signed turn from there about u. */
static inline double reference_arm_angle(const sm_srs *arm, const double q[7])
{
    mat4 f[7];
    reference_fk(arm, q, f);
    sm_vec3 s = origin(f[0]), e = origin(f[2]), w = origin(f[4]), x = minus(w, s);
    double L = sqrt(dot3(x, x));
    sm_vec3 u = {x.x / L, x.y / L, x.z / L}, up = {0, 0, 1};
    sm_vec3 toward_up = unit_normal_part(up, u), v = unit_normal_part(minus(e, s), u);
    double side = q[3] > 0 ? -1.0 : 1.0;
    sm_vec3 v_ref = {side * toward_up.x, side * toward_up.y, side * toward_up.z};
    sm_vec3 c = {v_ref.y * v.z - v_ref.z * v.y, v_ref.z * v.x - v_ref.x * v.z, v_ref.x * v.y - v_ref.y * v.x};
    return atan2(dot3(u, c), dot3(v_ref, v));
}

/* B(r) = sum_k C(n, k) (1 - r)^(n - k) r^k P_k. */
static inline sm_vec3 bezier3(const sm_vec3 *p, int count, double r)
{
    int n = count - 1;
    sm_vec3 out = {0, 0, 0};
    double binom = 1.0;
    for (int k = 0; k <= n; k++) {
        double w = binom * pow(1.0 - r, n - k) * pow(r, k);
        out.x += w * p[k].x, out.y += w * p[k].y, out.z += w * p[k].z;
        binom = binom * (n - k) / (k + 1);
    }
    return out;
}

/* The arm angle's path at r (docs/seven-joint.md §3). */
static inline double psi_at(double psi_i, double psi_f, double a6, double r)
{
    double s = r * r * r * (10.0 - 15.0 * r + 6.0 * r * r), bump = r * r * r * (r - 1.0) * (r - 1.0) * (r - 1.0);
    return psi_i + (psi_f - psi_i) * s + a6 * bump;
}

static inline double point_segment_distance(sm_vec3 p, sm_vec3 a, sm_vec3 b)
{
    sm_vec3 ab = minus(b, a), ap = minus(p, a);
    double len2 = dot3(ab, ab), t = len2 > 0 ? dot3(ap, ab) / len2 : 0.0;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    return dist3(p, (sm_vec3){a.x + t * ab.x, a.y + t * ab.y, a.z + t * ab.z});
}

/* ---- the inverse kinematics at an arm angle, from docs/seven-joint.md §4 ---- */

typedef double mat3[3][3];

static inline void rotation_of(mat4 t, mat3 r)
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r[i][j] = t[i][j];
}

/* out = a^T b when at, else a b. */
static inline void mul3(mat3 a, mat3 b, int at, mat3 out)
{
    mat3 c;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            c[i][j] = 0;
            for (int k = 0; k < 3; k++)
                c[i][j] += (at ? a[k][i] : a[i][k]) * b[k][j];
        }
    memcpy(out, c, sizeof c);
}

/* Rodrigues' rotation by angle about the unit axis u: I + sin [u]x + (1 - cos) [u]x^2. */
static inline void axis_rotation(sm_vec3 u, double angle, mat3 out)
{
    double k[3][3] = {{0, -u.z, u.y}, {u.z, 0, -u.x}, {-u.y, u.x, 0}}, s = sin(angle), c = 1.0 - cos(angle);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            double k2 = 0;
            for (int m = 0; m < 3; m++)
                k2 += k[i][m] * k[m][j];
            out[i][j] = (i == j) + s * k[i][j] + c * k2;
        }
}

/* The rotation of T1 T2 ... Tn at the first n of q. */
static inline void chain_rotation(const sm_srs *arm, const double *q, int n, mat3 out)
{
    double all[7] = {0};
    mat4 f[7];
    memcpy(all, q, (size_t)n * sizeof *q);
    reference_fk(arm, all, f);
    rotation_of(f[n - 1], out);
}

/* The joints (each in [-pi, pi]) that put the flange at pose with arm angle
 * psi, q2, q4 and q6 of the signs gc[0..2]; returns c4 (out of reach past
 * +-1, the angles then those of c4 clamped).  The cosine-type angles come
 * from atan2 of both their sine and cosine, which keeps them exact near 0. */
static inline double reference_ik(const sm_srs *arm, const sm_pose3 *pose, double psi, const int gc[3], double q[7])
{
    sm_vec3 w = {pose->p.x - arm->d_wf * pose->R.m[0][2], pose->p.y - arm->d_wf * pose->R.m[1][2],
                 pose->p.z - arm->d_wf * pose->R.m[2][2]};
    sm_vec3 x = minus(w, (sm_vec3){0, 0, arm->d_bs});
    double L = sqrt(dot3(x, x)), rho = hypot(x.x, x.y), se = arm->d_se, ew = arm->d_ew;
    sm_vec3 u = {x.x / L, x.y / L, x.z / L};
    double c4 = (L * L - se * se - ew * ew) / (2 * se * ew), cphi = (se * se + L * L - ew * ew) / (2 * se * L);
    double q4 = gc[1] * acos(fmax(-1.0, fmin(1.0, c4))), phi = acos(fmax(-1.0, fmin(1.0, cphi)));
    double plane[3] = {rho > 0 ? atan2(x.y, x.x) : 0.0, atan2(rho, x.z) + gc[1] * phi, 0.0};
    mat3 r03, turn, r34, r47, flange;
    mat4 t34;
    chain_rotation(arm, plane, 3, r03);
    axis_rotation(u, psi, turn);
    mul3(turn, r03, 0, r03);
    dh(q4, 0.0, -SM_PI / 2, t34);
    rotation_of(t34, r34);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            flange[i][j] = pose->R.m[i][j];
    mul3(r03, flange, 1, r47);
    mul3(r34, r47, 1, r47);
    double g2 = gc[0], g6 = gc[2];
    q[0] = atan2(g2 * r03[1][1], g2 * r03[0][1]);
    q[1] = g2 * atan2(hypot(r03[0][1], r03[1][1]), r03[2][1]);
    q[2] = atan2(-g2 * r03[2][2], -g2 * r03[2][0]);
    q[3] = q4;
    q[4] = atan2(g6 * r47[1][2], g6 * r47[0][2]);
    q[5] = g6 * atan2(hypot(r47[0][2], r47[1][2]), r47[2][2]);
    q[6] = atan2(g6 * r47[2][1], -g6 * r47[2][0]);
    return c4;
}

/* The orientation path of docs/seven-joint.md §5, Ri Exp(r Log(Ri^T Rf)):
 * Log's angle by atan2 of the skew part's length and the trace, Exp by
 * Rodrigues' formula.  The ends' turn must stay clear of pi, where the
 * skew part no longer gives the axis (the tests' paths turn far less). */
static inline sm_mat3 reference_orientation(const sm_mat3 *Ri, const sm_mat3 *Rf, double r)
{
    mat3 a, b, m, turn, out;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            a[i][j] = Ri->m[i][j], b[i][j] = Rf->m[i][j];
    mul3(a, b, 1, m);
    sm_vec3 v = {0.5 * (m[2][1] - m[1][2]), 0.5 * (m[0][2] - m[2][0]), 0.5 * (m[1][0] - m[0][1])};
    double s = sqrt(dot3(v, v)), angle = atan2(s, 0.5 * (m[0][0] + m[1][1] + m[2][2] - 1.0));
    sm_vec3 u = s > 0 ? (sm_vec3){v.x / s, v.y / s, v.z / s} : (sm_vec3){1, 0, 0};
    axis_rotation(u, r * angle, turn);
    mul3(a, turn, 0, out);
    sm_mat3 R;
    memcpy(R.m, out, sizeof out);
    return R;
}

#endif
