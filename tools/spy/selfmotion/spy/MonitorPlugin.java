package selfmotion.spy;

import java.awt.event.ActionEvent;
import javax.swing.AbstractAction;
import javax.swing.Action;
import javax.swing.JDesktopPane;

import lcm.spy.ChannelData;
import lcm.spy.SpyPlugin;
import selfmotion.daemon_status_t;
import selfmotion.plan_progress_t;

/**
 * lcm-spy's compact views of the daemon: for plan_progress_t a progress bar
 * per request in flight (ProgressView: gone two seconds after its last
 * report), for daemon_status_t every counter with its rate between the
 * last two heartbeats of the same instance (HeartbeatView).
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
                if (cd.fingerprint == plan_progress_t.LCM_FINGERPRINT) {
                    ProgressView view = new ProgressView(Bus.get(), cd.name, System::currentTimeMillis);
                    TrajectoryPlugin.openFrame(desktop, "selfmotion: plans in flight: " + cd.name, view, view::close);
                } else {
                    HeartbeatView view = new HeartbeatView(Bus.get(), cd.name);
                    TrajectoryPlugin.openFrame(desktop, "selfmotion: counters and rates: " + cd.name, view,
                                               view::close);
                }
            }
        };
    }
}
