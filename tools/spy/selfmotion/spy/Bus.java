package selfmotion.spy;

import java.io.IOException;
import java.util.LinkedHashMap;
import java.util.List;
import java.util.Map;
import java.util.concurrent.CopyOnWriteArrayList;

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
 * channel as it comes, on LCM's thread.
 */
final class Bus implements LCMSubscriber {
    private static final int KEEP = 256;
    private static Bus instance;

    interface Listener {
        void message(String channel, LCMDataInputStream in) throws IOException;
    }

    private final LCM lcm;
    private final Map<String, obstacle_set_t> sets = newLru();
    private final Map<String, path_request_t> requests = newLru();
    private final Map<String, List<Listener>> listeners = new java.util.concurrent.ConcurrentHashMap<>();

    private Bus(LCM lcm) {
        this.lcm = lcm;
        if (lcm != null)
            lcm.subscribe(".*SELFMOTION_(OBSTACLES|PATH)", this);
    }

    /** Null (and every view without obstacles) when LCM cannot be opened. */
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
        if (lcm == null)
            return;
        listeners.computeIfAbsent(channel, c -> {
            lcm.subscribe(java.util.regex.Pattern.quote(c), this);
            return new CopyOnWriteArrayList<>();
        }).add(l);
    }

    void forget(String channel, Listener l) {
        List<Listener> ls = listeners.get(channel);
        if (ls != null)
            ls.remove(l);
    }

    @Override
    public void messageReceived(LCM lcm, String channel, LCMDataInputStream in) {
        try {
            if (channel.endsWith("SELFMOTION_OBSTACLES")) {
                obstacle_set_t m = new obstacle_set_t(in);
                synchronized (this) {
                    sets.put(prefixOf(channel, "SELFMOTION_OBSTACLES") + "/" + m.utime, m);
                }
            } else if (channel.endsWith("SELFMOTION_PATH")) {
                path_request_t m = new path_request_t(in);
                synchronized (this) {
                    requests.put(prefixOf(channel, "SELFMOTION_PATH") + "/" + m.request_id, m);
                }
            }
            List<Listener> ls = listeners.get(channel);
            if (ls != null)
                for (Listener l : ls) {
                    in.reset();
                    l.message(channel, in);
                }
        } catch (IOException e) {
            /* another type, or another version: lcm-spy's own table counts it */
        }
    }
}
