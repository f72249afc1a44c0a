/* The planner a test program's tests share, made and destroyed by the
 * cmocka group fixtures: cmocka_run_group_tests(tests, setup, teardown). */
#ifndef SM_TEST_PLANNER_FIXTURE_H
#define SM_TEST_PLANNER_FIXTURE_H

#include <selfmotion/selfmotion.h>

static sm_planner *planner;

static int setup(void **state)
{
    (void)state;
    planner = sm_planner_create();
    return planner ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    sm_planner_destroy(planner);
    return 0;
}

#endif
