package selfmotion.spy;

import java.util.ArrayList;
import java.util.LinkedHashMap;
import java.util.List;
import java.util.Map;

import selfmotion.plan_progress_t;

/**
 * The plans in flight on a progress channel, as plain data with no display:
 * each request's last report, in the order the requests were first heard,
 * until STALE_MS after that report.  The caller gives the time, so that a
 * timer drops a plan whose reports stopped with no message coming to
 * prompt it, and a test does so on a clock of its own.  One thread only
 * (Swing's, in the plugin).
 */
final class Monitor {
    static final long STALE_MS = 2000;

    private static final class Heard {
        plan_progress_t last;
        long ms;
    }

    private final Map<Long, Heard> flying = new LinkedHashMap<>();

    void heard(plan_progress_t m, long nowMs) {
        Heard h = flying.computeIfAbsent(m.request_id, id -> new Heard());
        h.last = m;
        h.ms = nowMs;
    }

    /** Drops the plans last heard STALE_MS or more before nowMs: whether any went. */
    boolean expire(long nowMs) {
        return flying.values().removeIf(h -> nowMs - h.ms >= STALE_MS);
    }

    /** The last report of each plan in flight, the first heard first. */
    List<plan_progress_t> inFlight() {
        List<plan_progress_t> out = new ArrayList<>();
        for (Heard h : flying.values())
            out.add(h.last);
        return out;
    }

    /** A report as its progress bar says it. */
    static String describe(plan_progress_t m) {
        return String.format("request %d: generation %d/%d, best %.4f (%s)%s", m.request_id, m.generation,
                             m.generations, m.best_objective,
                             m.best_feasible ? "feasible" : m.best_violations + " flagged", m.done ? ", done" : "");
    }
}
