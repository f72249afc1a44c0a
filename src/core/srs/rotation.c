/* Rotations of 3-D space: Exp and Log between rotation vectors and
 * matrices, and the flange's orientation path (docs/seven-joint.md §5). */
#include <math.h>

#include "srs.h"
#include "vec3.h"

/* Exp of the rotation vector w: Rodrigues, with the series near 0. */
sm_mat3 sm_so3_exp(sm_vec3 w)
{
    double t2 = sm_v3_dot(w, w), t = sqrt(t2);
    /* sin t / t and (1 - cos t) / t^2, to the double's precision near 0 */
    double a = t < 1e-4 ? 1.0 - t2 / 6.0 : sin(t) / t;
    double b = t < 1e-4 ? 0.5 - t2 / 24.0 : (1.0 - cos(t)) / t2;
    const double k[3][3] = {{0, -w.z, w.y}, {w.z, 0, -w.x}, {-w.y, w.x, 0}};
    sm_mat3 R;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            R.m[i][j] = (i == j) + a * k[i][j] + b * (k[i][0] * k[0][j] + k[i][1] * k[1][j] + k[i][2] * k[2][j]);
    return R;
}

/* The rotation vector of R, of length t in [0, pi].  R's antisymmetric part
 * is sin t [a]x, which fades near pi; its symmetric part less cos t I is
 * (1 - cos t) a a^T, which does not: there its largest column gives the
 * axis a up to sign, and the antisymmetric part the sign. */
sm_vec3 sm_so3_log(const sm_mat3 *R)
{
    double c = fmax(-1.0, fmin(1.0, 0.5 * (R->m[0][0] + R->m[1][1] + R->m[2][2] - 1.0)));
    sm_vec3 s = sm_v3_scale(sm_v3(R->m[2][1] - R->m[1][2], R->m[0][2] - R->m[2][0], R->m[1][0] - R->m[0][1]), 0.5);
    double sn = sqrt(sm_v3_dot(s, s)), t = atan2(sn, c);
    if (t < 1e-4) /* t / sin t, to the double's precision near 0 */
        return sm_v3_scale(s, 1.0 + t * t / 6.0);
    if (c > -0.5)
        return sm_v3_scale(s, t / sn);
    int j = 0;
    for (int i = 1; i < 3; i++)
        if (R->m[i][i] > R->m[j][j])
            j = i;
    double col[3];
    for (int i = 0; i < 3; i++)
        col[i] = 0.5 * (R->m[i][j] + R->m[j][i]) - (i == j) * c;
    sm_vec3 a = sm_v3(col[0], col[1], col[2]);
    a = sm_v3_scale(a, 1.0 / sqrt(sm_v3_dot(a, a)));
    return sm_v3_scale(a, sm_v3_dot(a, s) < 0.0 ? -t : t);
}

sm_mat3 sm_orientation_at(const sm_mat3 *Ri, const sm_mat3 *Rf, double r)
{
    sm_mat3 Rit = sm_m3_transpose(Ri), rel = sm_m3_mul(&Rit, Rf);
    sm_mat3 step = sm_so3_exp(sm_v3_scale(sm_so3_log(&rel), r));
    return sm_m3_mul(Ri, &step);
}
