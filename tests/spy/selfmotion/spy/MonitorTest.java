package selfmotion.spy;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;
import static org.junit.jupiter.api.Assertions.fail;
import static selfmotion.spy.Feed.JUNK;
import static selfmotion.spy.Feed.deliver;
import static selfmotion.spy.Feed.encoded;
import static selfmotion.spy.Feed.onSwing;
import static selfmotion.spy.Feed.otherVersion;
import static selfmotion.spy.Feed.whyNot;

import java.nio.ByteBuffer;
import java.util.ArrayList;
import java.util.List;
import java.util.concurrent.atomic.AtomicLong;
import javax.swing.JProgressBar;

import org.junit.jupiter.api.Test;
import selfmotion.daemon_status_t;
import selfmotion.plan_progress_t;

/**
 * The monitor plugin's views without a display, fed as LCM feeds them: a
 * progress bar per plan that follows its reports and goes two seconds
 * after the last one with no message to prompt it (the view's own timer,
 * on a clock the test moves on); and on the progress and heartbeat
 * channels, junk and another version's messages counted and named in the
 * status bar while the good ones are shown.
 */
class MonitorTest {
    static final String PROGRESS = "SELFMOTION_PROGRESS", STATUS = "SELFMOTION_STATUS";

    static plan_progress_t report(long requestId, int generation, int generations) {
        plan_progress_t m = new plan_progress_t();
        m.request_id = requestId;
        m.generation = generation;
        m.generations = generations;
        m.best_objective = 0.25 * generation;
        m.best_feasible = generation > 2;
        m.best_violations = generation > 2 ? 0 : 3;
        return m;
    }

    static List<Long> ids(List<plan_progress_t> reports) {
        List<Long> out = new ArrayList<>();
        for (plan_progress_t m : reports)
            out.add(m.request_id);
        return out;
    }

    @Test
    void aPlanGoesTwoSecondsAfterItsLastReport() {
        Monitor monitor = new Monitor();
        monitor.heard(report(7, 1, 10), 0);
        monitor.heard(report(8, 1, 10), 0);
        monitor.heard(report(7, 5, 10), 1500);
        assertEquals(List.of(7L, 8L), ids(monitor.inFlight()));
        assertEquals(5, monitor.inFlight().get(0).generation);
        assertEquals(2000, Monitor.STALE_MS);
        assertFalse(monitor.expire(1999));
        assertEquals(List.of(7L, 8L), ids(monitor.inFlight()));
        assertTrue(monitor.expire(2000)); /* 8's only report, and not 7's first, counts */
        assertEquals(List.of(7L), ids(monitor.inFlight()));
        assertFalse(monitor.expire(3499));
        assertTrue(monitor.expire(3500));
        assertTrue(monitor.inFlight().isEmpty());
    }

    static List<String> barTexts(ProgressView view) throws Exception {
        return onSwing(() -> {
            List<String> out = new ArrayList<>();
            for (JProgressBar b : view.bars())
                out.add(b.getString());
            return out;
        });
    }

    /** The bars once the view's timer has had up to 20 ticks to change them to n. */
    static List<String> awaitBars(ProgressView view, int n) throws Exception {
        List<String> bars = barTexts(view);
        for (int tick = 0; tick < 20 && bars.size() != n; tick++) {
            Thread.sleep(ProgressView.TICK_MS);
            bars = barTexts(view);
        }
        if (bars.size() != n)
            fail(bars.size() + " bars, not " + n + ", with no report for 20 ticks: " + bars);
        return bars;
    }

    @Test
    void barsFollowTheReportsAndGoOnTheTimer() throws Exception {
        AtomicLong now = new AtomicLong(1_000_000);
        Bus bus = new Bus(null);
        ProgressView view = new ProgressView(bus, PROGRESS, now::get);
        try {
            deliver(bus, PROGRESS, encoded(report(7, 1, 10)));
            deliver(bus, PROGRESS, encoded(report(8, 2, 20)));
            assertEquals(List.of(Monitor.describe(report(7, 1, 10)), Monitor.describe(report(8, 2, 20))),
                         barTexts(view));
            now.addAndGet(1500);
            deliver(bus, PROGRESS, encoded(report(7, 5, 10)));
            assertEquals(List.of(Monitor.describe(report(7, 5, 10)), Monitor.describe(report(8, 2, 20))),
                         barTexts(view));
            JProgressBar first = onSwing(() -> view.bars().get(0));
            assertTrue(first.getString().startsWith("request 7: generation 5/10, "));
            assertEquals(5, first.getValue());
            assertEquals(10, first.getMaximum());

            now.addAndGet(500); /* two seconds since 8's only report, half one since 7's last */
            assertEquals(List.of(Monitor.describe(report(7, 5, 10))), awaitBars(view, 1));
            now.addAndGet(1500);
            awaitBars(view, 0);
        } finally {
            view.close();
        }
    }

    @Test
    void progressShownThroughJunkAndAnotherVersion() throws Exception {
        Bus bus = new Bus(null);
        ProgressView view = new ProgressView(bus, PROGRESS, System::currentTimeMillis);
        try {
            deliver(bus, PROGRESS, JUNK);
            deliver(bus, PROGRESS, otherVersion(encoded(report(7, 3, 10))));
            deliver(bus, PROGRESS, encoded(report(8, 4, 10)));
            assertEquals(List.of(Monitor.describe(report(8, 4, 10))), barTexts(view));
            assertEquals(2, view.undecodable.count());
            assertEquals("2 messages did not decode (another version's types?), the first on " + PROGRESS + ": "
                         + whyNot(plan_progress_t::new, JUNK), onSwing(view.status::getText));
        } finally {
            view.close();
        }
    }

    static daemon_status_t heartbeat(String instance, long utime, long requests) {
        daemon_status_t m = new daemon_status_t();
        m.utime = utime;
        m.version = "0.0-test";
        m.instance = instance;
        m.requests_received = requests;
        m.workers = 3;
        return m;
    }

    @Test
    void heartbeatsShownThroughJunkAndAnotherVersion() throws Exception {
        Bus bus = new Bus(null);
        HeartbeatView view = new HeartbeatView(bus, STATUS);
        try {
            byte[] other = otherVersion(encoded(heartbeat("old:1", 1_000_000, 9)));
            /* the right fingerprint and a utime, then junk: a string of length -1 */
            byte[] lying = ByteBuffer.allocate(20).putLong(daemon_status_t.LCM_FINGERPRINT).putLong(1).putInt(0)
                               .array();
            deliver(bus, STATUS, other);
            deliver(bus, STATUS, JUNK);
            deliver(bus, STATUS, lying);
            deliver(bus, STATUS, encoded(heartbeat("a:1", 1_000_000, 5)));
            deliver(bus, STATUS, JUNK);
            deliver(bus, STATUS, encoded(heartbeat("a:1", 3_000_000, 9)));
            assertEquals(4, view.undecodable.count());
            assertEquals("4 messages did not decode (another version's types?), the first on " + STATUS + ": "
                         + whyNot(daemon_status_t::new, other), onSwing(view.status::getText));
            assertTrue(onSwing(view.who::getText).startsWith("a:1  version 0.0-test"));
            List<Object> row = onSwing(() -> {
                for (int r = 0; r < view.counters.getRowCount(); r++)
                    if (view.counters.getValueAt(r, 0).equals("requests_received"))
                        return List.of(view.counters.getValueAt(r, 1), view.counters.getValueAt(r, 2));
                return List.of();
            });
            assertEquals(List.of(9L, String.format("%.2f", 2.0)), row); /* 4 more in 2 s */
            assertEquals(HeartbeatView.counters().size(), (int) onSwing(view.counters::getRowCount));
        } finally {
            view.close();
        }
    }
}
