package selfmotion.spy;

import java.util.List;
import java.util.concurrent.CopyOnWriteArrayList;

/**
 * The messages on a view's channels that did not decode: another version
 * of the type (another fingerprint) or junk.  Counted, with the first one's
 * channel and reason, so that the view's status bar names them once rather
 * than once a message.  LCM's thread counts; the watchers are told on it.
 */
final class Undecodable {
    private final List<Runnable> watchers = new CopyOnWriteArrayList<>();
    private int count;
    private String firstChannel, firstReason;

    void count(String channel, Exception why) {
        synchronized (this) {
            if (count++ == 0) {
                firstChannel = channel;
                firstReason = why.getMessage() != null ? why.getMessage() : why.getClass().getSimpleName();
            }
        }
        for (Runnable w : watchers)
            w.run();
    }

    synchronized int count() {
        return count;
    }

    /** The status bar's line for them; "" while every message decoded. */
    synchronized String text() {
        if (count == 0)
            return "";
        return String.format("%d message%s did not decode (another version's types?), the first on %s: %s", count,
                             count == 1 ? "" : "s", firstChannel, firstReason);
    }

    void watch(Runnable w) {
        watchers.add(w);
    }

    void unwatch(Runnable w) {
        watchers.remove(w);
    }
}
