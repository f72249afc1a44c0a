/* Fuzz harness: the JSON request path, as selfmotion-plan takes it: parse,
 * validate, plan (with a small budget), write the result. */
#include <stdlib.h>
#include <string.h>

#include "fuzz.h"
#include <selfmotion/json.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static sm_planner *planner;
    if (!planner && !(planner = sm_planner_create()))
        abort();
    char *text = malloc(size + 1), msg[SM_MESSAGE_LEN];
    if (!text)
        return 0;
    memcpy(text, data, size);
    text[size] = '\0';
    sm_json_request in;
    if (sm_json_read_request(text, &in, msg, sizeof msg) == SM_OK) {
        fuzz_small_budget(&in.req);
        sm_result res;
        sm_status st = sm_planner_solve(planner, &in.req, &res);
        if (fuzz_echo_on())
            res.solve_seconds = 0.0; /* the one field that is not a function of the input */
        char *out = sm_json_write_result(&res, in.name, 1);
        if (out && fuzz_echo_on())
            puts(out);
        if (!out || (st != SM_OK && st != SM_INFEASIBLE && st != SM_INVALID))
            abort(); /* a valid-looking request must plan, or be refused */
        free(out);
        sm_result_free(&res);
        sm_json_request_free(&in);
    } else if (fuzz_echo_on()) {
        printf("invalid: %s\n", msg);
    }
    free(text);
    return 0;
}
