/* nao-cpg-lola: the controller on a NAO V6, through LoLA (docs/integration.md).
 *
 * usage: nao-cpg-lola [--socket PATH] [--params FILE] [--dry-run] [--quiet] [--log FILE]
 *                     [--telemetry PATH] [--control PATH] [--rt-priority N]
 *                     [--connect-timeout-s S]
 *
 * Connects to LoLA's socket (default /tmp/robocup), and for every sensor packet: decodes
 * it (lola_packet.h), runs one ctl_step, answers with positions and stiffnesses
 * (lola_safety.h: ramp up from the measured posture, watchdog, ramp down on SIGINT /
 * SIGTERM). Then, after the answer is sent: the tick's telemetry as one datagram to
 * --telemetry (the firmware's wire TELEMETRY frame, firmware/wire.h; never blocks: dropped
 * when the receiver is full) and the log. The log is written by its own thread from a ring
 * the loop fills without a system call, so no packet waits for a write.
 * --control PATH: a datagram socket the program binds for requests: "double", "left",
 * "right" (the support mode), "stop" (as SIGTERM).
 * --dry-run: read, decode, run the controller, log; never write to LoLA.
 *
 * Exit: 0 stopped by a signal or "stop" after the ramp-down; 1 LoLA's socket failed or
 * closed; 2 usage or a bad parameter file (one line naming FILE:LINE); 3 stopped after the
 * watchdog had made the robot limp. */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

#include "ctl.h"
#include "lola_config.h"
#include "lola_packet.h"
#include "lola_safety.h"
#include "wire.h"

#define PROG "nao-cpg-lola"

static int64_t now_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (int64_t)t.tv_sec * 1000000000 + t.tv_nsec;
}

/* ---- the log: a ring the loop fills, a thread that writes it ------------------------------ */

#define LOG_SLOTS 256
#define LOG_LINE 224
typedef struct {
    char line[LOG_SLOTS][LOG_LINE];
    atomic_size_t head, tail;    /* head: next slot to fill (loop); tail: next to write */
    atomic_ulong dropped;
    atomic_bool stop;
    FILE *out;
    bool quiet;
    pthread_t thread;
    bool running;
} logq_t;

static logq_t g_log; /* one per process, shared with its thread */

static void logq_put(bool info, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void logq_put(bool info, const char *fmt, ...)
{
    size_t h, t;
    va_list ap;
    if (info && g_log.quiet) return;
    h = atomic_load_explicit(&g_log.head, memory_order_relaxed);
    t = atomic_load_explicit(&g_log.tail, memory_order_acquire);
    if (h - t >= LOG_SLOTS) {
        atomic_fetch_add(&g_log.dropped, 1ul);
        return;
    }
    va_start(ap, fmt);
    vsnprintf(g_log.line[h % LOG_SLOTS], LOG_LINE, fmt, ap);
    va_end(ap);
    atomic_store_explicit(&g_log.head, h + 1, memory_order_release);
}

static void logq_drain(void)
{
    size_t t = atomic_load_explicit(&g_log.tail, memory_order_relaxed);
    size_t h = atomic_load_explicit(&g_log.head, memory_order_acquire);
    for (; t != h; t++) {
        fprintf(g_log.out, "%s: %s\n", PROG, g_log.line[t % LOG_SLOTS]);
        atomic_store_explicit(&g_log.tail, t + 1, memory_order_release);
    }
    fflush(g_log.out);
}

static void *logq_thread(void *arg)
{
    (void)arg;
    while (!atomic_load(&g_log.stop)) {
        struct timespec d = {0, 20000000}; /* 20 ms */
        logq_drain();
        nanosleep(&d, NULL);
    }
    logq_drain();
    return NULL;
}

static void logq_start(void)
{
    g_log.running = pthread_create(&g_log.thread, NULL, logq_thread, NULL) == 0;
}

static void logq_finish(void)
{
    atomic_store(&g_log.stop, true);
    if (g_log.running) pthread_join(g_log.thread, NULL);
    else logq_drain();
    {
        unsigned long d = atomic_load(&g_log.dropped);
        if (d) fprintf(g_log.out, "%s: %lu log lines dropped (the ring was full)\n", PROG, d);
    }
}

/* ---- latency histogram: 1 us bins up to 50 ms ----------------------------------------------- */

#define LAT_BINS 50000
typedef struct {
    uint32_t bin[LAT_BINS + 1];
    uint64_t n;
    int64_t max_ns;
} lat_t;

static void lat_add(lat_t *l, int64_t ns)
{
    int64_t us = ns / 1000;
    l->bin[us < 0 ? 0 : us > LAT_BINS ? LAT_BINS : us]++;
    l->n++;
    if (ns > l->max_ns) l->max_ns = ns;
}

static double lat_quantile_us(const lat_t *l, double q)
{
    uint64_t want = (uint64_t)ceil(q * (double)l->n), seen = 0;
    if (l->n == 0) return NAN;
    if (want < 1) want = 1;
    for (int i = 0; i <= LAT_BINS; i++) {
        seen += l->bin[i];
        if (seen >= want) return (double)i + 0.5;
    }
    return (double)LAT_BINS;
}

/* ---- the program ------------------------------------------------------------------------------ */

static volatile sig_atomic_t g_signals;
static void on_signal(int sig)
{
    (void)sig;
    g_signals++;
}

typedef struct {
    const char *socket_path, *params_path, *telemetry_path, *control_path, *log_path;
    bool dry_run;
    int rt_priority;
    double connect_timeout_s;
    /* state */
    ctl_params_t params;
    ctl_state_t ctl;
    lola_config_t cfg;
    lola_safety_t safety;
    lola_rx_t rx;
    msgpack_zone zone;
    int fd, tm_fd, ctl_fd;
    struct sockaddr_un tm_addr;
    uint32_t seq;                 /* packets seen (valid or not): the controller's seq */
    bool have_seq;
    uint8_t mode;
    float hands_rad[2];
    bool started;                 /* the first valid packet was seen */
    bool stop_requested;
    /* counters */
    uint64_t valid, answered, stale, bad_ticks, ctl_faults, tm_dropped;
    int32_t last_status;
    lola_phase_t last_phase;
    lat_t lat;
} prog_t;

static prog_t g_prog; /* the controller state is large: static storage, owned by main */

static int usage(void)
{
    fprintf(stderr, "usage: " PROG " [--socket PATH] [--params FILE] [--dry-run] [--quiet] [--log FILE]\n"
                    "       [--telemetry PATH] [--control PATH] [--rt-priority N] [--connect-timeout-s S]\n");
    return 2;
}

static int connect_lola(prog_t *p)
{
    struct sockaddr_un a;
    int64_t deadline = now_ns() + (int64_t)(p->connect_timeout_s * 1e9);
    if (lola_unix_addr(p->socket_path, &a) != 0) {
        fprintf(stderr, PROG ": %s: socket path too long\n", p->socket_path);
        return -1;
    }
    for (;;) {
        int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
        if (fd < 0) {
            fprintf(stderr, PROG ": socket: %s\n", strerror(errno));
            return -1;
        }
        if (connect(fd, (struct sockaddr *)&a, sizeof a) == 0) {
            p->fd = fd;
            return 0;
        }
        close(fd);
        if (now_ns() > deadline) {
            fprintf(stderr, PROG ": cannot connect to LoLA at %s: %s (is LoLA running?)\n",
                    p->socket_path, strerror(errno));
            return -1;
        }
        {
            struct timespec d = {0, 50000000};
            nanosleep(&d, NULL);
        }
    }
}

static int open_side_sockets(prog_t *p)
{
    p->tm_fd = p->ctl_fd = -1;
    if (p->telemetry_path) {
        if (lola_unix_addr(p->telemetry_path, &p->tm_addr) != 0) {
            fprintf(stderr, PROG ": --telemetry %s: path too long\n", p->telemetry_path);
            return -1;
        }
        p->tm_fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
        if (p->tm_fd < 0) return -1;
    }
    if (p->control_path) {
        struct sockaddr_un a;
        if (lola_unix_addr(p->control_path, &a) != 0) {
            fprintf(stderr, PROG ": --control %s: path too long\n", p->control_path);
            return -1;
        }
        p->ctl_fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
        (void)unlink(p->control_path);
        if (p->ctl_fd < 0 || bind(p->ctl_fd, (struct sockaddr *)&a, sizeof a) != 0) {
            fprintf(stderr, PROG ": --control %s: %s\n", p->control_path, strerror(errno));
            return -1;
        }
    }
    return 0;
}

static void send_wire(prog_t *p, uint8_t type, uint32_t seq, const uint8_t *payload, uint16_t len)
{
    uint8_t f[WIRE_MAX_FRAME];
    size_t n;
    if (p->tm_fd < 0) return;
    n = wire_encode(type, seq, payload, len, f, sizeof f);
    if (n == 0 || sendto(p->tm_fd, f, n, MSG_DONTWAIT | MSG_NOSIGNAL, (struct sockaddr *)&p->tm_addr,
                         sizeof p->tm_addr) != (ssize_t)n)
        p->tm_dropped++;
}

/* Requests on the control socket, all that are queued (non-blocking). */
static void read_control(prog_t *p)
{
    char m[64];
    ssize_t k;
    if (p->ctl_fd < 0) return;
    while ((k = recv(p->ctl_fd, m, sizeof m - 1, MSG_DONTWAIT)) >= 0) {
        while (k > 0 && (m[k - 1] == '\n' || m[k - 1] == ' ')) k--;
        m[k] = '\0';
        if (strcmp(m, "double") == 0 || strcmp(m, "0") == 0) p->mode = CTL_MODE_DOUBLE;
        else if (strcmp(m, "left") == 0 || strcmp(m, "1") == 0) p->mode = CTL_MODE_LEFT_SUPPORT;
        else if (strcmp(m, "right") == 0 || strcmp(m, "2") == 0) p->mode = CTL_MODE_RIGHT_SUPPORT;
        else if (strcmp(m, "stop") == 0) p->stop_requested = true;
        else {
            logq_put(false, "control: unknown request '%.40s' (double, left, right, stop)", m);
            continue;
        }
        logq_put(true, "control: %s", m);
    }
}

/* Write one actuator packet (unless --dry-run). 0, or -1 if the socket failed. */
static int send_actuator(prog_t *p, const lola_actuator_t *a)
{
    uint8_t buf[LOLA_ACTUATOR_MAX_BYTES];
    size_t n = lola_encode_actuator(a, buf, sizeof buf), off = 0;
    if (p->dry_run) return 0;
    while (off < n) {
        ssize_t k = send(p->fd, buf + off, n - off, MSG_NOSIGNAL);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) return -1;
        off += (size_t)k;
    }
    p->answered++;
    return 0;
}

static void note_phase(prog_t *p)
{
    lola_phase_t ph = p->safety.phase;
    if (ph == p->last_phase) return;
    if (ph == LOLA_PHASE_LIMP)
        logq_put(false, "WATCHDOG: limp (stiffness 0): %s",
                 p->safety.limp_reason == LOLA_LIMP_TIMEOUT ? "no packet from LoLA in lola.packet_timeout_s"
                                                            : "bad ticks for longer than lola.fault_hold_s");
    else
        logq_put(true, "phase %s -> %s (packet %u)", lola_phase_name(p->last_phase), lola_phase_name(ph),
                 (unsigned)p->seq);
    p->last_phase = ph;
}

/* One valid packet: step, answer, then telemetry and log. t_recv: when its last byte was read. */
static int handle_packet(prog_t *p, const lola_sensor_t *s, int64_t t_recv)
{
    lola_actuator_t act;
    ctl_telemetry_t tel;
    int32_t st = CTL_OK;
    int64_t step_ns = 0, t_sent;
    bool stepping = p->safety.phase == LOLA_PHASE_RAMP_UP || p->safety.phase == LOLA_PHASE_RUN;
    float pos[LOLA_JOINTS] = {0};
    memset(&tel, 0, sizeof tel);
    read_control(p); /* a mode request sent before this packet applies to it */
    if (!p->started) {
        p->started = true;
        p->hands_rad[0] = s->position_rad[LOLA_L_HAND];
        p->hands_rad[1] = s->position_rad[LOLA_R_HAND];
    }
    if (stepping) {
        ctl_sensors_t in;
        ctl_command_t cmd;
        int64_t t0 = now_ns();
        lola_to_ctl_sensors(s, p->cfg.acc_sign, p->seq, p->mode, &in);
        st = (int32_t)ctl_step(&p->params, &p->ctl, &in, &cmd, &tel);
        step_ns = now_ns() - t0;
        lola_positions_from_ctl(cmd.joint_target_rad, p->hands_rad, pos);
    }
    if (lola_safety_step(&p->safety, stepping ? pos : NULL, st, &act) && send_actuator(p, &act) != 0) {
        logq_put(false, "cannot write to LoLA: %s", strerror(errno));
        return -1;
    }
    t_sent = now_ns();
    lat_add(&p->lat, t_sent - t_recv);
    /* after the answer: telemetry and log */
    if (stepping) {
        uint8_t pl[WIRE_TELEMETRY_PAYLOAD];
        uint64_t rej = 0;
        wire_link_t lk;
        for (int v = 0; v < LOLA_ERR_COUNT; v++) rej += p->rx.rejected[v];
        lk.rx_rejected = (uint32_t)rej;
        lk.rx_dropped = (uint32_t)(p->rx.short_dropped + p->stale);
        lk.step_cycles = (uint32_t)step_ns;            /* ns: HELLO's core_clock_hz is 1e9 */
        lk.proc_cycles = (uint32_t)(t_sent - t_recv);  /* packet received -> answer sent   */
        wire_pack_telemetry(&tel, st, &lk, pl);
        send_wire(p, WIRE_T_TELEMETRY, p->seq, pl, (uint16_t)sizeof pl);
    }
    if (p->valid == 0) {
        float acc_z = p->cfg.acc_sign * s->acc[2];
        logq_put(true, "first packet: specific force z %.2f m/s^2", (double)acc_z);
        if (acc_z < 4.9f)
            logq_put(false, "WARNING: the accelerometer reads %.2f m/s^2 up after lola.acc_sign %g: "
                            "upright at rest it should be about +9.8 (wrong sign, or not upright?)",
                     (double)acc_z, (double)p->cfg.acc_sign);
    }
    p->valid++;
    if (stepping && st != p->last_status)
        logq_put(st != CTL_OK, "packet %u: controller status %d (was %d)", (unsigned)p->seq, (int)st,
                 (int)p->last_status);
    if (stepping) p->last_status = st;
    if (lola_status_is_fault(st)) p->ctl_faults++;
    note_phase(p);
    return 0;
}

static void summary(prog_t *p)
{
    uint64_t rej = 0;
    for (int v = 0; v < LOLA_ERR_COUNT; v++) rej += p->rx.rejected[v];
    logq_put(false,
             "%llu packets (%llu valid), %llu answered; rejected %llu (garbled %llu, missing key %llu, "
             "bad size %llu, not a number %llu), short %llu, stale %llu; controller faults %llu; "
             "received -> answered p50 %.0f us, p99 %.0f us, max %.0f us over %llu; phase %s",
             (unsigned long long)(p->have_seq ? p->seq + 1u : 0u), (unsigned long long)p->valid,
             (unsigned long long)p->answered, (unsigned long long)rej,
             (unsigned long long)p->rx.rejected[LOLA_GARBLED], (unsigned long long)p->rx.rejected[LOLA_MISSING_KEY],
             (unsigned long long)p->rx.rejected[LOLA_BAD_SIZE], (unsigned long long)p->rx.rejected[LOLA_NOT_A_NUMBER],
             (unsigned long long)p->rx.short_dropped, (unsigned long long)p->stale,
             (unsigned long long)p->ctl_faults, lat_quantile_us(&p->lat, 0.5), lat_quantile_us(&p->lat, 0.99),
             (double)p->lat.max_ns * 1e-3, (unsigned long long)p->lat.n, lola_phase_name(p->safety.phase));
}

/* Signals, "stop" and the ramp-down: -1 to go on, else the exit code. */
static int check_stop(prog_t *p)
{
    if (g_signals > 0) p->stop_requested = true;
    if (g_signals > 1 && p->safety.phase != LOLA_PHASE_DONE && p->safety.phase != LOLA_PHASE_LIMP) {
        /* a second signal: no ramp, stiffness 0 now */
        lola_actuator_t a;
        lola_safety_timeout(&p->safety, &a);
        (void)send_actuator(p, &a);
        logq_put(false, "second signal: stiffness 0 now");
        return 3;
    }
    if (p->stop_requested && (p->safety.phase == LOLA_PHASE_RAMP_UP || p->safety.phase == LOLA_PHASE_RUN)) {
        lola_safety_stop(&p->safety);
        logq_put(true, "stop: ramping the stiffness down over %.2f s", (double)p->cfg.ramp_down_s);
        note_phase(p);
    }
    if (p->stop_requested && (p->dry_run || p->safety.phase == LOLA_PHASE_DONE)) return 0;
    if (p->stop_requested && p->safety.phase == LOLA_PHASE_LIMP) return 3;
    return -1;
}

/* Everything LoLA's socket holds now into the receiver; *t_recv: when the last byte came.
 * -1 to go on, else the exit code (LoLA closed the socket). */
static int read_socket(prog_t *p, int64_t *t_recv)
{
    *t_recv = now_ns();
    for (;;) {
        size_t room;
        ssize_t k;
        int64_t t = now_ns();
        while ((room = lola_rx_prepare(&p->rx, t)) == 0) {
        }
        k = recv(p->fd, p->rx.buf + p->rx.len, room, MSG_DONTWAIT);
        if (k < 0 && errno == EINTR) continue;
        if (k < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return -1;
        if (k <= 0) {
            logq_put(false, "LoLA closed the socket%s%s", k < 0 ? ": " : "", k < 0 ? strerror(errno) : "");
            return p->safety.phase == LOLA_PHASE_LIMP ? 3 : 1;
        }
        *t_recv = now_ns();
        lola_rx_commit(&p->rx, (size_t)k, *t_recv);
    }
}

/* What one read's bytes made: the valid packets (the newest kept) and the bad pieces. */
typedef struct {
    uint32_t n_valid;
    int bad;
    lola_sensor_t newest;
} burst_t;

/* Decode the packets of one read; `shorts`: the receiver's short count before it. */
static void decode_burst(prog_t *p, uint64_t shorts, burst_t *b)
{
    lola_verdict_t first_bad = LOLA_OK;
    const char *first_key = NULL;
    b->n_valid = 0;
    b->bad = (int)(p->rx.short_dropped - shorts);
    if (b->bad > 0) logq_put(false, "packet %u rejected: short (the rest never came)", (unsigned)(p->seq + 1u));
    for (;;) {
        lola_sensor_t s;
        lola_decode_info_t info;
        lola_verdict_t v = lola_rx_next(&p->rx, &p->zone, &s, &info);
        if (v == LOLA_INCOMPLETE) break;
        if (v == LOLA_OK) {
            b->newest = s;
            b->n_valid++;
        } else {
            if (first_bad == LOLA_OK) {
                first_bad = v;
                first_key = info.key;
            }
            b->bad++;
        }
    }
    if (first_bad != LOLA_OK) /* one line per read, however many pieces the bytes made */
        logq_put(false, "packet %u rejected: %s%s%s%s", (unsigned)(p->seq + 1u), lola_verdict_name(first_bad),
                 first_key ? ": " : "", first_key ? first_key : "",
                 b->bad > 1 ? " (and more pieces of the same bytes)" : "");
}

/* Answer one read that held packets or bad bytes: 0, or -1 if LoLA's socket failed. */
static int answer_burst(prog_t *p, const burst_t *b, int64_t t_recv)
{
    /* the controller's seq: one per valid packet, one for the rejected bytes of this read
     * (LoLA writes one packet per cycle), so the next valid packet reports the gap */
    const uint32_t advance = b->n_valid + (b->bad > 0 ? 1u : 0u);
    p->seq = p->have_seq ? p->seq + advance : advance - 1u;
    p->have_seq = true;
    if (b->n_valid > 1) p->stale += b->n_valid - 1; /* more than one in one read: answer the newest */
    if (b->n_valid > 0) {
        if (b->bad > 0) p->bad_ticks++;
        return handle_packet(p, &b->newest, t_recv);
    }
    {
        lola_actuator_t a;
        p->bad_ticks++;
        if (lola_safety_bad_packet(&p->safety, &a) && send_actuator(p, &a) != 0) return -1;
        lat_add(&p->lat, now_ns() - t_recv);
        note_phase(p);
    }
    return 0;
}

static int run(prog_t *p)
{
    int64_t last_packet = now_ns();
    const int64_t timeout_ns = (int64_t)((double)p->cfg.packet_timeout_s * 1e9);
    bool timed_out = false;
    for (;;) {
        struct pollfd pf[2] = {{p->fd, POLLIN, 0}, {p->ctl_fd, POLLIN, 0}};
        int64_t left;
        int rc;
        const uint64_t shorts = p->rx.short_dropped;
        burst_t b;
        int64_t t_recv = 0;
        rc = check_stop(p);
        if (rc >= 0) return rc;
        left = last_packet + timeout_ns - now_ns();
        if (left <= 0 && !timed_out) {
            lola_actuator_t a;
            timed_out = true;
            if (lola_safety_timeout(&p->safety, &a) && send_actuator(p, &a) != 0) return 1;
            note_phase(p);
            continue;
        }
        rc = poll(pf, p->ctl_fd >= 0 ? 2 : 1, left <= 0 ? 1000 : (int)((left + 999999) / 1000000));
        if (rc < 0 && errno == EINTR) continue;
        if (rc < 0) {
            logq_put(false, "poll: %s", strerror(errno));
            return 1;
        }
        if (p->ctl_fd >= 0 && (pf[1].revents & POLLIN)) read_control(p);
        if (!(pf[0].revents & (POLLIN | POLLHUP | POLLERR))) continue;
        rc = read_socket(p, &t_recv);
        if (rc >= 0) return rc;
        decode_burst(p, shorts, &b);
        if (b.n_valid == 0 && b.bad == 0) continue; /* part of a packet: wait for the rest */
        last_packet = t_recv;
        timed_out = false;
        if (answer_burst(p, &b, t_recv) != 0) return 1;
    }
}

/* The command line into p (and the log's --quiet): -1 to go on, else the exit code. */
static int parse_args(prog_t *p, int argc, char **argv)
{
    p->socket_path = LOLA_DEFAULT_SOCKET;
    p->connect_timeout_s = 10.0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        char *end = NULL;
        if (strcmp(a, "--dry-run") == 0) { p->dry_run = true; continue; }
        if (strcmp(a, "--quiet") == 0) { g_log.quiet = true; continue; }
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) { usage(); return 0; }
        if (!v) return usage();
        i++;
        if (strcmp(a, "--socket") == 0) p->socket_path = v;
        else if (strcmp(a, "--params") == 0) p->params_path = v;
        else if (strcmp(a, "--telemetry") == 0) p->telemetry_path = v;
        else if (strcmp(a, "--control") == 0) p->control_path = v;
        else if (strcmp(a, "--log") == 0) p->log_path = v;
        else if (strcmp(a, "--rt-priority") == 0) {
            p->rt_priority = (int)strtol(v, &end, 10);
            if (*end || p->rt_priority < 0 || p->rt_priority > 99) return usage();
        } else if (strcmp(a, "--connect-timeout-s") == 0) {
            p->connect_timeout_s = strtod(v, &end);
            if (*end || !(p->connect_timeout_s >= 0.0)) return usage();
        } else {
            fprintf(stderr, PROG ": unknown option %s\n", a);
            return usage();
        }
    }
    return -1;
}

/* Parameters, watchdog, controller, log file, receiver: -1 to go on, else the exit code. */
static int setup(prog_t *p)
{
    const char *bad = NULL;
    char err[512];
    int rc;
    ctl_params_default(&p->params);
    lola_config_default(&p->cfg);
    if (p->params_path && lola_config_load(p->params_path, &p->params, &p->cfg, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        return 2;
    }
    if (lola_safety_init(&p->cfg, CTL_TICK_S, &p->safety, &bad) != 0) {
        fprintf(stderr, PROG ": %s: %s\n", p->params_path ? p->params_path : "defaults", bad);
        return 2;
    }
    rc = (int)ctl_init(&p->params, &p->ctl);
    if (rc != CTL_OK) {
        fprintf(stderr, PROG ": %s: the controller rejects the parameters (ctl_init status %d, "
                        "docs/controller.md §7)\n", p->params_path ? p->params_path : "defaults", rc);
        return 2;
    }
    if (p->log_path) {
        g_log.out = fopen(p->log_path, "a");
        if (!g_log.out) {
            fprintf(stderr, PROG ": --log %s: %s\n", p->log_path, strerror(errno));
            return 2;
        }
    }
    p->mode = (uint8_t)p->cfg.mode_request;
    p->last_status = CTL_OK;
    p->last_phase = LOLA_PHASE_RAMP_UP;
    lola_rx_init(&p->rx, (int64_t)CTL_TICK_US * 1000 / 2);
    if (!msgpack_zone_init(&p->zone, 16384)) {
        fprintf(stderr, PROG ": out of memory\n");
        return 1;
    }
    return -1;
}

static void catch_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    signal(SIGPIPE, SIG_IGN);
}

/* --rt-priority N: locked memory and SCHED_FIFO (a warning if either is refused). */
static void go_realtime(const prog_t *p)
{
    struct sched_param sp;
    if (p->rt_priority <= 0) return;
    memset(&sp, 0, sizeof sp);
    sp.sched_priority = p->rt_priority;
    if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
        fprintf(stderr, PROG ": warning: mlockall: %s\n", strerror(errno));
    if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0)
        fprintf(stderr, PROG ": warning: SCHED_FIFO %d: %s\n", p->rt_priority, strerror(errno));
}

/* The start's log line(s) and the HELLO datagram. */
static void announce(prog_t *p)
{
    wire_hello_t h = {WIRE_VERSION, CTL_TICK_US, 1000000000u, 0u};
    uint8_t pl[WIRE_HELLO_PAYLOAD];
    logq_put(true, "connected to %s; tick %u us%s; ramp up %.2f s, legs %.2f, head and arms %.2f; "
                   "watchdog: no packet %.3f s, bad ticks %.3f s",
             p->socket_path, (unsigned)CTL_TICK_US, p->dry_run ? "; DRY RUN: nothing is sent to LoLA" : "",
             (double)p->cfg.ramp_up_s, (double)p->cfg.stiffness_legs, (double)p->cfg.stiffness_upper,
             (double)p->cfg.packet_timeout_s, (double)p->cfg.fault_hold_s);
    if (CTL_TICK_US != 12000u)
        logq_put(false, "WARNING: built for a %u us tick; LoLA sends a packet every 12 ms, so the "
                        "controller's time runs at %.0f %% (build with make CTL_TICK_US=12000)",
                 (unsigned)CTL_TICK_US, 100.0 * (double)CTL_TICK_US / 12000.0);
    wire_pack_hello(&h, pl);
    send_wire(p, WIRE_T_HELLO, 0u, pl, (uint16_t)sizeof pl);
}

static void teardown(prog_t *p)
{
    summary(p);
    logq_finish();
    close(p->fd);
    if (p->ctl_fd >= 0) {
        close(p->ctl_fd);
        (void)unlink(p->control_path);
    }
    msgpack_zone_destroy(&p->zone);
    if (p->log_path) fclose(g_log.out);
}

int main(int argc, char **argv)
{
    prog_t *p = &g_prog;
    int rc;
    g_log.out = stderr;
    rc = parse_args(p, argc, argv);
    if (rc < 0) rc = setup(p);
    if (rc >= 0) return rc;
    catch_signals();
    if (open_side_sockets(p) != 0 || connect_lola(p) != 0) return 1;
    go_realtime(p);
    logq_start();
    announce(p);
    rc = run(p);
    teardown(p);
    return rc;
}
