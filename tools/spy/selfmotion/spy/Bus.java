package selfmotion.spy;

import java.io.IOException;
import java.util.LinkedHashMap;
import java.util.List;
import java.util.Map;
import java.util.concurrent.CopyOnWriteArrayList;
import java.util.function.BiConsumer;

import lcm.lcm.LCM;
import lcm.lcm.LCMDataInputStream;
import lcm.lcm.LCMSubscriber;
import selfmotion.obstacle_set_t;
import selfmotion.path_request_t;

/**
 * The plugins' own view of the bus: LCM's singleton (selfmotion-spy sets
 * LCM_DEFAULT_URL to lcm-spy's --lcm-url), subscribed from lcm-spy's start
 * to every SELFMOTION_OBSTACLES and SELFMOTION_PATH channel, with or
 * without a channel prefix, so that a reply opened later still finds the
 * obstacle set and the request it names.  Listeners get each message of a
 * channel as it comes, on LCM's thread.  Any of these channels can carry
 * another version's message, or junk: such a message is counted (the
 * bus's own in undecodable) and the next good one is taken as ever.
 */
final class Bus implements LCMSubscriber {
    private static final int KEEP = 256;
    private static Bus instance;

    interface Listener {
        void message(String channel, LCMDataInputStream in);
    }

    /** A generated type's decoding constructor, as in joint_trajectory_t::new. */
    interface Decoder<T> {
        T decode(LCMDataInputStream in) throws IOException;
    }

    private final LCM lcm;
    private final Map<String, obstacle_set_t> sets = newLru();
    private final Map<String, path_request_t> requests = newLru();
    private final Map<String, List<Listener>> listeners = new java.util.concurrent.ConcurrentHashMap<>();
    /** The obstacle sets and requests that did not decode. */
    final Undecodable undecodable = new Undecodable();
    private final Listener rememberSet = decoding(obstacle_set_t::new, undecodable, (channel, m) -> {
        synchronized (this) {
            sets.put(prefixOf(channel, "SELFMOTION_OBSTACLES") + "/" + m.utime, m);
        }
    });
    private final Listener rememberRequest = decoding(path_request_t::new, undecodable, (channel, m) -> {
        synchronized (this) {
            requests.put(prefixOf(channel, "SELFMOTION_PATH") + "/" + m.request_id, m);
        }
    });

    /* null: no LCM, and messages only as a test hands them to messageReceived */
    Bus(LCM lcm) {
        this.lcm = lcm;
        if (lcm != null)
            lcm.subscribe(".*SELFMOTION_(OBSTACLES|PATH)", this);
    }

    /** With no LCM when it cannot be opened: then no message comes, and every view stays empty. */
    static synchronized Bus get() {
        if (instance == null) {
            LCM lcm = null;
            try {
                lcm = LCM.getSingleton();
            } catch (RuntimeException e) {
                System.err.println("selfmotion spy plugins: no LCM: " + e);
            }
            instance = new Bus(lcm);
        }
        return instance;
    }

    private static <V> Map<String, V> newLru() {
        return new LinkedHashMap<String, V>(16, 0.75f, true) {
            @Override
            protected boolean removeEldestEntry(Map.Entry<String, V> eldest) {
                return size() > KEEP;
            }
        };
    }

    /** The channel prefix of a channel named prefix + what (may be ""). */
    static String prefixOf(String channel, String what) {
        return channel.endsWith(what) ? channel.substring(0, channel.length() - what.length()) : "";
    }

    synchronized obstacle_set_t set(String prefix, long utime) {
        return sets.get(prefix + "/" + utime);
    }

    synchronized path_request_t request(String prefix, long requestId) {
        return requests.get(prefix + "/" + requestId);
    }

    void listen(String channel, Listener l) {
        listeners.computeIfAbsent(channel, c -> {
            if (lcm != null)
                lcm.subscribe(java.util.regex.Pattern.quote(c), this);
            return new CopyOnWriteArrayList<>();
        }).add(l);
    }

    void forget(String channel, Listener l) {
        List<Listener> ls = listeners.get(channel);
        if (ls != null)
            ls.remove(l);
    }

    /** A listener that hands use each message of its channel decoded, and
     * counts in undecodable one that does not decode instead. */
    static <T> Listener decoding(Decoder<T> decoder, Undecodable undecodable, BiConsumer<String, T> use) {
        return (channel, in) -> {
            T m;
            try {
                m = decoder.decode(in);
            } catch (IOException | RuntimeException e) {
                /* IOException: another fingerprint, or too few bytes.  Junk
                 * behind the right fingerprint can give a negative array
                 * length: thrown on, it would end the UDP reader thread of
                 * the plugins' LCM, and every view with it. */
                undecodable.count(channel, e);
                return;
            }
            use.accept(channel, m);
        };
    }

    @Override
    public void messageReceived(LCM lcm, String channel, LCMDataInputStream in) {
        if (channel.endsWith("SELFMOTION_OBSTACLES"))
            rememberSet.message(channel, in);
        else if (channel.endsWith("SELFMOTION_PATH"))
            rememberRequest.message(channel, in);
        List<Listener> ls = listeners.get(channel);
        if (ls != null)
            for (Listener l : ls) {
                in.reset();
                l.message(channel, in);
            }
    }
}
