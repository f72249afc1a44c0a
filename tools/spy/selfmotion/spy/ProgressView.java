package selfmotion.spy;

import java.awt.BorderLayout;
import java.awt.GridLayout;
import java.util.ArrayList;
import java.util.HashMap;
import java.util.List;
import java.util.Map;
import java.util.function.LongSupplier;
import javax.swing.JPanel;
import javax.swing.JProgressBar;
import javax.swing.JScrollPane;
import javax.swing.SwingUtilities;
import javax.swing.Timer;

import selfmotion.plan_progress_t;

/**
 * A progress channel's view: a bar per plan in flight (its Monitor's), and
 * a timer that drops a plan's bar Monitor.STALE_MS after its last report,
 * as the bus may stay quiet after it.  The clock is the caller's, so that
 * a test can move it on.
 */
final class ProgressView extends JPanel {
    static final int TICK_MS = 250;

    final Monitor monitor = new Monitor();
    final Undecodable undecodable = new Undecodable();
    private final JPanel bars = new JPanel(new GridLayout(0, 1, 2, 2));
    private final Map<Long, JProgressBar> shown = new HashMap<>();
    final StatusBar status = new StatusBar(undecodable);
    private final Bus bus;
    private final String channel;
    private final Bus.Listener listener;
    private final Timer timer;

    ProgressView(Bus bus, String channel, LongSupplier clockMs) {
        super(new BorderLayout());
        this.bus = bus;
        this.channel = channel;
        JPanel top = new JPanel(new BorderLayout());
        top.add(bars, BorderLayout.NORTH); /* bars of their own height, from the top */
        add(new JScrollPane(top), BorderLayout.CENTER);
        add(status, BorderLayout.SOUTH);
        listener = Bus.decoding(plan_progress_t::new, undecodable, (ch, m) -> SwingUtilities.invokeLater(() -> {
            monitor.heard(m, clockMs.getAsLong());
            showBars();
        }));
        bus.listen(channel, listener);
        timer = new Timer(TICK_MS, e -> {
            if (monitor.expire(clockMs.getAsLong()))
                showBars();
        });
        timer.start();
    }

    /** When its frame closes. */
    void close() {
        timer.stop();
        bus.forget(channel, listener);
        status.close();
    }

    /** The bars shown, the first heard first (Swing's thread). */
    List<JProgressBar> bars() {
        List<JProgressBar> out = new ArrayList<>();
        for (java.awt.Component c : bars.getComponents())
            out.add((JProgressBar) c);
        return out;
    }

    private void showBars() {
        bars.removeAll();
        Map<Long, JProgressBar> kept = new HashMap<>();
        for (plan_progress_t m : monitor.inFlight()) {
            JProgressBar bar = shown.get(m.request_id);
            if (bar == null) {
                bar = new JProgressBar(0, 1);
                bar.setStringPainted(true);
            }
            bar.setMaximum(Math.max(1, m.generations));
            bar.setValue(m.done ? m.generations : m.generation);
            bar.setString(Monitor.describe(m));
            bars.add(bar);
            kept.put(m.request_id, bar);
        }
        shown.clear();
        shown.putAll(kept);
        bars.revalidate();
        bars.repaint();
    }
}
