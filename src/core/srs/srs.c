/* The seven-joint SRS arm (spherical shoulder and wrist, as KUKA's LBR
 * iiwa): DH forward kinematics, the closed-form IK at an arm angle psi and
 * the arm angle of a configuration (Shimizu et al. 2008; Faria et al. 2018;
 * docs/seven-joint.md).  The seven-joint counterpart of kinematics.c. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core.h"
#include "srs.h"
#include "vec3.h"

const sm_srs SM_IIWA14 = {0.360, 0.420, 0.400, 0.126};
const sm_srs SM_IIWA7 = {0.340, 0.400, 0.400, 0.126};

/* sin and cos of the twists alpha_i = -pi/2, pi/2, pi/2, -pi/2, -pi/2, pi/2,
 * 0, exact: cos(pi/2) computed would leave 6e-17 in every product. */
static const double twist_sin[7] = {-1, 1, 1, -1, -1, 1, 0};
static const double twist_cos[7] = {0, 0, 0, 0, 0, 0, 1};

/* Rz(q) Rx(alpha_i): joint i's rotation. */
static sm_mat3 joint_rotation(int i, double q)
{
    double c = cos(q), s = sin(q), ca = twist_cos[i], sa = twist_sin[i];
    return (sm_mat3){{{c, -s * ca, s * sa}, {s, c * ca, -c * sa}, {0, sa, ca}}};
}

static double link_offset(const sm_srs *arm, int i)
{
    const double d[7] = {arm->d_bs, 0.0, arm->d_se, 0.0, arm->d_ew, 0.0, arm->d_wf};
    return d[i];
}

/* Frame i's origin is frame i-1's plus d_i along frame i-1's z: T_i = Rz(q_i)
 * Tz(d_i) Rx(alpha_i).  S, E, W and the flange are frames 1, 3, 5 and 7. */
void sm_srs_fk(const sm_srs *arm, const double q[7], sm_srs_skeleton *out)
{
    sm_mat3 R = sm_m3_identity();
    sm_vec3 p = sm_v3(0, 0, 0);
    for (int i = 0; i < 7; i++) {
        p = sm_v3_add(p, sm_v3_scale(sm_m3_column(&R, 2), link_offset(arm, i)));
        sm_mat3 Ri = joint_rotation(i, q[i]);
        R = sm_m3_mul(&R, &Ri);
        if (i == 0)
            out->shoulder = p;
        else if (i == 2)
            out->elbow = p;
        else if (i == 4)
            out->wrist = p;
    }
    out->flange.R = R;
    out->flange.p = p;
}

static double sign_of(double v) { return v < 0.0 ? -1.0 : 1.0; }

/* The signs of the angles as the IK gives them, in [-pi, pi]: a label 2 pi
 * away is the same joint (q6 = 2 pi - 1 is -1). */
static double wrapped_sign(double q) { return sign_of(remainder(q, 2.0 * SM_PI)); }

sm_srs_config sm_srs_config_of(const double q[7])
{
    return (sm_srs_config){(int)wrapped_sign(q[1]), (int)wrapped_sign(q[3]), (int)wrapped_sign(q[5])};
}

/* acos with rounding past +-1 taken back, and NaN kept (fmin would drop it). */
static double clamped_acos(double c) { return acos(c > 1.0 ? 1.0 : c < -1.0 ? -1.0 : c); }

/* The virtual arm with q3 = 0 that puts the wrist at S + x, on branch gc4:
 * its q1 and q2 (docs/seven-joint.md §4). */
static void reference_arm(const sm_srs *arm, sm_vec3 x, int gc4, double *q1, double *q2)
{
    double L = sqrt(sm_v3_dot(x, x)), rho = hypot(x.x, x.y);
    double phi = clamped_acos((arm->d_se * arm->d_se + L * L - arm->d_ew * arm->d_ew) / (2.0 * arm->d_se * L));
    *q1 = rho > 0.0 ? atan2(x.y, x.x) : 0.0;
    *q2 = atan2(rho, x.z) + gc4 * phi;
}

static sm_mat3 r03(double q1, double q2, double q3)
{
    sm_mat3 a = joint_rotation(0, q1), b = joint_rotation(1, q2), c = joint_rotation(2, q3);
    sm_mat3 ab = sm_m3_mul(&a, &b);
    return sm_m3_mul(&ab, &c);
}

/* docs/seven-joint.md §4.  R03(psi) = A sin psi + B cos psi + C, with A =
 * [u]x R03ref, B = -[u]x^2 R03ref and C = u u^T R03ref: R03ref turned by psi
 * about u (Rodrigues).  R47(psi) = R34^T R03(psi)^T R is then linear in sin
 * psi and cos psi too; q4, and so reach, do not depend on psi.  Out of
 * reach, c4 is clamped to +-1 for the angles: the elbow stretched (or
 * folded) toward the wrist. */
void sm_srs_form_of(const sm_srs *arm, const sm_pose3 *flange, int gc4, sm_srs_form *f)
{
    sm_vec3 shoulder = sm_v3(0, 0, arm->d_bs);
    sm_vec3 wrist = sm_v3_sub(flange->p, sm_v3_scale(sm_m3_column(&flange->R, 2), arm->d_wf));
    sm_vec3 x = sm_v3_sub(wrist, shoulder);
    double L = sqrt(sm_v3_dot(x, x));
    f->c4 = (L * L - arm->d_se * arm->d_se - arm->d_ew * arm->d_ew) / (2.0 * arm->d_se * arm->d_ew);
    f->q4 = gc4 * clamped_acos(f->c4);

    double q1_ref, q2_ref;
    reference_arm(arm, x, gc4, &q1_ref, &q2_ref);
    sm_mat3 ref = r03(q1_ref, q2_ref, 0.0);
    sm_vec3 u = L > 0.0 ? sm_v3_scale(x, 1.0 / L) : sm_v3(0, 0, 1);
    const double k[3][3] = {{0, -u.z, u.y}, {u.z, 0, -u.x}, {-u.y, u.x, 0}}, uu[3] = {u.x, u.y, u.z};
    sm_mat3 turn[3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            turn[0].m[i][j] = k[i][j];
            turn[1].m[i][j] = -(k[i][0] * k[0][j] + k[i][1] * k[1][j] + k[i][2] * k[2][j]);
            turn[2].m[i][j] = uu[i] * uu[j];
        }
    sm_mat3 R34 = joint_rotation(3, f->q4), R34t = sm_m3_transpose(&R34);
    for (int n = 0; n < 3; n++) {
        f->r03[n] = sm_m3_mul(&turn[n], &ref);
        sm_mat3 t = sm_m3_transpose(&f->r03[n]), a = sm_m3_mul(&R34t, &t);
        f->r47[n] = sm_m3_mul(&a, &flange->R);
    }
}

/* How each joint but q4 reads off R03 (q1 to q3, signs by GC2) or R47 (q5
 * to q7, by GC6), docs/seven-joint.md §4: a tangent-type joint is atan2(N, D), a
 * cosine-type one g acos(V), V in N's place.  One table for the IK and for
 * the limits' crossings, so that the two cannot part. */
typedef struct {
    int of_r47, cosine;
    int n_row, n_col, n_sign; /* N, or V */
    int d_row, d_col, d_sign;
} joint_reading;

static const joint_reading readings[7] = {
    {0, 0, 1, 1, 1, 0, 1, 1},   /* q1 = atan2(g R03[1][1], g R03[0][1]) */
    {0, 1, 2, 1, 1, 0, 0, 0},   /* q2 = g acos R03[2][1] */
    {0, 0, 2, 2, -1, 2, 0, -1}, /* q3 = atan2(-g R03[2][2], -g R03[2][0]) */
    {0, 0, 0, 0, 0, 0, 0, 0},   /* q4 does not depend on psi */
    {1, 0, 1, 2, 1, 0, 2, 1},   /* q5 = atan2(g R47[1][2], g R47[0][2]) */
    {1, 1, 2, 2, 1, 0, 0, 0},   /* q6 = g acos R47[2][2] */
    {1, 0, 2, 1, 1, 2, 0, -1},  /* q7 = atan2(g R47[2][1], -g R47[2][0]) */
};

static double reading_sign(const joint_reading *r, sm_srs_config gc) { return r->of_r47 ? gc.gc6 : gc.gc2; }

/* Entry (i, j) of a form's matrix at sin psi = s, cos psi = c. */
static double entry_at(const sm_mat3 m[3], int i, int j, double s, double c)
{
    return m[0].m[i][j] * s + m[1].m[i][j] * c + m[2].m[i][j];
}

/* Joint j (not q4) at psi, from the two entries its reading needs. */
static double joint_at(const sm_srs_form *f, sm_srs_config gc, int j, double s, double c)
{
    const joint_reading *r = &readings[j];
    const sm_mat3 *m = r->of_r47 ? f->r47 : f->r03;
    double g = reading_sign(r, gc), v = entry_at(m, r->n_row, r->n_col, s, c);
    if (r->cosine)
        return g * clamped_acos(v);
    return atan2(g * r->n_sign * v, g * r->d_sign * entry_at(m, r->d_row, r->d_col, s, c));
}

void sm_srs_joints_at(const sm_srs_form *f, double psi, sm_srs_config gc, double q[7])
{
    double s = sin(psi), c = cos(psi);
    for (int j = 0; j < 7; j++)
        q[j] = j == 3 ? f->q4 : joint_at(f, gc, j, s, c);
}

double sm_srs_ik(const sm_srs *arm, const sm_pose3 *flange, double psi, sm_srs_config gc, double q[7])
{
    sm_srs_form f;
    sm_srs_form_of(arm, flange, gc.gc4, &f);
    sm_srs_joints_at(&f, psi, gc, q);
    return f.c4;
}

/* ---- joint limits as arm-angle intervals (Shimizu et al. 2008) ---- */

/* a sin psi + b cos psi + c */
typedef struct {
    double a, b, c;
} sinusoid;

static sinusoid entry_of(const sm_mat3 m[3], int i, int j, double sign)
{
    return (sinusoid){sign * m[0].m[i][j], sign * m[1].m[i][j], sign * m[2].m[i][j]};
}

static sinusoid blend(sinusoid x, double kx, sinusoid y, double ky)
{
    return (sinusoid){kx * x.a + ky * y.a, kx * x.b + ky * y.b, kx * x.c + ky * y.c};
}

/* Roots closer to tangency than this are one: acos near 1 turns the
 * rounding of its argument, 1e-16, into 1e-8 between the two roots, with
 * noise between them.  The stretch it drops is under 1e-6 wide, where the
 * joint is past its limit by under 1e-13. */
#define TANGENT 1e-13

/* The psi in [-pi, pi] where w vanishes: a sin psi + b cos psi =
 * R cos(psi - atan2(a, b)), at most two. */
static int zeros(sinusoid w, double *out)
{
    double R = hypot(w.a, w.b);
    if (!(R > 1e-300) || fabs(w.c) > R)
        return 0;
    double x = -w.c / R, mid = atan2(w.a, w.b);
    if (1.0 - fabs(x) < TANGENT) {
        out[0] = remainder(x > 0.0 ? mid : mid + SM_PI, SM_TWO_PI);
        return 1;
    }
    double half = acos(x);
    out[0] = remainder(mid + half, SM_TWO_PI);
    out[1] = remainder(mid - half, SM_TWO_PI);
    return 2;
}

/* Where the joint can meet theta, or turn singular.  A tangent-type joint
 * q = atan2(N, D) meets theta where N cos theta - D sin theta = 0; a
 * cosine-type one q = g acos(v) where v = cos theta.  Each is a sinusoid in
 * psi: a quadratic in tan(psi/2).  Where v = +-1 (q2 or q6 at 0 or pi) the
 * neighbouring tangent-type joints jump by pi; their N and D both vanish
 * there, so their own crossings hold that point already, and it is listed
 * again lest rounding lose it.  Extra points (q = theta + pi) are harmless. */
static int joint_crossings(const sm_srs_form *f, sm_srs_config gc, int j, const double theta[2], double *out)
{
    const joint_reading *r = &readings[j];
    const sm_mat3 *m = r->of_r47 ? f->r47 : f->r03;
    double g = reading_sign(r, gc);
    sinusoid n = entry_of(m, r->n_row, r->n_col, r->cosine ? 1.0 : g * r->n_sign);
    sinusoid d = entry_of(m, r->d_row, r->d_col, g * r->d_sign);
    int n_out = 0;
    for (int k = 0; k < (r->cosine ? 4 : 2); k++) {
        double t = k < 2 ? theta[k] : (k == 2 ? 0.0 : SM_PI);
        sinusoid w = r->cosine ? (sinusoid){n.a, n.b, n.c - cos(t)} : blend(n, cos(t), d, -sin(t));
        n_out += zeros(w, out + n_out);
    }
    return n_out;
}

static int by_value(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Cuts closer than this are one point split by rounding: at a singular
 * pose several land together, each off by rounding over the slope of its
 * sinusoid there, and the joint read between them is noise.  What lies
 * between them decides nothing. */
#define SLIVER 1e-10

/* A joint's two limits, two roots each, and for a cosine-type one 0 and
 * pi too; -pi and pi. */
#define MAX_CUTS (4 * 2 + 2)

/* Sorted, each cluster of cuts within SLIVER one cut; -pi and pi, the
 * first and the last, kept as they are. */
static int sorted_cuts(double *cuts, int n)
{
    qsort(cuts, (size_t)n, sizeof *cuts, by_value);
    int kept = 1;
    for (int k = 1; k < n; k++) {
        if (cuts[k] - cuts[kept - 1] >= SLIVER)
            cuts[kept++] = cuts[k];
        else if (k == n - 1)
            cuts[kept - 1] = cuts[k];
    }
    return kept;
}

/* The psi in [-pi, pi] where joint j is within [lo, hi], as sorted
 * intervals (at most MAX_CUTS - 1): between two neighbouring crossings
 * the joint is continuous and clear of its limits, or past one
 * throughout, so its midpoint decides. */
static int joint_intervals(const sm_srs_form *f, sm_srs_config gc, int j, double lo, double hi, sm_interval *out)
{
    double cuts[MAX_CUTS];
    int n = joint_crossings(f, gc, j, (const double[2]){lo, hi}, cuts), count = 0;
    cuts[n++] = -SM_PI;
    cuts[n++] = SM_PI;
    n = sorted_cuts(cuts, n);
    for (int k = 0; k + 1 < n; k++) {
        double mid = 0.5 * (cuts[k] + cuts[k + 1]), q = joint_at(f, gc, j, sin(mid), cos(mid));
        if (!(q >= lo && q <= hi))
            continue;
        if (count > 0 && out[count - 1].hi == cuts[k])
            out[count - 1].hi = cuts[k + 1];
        else
            out[count++] = (sm_interval){cuts[k], cuts[k + 1]};
    }
    return count;
}

/* a := a ∩ b, both sorted; pieces narrower than SLIVER, where two joints'
 * cuts met split by rounding, are dropped. */
static int intersect(sm_interval *a, int na, const sm_interval *b, int nb)
{
    sm_interval out[2 * MAX_CUTS * 7];
    int n = 0;
    for (int i = 0, k = 0; i < na && k < nb;) {
        double lo = fmax(a[i].lo, b[k].lo), hi = fmin(a[i].hi, b[k].hi);
        if (hi - lo >= SLIVER && n < (int)(sizeof out / sizeof out[0]))
            out[n++] = (sm_interval){lo, hi};
        if (a[i].hi < b[k].hi)
            i++;
        else
            k++;
    }
    memcpy(a, out, sizeof *out * (size_t)n);
    return n;
}

int sm_srs_limit_intervals(const sm_srs *arm, const sm_pose3 *flange, sm_srs_config gc, const double lo[7],
                           const double hi[7], sm_interval *out, int max, int *truncated)
{
    sm_srs_form f;
    sm_srs_form_of(arm, flange, gc.gc4, &f);
    *truncated = 0;
    if (!(fabs(f.c4) <= 1.0) || !(f.q4 >= lo[3] && f.q4 <= hi[3]))
        return 0;
    sm_interval all[2 * MAX_CUTS * 7], one[MAX_CUTS];
    int n = 1;
    all[0] = (sm_interval){-SM_PI, SM_PI};
    for (int j = 0; j < 7 && n > 0; j++)
        if (j != 3)
            n = intersect(all, n, one, joint_intervals(&f, gc, j, lo[j], hi[j], one));
    if (n > max) {
        *truncated = 1;
        n = max;
    }
    memcpy(out, all, sizeof *out * (size_t)n);
    return n;
}

/* The component of v normal to the unit vector u. */
static sm_vec3 normal_part(sm_vec3 v, sm_vec3 u) { return sm_v3_sub(v, sm_v3_scale(u, sm_v3_dot(v, u))); }

/* docs/seven-joint.md §3: the signed angle about the shoulder-wrist axis from the
 * reference arm's elbow to this one's. */
double sm_srs_arm_angle(const sm_srs *arm, const double q[7])
{
    sm_srs_skeleton sk;
    sm_srs_fk(arm, q, &sk);
    sm_vec3 x = sm_v3_sub(sk.wrist, sk.shoulder);
    double L = sqrt(sm_v3_dot(x, x)), q1_ref, q2_ref;
    if (!(L > 0.0)) /* the wrist on the shoulder: no axis, no arm angle */
        return 0.0;
    sm_vec3 u = sm_v3_scale(x, 1.0 / L);
    reference_arm(arm, x, (int)wrapped_sign(q[3]), &q1_ref, &q2_ref);
    sm_mat3 a = joint_rotation(0, q1_ref), b = joint_rotation(1, q2_ref), R02 = sm_m3_mul(&a, &b);
    sm_vec3 v_ref = normal_part(sm_v3_scale(sm_m3_column(&R02, 2), arm->d_se), u);
    sm_vec3 v = normal_part(sm_v3_sub(sk.elbow, sk.shoulder), u);
    return atan2(sm_v3_dot(u, sm_v3_cross(v_ref, v)), sm_v3_dot(v_ref, v));
}
