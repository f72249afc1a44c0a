package selfmotion.spy;

import java.awt.BorderLayout;
import java.lang.reflect.Field;
import java.util.ArrayList;
import java.util.LinkedHashMap;
import java.util.List;
import java.util.Map;
import javax.swing.JLabel;
import javax.swing.JPanel;
import javax.swing.JScrollPane;
import javax.swing.JTable;
import javax.swing.SwingUtilities;
import javax.swing.table.DefaultTableModel;

import selfmotion.daemon_status_t;

/**
 * A heartbeat channel's view: the last heartbeat's instance, version,
 * fleet, queue and workers, and every counter with its rate since the same
 * instance's previous heartbeat.
 */
final class HeartbeatView extends JPanel {
    final DefaultTableModel counters = new DefaultTableModel(new Object[] {"counter", "value", "per second"}, 0);
    final JLabel who = new JLabel(" ");
    final Undecodable undecodable = new Undecodable();
    final StatusBar status = new StatusBar(undecodable);
    private final Map<String, daemon_status_t> last = new LinkedHashMap<>();
    private final List<Field> fields = counters();
    private final Bus bus;
    private final String channel;
    private final Bus.Listener listener;

    HeartbeatView(Bus bus, String channel) {
        super(new BorderLayout());
        this.bus = bus;
        this.channel = channel;
        add(who, BorderLayout.NORTH);
        add(new JScrollPane(new JTable(counters)), BorderLayout.CENTER);
        add(status, BorderLayout.SOUTH);
        listener = Bus.decoding(daemon_status_t::new, undecodable,
                                (ch, m) -> SwingUtilities.invokeLater(() -> show(m)));
        bus.listen(channel, listener);
    }

    /** When its frame closes. */
    void close() {
        bus.forget(channel, listener);
        status.close();
    }

    /** The heartbeat's counters (its int64 fields but utime), in .lcm order. */
    static List<Field> counters() {
        List<Field> out = new ArrayList<>();
        for (Field f : daemon_status_t.class.getFields())
            if (f.getType() == long.class && !f.getName().equals("utime")
                && !java.lang.reflect.Modifier.isStatic(f.getModifiers()))
                out.add(f);
        return out;
    }

    private void show(daemon_status_t m) {
        daemon_status_t before = last.put(m.instance, m);
        double dt = before == null ? 0.0 : 1e-6 * (m.utime - before.utime);
        who.setText(String.format("%s  version %s  fleet of %d  queue %d/%d  workers %d  in flight %d%s", m.instance,
                                  m.version, m.fleet_size, m.queue_depth, m.queue_capacity, m.workers, m.in_flight,
                                  m.stopping ? "  STOPPING" : ""));
        counters.setRowCount(0);
        for (Field f : fields) {
            try {
                long v = f.getLong(m);
                String rate = dt > 0 ? String.format("%.2f", (v - f.getLong(before)) / dt) : "";
                counters.addRow(new Object[] {f.getName(), v, rate});
            } catch (IllegalAccessException e) {
                /* public fields: cannot happen */
            }
        }
    }
}
