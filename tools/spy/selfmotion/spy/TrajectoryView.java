package selfmotion.spy;

import java.awt.BasicStroke;
import java.awt.BorderLayout;
import java.awt.Color;
import java.awt.Graphics;
import java.awt.Graphics2D;
import java.awt.RenderingHints;
import java.awt.geom.AffineTransform;
import java.awt.geom.Ellipse2D;
import java.awt.geom.Line2D;
import java.awt.geom.Path2D;
import java.awt.geom.Point2D;
import javax.swing.JCheckBox;
import javax.swing.JLabel;
import javax.swing.JPanel;
import javax.swing.JSlider;

import selfmotion.joint_trajectory_t;
import selfmotion.obstacle_t;
import selfmotion.trajectory_sample_t;

/**
 * One reply drawn as selfmotion-plot's envelope figure draws it, in its
 * colours: the obstacles, the arm at about 25 samples (start and goal
 * thick, flagged postures red, a repair's self-motion lilac), the path,
 * and the current sample (the slider, or the arrow keys) with its t, q,
 * θg and flags.  It follows new replies unless pinned.
 */
final class TrajectoryView extends JPanel {
    /* selfmotion_plot.py's */
    static final Color FLAGGED = new Color(0xd62728), POSTURE = new Color(0x7f9fbf), START = new Color(0x2ca02c),
                       GOAL = new Color(0x6a3d9a), SELF_MOTION = new Color(0xb39ddb),
                       OBSTACLE = new Color(0x9a9a9a), OBSTACLE_EDGE = new Color(0x404040),
                       HALO = new Color(0xff, 0x7f, 0x0e, 0x70); /* PLAN_COLOURS[1], see-through */

    private final Canvas canvas = new Canvas();
    private final JSlider slider = new JSlider(0, 0, 0);
    private final JLabel info = new JLabel(" ");
    private final JCheckBox pin = new JCheckBox("pin this reply");
    private Scene scene;

    TrajectoryView() {
        super(new BorderLayout());
        JPanel bottom = new JPanel(new BorderLayout());
        bottom.add(slider, BorderLayout.CENTER);
        bottom.add(pin, BorderLayout.EAST);
        bottom.add(info, BorderLayout.SOUTH);
        add(canvas, BorderLayout.CENTER);
        add(bottom, BorderLayout.SOUTH);
        slider.addChangeListener(e -> {
            showInfo();
            canvas.repaint();
        });
    }

    /** A new reply: shown unless pinned (call on Swing's thread). */
    void show(Scene s) {
        if (s == null || (scene != null && pin.isSelected()))
            return;
        scene = s;
        slider.setMaximum(Math.max(0, s.samples.size() - 1));
        slider.setValue(s.pathStart);
        showInfo();
        canvas.repaint();
    }

    private void showInfo() {
        if (scene == null || scene.samples.isEmpty()) {
            info.setText(scene == null ? "no reply yet" : "request " + scene.reply.request_id + ": "
                         + scene.reply.message);
            return;
        }
        int i = slider.getValue();
        trajectory_sample_t s = scene.samples.get(i).s;
        String part = i < scene.pathStart ? "self-motion before the path" : i >= scene.pathEnd
                      ? "self-motion after the path" : "path";
        info.setText(String.format("<html>request %d, sample %d of %d (%s): t %.4f s, r %.4f<br>"
                                   + "q (%.4f, %.4f, %.4f), θg %.4f, flags %s%s</html>",
                                   scene.reply.request_id, i, scene.samples.size() - 1, part, s.t, s.r, s.q[0],
                                   s.q[1], s.q[2], s.theta_g, Scene.flagNames(s.flags),
                                   scene.obstacles == null && scene.reply.obstacles_utime != 0
                                       ? "<br>(obstacle set " + scene.reply.obstacles_utime + " not heard)" : ""));
    }

    /** Keys move the current sample: the slider takes them when focused. */
    JSlider slider() {
        return slider;
    }

    /** The reply shown, null before the first (Swing's thread). */
    Scene scene() {
        return scene;
    }

    private final class Canvas extends JPanel {
        Canvas() {
            setBackground(Color.WHITE);
            setPreferredSize(new java.awt.Dimension(640, 520));
        }

        @Override
        protected void paintComponent(Graphics g0) {
            super.paintComponent(g0);
            if (scene == null || scene.samples.isEmpty())
                return;
            Graphics2D g = (Graphics2D) g0.create();
            g.setRenderingHint(RenderingHints.KEY_ANTIALIASING, RenderingHints.VALUE_ANTIALIAS_ON);
            AffineTransform world = worldToScreen();
            drawObstacles(g, world);
            for (int i : scene.postures())
                drawArm(g, world, i, i >= scene.pathStart && i < scene.pathEnd ? POSTURE : SELF_MOTION, 1.0f);
            drawPath(g, world);
            /* the current sample as a halo under the rest, so that it hides
             * neither the start nor the goal when it is one of them */
            drawArm(g, world, slider.getValue(), HALO, 7.0f);
            drawArm(g, world, scene.pathStart, START, 3.0f);
            drawArm(g, world, scene.pathEnd - 1, GOAL, 3.0f);
            g.dispose();
        }

        /** Everything drawn, with a margin, fitted to the panel, y up. */
        private AffineTransform worldToScreen() {
            double[] b = {0, 0, 0, 0}; /* the base is at the origin */
            for (int i = 0; i < scene.samples.size(); i++) {
                double[] p = scene.jointPoints(i);
                for (int k = 0; k < 8; k += 2)
                    grow(b, p[k], p[k + 1]);
            }
            if (scene.obstacles != null)
                for (obstacle_t o : scene.obstacles.obstacles) {
                    if (o.kind == obstacle_t.CIRCLE) {
                        grow(b, o.center.x - o.radius, o.center.y - o.radius);
                        grow(b, o.center.x + o.radius, o.center.y + o.radius);
                    }
                    for (int v = 0; v < o.num_vertices; v++)
                        grow(b, o.vertices[v].x, o.vertices[v].y);
                }
            double w = Math.max(b[2] - b[0], 1e-9), h = Math.max(b[3] - b[1], 1e-9);
            double scale = 0.92 * Math.min(getWidth() / w, getHeight() / h);
            AffineTransform t = new AffineTransform();
            t.translate(getWidth() / 2.0, getHeight() / 2.0);
            t.scale(scale, -scale);
            t.translate(-(b[0] + b[2]) / 2, -(b[1] + b[3]) / 2);
            return t;
        }

        private void grow(double[] b, double x, double y) {
            b[0] = Math.min(b[0], x);
            b[1] = Math.min(b[1], y);
            b[2] = Math.max(b[2], x);
            b[3] = Math.max(b[3], y);
        }

        private void drawObstacles(Graphics2D g, AffineTransform world) {
            if (scene.obstacles == null)
                return;
            for (obstacle_t o : scene.obstacles.obstacles) {
                java.awt.Shape shape;
                if (o.kind == obstacle_t.CIRCLE) {
                    shape = new Ellipse2D.Double(o.center.x - o.radius, o.center.y - o.radius, 2 * o.radius,
                                                 2 * o.radius);
                } else {
                    Path2D.Double p = new Path2D.Double();
                    for (int v = 0; v < o.num_vertices; v++) {
                        if (v == 0)
                            p.moveTo(o.vertices[v].x, o.vertices[v].y);
                        else
                            p.lineTo(o.vertices[v].x, o.vertices[v].y);
                    }
                    p.closePath();
                    shape = p;
                }
                java.awt.Shape s = world.createTransformedShape(shape);
                g.setColor(OBSTACLE);
                g.fill(s);
                g.setColor(OBSTACLE_EDGE);
                g.setStroke(new BasicStroke(1.0f));
                g.draw(s);
            }
        }

        private void drawPath(Graphics2D g, AffineTransform world) {
            Path2D.Double p = new Path2D.Double();
            for (int i = scene.pathStart; i < scene.pathEnd; i++) {
                trajectory_sample_t s = scene.samples.get(i).s;
                if (i == scene.pathStart)
                    p.moveTo(s.position.x, s.position.y);
                else
                    p.lineTo(s.position.x, s.position.y);
            }
            g.setColor(Color.BLACK);
            g.setStroke(new BasicStroke(1.5f));
            g.draw(world.createTransformedShape(p));
        }

        private void drawArm(Graphics2D g, AffineTransform world, int i, Color colour, float width) {
            if (i < 0 || i >= scene.samples.size())
                return;
            double[] p = scene.jointPoints(i);
            g.setColor(scene.flagged(i) && colour == POSTURE ? FLAGGED : colour);
            g.setStroke(new BasicStroke(width, BasicStroke.CAP_ROUND, BasicStroke.JOIN_ROUND));
            for (int k = 0; k < 6; k += 2) {
                Point2D a = world.transform(new Point2D.Double(p[k], p[k + 1]), null);
                Point2D b = world.transform(new Point2D.Double(p[k + 2], p[k + 3]), null);
                g.draw(new Line2D.Double(a, b));
            }
        }
    }
}
