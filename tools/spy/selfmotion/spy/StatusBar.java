package selfmotion.spy;

import javax.swing.JLabel;
import javax.swing.SwingUtilities;

/**
 * A view's bottom line: what did not decode on the channels it reads (its
 * own, and the bus's obstacle sets and requests where it draws them), else
 * blank.  A message that does not decode changes no other part of a view,
 * so this is where it shows.
 */
final class StatusBar extends JLabel {
    private final Undecodable[] tallies;
    private final Runnable changed = () -> SwingUtilities.invokeLater(this::refresh);

    StatusBar(Undecodable... tallies) {
        super(" "); /* a line's height while blank */
        this.tallies = tallies;
        for (Undecodable u : tallies)
            u.watch(changed);
        refresh();
    }

    /** Stops following the tallies: the bus's outlives the view. */
    void close() {
        for (Undecodable u : tallies)
            u.unwatch(changed);
    }

    private void refresh() {
        StringBuilder b = new StringBuilder();
        for (Undecodable u : tallies) {
            String t = u.text();
            if (!t.isEmpty())
                b.append(b.length() > 0 ? "; " : "").append(t);
        }
        setText(b.length() > 0 ? b.toString() : " ");
    }
}
