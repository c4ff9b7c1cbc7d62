/* sil-pil's serial link (sil/nodes/pil.h): the firmware's wire protocol (firmware/wire.h,
 * docs/pil.md) to the Cortex-M4F image under QEMU or on a board behind a serial port. */
#define _POSIX_C_SOURCE 200809L
#define _DEFAULT_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include "pil.h"
#include "sil_util.h"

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
int32_t pil_configure_target(pil_t *b, const sil_config_t *cfg)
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
int pil_link_tick(pil_t *b, const ctl_sensors_t *in, ctl_command_t *c, ctl_telemetry_t *t,
                     int32_t *st)
{
    uint8_t p[WIRE_SENSOR_PAYLOAD];
    bool got_c = false, got_t = false;
    const int64_t t0 = sil_now_ns();
    if (b->qemu_cpu0_ns < 0) b->qemu_cpu0_ns = pil_qemu_cpu_ns(b);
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

int pil_start_qemu(pil_t *b, const char *qemu, const char *elf, const char *const *extra,
                   int n_extra)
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

int pil_open_tty(pil_t *b, const char *dev, long baud)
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
int pil_wait_hello(pil_t *b, double timeout_s, bool required)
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

void pil_stop_target(pil_t *b)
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
int64_t pil_qemu_cpu_ns(const pil_t *b)
{
    return b->qemu > 0 ? sil_proc_cpu_ns((int)b->qemu) : 0;
}
