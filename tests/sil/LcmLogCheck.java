// LcmLogCheck: decode the first message of every channel of a SIL run's LCM log with Java's
// LCM (lcm.logging.Log, Debian's liblcm-java) and the lcm-gen --java types of the bench's jar,
// finding each message's class by its fingerprint in lcm-spy's own type database
// (lcm.spy.LCMTypeDatabase, which scans the classpath as lcm-spy does). So this proves what
// lcm-spy needs to decode the bench's traffic, without a display.
//
// usage: java -cp lcm.jar:lcmtypes.jar:DIR LcmLogCheck run.log.lcm
//        java -cp ... LcmLogCheck --listen URL N
// Prints one line per channel: CHANNEL<TAB>count<TAB>type<TAB>field=value;... of the first
// message (floats as Java prints them, which round-trips the float32). Exit 1 on any channel
// whose type lcm-spy would not know, or a message that does not decode. With --listen it
// subscribes to every channel on URL, as lcm-spy does, and prints the same once N messages
// arrived (exit 1 if they do not within 20 s): sil/analysis/sil-spy --check uses it.
import java.io.EOFException;
import java.lang.reflect.Array;
import java.lang.reflect.Field;
import java.lang.reflect.Modifier;
import java.util.Map;
import java.util.TreeMap;

import lcm.lcm.LCM;
import lcm.lcm.LCMDataInputStream;
import lcm.lcm.LCMSubscriber;
import lcm.logging.Log;
import lcm.spy.LCMTypeDatabase;

public class LcmLogCheck {
    private static String value(Object v) {
        if (v != null && v.getClass().isArray()) {
            StringBuilder b = new StringBuilder("[");
            for (int i = 0; i < Array.getLength(v); i++) {
                if (i > 0) b.append(',');
                b.append(value(Array.get(v, i)));
            }
            return b.append(']').toString();
        }
        return String.valueOf(v);
    }

    /** Decode the first message of each channel; print one line each. Returns the failures. */
    private static int report(String where, Map<String, byte[]> first, Map<String, Integer> count)
            throws Exception {
        LCMTypeDatabase db = new LCMTypeDatabase();
        int bad = 0;
        for (Map.Entry<String, byte[]> e : first.entrySet()) {
            byte[] data = e.getValue();
            long fp = 0;
            for (int i = 0; i < 8 && i < data.length; i++) fp = (fp << 8) | (data[i] & 0xFF);
            Class<?> cls = db.getClassByFingerprint(fp);
            if (cls == null) {
                System.err.printf("LcmLogCheck: %s: channel %s: fingerprint %016x unknown to lcm-spy's "
                                  + "type database (is the bench's jar on the classpath?)%n",
                                  where, e.getKey(), fp);
                bad++;
                continue;
            }
            Object msg = cls.getConstructor(byte[].class).newInstance((Object) data);
            StringBuilder b = new StringBuilder();
            for (Field f : cls.getFields()) {
                if (Modifier.isStatic(f.getModifiers())) continue;
                if (b.length() > 0) b.append(';');
                b.append(f.getName()).append('=').append(value(f.get(msg)));
            }
            System.out.println(e.getKey() + "\t" + count.get(e.getKey()) + "\t" + cls.getName() + "\t" + b);
        }
        return bad;
    }

    private static void listen(String url, int n) throws Exception {
        final Map<String, byte[]> first = new TreeMap<>();
        final Map<String, Integer> count = new TreeMap<>();
        final int[] total = {0};
        LCM lcm = new LCM(url);
        lcm.subscribeAll(new LCMSubscriber() {
            public void messageReceived(LCM l, String channel, LCMDataInputStream ins) {
                byte[] data = new byte[ins.available()];
                try {
                    ins.readFully(data);
                } catch (java.io.IOException e) {
                    return;
                }
                synchronized (first) {
                    first.putIfAbsent(channel, data);
                    count.merge(channel, 1, Integer::sum);
                    total[0]++;
                    first.notifyAll();
                }
            }
        });
        long deadline = System.currentTimeMillis() + 20000;
        synchronized (first) {
            while (total[0] < n && System.currentTimeMillis() < deadline) first.wait(200);
            if (total[0] < n) {
                System.err.printf("LcmLogCheck: %s: %d of %d messages received%n", url, total[0], n);
                System.exit(1);
            }
            System.exit(report(url, first, count) == 0 ? 0 : 1);
        }
    }

    public static void main(String[] args) throws Exception {
        if (args.length == 3 && args[0].equals("--listen")) {
            listen(args[1], Integer.parseInt(args[2]));
            return;
        }
        if (args.length != 1) {
            System.err.println("usage: LcmLogCheck run.log.lcm | --listen URL N");
            System.exit(2);
        }
        Log log = new Log(args[0], "r");
        Map<String, byte[]> first = new TreeMap<>();
        Map<String, Integer> count = new TreeMap<>();
        try {
            while (true) {
                Log.Event ev = log.readNext();
                first.putIfAbsent(ev.channel, ev.data);
                count.merge(ev.channel, 1, Integer::sum);
            }
        } catch (EOFException end) {
            // the whole log was read
        }
        log.close();
        int bad = report(args[0], first, count);
        // every type of the jar, SIL_CTL_STATS's too (never logged: wall-clock figures), is
        // known to lcm-spy, and ctl_stats_t survives an encode / decode round trip
        LCMTypeDatabase db = new LCMTypeDatabase();
        String[] all = {"command_t", "config_t", "ctl_stats_t", "ready_t", "sensor_t", "telemetry_t"};
        for (String name : all) {
            Class<?> cls = Class.forName("sil." + name);
            long fp = cls.getField("LCM_FINGERPRINT").getLong(null);
            if (db.getClassByFingerprint(fp) != cls) {
                System.err.println("LcmLogCheck: lcm-spy's type database does not know sil." + name);
                bad++;
            }
        }
        sil.ctl_stats_t st = new sil.ctl_stats_t();
        st.run_id = 0x123456789abcdefL;
        st.frames = 1200;
        st.error_frames = 3;
        st.ctl_step_ns = 987654321L;
        st.node_ns = -1;
        st.cpu_ns = Long.MAX_VALUE;
        java.io.ByteArrayOutputStream buf = new java.io.ByteArrayOutputStream();
        st.encode(new java.io.DataOutputStream(buf));
        sil.ctl_stats_t back = new sil.ctl_stats_t(buf.toByteArray());
        if (back.run_id != st.run_id || back.frames != st.frames || back.error_frames != st.error_frames
                || back.ctl_step_ns != st.ctl_step_ns || back.node_ns != st.node_ns || back.cpu_ns != st.cpu_ns) {
            System.err.println("LcmLogCheck: ctl_stats_t does not survive encode / decode");
            bad++;
        }
        System.out.println("types\t" + all.length + " known to lcm-spy; ctl_stats_t round trip "
                           + (bad == 0 ? "ok" : "FAILED"));
        System.exit(bad == 0 ? 0 : 1);
    }
}
