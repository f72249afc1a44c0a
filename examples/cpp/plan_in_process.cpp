// Plans one JSON request in process, with the planner's library of an
// installed selfmotion (no daemon, no LCM), and prints what plan_over_lcm
// prints for the same request.
//
//   plan_in_process REQUEST.json
//
// Exit code: selfmotion-plan's (0 ok, 1 infeasible, 2 invalid, 3 internal).
#include <cstdio>
#include <cstdlib>
#include <memory>

#include <selfmotion/json.h>
#include <selfmotion/selfmotion.h>

int main(int argc, char **argv)
{
    if (argc != 2) {
        std::fprintf(stderr, "usage: plan_in_process REQUEST.json\n");
        return 2;
    }
    char msg[SM_MESSAGE_LEN];
    std::unique_ptr<char, decltype(&std::free)> text(sm_json_read_file(argv[1], nullptr, msg, sizeof msg),
                                                     &std::free);
    sm_json_request in;
    if (!text || sm_json_read_request(text.get(), &in, msg, sizeof msg) != SM_OK) {
        std::fprintf(stderr, "plan_in_process: %s\n", msg);
        return 2;
    }
    std::unique_ptr<sm_planner, decltype(&sm_planner_destroy)> planner(sm_planner_create(),
                                                                       &sm_planner_destroy);
    sm_result res;
    sm_status st = planner ? sm_planner_solve(planner.get(), &in.req, &res) : SM_INTERNAL;
    sm_json_request_free(&in);
    if (!planner) {
        std::fprintf(stderr, "plan_in_process: out of memory\n");
        return 3;
    }
    std::printf("status %d\nmessage %s\n", static_cast<int>(res.status), res.message);
    if (res.num_samples > 0) {
        std::printf("a6 %.17g\nobjective %.17g\nevaluations %ld\nsamples %d\n", res.a6, res.objective,
                    static_cast<long>(res.evaluations), res.num_samples);
        const double *q = res.samples[res.num_samples - 1].q;
        std::printf("q_final %.17g %.17g %.17g\n", q[0], q[1], q[2]);
    }
    sm_result_free(&res);
    return st < 0 ? -st : st;
}
