/* What the two fuzz harnesses share: the entry point libFuzzer calls (or
 * replay.c, over a corpus, in CTest) and the small budget they plan with. */
#ifndef SM_FUZZ_H
#define SM_FUZZ_H

#include <stdio.h>
#include <stdlib.h>
#include <stddef.h>
#include <stdint.h>

#include <selfmotion/selfmotion.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* Shrinks what a valid request may ask for, so that one input plans in
 * milliseconds; values that are invalid stay invalid (NaN compares false). */
static inline void fuzz_small_budget(sm_request *req)
{
    if (req->ga.population > 6)
        req->ga.population = 6;
    if (req->ga.generations > 3)
        req->ga.generations = 3;
    if (req->num_samples > 41)
        req->num_samples = 41;
    double range = req->ga.a6_max - req->ga.a6_min;
    if (range > 0.0 && range < 1e300 && req->scan_resolution < range / 40.0)
        req->scan_resolution = range / 40.0;
}

/* With SM_FUZZ_ECHO set, each input's output goes to standard output, one
 * line each: tests/answers.py compares them across a refactoring. */
static inline int fuzz_echo_on(void)
{
    static int on = -1;
    if (on < 0)
        on = getenv("SM_FUZZ_ECHO") != NULL;
    return on;
}

static inline void fuzz_echo_bytes(const uint8_t *data, size_t size)
{
    for (size_t i = 0; i < size; i++)
        printf("%02x", data[i]);
    putchar('\n');
}

#endif
