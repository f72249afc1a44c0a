/* What the whole core shares and no one module owns: validation's
 * bounds, pi, the slack on derived bounds. */
#ifndef SM_CORE_H
#define SM_CORE_H

#include <math.h>

#include <selfmotion/selfmotion.h>

/* Validation's bounds (request.c and each arm's validation): magnitudes past these
 * overflow somewhere (squared lengths, sums of angles) long before they
 * mean anything for an arm. */
#define SM_MAX_LENGTH 1e6
#define SM_MAX_ANGLE 1e3
#define SM_MIN_DURATION 1e-6 /* s: the shortest a request may ask for */
static inline int sm_within(double v, double limit) { return fabs(v) <= limit; } /* false for NaN */

#define SM_PI 3.14159265358979323846
#define SM_TWO_PI (2.0 * SM_PI)

/* Rounding slack on derived bounds: they must not come out a hair small. */
#define SM_BOUND_SLACK (1.0 + 1e-9)

#endif /* SM_CORE_H */
