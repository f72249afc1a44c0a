/* Fuzz harness: the LCM path, as selfmotiond takes it.  An input is an
 * obstacle_set_t and a path_request_t (or an obstacle3_set_t and an
 * arm_path_request_t) as raw bytes: two bytes (little-endian) give the
 * obstacle set's length (0: none), the rest is the request.  Decode
 * both, plan through sm_lcm_answer (with a small budget), and the reply must
 * decode again; a request that does not decode is read as another
 * version's, whose refusal must decode with its request_id. */
#include <stdlib.h>

#include "fuzz.h"
#include <selfmotion/lcm.h>

/* The refusal of another version's request must decode, in its family's
 * type, with its request_id. */
static void refuse_other_version(const sm_lcm_path *path)
{
    sm_lcm_bytes reply;
    sm_lcm_reply_info info;
    int status = sm_lcm_encode_refusal(path, 0, 1, SM_LCM_INVALID, path->error, &reply);
    if (!reply.data || !sm_lcm_reply_peek(reply.data, reply.size, &info) || info.request_id != path->request_id ||
        status != SM_LCM_INVALID || info.family != path->family)
        abort();
    sm_lcm_bytes_free(&reply);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static sm_planner *planner;
    static sm_lcm_path path;
    if (!planner) {
        sm_lcm_prepare();
        if (!(planner = sm_planner_create()))
            abort();
    }
    if (size < 2)
        return 0;
    size_t set_len = (size_t)data[0] | (size_t)data[1] << 8;
    if (set_len > size - 2)
        set_len = size - 2;
    const uint8_t *req = data + 2 + set_len;
    int req_len = (int)(size - 2 - set_len);
    /* a planar request, else a seven-joint arm's; the set read as its family's */
    int decoded = sm_lcm_path_decode(req, req_len, &path) || sm_lcm_arm_path_decode(req, req_len, &path);
    sm_lcm_obstacles *set = !set_len ? NULL
                            : path.family == SM_LCM_ARM ? sm_lcm_arm_obstacles_decode(data + 2, (int)set_len)
                                                        : sm_lcm_obstacles_decode(data + 2, (int)set_len);
    if (decoded) {
        fuzz_small_budget(&path.req);
        sm_lcm_bytes reply;
        sm_lcm_reply_info info;
        int status = sm_lcm_answer(planner, &path, set, 1, 0.0, &reply, NULL);
        if (!reply.data || !sm_lcm_reply_peek(reply.data, reply.size, &info) ||
            info.request_id != path.request_id || info.status != status || status == SM_LCM_INTERNAL)
            abort();
        if (fuzz_echo_on())
            fuzz_echo_bytes(reply.data, reply.size);
        sm_lcm_bytes_free(&reply);
    } else if (sm_lcm_path_other_version(req, req_len, &path)) {
        /* another version's request, as either family's channel reads it */
        refuse_other_version(&path);
        if (!sm_lcm_arm_path_other_version(req, req_len, &path))
            abort();
        refuse_other_version(&path);
        if (fuzz_echo_on())
            puts("another version");
    } else if (fuzz_echo_on()) {
        puts("not a request");
    }
    sm_lcm_obstacles_release(set);
    return 0;
}
