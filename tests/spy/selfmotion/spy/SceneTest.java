package selfmotion.spy;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertNotNull;
import static org.junit.jupiter.api.Assertions.assertNull;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.awt.image.BufferedImage;
import java.io.IOException;
import java.util.ArrayList;
import java.util.HashMap;
import java.util.List;
import java.util.Map;

import lcm.logging.Log;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import selfmotion.joint_trajectory_t;
import selfmotion.obstacle_set_t;
import selfmotion.path_request_t;

/**
 * The trajectory plugin's geometry and drawing, without a display, on
 * replies selfmotion-plan's log replay planned (tests/test_spy_plugin.py
 * records them: -Dselfmotion.spy.requests and .replies name the logs).
 * Checked against computations of its own: the Bézier path from the
 * request's control points, and pixels counted in a rendered frame; and
 * fed as LCM feeds it, junk and another version's messages among a reply
 * and the obstacle set it names.
 */
class SceneTest {
    static final Map<Long, path_request_t> requests = new HashMap<>();
    static final Map<Long, obstacle_set_t> sets = new HashMap<>();
    static final List<joint_trajectory_t> replies = new ArrayList<>();

    @BeforeAll
    static void readLogs() throws IOException {
        Log in = new Log(System.getProperty("selfmotion.spy.requests"), "r");
        try {
            for (Log.Event e; (e = in.readNext()) != null;) {
                if (e.channel.equals("SELFMOTION_PATH")) {
                    path_request_t m = new path_request_t(e.data);
                    requests.put(m.request_id, m);
                } else if (e.channel.equals("SELFMOTION_OBSTACLES")) {
                    obstacle_set_t m = new obstacle_set_t(e.data);
                    sets.put(m.utime, m);
                }
            }
        } catch (java.io.EOFException end) {
            /* the log's end */
        }
        Log out = new Log(System.getProperty("selfmotion.spy.replies"), "r");
        try {
            for (Log.Event e; (e = out.readNext()) != null;)
                replies.add(new joint_trajectory_t(e.data));
        } catch (java.io.EOFException end) {
            /* the log's end */
        }
        assertTrue(replies.size() >= 2, "replies in the log");
    }

    /** P(r) of the request's Bézier curve, from its Bernstein sum. */
    static double[] bezier(path_request_t req, double r) {
        int n = req.num_control_points - 1;
        double x = 0, y = 0;
        for (int k = 0; k <= n; k++) {
            double b = binomial(n, k) * Math.pow(1 - r, n - k) * Math.pow(r, k);
            x += b * req.control_points[k].x;
            y += b * req.control_points[k].y;
        }
        return new double[] {x, y};
    }

    static double binomial(int n, int k) {
        double c = 1;
        for (int i = 1; i <= k; i++)
            c = c * (n - k + i) / i;
        return c;
    }

    Scene scene(joint_trajectory_t m) {
        return new Scene(m, requests.get(m.request_id), sets.get(m.obstacles_utime));
    }

    @Test
    void drawnArmsEndOnThePath() {
        for (joint_trajectory_t m : replies) {
            Scene s = scene(m);
            path_request_t req = requests.get(m.request_id);
            assertTrue(s.linksFromRequest);
            for (int i = s.pathStart; i < s.pathEnd; i++) {
                if ((s.samples.get(i).s.flags & joint_trajectory_t.FLAG_UNREACHABLE) != 0)
                    continue;
                double[] p = s.jointPoints(i), want = bezier(req, s.samples.get(i).s.r);
                assertEquals(0.0, Math.hypot(p[6] - want[0], p[7] - want[1]), 1e-9, "sample " + i);
                assertEquals(0.0, Math.hypot(p[0], p[1]), 0.0); /* the base */
                for (int k = 0; k < 3; k++) /* each link its length */
                    assertEquals(req.link_length[k], Math.hypot(p[2 * k + 2] - p[2 * k], p[2 * k + 3] - p[2 * k + 1]),
                                 1e-9);
            }
        }
    }

    @Test
    void linkLengthsRecoveredWithoutTheRequest() {
        for (joint_trajectory_t m : replies) {
            Scene s = new Scene(m, null, null);
            assertTrue(!s.linksFromRequest);
            double[] want = requests.get(m.request_id).link_length;
            for (int k = 0; k < 3; k++)
                assertEquals(want[k], s.links[k], 1e-9 * want[k]);
        }
    }

    @Test
    void posturesFlagsAndSelfMotion() {
        boolean sawRepair = false, sawFlagged = false;
        for (joint_trajectory_t m : replies) {
            Scene s = scene(m);
            int[] p = s.postures();
            int onPath = 0;
            for (int k = 0; k < p.length; k++) {
                assertTrue(k == 0 || p[k] > p[k - 1]);
                onPath += p[k] >= s.pathStart && p[k] < s.pathEnd ? 1 : 0;
            }
            assertTrue(onPath >= Scene.POSTURES && onPath <= Scene.POSTURES + 2, "postures on the path: " + onPath);
            assertTrue(contains(p, s.pathStart) && contains(p, s.pathEnd - 1));
            int flagged = 0;
            for (int i = s.pathStart; i < s.pathEnd; i++)
                flagged += s.flagged(i) ? 1 : 0;
            assertEquals(m.violations, flagged);
            sawFlagged |= flagged > 0;
            assertEquals(m.num_pre_samples + m.num_samples + m.num_post_samples, s.samples.size());
            for (int i = 0; i < s.samples.size(); i++)
                assertEquals(i < s.pathStart || i >= s.pathEnd, s.samples.get(i).selfMotion);
            sawRepair |= m.num_pre_samples + m.num_post_samples > 0;
        }
        assertTrue(sawRepair, "a repair with self-motions among the replies");
        assertTrue(sawFlagged, "an infeasible reply among them");
    }

    @Test
    void theObstaclesAreTheSetTheReplyNames() {
        for (joint_trajectory_t m : replies) {
            Scene s = scene(m);
            if (m.obstacles_utime != 0)
                assertNotNull(s.obstacles);
            obstacle_set_t other = new obstacle_set_t();
            other.utime = m.obstacles_utime + 1;
            assertNull(new Scene(m, null, other).obstacles);
        }
    }

    @Test
    void repliesShownThroughJunkAndAnotherVersion() throws Exception {
        joint_trajectory_t m = replyWithObstacles();
        assertNotNull(m);
        Bus bus = new Bus(null);
        TrajectoryView view = new TrajectoryView();
        Undecodable undecodable = new Undecodable();
        StatusBar status = new StatusBar(undecodable, bus.undecodable); /* as the plugin's frame has it */
        bus.listen("SELFMOTION_TRAJECTORY", TrajectoryPlugin.follow(bus, view, undecodable));
        byte[] otherSet = Feed.otherVersion(Feed.encoded(sets.get(m.obstacles_utime)));
        Feed.deliver(bus, "SELFMOTION_OBSTACLES", otherSet);
        Feed.deliver(bus, "SELFMOTION_OBSTACLES", Feed.encoded(sets.get(m.obstacles_utime)));
        Feed.deliver(bus, "SELFMOTION_PATH", Feed.JUNK);
        Feed.deliver(bus, "SELFMOTION_TRAJECTORY", Feed.JUNK);
        Feed.deliver(bus, "SELFMOTION_TRAJECTORY", Feed.otherVersion(Feed.encoded(m)));
        Feed.deliver(bus, "SELFMOTION_TRAJECTORY", Feed.encoded(m));
        Scene shown = Feed.onSwing(view::scene);
        assertNotNull(shown);
        assertEquals(m.request_id, shown.reply.request_id);
        assertNotNull(shown.obstacles); /* the good set after the other version's */
        assertFalse(shown.linksFromRequest); /* the request was junk */
        assertEquals(2, undecodable.count());
        assertEquals(2, bus.undecodable.count());
        String twice = "2 messages did not decode (another version's types?), the first on ";
        String replyLine = twice + "SELFMOTION_TRAJECTORY: " + Feed.whyNot(joint_trajectory_t::new, Feed.JUNK);
        String busLine = twice + "SELFMOTION_OBSTACLES: " + Feed.whyNot(obstacle_set_t::new, otherSet);
        assertEquals(replyLine + "; " + busLine, Feed.onSwing(status::getText));
        status.close();
    }

    /** The last reply that names a set with obstacles in it. */
    static joint_trajectory_t replyWithObstacles() {
        joint_trajectory_t last = null;
        for (joint_trajectory_t m : replies)
            if (m.obstacles_utime != 0 && sets.get(m.obstacles_utime).num_obstacles > 0)
                last = m;
        return last;
    }

    static boolean contains(int[] a, int v) {
        for (int x : a)
            if (x == v)
                return true;
        return false;
    }

    /** Pixels of the arm's and the obstacles' colours in a rendered frame,
     * against none in a frame with no reply. */
    @Test
    void theViewDrawsArmObstaclesAndPath() throws Exception {
        joint_trajectory_t withObstacles = replyWithObstacles();
        assertNotNull(withObstacles);
        Scene s = scene(withObstacles);
        TrajectoryView empty = new TrajectoryView(), view = new TrajectoryView();
        javax.swing.SwingUtilities.invokeAndWait(() -> view.show(s));
        int[] none = count(render(empty)), drawn = count(render(view));
        assertEquals(0, none[0] + none[1] + none[2] + none[3]);
        assertTrue(drawn[0] > 100, "obstacle pixels: " + drawn[0]);
        assertTrue(drawn[1] > 100, "posture pixels: " + drawn[1]);
        assertTrue(drawn[2] > 20, "start pixels: " + drawn[2]);
        assertTrue(drawn[3] > 20, "goal pixels: " + drawn[3]);
    }

    static BufferedImage render(TrajectoryView v) throws Exception {
        BufferedImage img = new BufferedImage(800, 700, BufferedImage.TYPE_INT_RGB);
        javax.swing.SwingUtilities.invokeAndWait(() -> {
            v.setSize(800, 700);
            v.doLayout();
            for (java.awt.Component c : v.getComponents())
                c.doLayout();
            java.awt.Graphics2D g = img.createGraphics();
            v.printAll(g);
            g.dispose();
        });
        return img;
    }

    /** Pixels of obstacle fill, posture, start and goal colour: within a
     * small distance, as antialiasing blends a thin line's edges. */
    static int[] count(BufferedImage img) {
        java.awt.Color[] want = {TrajectoryView.OBSTACLE, TrajectoryView.POSTURE, TrajectoryView.START,
                                 TrajectoryView.GOAL};
        int[] n = new int[want.length];
        for (int y = 0; y < img.getHeight(); y++)
            for (int x = 0; x < img.getWidth(); x++) {
                java.awt.Color c = new java.awt.Color(img.getRGB(x, y));
                for (int k = 0; k < want.length; k++)
                    n[k] += Math.abs(c.getRed() - want[k].getRed()) + Math.abs(c.getGreen() - want[k].getGreen())
                            + Math.abs(c.getBlue() - want[k].getBlue()) <= 24 ? 1 : 0;
            }
        return n;
    }
}
