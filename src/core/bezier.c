/* Bézier paths: position and derivatives by de Casteljau's algorithm. */
#include "theta.h"

static sm_vec2 lerp(sm_vec2 a, sm_vec2 b, double r)
{
    sm_vec2 p = {a.x + r * (b.x - a.x), a.y + r * (b.y - a.y)};
    return p;
}

/* The last two levels of de Casteljau's triangle hold the derivatives:
 * with b0, b1, b2 the points of level n-2, P'' = n(n-1)(b2 - 2 b1 + b0) and
 * with c0, c1 those of level n-1, P' = n(c1 - c0). */
void sm_bezier_eval(const sm_vec2 *control, int count, double r, sm_vec2 *p, sm_vec2 *d1,
                    sm_vec2 *d2)
{
    sm_vec2 b[SM_MAX_CONTROL_POINTS];
    int n = count - 1;

    for (int k = 0; k < count; k++)
        b[k] = control[k];
    for (int level = count; level > 3; level--)
        for (int k = 0; k + 1 < level; k++)
            b[k] = lerp(b[k], b[k + 1], r);

    if (d2) {
        if (n >= 2) {
            d2->x = n * (n - 1) * (b[2].x - 2.0 * b[1].x + b[0].x);
            d2->y = n * (n - 1) * (b[2].y - 2.0 * b[1].y + b[0].y);
        } else {
            d2->x = d2->y = 0.0;
        }
    }
    if (n >= 2) {
        b[0] = lerp(b[0], b[1], r);
        b[1] = lerp(b[1], b[2], r);
    }
    if (d1) {
        d1->x = n * (b[1].x - b[0].x);
        d1->y = n * (b[1].y - b[0].y);
    }
    if (p)
        *p = lerp(b[0], b[1], r);
}
