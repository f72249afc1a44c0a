// Asks a running selfmotiond for one plan over LCM, with the C++ types of an
// installed selfmotion: publishes an obstacle set and a path request (the
// request of ../request.json, written out here as a program would; the
// install test holds the three copies to one plan), waits for the reply
// with its request_id and prints it.
//
//   plan_over_lcm [LCM_URL]      (default: LCM's own, $LCM_DEFAULT_URL)
//
// Exit code: 0 a plan (ok or infeasible), 1 an error reply, 2 no reply.
#include <chrono>
#include <cstdio>
#include <optional>
#include <string>

#include <lcm/lcm-cpp.hpp>
#include <selfmotion/joint_trajectory_t.hpp>
#include <selfmotion/obstacle_set_t.hpp>
#include <selfmotion/path_request_t.hpp>

namespace {

using selfmotion::joint_trajectory_t;
using selfmotion::obstacle_t;
using selfmotion::path_request_t;
using selfmotion::point2_t;

int64_t now_us()
{
    using namespace std::chrono;
    return duration_cast<microseconds>(system_clock::now().time_since_epoch()).count();
}

point2_t point(double x, double y)
{
    point2_t p;
    p.x = x;
    p.y = y;
    return p;
}

selfmotion::obstacle_set_t obstacles(int64_t utime)
{
    obstacle_t circle{};
    circle.kind = obstacle_t::CIRCLE;
    circle.center = point(17.5, 1.0);
    circle.radius = 3.9;
    obstacle_t box{};
    box.kind = obstacle_t::CONVEX_POLYGON;
    box.vertices = {point(34, -43), point(43, -42), point(42, -34), point(35, -35)};
    box.num_vertices = static_cast<int32_t>(box.vertices.size());
    selfmotion::obstacle_set_t set{};
    set.utime = utime;
    set.obstacles = {circle, box};
    set.num_obstacles = static_cast<int32_t>(set.obstacles.size());
    return set;
}

// A field left at zero takes the daemon's default.
path_request_t request(int64_t request_id)
{
    path_request_t r{};
    r.utime = now_us();
    r.request_id = request_id;
    r.name = "example";
    const double links[3] = {30, 30, 20}, q0[3] = {-1.6551, 2.3765, -0.717367},
                 q1[3] = {-1.06, 1.6252, -0.56002};
    for (int j = 0; j < 3; j++) {
        r.link_length[j] = links[j];
        r.q_initial[j] = q0[j];
        r.q_final[j] = q1[j];
    }
    r.control_points = {point(40, -10), point(70, 50), point(20, 50),
                        point(20, -10), point(38, 54), point(60, -10)};
    r.num_control_points = static_cast<int32_t>(r.control_points.size());
    r.num_samples = 51;
    r.solver = path_request_t::SOLVER_GA_NLOPT;
    r.seed = 11;
    return r;
}

void print_reply(const joint_trajectory_t &m)
{
    std::printf("request_id %lld\nstatus %d\nmessage %s\nobstacles_utime %lld\n",
                static_cast<long long>(m.request_id), m.status, m.message.c_str(),
                static_cast<long long>(m.obstacles_utime));
    std::printf("a6 %.17g\nobjective %.17g\nevaluations %lld\nsamples %d\n", m.a6, m.objective,
                static_cast<long long>(m.evaluations), m.num_samples);
    std::printf("q_final %.17g %.17g %.17g\n", m.q_final[0], m.q_final[1], m.q_final[2]);
}

}  // namespace

int main(int argc, char **argv)
{
    lcm::LCM lc(argc > 1 ? argv[1] : "");
    if (!lc.good()) {
        std::fprintf(stderr, "plan_over_lcm: LCM refused the URL\n");
        return 2;
    }
    // Ours among other clients' request_ids: the microseconds of now.
    const int64_t request_id = now_us();
    std::optional<joint_trajectory_t> reply;
    lcm::LCM::HandlerFunction<joint_trajectory_t> on_reply =
        [&](const lcm::ReceiveBuffer *, const std::string &, const joint_trajectory_t *m) {
            // A BUSY reply means: send it again later.
            if (m->request_id == request_id && m->status != joint_trajectory_t::STATUS_BUSY)
                reply = *m;
        };
    lc.subscribe("SELFMOTION_TRAJECTORY", on_reply);

    const selfmotion::obstacle_set_t set = obstacles(now_us());
    const path_request_t req = request(request_id);
    // The same request_id and bytes on a resend, so the daemon answers once.
    for (int attempt = 0; attempt < 10 && !reply; attempt++) {
        lc.publish("SELFMOTION_OBSTACLES", &set);
        lc.handleTimeout(50);  // the set first: a request plans against the latest
        lc.publish("SELFMOTION_PATH", &req);
        for (auto end = std::chrono::steady_clock::now() + std::chrono::seconds(2);
             !reply && std::chrono::steady_clock::now() < end;)
            lc.handleTimeout(100);
    }
    if (!reply) {
        std::fprintf(stderr, "plan_over_lcm: no reply from selfmotiond\n");
        return 2;
    }
    print_reply(*reply);
    return reply->status <= joint_trajectory_t::STATUS_INFEASIBLE ? 0 : 1;
}
