package selfmotion.spy;

import java.io.IOException;
import java.nio.ByteBuffer;
import java.util.concurrent.atomic.AtomicReference;
import java.util.function.Supplier;
import javax.swing.SwingUtilities;

import lcm.lcm.LCMDataInputStream;
import lcm.lcm.LCMDataOutputStream;
import lcm.lcm.LCMEncodable;

/**
 * What a channel can carry, handed to the plugins' Bus as LCM's thread
 * hands it: a message of this build's types, junk, and another version's
 * message; and a wait for Swing's thread to show what came.
 */
final class Feed {
    static final byte[] JUNK = {42}; /* too short for any fingerprint */

    static void deliver(Bus bus, String channel, byte[] data) {
        bus.messageReceived(null, channel, new LCMDataInputStream(data));
    }

    static byte[] encoded(LCMEncodable m) throws IOException {
        LCMDataOutputStream out = new LCMDataOutputStream();
        m.encode(out);
        return out.toByteArray();
    }

    /** m as another version of its type sends it: another fingerprint, the
     * same fields behind it. */
    static byte[] otherVersion(byte[] m) {
        ByteBuffer b = ByteBuffer.wrap(m.clone());
        b.putLong(0, Long.rotateLeft(b.getLong(0), 1) ^ 0x5a5a5a5a5a5a5a5aL);
        return b.array();
    }

    /** Why data does not decode, as its decoder says. */
    static String whyNot(Bus.Decoder<?> decoder, byte[] data) {
        try {
            decoder.decode(new LCMDataInputStream(data));
        } catch (IOException | RuntimeException e) {
            return e.getMessage();
        }
        throw new AssertionError("it decodes");
    }

    /** What Swing's thread says, once all it was given so far has run. */
    static <T> T onSwing(Supplier<T> what) throws Exception {
        AtomicReference<T> out = new AtomicReference<>();
        SwingUtilities.invokeAndWait(() -> out.set(what.get()));
        return out.get();
    }
}
