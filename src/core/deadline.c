/* The plan's deadline and the monotonic clock it is read on. */
#include <time.h>

#include <selfmotion/selfmotion.h>

#include "deadline.h"

double sm_seconds_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

sm_deadline sm_deadline_in(double seconds, const atomic_int *stop)
{
    return (sm_deadline){seconds > 0.0 ? sm_seconds_now() + seconds : 0.0, 0, stop};
}

int sm_deadline_passed(sm_deadline *d)
{
    if (!d)
        return 0;
    if (!d->passed && d->at > 0.0 && sm_seconds_now() >= d->at)
        d->passed = 1;
    if (!d->passed && d->stop && atomic_load_explicit(d->stop, memory_order_relaxed))
        d->passed = 1;
    return d->passed;
}
