package selfmotion.spy;

import java.awt.BorderLayout;
import java.awt.GridLayout;
import java.awt.event.ActionEvent;
import java.lang.reflect.Field;
import java.util.ArrayList;
import java.util.LinkedHashMap;
import java.util.List;
import java.util.Map;
import javax.swing.AbstractAction;
import javax.swing.Action;
import javax.swing.JDesktopPane;
import javax.swing.JLabel;
import javax.swing.JPanel;
import javax.swing.JProgressBar;
import javax.swing.JScrollPane;
import javax.swing.JTable;
import javax.swing.SwingUtilities;
import javax.swing.table.DefaultTableModel;

import lcm.spy.ChannelData;
import lcm.spy.SpyPlugin;
import selfmotion.daemon_status_t;
import selfmotion.plan_progress_t;

/**
 * lcm-spy's compact views of the daemon: for plan_progress_t a progress bar
 * per request in flight (gone two seconds after its last report), for
 * daemon_status_t every counter with its rate between the last two
 * heartbeats of the same instance.
 */
public class MonitorPlugin implements SpyPlugin {
    /* made once per class-path entry that holds it: the first offers itself */
    private static final java.util.concurrent.atomic.AtomicReference<Object> first =
        new java.util.concurrent.atomic.AtomicReference<>();

    public MonitorPlugin() {
        first.compareAndSet(null, this);
        Bus.get();
    }

    @Override
    public boolean canHandle(long fingerprint) {
        return first.get() == this
            && (fingerprint == plan_progress_t.LCM_FINGERPRINT || fingerprint == daemon_status_t.LCM_FINGERPRINT);
    }

    public static final String NAME = "selfmotion: plans in flight, counters and rates";

    /* lcm-spy asks for the action with no desktop and no channel first, for
     * its name in the menu: the channel decides the view only when run. */
    @Override
    public Action getAction(JDesktopPane desktop, ChannelData cd) {
        return new AbstractAction(NAME) {
            @Override
            public void actionPerformed(ActionEvent e) {
                boolean progress = cd.fingerprint == plan_progress_t.LCM_FINGERPRINT;
                String name = progress ? "selfmotion: plans in flight" : "selfmotion: counters and rates";
                TrajectoryPlugin.openFrame(desktop, name + ": " + cd.name,
                                           progress ? progressView(cd.name) : statusView(cd.name));
            }
        };
    }

    /* ---- progress ---- */

    private static final class InFlight {
        final JProgressBar bar = new JProgressBar(0, 1);
        long lastHeard;
    }

    private static JPanel progressView(String channel) {
        JPanel bars = new JPanel(new GridLayout(0, 1, 2, 2)), top = new JPanel(new BorderLayout());
        top.add(bars, BorderLayout.NORTH); /* bars of their own height, from the top */
        JPanel view = new JPanel(new BorderLayout());
        view.add(new JScrollPane(top), BorderLayout.CENTER);
        Map<Long, InFlight> flying = new LinkedHashMap<>();
        Bus.get().listen(channel, (ch, in) -> {
            plan_progress_t m = new plan_progress_t(in);
            SwingUtilities.invokeLater(() -> {
                InFlight f = flying.get(m.request_id);
                if (f == null) {
                    flying.put(m.request_id, f = new InFlight());
                    f.bar.setStringPainted(true);
                    bars.add(f.bar);
                }
                f.lastHeard = System.currentTimeMillis();
                f.bar.setMaximum(Math.max(1, m.generations));
                f.bar.setValue(m.done ? m.generations : m.generation);
                f.bar.setString(String.format("request %d: generation %d/%d, best %.4f (%s)%s", m.request_id,
                                              m.generation, m.generations, m.best_objective,
                                              m.best_feasible ? "feasible" : m.best_violations + " flagged",
                                              m.done ? ", done" : ""));
                long now = System.currentTimeMillis();
                flying.entrySet().removeIf(x -> {
                    boolean gone = now - x.getValue().lastHeard > 2000;
                    if (gone)
                        bars.remove(x.getValue().bar);
                    return gone;
                });
                bars.revalidate();
                bars.repaint();
            });
        });
        return view;
    }

    /* ---- heartbeats ---- */

    /** The heartbeat's counters (its int64 fields but utime), in .lcm order. */
    static List<Field> counters() {
        List<Field> out = new ArrayList<>();
        for (Field f : daemon_status_t.class.getFields())
            if (f.getType() == long.class && !f.getName().equals("utime")
                && !java.lang.reflect.Modifier.isStatic(f.getModifiers()))
                out.add(f);
        return out;
    }

    private static JPanel statusView(String channel) {
        DefaultTableModel model = new DefaultTableModel(new Object[] {"counter", "value", "per second"}, 0);
        JLabel who = new JLabel(" ");
        JPanel view = new JPanel(new BorderLayout());
        view.add(who, BorderLayout.NORTH);
        view.add(new JScrollPane(new JTable(model)), BorderLayout.CENTER);
        Map<String, daemon_status_t> last = new LinkedHashMap<>();
        List<Field> fields = counters();
        Bus.get().listen(channel, (ch, in) -> {
            daemon_status_t m = new daemon_status_t(in);
            SwingUtilities.invokeLater(() -> {
                daemon_status_t before = last.put(m.instance, m);
                double dt = before == null ? 0.0 : 1e-6 * (m.utime - before.utime);
                who.setText(String.format("%s  version %s  fleet of %d  queue %d/%d  workers %d  in flight %d%s",
                                          m.instance, m.version, m.fleet_size, m.queue_depth, m.queue_capacity,
                                          m.workers, m.in_flight, m.stopping ? "  STOPPING" : ""));
                model.setRowCount(0);
                for (Field f : fields) {
                    try {
                        long v = f.getLong(m);
                        String rate = dt > 0 ? String.format("%.2f", (v - f.getLong(before)) / dt) : "";
                        model.addRow(new Object[] {f.getName(), v, rate});
                    } catch (IllegalAccessException e) {
                        /* public fields: cannot happen */
                    }
                }
            });
        });
        return view;
    }
}
