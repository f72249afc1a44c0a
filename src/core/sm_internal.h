/* Every private header of the core, for the tests and tools that reach
 * inside it; the core's own files include only what they use. */
#ifndef SM_INTERNAL_H
#define SM_INTERNAL_H

#include "arm.h"
#include "core.h"
#include "deadline.h"
#include "exact.h"
#include "ga.h"
#include "map.h"
#include "path.h"
#include "planner.h"
#include "refine.h"
#include "repair.h"
#include "rng.h"
#include "theta.h"
#include "timing.h"
#include "planar/collision.h"
#include "planar/planar.h"
#include "planar/reorient.h"
#include "srs/collision3.h"
#include "srs/srs.h"
#include "srs/srs_model.h"

#endif /* SM_INTERNAL_H */
