/* sil-pil: the processor-in-the-loop bridge. To sil-sim it is sil-ctl: the same LCM
 * channels, messages and answers (docs/sil.md). Behind it, instead of a host build of the
 * firmware, the Cortex-M4F image runs under QEMU (netduinoplus2, STM32F405) or on a board,
 * reached over a serial link that speaks the firmware's wire protocol (firmware/wire.h,
 * docs/pil.md): per sensor_t one SENSOR frame out, one COMMAND and one TELEMETRY frame back,
 * republished as command_t and telemetry_t.
 *
 * usage: sil-pil [--lcm URL] [--startup-timeout-s S] [--idle-timeout-s S] [--quiet]
 *                (--elf IMAGE [--qemu QEMU] [--qemu-arg ARG]... | --tty DEVICE [--baud N])
 *                [--try-timeout-s S] [--retries N] [--report FILE]
 *                [--corrupt-tx-every N] [--corrupt-rx-every N]
 *        sil-pil --bench N (--elf IMAGE ... | --tty DEVICE ...) [--report FILE]
 *
 * --elf starts QEMU with the image and serial0 on one end of a socket pair (no file, no
 * network). --tty opens a real serial port (raw 8N1). A frame that is not answered within
 * --try-timeout-s is sent again (at most --retries times; the target answers a repeat from
 * its cache); then the tick goes unanswered and sil-sim's lockstep timeout ends the run, as
 * in SIL. Defaults: QEMU 120 s and no retransmission (the socket loses nothing); a tty
 * 0.05 s and 3. --corrupt-*-every flip one bit in every Nth tick's first sensor frame (tx) or in
 * its first answer (rx): fault injection for the tests. --bench runs N ticks of a standing
 * robot without LCM and reports the frames per second the target sustains.
 * The report (stderr, and --report as JSON) gives frames, frame errors on both ends, retries
 * and the round-trip time split into target processing and serial transfer. */
#define _POSIX_C_SOURCE 200809L
#define _DEFAULT_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <lcm/lcm.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include "ctl.h"
#include "sil_msg.h"
#include "sil_util.h"
#include "wire.h"

#define PIL_SPIN_NS 2000000 /* poll 2 ms after the last message, then block (sil-ctl now blocks
                               at once: docs/sil.md "Round trip"; not re-measured for sil-pil) */
#define PIL_MAX_QEMU_ARGS 16

typedef struct {
    /* link */
    int fd;
    pid_t qemu;
    uint8_t in[512];            /* bytes read from the link, not yet decoded */
    size_t in_pos, in_len;
    wire_rx_t rx;
    wire_hello_t hello;
    bool have_hello;
    double try_s;
    int retries;
    uint32_t cfg_seq;
    long corrupt_tx_every, corrupt_rx_every;
    bool corrupt_rx_armed;
    /* LCM side, as sil-ctl */
    lcm_t *lcm;
    bool configured, done, quiet, failed;
    int64_t run_id;
    int32_t tick_us;
    int64_t frames, error_frames, ignored_frames;
    int64_t node_ns, cpu0_ns, last_msg_ns;
    /* link statistics */
    int64_t tx_bytes, rx_bytes, tx_frames;
    int64_t retries_done, unanswered, stale, resets, corrupted_tx, corrupted_rx;
    wire_link_t last_link;      /* the target's counters, from its last telemetry */
    int64_t qemu_cpu0_ns;       /* QEMU's CPU time at the first tick (-1: not yet)  */
    int64_t step_cycles, proc_cycles;
    double *rtt_us;             /* per answered tick */
    size_t n_rtt, cap_rtt;
} pil_t;

static void die_cleanup(pil_t *b);
static int64_t qemu_cpu_ns(const pil_t *b);

/* ---- serial link ---------------------------------------------------------------------- */

static int write_all(pil_t *b, const uint8_t *p, size_t n)
{
    while (n > 0) {
        ssize_t k = write(b->fd, p, n);
        if (k < 0 && errno == EINTR) continue;
        if (k < 0 && errno == EAGAIN) {
            struct pollfd pf = {b->fd, POLLOUT, 0};
            (void)poll(&pf, 1, 100);
            continue;
        }
        if (k <= 0) return -1;
        p += k;
        n -= (size_t)k;
        b->tx_bytes += k;
    }
    return 0;
}

static int send_frame(pil_t *b, uint8_t type, uint32_t seq, const uint8_t *payload, uint16_t len,
                      bool corrupt)
{
    uint8_t f[WIRE_MAX_FRAME];
    size_t n = wire_encode(type, seq, payload, len, f, sizeof f);
    if (n == 0) return -1;
    if (corrupt) {
        /* one bit in the middle of the frame, never making a zero (that would split it) */
        size_t at = n / 2;
        f[at] ^= (f[at] ^ 0x01u) ? 0x01u : 0x02u;
        b->corrupted_tx++;
    }
    b->tx_frames++;
    return write_all(b, f, n);
}

/* Bytes until a frame is decoded or the deadline passes. 1: frame in *out, 0: timeout,
 * -1: link closed or failed. Reads in blocks; bytes after a frame wait in b->in. */
static int read_frame(pil_t *b, int64_t deadline_ns, wire_frame_t *out)
{
    for (;;) {
        int64_t left;
        struct pollfd pf = {b->fd, POLLIN, 0};
        int rc;
        ssize_t k;
        while (b->in_pos < b->in_len) {
            uint8_t c = b->in[b->in_pos++];
            if (b->corrupt_rx_armed && c != 0 && c != 1) {
                c ^= (c ^ 0x01u) ? 0x01u : 0x02u;
                b->corrupt_rx_armed = false;
                b->corrupted_rx++;
            }
            if (wire_rx_push(&b->rx, c, out, NULL) == WIRE_RX_FRAME) return 1;
        }
        left = deadline_ns - sil_now_ns();
        if (left <= 0) return 0;
        rc = poll(&pf, 1, (int)((left + 999999) / 1000000));
        if (rc < 0 && errno == EINTR) continue;
        if (rc < 0) return -1;
        if (rc == 0) continue;
        k = read(b->fd, b->in, sizeof b->in);
        if (k < 0 && (errno == EINTR || errno == EAGAIN)) continue;
        if (k <= 0) return -1;
        b->rx_bytes += k;
        b->in_pos = 0;
        b->in_len = (size_t)k;
    }
}

static void note_hello(pil_t *b, const wire_frame_t *f)
{
    wire_unpack_hello(f->payload, &b->hello);
    if (b->have_hello) {
        b->resets++;
        fprintf(stderr, "sil-pil: the target reset (HELLO during the run)\n");
    }
    b->have_hello = true;
}

/* One configuration step, retried. Returns the ack status, or INT32_MIN if unanswered. */
static int32_t config_step(pil_t *b, uint8_t op, uint8_t cpg, uint8_t index, const char *name,
                           float value)
{
    wire_config_t c;
    uint8_t p[WIRE_CONFIG_PAYLOAD];
    uint32_t seq = ++b->cfg_seq;
    memset(&c, 0, sizeof c);
    c.op = op;
    c.cpg_enabled = cpg;
    c.index = index;
    if (name) memcpy(c.name, name, WIRE_NAME_LEN - 1);
    c.value = value;
    wire_pack_config(&c, p);
    for (int attempt = 0; attempt <= b->retries; attempt++) {
        int64_t deadline = sil_now_ns() + (int64_t)(b->try_s * 1e9);
        wire_frame_t f;
        int rc;
        if (attempt > 0) b->retries_done++;
        if (send_frame(b, WIRE_T_CONFIG, seq, p, sizeof p, false) != 0) return INT32_MIN;
        while ((rc = read_frame(b, deadline, &f)) == 1) {
            if (f.type == WIRE_T_HELLO) {
                note_hello(b, &f);
                continue;
            }
            if (f.type == WIRE_T_CONFIG_ACK && f.seq == seq) {
                wire_config_ack_t a;
                wire_unpack_config_ack(f.payload, &a);
                b->tick_us = (int32_t)a.tick_us;
                return a.status;
            }
            b->stale++;
        }
        if (rc < 0) return INT32_MIN;
    }
    return INT32_MIN;
}

/* sil_ctl_configure over the link: BEGIN, the overrides in order, COMMIT. Returns the
 * ready_t status (0, 99, 100 + i, the ctl_init status) or INT32_MIN if the link failed. */
static int32_t configure_target(pil_t *b, const sil_config_t *cfg)
{
    int count = cfg->override_count;
    int32_t st = config_step(b, WIRE_CFG_BEGIN, cfg->cpg_enabled != 0, 0, NULL, 0.0f);
    if (st != 0) return st;
    if (count < 0 || count > SIL_CONFIG_T_MAX_OVERRIDES) return 99;
    for (int i = 0; i < count; i++) {
        char name[SIL_CONFIG_T_NAME_LEN];
        memcpy(name, cfg->override_name[i], sizeof name);
        name[sizeof name - 1] = '\0';
        st = config_step(b, WIRE_CFG_PARAM, 0, (uint8_t)i, name, cfg->override_value[i]);
        if (st != 0) return st;
    }
    return config_step(b, WIRE_CFG_COMMIT, 0, 0, NULL, 0.0f);
}

static void rtt_add(pil_t *b, double us)
{
    if (b->n_rtt == b->cap_rtt) {
        size_t cap = b->cap_rtt ? 2 * b->cap_rtt : 4096;
        double *p = realloc(b->rtt_us, cap * sizeof *p);
        if (!p) return;
        b->rtt_us = p;
        b->cap_rtt = cap;
    }
    b->rtt_us[b->n_rtt++] = us;
}

/* One tick over the link. Returns 0 with *c, *t, *st filled, -1 if unanswered. */
static int link_tick(pil_t *b, const ctl_sensors_t *in, ctl_command_t *c, ctl_telemetry_t *t,
                     int32_t *st)
{
    uint8_t p[WIRE_SENSOR_PAYLOAD];
    bool got_c = false, got_t = false;
    const int64_t t0 = sil_now_ns();
    if (b->qemu_cpu0_ns < 0) b->qemu_cpu0_ns = qemu_cpu_ns(b);
    wire_pack_sensor(in, p);
    for (int attempt = 0; attempt <= b->retries && !(got_c && got_t); attempt++) {
        int64_t deadline = sil_now_ns() + (int64_t)(b->try_s * 1e9);
        bool corrupt = attempt == 0 && b->corrupt_tx_every > 0 && in->seq > 0 &&
                       in->seq % (uint32_t)b->corrupt_tx_every == 0;
        wire_frame_t f;
        int rc = 0;
        if (attempt > 0) b->retries_done++;
        b->corrupt_rx_armed = attempt == 0 && b->corrupt_rx_every > 0 && in->seq > 0 &&
                              in->seq % (uint32_t)b->corrupt_rx_every == 0 && !corrupt;
        if (send_frame(b, WIRE_T_SENSOR, in->seq, p, sizeof p, corrupt) != 0) return -1;
        while (!(got_c && got_t) && (rc = read_frame(b, deadline, &f)) == 1) {
            if (f.type == WIRE_T_HELLO) {
                note_hello(b, &f);
                continue;
            }
            if (f.seq != in->seq) {
                b->stale++; /* a late answer to an earlier attempt or tick */
                continue;
            }
            if (f.type == WIRE_T_COMMAND && !got_c) {
                wire_unpack_command(f.payload, f.seq, c);
                got_c = true;
            } else if (f.type == WIRE_T_TELEMETRY && !got_t) {
                wire_link_t lk;
                wire_unpack_telemetry(f.payload, t, st, &lk);
                b->last_link = lk;
                b->step_cycles += lk.step_cycles;
                b->proc_cycles += lk.proc_cycles;
                got_t = true;
            } else {
                b->stale++; /* a second answer to a retransmission */
            }
        }
        b->corrupt_rx_armed = false;
        if (!(got_c && got_t) && rc < 0) return -1;
    }
    if (!(got_c && got_t)) return -1;
    rtt_add(b, (double)(sil_now_ns() - t0) * 1e-3);
    return 0;
}

/* ---- target: QEMU or a serial port ------------------------------------------------------ */

static int start_qemu(pil_t *b, const char *qemu, const char *elf, const char **extra, int n_extra)
{
    int sv[2];
    char chardev[64];
    const char *argv[24 + PIL_MAX_QEMU_ARGS];
    int a = 0;
    if (access(elf, R_OK) != 0) {
        fprintf(stderr, "sil-pil: %s: %s (run make pil-image)\n", elf, strerror(errno));
        return -1;
    }
    if (socketpair(AF_UNIX, SOCK_STREAM, 0, sv) != 0) {
        fprintf(stderr, "sil-pil: socketpair: %s\n", strerror(errno));
        return -1;
    }
    snprintf(chardev, sizeof chardev, "socket,id=link,fd=%d", sv[1]);
    argv[a++] = qemu;
    argv[a++] = "-M";
    argv[a++] = "netduinoplus2";
    argv[a++] = "-display";
    argv[a++] = "none";
    argv[a++] = "-monitor";
    argv[a++] = "none";
    argv[a++] = "-nic";
    argv[a++] = "none";
    argv[a++] = "-chardev";
    argv[a++] = chardev;
    argv[a++] = "-serial";
    argv[a++] = "chardev:link";
    for (int i = 0; i < n_extra; i++) argv[a++] = extra[i];
    argv[a++] = "-kernel";
    argv[a++] = elf;
    argv[a] = NULL;
    b->qemu = fork();
    if (b->qemu < 0) {
        fprintf(stderr, "sil-pil: fork: %s\n", strerror(errno));
        return -1;
    }
    if (b->qemu == 0) {
        close(sv[0]);
        (void)prctl(PR_SET_PDEATHSIG, SIGKILL); /* never outlive the bridge */
        execvp(qemu, (char *const *)argv);
        fprintf(stderr, "sil-pil: cannot run %s: %s (Debian package qemu-system-arm)\n", qemu,
                strerror(errno));
        _exit(127);
    }
    close(sv[1]);
    b->fd = sv[0];
    return 0;
}

static int open_tty(pil_t *b, const char *dev, long baud)
{
    struct termios tio;
    speed_t sp;
    switch (baud) {
    case 115200: sp = B115200; break;
    case 230400: sp = B230400; break;
    case 460800: sp = B460800; break;
    case 921600: sp = B921600; break;
    case 1000000: sp = B1000000; break;
    case 2000000: sp = B2000000; break;
    default:
        fprintf(stderr, "sil-pil: --baud %ld: not a standard rate (115200 ... 2000000)\n", baud);
        return -1;
    }
    b->fd = open(dev, O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (b->fd < 0) {
        fprintf(stderr, "sil-pil: %s: %s\n", dev, strerror(errno));
        return -1;
    }
    if (tcgetattr(b->fd, &tio) != 0) {
        fprintf(stderr, "sil-pil: %s: not a serial port (%s)\n", dev, strerror(errno));
        return -1;
    }
    cfmakeraw(&tio);
    tio.c_cflag |= CLOCAL | CREAD;
    tio.c_cflag &= ~(tcflag_t)(CSTOPB | PARENB | CRTSCTS);
    tio.c_cc[VMIN] = 1;
    tio.c_cc[VTIME] = 0;
    if (cfsetispeed(&tio, sp) != 0 || cfsetospeed(&tio, sp) != 0 ||
        tcsetattr(b->fd, TCSANOW, &tio) != 0) {
        fprintf(stderr, "sil-pil: %s: cannot set %ld baud 8N1 raw: %s\n", dev, baud, strerror(errno));
        return -1;
    }
    (void)tcflush(b->fd, TCIOFLUSH);
    /* a delimiter ends whatever the target's receiver holds */
    {
        const uint8_t z = 0;
        if (write_all(b, &z, 1) != 0) return -1;
    }
    return 0;
}

/* The target's HELLO (QEMU: sent at boot; a board that is already running sends none, so a
 * serial port proceeds without it). */
static int wait_hello(pil_t *b, double timeout_s, bool required)
{
    int64_t deadline = sil_now_ns() + (int64_t)(timeout_s * 1e9);
    wire_frame_t f;
    int rc;
    while ((rc = read_frame(b, deadline, &f)) == 1) {
        if (f.type == WIRE_T_HELLO) {
            note_hello(b, &f);
            if (b->hello.version != WIRE_VERSION) {
                fprintf(stderr, "sil-pil: the target speaks wire protocol version %u, the bridge %u\n",
                        (unsigned)b->hello.version, (unsigned)WIRE_VERSION);
                return -1;
            }
            return 0;
        }
        b->stale++;
    }
    if (!required) return 0;
    fprintf(stderr, "sil-pil: no HELLO from the target within %g s%s\n", timeout_s,
            rc < 0 ? " (the link closed: did QEMU start? see its messages above)" : "");
    return -1;
}

static void stop_target(pil_t *b)
{
    if (b->fd >= 0) close(b->fd);
    b->fd = -1;
    if (b->qemu > 0) {
        int status;
        kill(b->qemu, SIGKILL); /* an emulator has nothing to save; SIGTERM makes it print */
        (void)waitpid(b->qemu, &status, 0);
        b->qemu = 0;
    }
}

/* CPU time of the QEMU process so far (utime + stime), ns; 0 if unknown. */
static int64_t qemu_cpu_ns(const pil_t *b)
{
    return b->qemu > 0 ? sil_proc_cpu_ns((int)b->qemu) : 0;
}

/* ---- report ------------------------------------------------------------------------------ */

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double quantile(const double *sorted, size_t n, double q)
{
    size_t i;
    if (n == 0) return NAN;
    i = (size_t)floor(q * (double)(n - 1) + 0.5);
    return sorted[i < n ? i : n - 1];
}

static void report(pil_t *b, const char *path, double wall_s)
{
    double *s = NULL, sum = 0.0;
    double clk = b->have_hello && b->hello.core_clock_hz ? (double)b->hello.core_clock_hz : NAN;
    double n = (double)b->n_rtt;
    double proc_us = n > 0 ? (double)b->proc_cycles / clk * 1e6 / n : NAN;
    double step_us = n > 0 ? (double)b->step_cycles / clk * 1e6 / n : NAN;
    uint32_t bridge_rej = wire_rx_rejected_total(&b->rx);
    FILE *f = NULL;
    sil_afile_t af;
    char err[256];
    if (b->n_rtt) {
        s = malloc(b->n_rtt * sizeof *s);
        if (s) {
            memcpy(s, b->rtt_us, b->n_rtt * sizeof *s);
            qsort(s, b->n_rtt, sizeof *s, cmp_double);
        }
        for (size_t i = 0; i < b->n_rtt; i++) sum += b->rtt_us[i];
    }
    if (!b->quiet || path == NULL)
        fprintf(stderr, "sil-pil: %lld ticks over the link, round trip mean %.0f us (median %.0f, "
                        "p99 %.0f, max %.0f): target %.0f us (ctl_step %.0f us), serial %.0f us; "
                        "%.0f frames/s; frame errors: target rejected %u, bridge rejected %u; "
                        "retries %lld, unanswered %lld, target resets %lld\n",
                (long long)b->n_rtt, n ? sum / n : NAN, s ? quantile(s, b->n_rtt, 0.5) : NAN,
                s ? quantile(s, b->n_rtt, 0.99) : NAN, s ? s[b->n_rtt - 1] : NAN, proc_us, step_us,
                n ? sum / n - proc_us : NAN, sum > 0 ? n / (sum * 1e-6) : NAN,
                (unsigned)b->last_link.rx_rejected, (unsigned)bridge_rej,
                (long long)b->retries_done, (long long)b->unanswered, (long long)b->resets);
    if (path) {
        const char *slash = strrchr(path, '/');
        char dir[512];
        snprintf(dir, sizeof dir, "%.*s", slash ? (int)(slash - path) : 1, slash ? path : ".");
        if (sil_afile_open(&af, dir, slash ? slash + 1 : path, err, sizeof err) != 0) {
            fprintf(stderr, "sil-pil: %s\n", err);
            b->failed = true;
        } else {
            f = af.f;
            fprintf(f, "{\n  \"ticks\": %lld,\n  \"wall_s\": ", (long long)b->n_rtt);
            sil_json_num(f, wall_s);
            fputs(",\n  \"round_trip_us\": {\"mean\": ", f);
            sil_json_num(f, n ? sum / n : NAN);
            fputs(", \"median\": ", f);
            sil_json_num(f, s ? quantile(s, b->n_rtt, 0.5) : NAN);
            fputs(", \"p99\": ", f);
            sil_json_num(f, s ? quantile(s, b->n_rtt, 0.99) : NAN);
            fputs(", \"max\": ", f);
            sil_json_num(f, s ? s[b->n_rtt - 1] : NAN);
            fputs("},\n  \"target_us\": {\"processing\": ", f);
            sil_json_num(f, proc_us);
            fputs(", \"ctl_step\": ", f);
            sil_json_num(f, step_us);
            fputs("},\n  \"serial_us\": ", f);
            sil_json_num(f, n ? sum / n - proc_us : NAN);
            fputs(",\n  \"qemu_cpu_us_per_tick\": ", f);
            sil_json_num(f, b->qemu > 0 && n > 0 && b->qemu_cpu0_ns >= 0
                                ? (double)(qemu_cpu_ns(b) - b->qemu_cpu0_ns) * 1e-3 / n : NAN);
            fputs(",\n  \"frames_per_s\": ", f);
            sil_json_num(f, sum > 0 ? n / (sum * 1e-6) : NAN);
            fprintf(f, ",\n  \"wire_bytes\": {\"to_target\": %lld, \"from_target\": %lld},\n"
                       "  \"frame_errors\": {\"target_rejected\": %u, \"target_rx_dropped\": %u, "
                       "\"bridge_rejected\": %u, \"bridge_rejected_by_reason\": "
                       "{\"cobs\": %u, \"long\": %u, \"short\": %u, \"crc\": %u, \"version\": %u, "
                       "\"type\": %u, \"length\": %u}, \"stale\": %lld},\n"
                       "  \"retries\": %lld,\n  \"unanswered\": %lld,\n  \"target_resets\": %lld,\n"
                       "  \"injected\": {\"tx\": %lld, \"rx\": %lld},\n  \"target_clock_hz\": ",
                    (long long)b->tx_bytes, (long long)b->rx_bytes,
                    (unsigned)b->last_link.rx_rejected, (unsigned)b->last_link.rx_dropped,
                    (unsigned)bridge_rej, (unsigned)b->rx.rejected[WIRE_REJ_COBS],
                    (unsigned)b->rx.rejected[WIRE_REJ_LONG], (unsigned)b->rx.rejected[WIRE_REJ_SHORT],
                    (unsigned)b->rx.rejected[WIRE_REJ_CRC], (unsigned)b->rx.rejected[WIRE_REJ_VERSION],
                    (unsigned)b->rx.rejected[WIRE_REJ_TYPE], (unsigned)b->rx.rejected[WIRE_REJ_LENGTH],
                    (long long)b->stale, (long long)b->retries_done, (long long)b->unanswered,
                    (long long)b->resets, (long long)b->corrupted_tx, (long long)b->corrupted_rx);
            sil_json_num(f, clk);
            fputs(",\n  \"note\": \"wall-clock figures; serial = round trip - target processing "
                  "(emulated UART, socket, wake-ups); target times from its SysTick at "
                  "target_clock_hz (under QEMU without -icount: host time of the emulation)\"\n}\n", f);
            if (sil_afile_commit(&af, err, sizeof err) != 0) {
                fprintf(stderr, "sil-pil: %s\n", err);
                b->failed = true;
            }
        }
    }
    free(s);
}

/* ---- LCM side: as sil-ctl (sil/nodes/ctl_node.c) ----------------------------------------------- */

static void on_sensor(const lcm_recv_buf_t *rb, const char *ch, const sil_sensor_t *msg, void *user)
{
    pil_t *b = user;
    ctl_sensors_t sen;
    ctl_command_t c;
    ctl_telemetry_t t;
    int32_t st = 0;
    int64_t t0 = sil_now_ns();
    (void)rb;
    (void)ch;
    b->last_msg_ns = t0;
    if (!b->configured || b->failed) {
        b->ignored_frames++;
        return;
    }
    if (b->frames == 0) b->cpu0_ns = sil_cpu_ns() + qemu_cpu_ns(b);
    memset(&sen, 0, sizeof sen);
    memset(&c, 0, sizeof c);
    memset(&t, 0, sizeof t);
    sil_sensor_to_ctl(msg, &sen);
    if (link_tick(b, &sen, &c, &t, &st) != 0) {
        /* unanswered: publish nothing, sil-sim's lockstep timeout reports it as in SIL */
        if (b->unanswered++ == 0)
            fprintf(stderr, "sil-pil: the target did not answer sensor frame %lld after %d tries "
                            "of %g s\n", (long long)msg->seq, b->retries + 1, b->try_s);
        return;
    }
    sil_publish_answer(b->lcm, &c, &t, msg->seq, st);
    b->frames++;
    if (st != CTL_OK) b->error_frames++;
    b->node_ns += sil_now_ns() - t0;
}

static void on_config(const lcm_recv_buf_t *rb, const char *ch, const sil_config_t *msg, void *user)
{
    pil_t *b = user;
    sil_ready_t ready;
    (void)rb;
    (void)ch;
    b->last_msg_ns = sil_now_ns();
    if (msg->op == SIL_CONFIG_T_OP_SHUTDOWN) {
        sil_ctl_stats_t s;
        double clk = b->hello.core_clock_hz ? (double)b->hello.core_clock_hz : 1.0;
        if (msg->run_id != b->run_id) return;
        s.run_id = b->run_id;
        s.frames = b->frames;
        s.error_frames = b->error_frames;
        s.ctl_step_ns = (int64_t)((double)b->step_cycles / clk * 1e9); /* on the target */
        s.node_ns = b->node_ns;
        s.cpu_ns = b->frames > 0 ? sil_cpu_ns() + qemu_cpu_ns(b) - b->cpu0_ns : 0;
        sil_ctl_stats_t_publish(b->lcm, SIL_CH_STATS, &s);
        b->done = true;
        return;
    }
    if (msg->op != SIL_CONFIG_T_OP_CONFIGURE) return;
    if (b->frames > 0) {
        if (msg->run_id != b->run_id && !b->quiet)
            fprintf(stderr, "sil-pil: ignoring configuration of run %lld during run %lld\n",
                    (long long)msg->run_id, (long long)b->run_id);
        return;
    }
    ready.run_id = msg->run_id;
    ready.ctl_tick_us = b->tick_us;
    ready.status = 0;
    if (!(b->configured && msg->run_id == b->run_id)) {
        int32_t st = configure_target(b, msg);
        if (st == INT32_MIN) {
            fprintf(stderr, "sil-pil: the target did not answer its configuration\n");
            b->failed = true;
            b->done = true;
            return;
        }
        ready.status = st;
        ready.ctl_tick_us = b->tick_us;
        b->configured = st == 0;
        b->run_id = msg->run_id;
    }
    sil_ready_t_publish(b->lcm, SIL_CH_READY, &ready);
}

/* ---- bench: N ticks of a standing robot, no LCM ------------------------------------------ */

static int bench(pil_t *b, long ticks)
{
    sil_config_t cfg;
    ctl_sensors_t s;
    ctl_command_t c;
    ctl_telemetry_t t;
    float q[NAO_JOINT_COUNT] = {0};
    int32_t st;
    memset(&cfg, 0, sizeof cfg);
    cfg.op = SIL_CONFIG_T_OP_CONFIGURE;
    cfg.cpg_enabled = 1;
    if ((st = configure_target(b, &cfg)) != 0) {
        fprintf(stderr, "sil-pil: bench: configuration failed (status %d)\n", (int)st);
        return 1;
    }
    for (long k = 0; k < ticks; k++) {
        memset(&s, 0, sizeof s);
        s.seq = (uint32_t)k;
        memcpy(s.joint_rad, q, sizeof q);
        for (int i = 0; i < NAO_FSR_COUNT; i++) s.fsr_n[i] = 5.30539f * 9.80665f / 8.0f;
        s.acc_m_s2[2] = 9.80665f;
        memset(&c, 0, sizeof c);
        if (link_tick(b, &s, &c, &t, &st) != 0) {
            fprintf(stderr, "sil-pil: bench: tick %ld unanswered\n", k);
            return 1;
        }
        if (st != CTL_OK) b->error_frames++;
        memcpy(q, c.joint_target_rad, sizeof q);
    }
    b->frames = ticks;
    return b->error_frames ? 1 : 0;
}

static int usage(void)
{
    fprintf(stderr,
            "usage: sil-pil [--lcm URL] [--startup-timeout-s S] [--idle-timeout-s S] [--quiet]\n"
            "               (--elf IMAGE [--qemu QEMU] [--qemu-arg ARG]... | --tty DEVICE [--baud N])\n"
            "               [--try-timeout-s S] [--retries N] [--report FILE] [--bench N]\n"
            "               [--corrupt-tx-every N] [--corrupt-rx-every N]\n");
    return 2;
}

static void die_cleanup(pil_t *b)
{
    stop_target(b);
    if (b->lcm) lcm_destroy(b->lcm);
    b->lcm = NULL;
}

int main(int argc, char **argv)
{
    static pil_t b; /* static storage, owned by main */
    const char *url = SIL_DEFAULT_LCM_URL, *elf = NULL, *tty = NULL, *qemu = "qemu-system-arm";
    const char *report_path = NULL, *qemu_extra[PIL_MAX_QEMU_ARGS];
    int n_extra = 0;
    double startup_s = 10.0, idle_s = 10.0;
    long baud = 1000000, bench_ticks = 0;
    int64_t t_start;
    b.fd = -1;
    b.qemu_cpu0_ns = -1;
    b.try_s = -1.0; /* default per target, below */
    b.retries = -1;
    b.tick_us = (int32_t)CTL_TICK_US;
    for (int i = 1; i < argc; i++) {
        char *end = NULL;
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(a, "--quiet") == 0) { b.quiet = true; continue; }
        if (!v) return usage();
        i++;
        if (strcmp(a, "--lcm") == 0) url = v;
        else if (strcmp(a, "--elf") == 0) elf = v;
        else if (strcmp(a, "--tty") == 0) tty = v;
        else if (strcmp(a, "--qemu") == 0) qemu = v;
        else if (strcmp(a, "--report") == 0) report_path = v;
        else if (strcmp(a, "--qemu-arg") == 0) {
            if (n_extra == PIL_MAX_QEMU_ARGS) return usage();
            qemu_extra[n_extra++] = v;
        } else if (strcmp(a, "--startup-timeout-s") == 0) {
            startup_s = strtod(v, &end);
            if (*end || !(startup_s > 0.0)) return usage();
        } else if (strcmp(a, "--idle-timeout-s") == 0) {
            idle_s = strtod(v, &end);
            if (*end || !(idle_s > 0.0)) return usage();
        } else if (strcmp(a, "--try-timeout-s") == 0) {
            b.try_s = strtod(v, &end);
            if (*end || !(b.try_s > 0.0)) return usage();
        } else if (strcmp(a, "--retries") == 0) {
            b.retries = (int)strtol(v, &end, 10);
            if (*end || b.retries < 0 || b.retries > 100) return usage();
        } else if (strcmp(a, "--baud") == 0) {
            baud = strtol(v, &end, 10);
            if (*end) return usage();
        } else if (strcmp(a, "--bench") == 0) {
            bench_ticks = strtol(v, &end, 10);
            if (*end || bench_ticks <= 0) return usage();
        } else if (strcmp(a, "--corrupt-tx-every") == 0) {
            b.corrupt_tx_every = strtol(v, &end, 10);
            if (*end || b.corrupt_tx_every <= 0) return usage();
        } else if (strcmp(a, "--corrupt-rx-every") == 0) {
            b.corrupt_rx_every = strtol(v, &end, 10);
            if (*end || b.corrupt_rx_every <= 0) return usage();
        } else return usage();
    }
    if ((elf == NULL) == (tty == NULL)) {
        fprintf(stderr, "sil-pil: give exactly one target: --elf IMAGE (QEMU) or --tty DEVICE\n");
        return usage();
    }
    /* QEMU's socket never loses a byte, and a retransmission only queues 171 more bytes in
     * front of the next tick's frame: wait as long as sil-sim may (its lockstep timeout,
     * 2 s by default and at most 120 s, ends the run first). A serial port can lose bytes:
     * retransmit after 50 ms, 3 times. */
    if (b.try_s < 0.0) b.try_s = elf ? 120.0 : 0.05;
    if (b.retries < 0) b.retries = elf ? 0 : 3;
    signal(SIGPIPE, SIG_IGN);
    wire_rx_init(&b.rx);
    if (!bench_ticks) {
        char err[512];
        if (sil_netns_check(url, err, sizeof err) != 0) {
            fprintf(stderr, "sil-pil: %s\n", err);
            return 1;
        }
    }
    if ((elf ? start_qemu(&b, qemu, elf, qemu_extra, n_extra) : open_tty(&b, tty, baud)) != 0 ||
        wait_hello(&b, elf ? startup_s : 0.2, elf != NULL) != 0) {
        die_cleanup(&b);
        return 1;
    }
    t_start = sil_now_ns();
    if (bench_ticks) {
        int rc = bench(&b, bench_ticks);
        report(&b, report_path, (double)(sil_now_ns() - t_start) * 1e-9);
        die_cleanup(&b);
        return rc || b.failed;
    }
    b.lcm = lcm_create(url);
    if (!b.lcm) {
        fprintf(stderr, "sil-pil: cannot open LCM at %s (inside the bench's network namespace? "
                        "see docs/sil.md)\n", url);
        die_cleanup(&b);
        return 1;
    }
    sil_sensor_t_subscribe(b.lcm, SIL_CH_SENSOR, on_sensor, &b);
    sil_config_t_subscribe(b.lcm, SIL_CH_CONFIG, on_config, &b);
    b.last_msg_ns = sil_now_ns();
    while (!b.done) {
        int rc = lcm_handle_timeout(b.lcm, (sil_now_ns() - b.last_msg_ns < PIL_SPIN_NS) ? 0 : 100);
        double quiet_s = (double)(sil_now_ns() - b.last_msg_ns) * 1e-9;
        if (rc < 0) {
            fprintf(stderr, "sil-pil: LCM error while waiting for messages\n");
            die_cleanup(&b);
            return 1;
        }
        if (!b.configured && b.frames == 0 && quiet_s > startup_s) {
            fprintf(stderr, "sil-pil: no valid configuration from the simulator within %g s\n",
                    startup_s);
            die_cleanup(&b);
            return 1;
        }
        if (b.configured && quiet_s > idle_s) {
            fprintf(stderr, "sil-pil: no message from the simulator for %g s after %lld frames; "
                            "giving up\n", idle_s, (long long)b.frames);
            die_cleanup(&b);
            return 1;
        }
    }
    report(&b, report_path, (double)(sil_now_ns() - t_start) * 1e-9);
    die_cleanup(&b);
    free(b.rtt_us);
    return (b.failed || b.unanswered || b.resets) ? 1 : 0;
}
