package selfmotion.spy;

import java.awt.BorderLayout;
import java.awt.event.ActionEvent;
import javax.swing.AbstractAction;
import javax.swing.Action;
import javax.swing.JDesktopPane;
import javax.swing.JInternalFrame;
import javax.swing.JPanel;
import javax.swing.SwingUtilities;

import lcm.spy.ChannelData;
import lcm.spy.SpyPlugin;
import selfmotion.joint_trajectory_t;

/**
 * lcm-spy's plugin for selfmotiond's replies (right-click the
 * SELFMOTION_TRAJECTORY row): the arm, the path and the obstacles of each
 * reply, with a sample at a time to step through.
 */
public class TrajectoryPlugin implements SpyPlugin {
    public static final String NAME = "selfmotion: arm, path and obstacles";
    /* lcm-spy makes a plugin once per class-path entry that holds it (its
     * own class path and $CLASSPATH both): only the first offers itself. */
    private static final java.util.concurrent.atomic.AtomicReference<Object> first =
        new java.util.concurrent.atomic.AtomicReference<>();

    public TrajectoryPlugin() {
        first.compareAndSet(null, this);
        Bus.get(); /* the obstacle sets and requests, from lcm-spy's start */
    }

    @Override
    public boolean canHandle(long fingerprint) {
        return first.get() == this && fingerprint == joint_trajectory_t.LCM_FINGERPRINT;
    }

    @Override
    public Action getAction(JDesktopPane desktop, ChannelData cd) {
        return new AbstractAction(NAME) {
            @Override
            public void actionPerformed(ActionEvent e) {
                open(desktop, cd);
            }
        };
    }

    static Scene sceneOf(Bus bus, String channel, joint_trajectory_t m) {
        String prefix = Bus.prefixOf(channel, "SELFMOTION_TRAJECTORY");
        return new Scene(m, bus.request(prefix, m.request_id), bus.set(prefix, m.obstacles_utime));
    }

    /** The listener that shows each reply of its channel in view, with the
     * request and obstacle set the bus heard; a message that does not
     * decode goes to undecodable. */
    static Bus.Listener follow(Bus bus, TrajectoryView view, Undecodable undecodable) {
        return Bus.decoding(joint_trajectory_t::new, undecodable, (channel, m) -> {
            Scene s = sceneOf(bus, channel, m);
            SwingUtilities.invokeLater(() -> view.show(s));
        });
    }

    /** A view in a frame of lcm-spy's plugin window, filling it; closed
     * runs when the frame closes. */
    static JInternalFrame openFrame(JDesktopPane desktop, String title, java.awt.Component view, Runnable closed) {
        JInternalFrame frame = new JInternalFrame(title, true, true, true, true);
        frame.add(view);
        frame.setSize(760, 640);
        frame.setVisible(true);
        desktop.add(frame);
        try {
            frame.setMaximum(true);
        } catch (java.beans.PropertyVetoException e) {
            /* keep the size above */
        }
        frame.addInternalFrameListener(new javax.swing.event.InternalFrameAdapter() {
            @Override
            public void internalFrameClosed(javax.swing.event.InternalFrameEvent e) {
                closed.run();
            }
        });
        return frame;
    }

    private static void open(JDesktopPane desktop, ChannelData cd) {
        Bus bus = Bus.get();
        TrajectoryView view = new TrajectoryView();
        Undecodable undecodable = new Undecodable();
        /* a reply drawn without its obstacles may be an obstacle set that did not decode */
        StatusBar status = new StatusBar(undecodable, bus.undecodable);
        JPanel framed = new JPanel(new BorderLayout());
        framed.add(view, BorderLayout.CENTER);
        framed.add(status, BorderLayout.SOUTH);
        if (cd.last instanceof joint_trajectory_t)
            view.show(sceneOf(bus, cd.name, (joint_trajectory_t) cd.last));
        Bus.Listener l = follow(bus, view, undecodable);
        bus.listen(cd.name, l);
        openFrame(desktop, NAME + ": " + cd.name, framed, () -> {
            bus.forget(cd.name, l);
            status.close();
        });
        view.slider().requestFocusInWindow();
    }
}
