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
#include <lcm/lcm.h>
#include <signal.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ctl.h"
#include "ctl_lcm.h"
#include "pil.h"
#include "sil_msg.h"
#include "sil_util.h"

#define PIL_SPIN_NS 2000000 /* poll 2 ms after the last message, then block (sil-ctl now blocks
                               at once: docs/sil.md "Round trip"; not re-measured for sil-pil) */

/* ---- LCM side: sil-ctl's (sil/nodes/ctl_lcm.h), the target behind it ------------------------ */

static int32_t pil_configure(void *self, const sil_config_t *cfg)
{
    pil_t *b = self;
    int32_t st = pil_configure_target(b, cfg);
    if (st == INT32_MIN) {
        fprintf(stderr, "sil-pil: the target did not answer its configuration\n");
        return CTL_LCM_FAILED;
    }
    return st;
}

static int32_t pil_tick_us(const void *self)
{
    return ((const pil_t *)self)->tick_us;
}

static int pil_step(void *self, const sil_sensor_t *msg, sil_command_t *cmd, sil_telemetry_t *tm,
                    int32_t *st, int64_t *step_ns)
{
    pil_t *b = self;
    ctl_sensors_t sen;
    ctl_command_t c;
    ctl_telemetry_t t;
    (void)step_ns; /* measured on the target: ctl_step_ns at the shutdown */
    memset(&sen, 0, sizeof sen);
    memset(&c, 0, sizeof c);
    memset(&t, 0, sizeof t);
    sil_sensor_to_ctl(msg, &sen);
    if (pil_link_tick(b, &sen, &c, &t, st) != 0) {
        /* unanswered: publish nothing, sil-sim's lockstep timeout reports it as in SIL */
        if (b->unanswered++ == 0)
            fprintf(stderr, "sil-pil: the target did not answer sensor frame %lld after %d tries "
                            "of %g s\n", (long long)msg->seq, b->retries + 1, b->try_s);
        return -1;
    }
    sil_answer_from_ctl(&c, &t, msg->seq, *st, cmd, tm);
    return 0;
}

static int64_t pil_child_cpu_ns(const void *self)
{
    return pil_qemu_cpu_ns(self);
}

static void pil_shutdown(void *self, sil_ctl_stats_t *s)
{
    const pil_t *b = self;
    double clk = b->hello.core_clock_hz ? (double)b->hello.core_clock_hz : 1.0;
    s->ctl_step_ns = (int64_t)((double)b->step_cycles / clk * 1e9); /* on the target */
}

static const ctl_lcm_ops_t pil_ops = {"sil-pil", pil_configure, pil_tick_us, pil_step,
                                      pil_child_cpu_ns, NULL, pil_shutdown};

/* ---- bench: N ticks of a standing robot, no LCM ------------------------------------------ */

static int bench(pil_t *b, long ticks)
{
    sil_config_t cfg;
    ctl_sensors_t s;
    ctl_command_t c;
    ctl_telemetry_t t;
    float q[NAO_JOINT_COUNT] = {0};
    int32_t st;
    int64_t errors = 0;
    memset(&cfg, 0, sizeof cfg);
    cfg.op = SIL_CONFIG_T_OP_CONFIGURE;
    cfg.cpg_enabled = 1;
    if ((st = pil_configure_target(b, &cfg)) != 0) {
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
        if (pil_link_tick(b, &s, &c, &t, &st) != 0) {
            fprintf(stderr, "sil-pil: bench: tick %ld unanswered\n", k);
            return 1;
        }
        if (st != CTL_OK) errors++;
        memcpy(q, c.joint_target_rad, sizeof q);
    }
    return errors ? 1 : 0;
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
    pil_stop_target(b);
    if (b->lcm.lcm) lcm_destroy(b->lcm.lcm);
    b->lcm.lcm = NULL;
}

typedef struct {
    ctl_lcm_opts_t lcm;         /* --lcm, --startup-timeout-s, --idle-timeout-s */
    const char *elf, *tty, *qemu, *report_path;
    const char *qemu_extra[PIL_MAX_QEMU_ARGS];
    int n_extra;
    long baud, bench_ticks;
} args_t;

/* One option with its value v: 0, or -1 (a usage error). */
static int parse_opt(pil_t *b, args_t *o, const char *a, const char *v)
{
    char *end = NULL;
    int k = ctl_lcm_opt(&o->lcm, a, v);
    if (k != 0) return k > 0 ? 0 : -1;
    if (strcmp(a, "--elf") == 0) o->elf = v;
    else if (strcmp(a, "--tty") == 0) o->tty = v;
    else if (strcmp(a, "--qemu") == 0) o->qemu = v;
    else if (strcmp(a, "--report") == 0) o->report_path = v;
    else if (strcmp(a, "--qemu-arg") == 0) {
        if (o->n_extra == PIL_MAX_QEMU_ARGS) return -1;
        o->qemu_extra[o->n_extra++] = v;
    } else if (strcmp(a, "--try-timeout-s") == 0) {
        b->try_s = strtod(v, &end);
        if (*end || !(b->try_s > 0.0)) return -1;
    } else if (strcmp(a, "--retries") == 0) {
        b->retries = (int)strtol(v, &end, 10);
        if (*end || b->retries < 0 || b->retries > 100) return -1;
    } else if (strcmp(a, "--baud") == 0) {
        o->baud = strtol(v, &end, 10);
        if (*end) return -1;
    } else if (strcmp(a, "--bench") == 0) {
        o->bench_ticks = strtol(v, &end, 10);
        if (*end || o->bench_ticks <= 0) return -1;
    } else if (strcmp(a, "--corrupt-tx-every") == 0) {
        b->corrupt_tx_every = strtol(v, &end, 10);
        if (*end || b->corrupt_tx_every <= 0) return -1;
    } else if (strcmp(a, "--corrupt-rx-every") == 0) {
        b->corrupt_rx_every = strtol(v, &end, 10);
        if (*end || b->corrupt_rx_every <= 0) return -1;
    } else return -1;
    return 0;
}

/* 0, or the exit status of a usage error (printed). */
static int parse_args(int argc, char **argv, pil_t *b, args_t *o)
{
    ctl_lcm_opts_default(&o->lcm);
    o->qemu = "qemu-system-arm";
    o->baud = 1000000;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(a, "--quiet") == 0) { b->quiet = true; continue; }
        if (!v) return usage();
        i++;
        if (parse_opt(b, o, a, v) != 0) return usage();
    }
    if ((o->elf == NULL) == (o->tty == NULL)) {
        fprintf(stderr, "sil-pil: give exactly one target: --elf IMAGE (QEMU) or --tty DEVICE\n");
        return usage();
    }
    /* QEMU's socket never loses a byte, and a retransmission only queues 171 more bytes in
     * front of the next tick's frame: wait as long as sil-sim may (its lockstep timeout,
     * 2 s by default and at most 120 s, ends the run first). A serial port can lose bytes:
     * retransmit after 50 ms, 3 times. */
    if (b->try_s < 0.0) b->try_s = o->elf ? 120.0 : 0.05;
    if (b->retries < 0) b->retries = o->elf ? 0 : 3;
    return 0;
}

/* The target started (QEMU) or opened (a tty), its HELLO taken: 0, or 1 (printed). */
static int open_target(pil_t *b, const args_t *o)
{
    if (!o->bench_ticks && ctl_lcm_check_url("sil-pil", o->lcm.url) != 0) return 1;
    if ((o->elf ? pil_start_qemu(b, o->qemu, o->elf, o->qemu_extra, o->n_extra)
                : pil_open_tty(b, o->tty, o->baud)) != 0 ||
        pil_wait_hello(b, o->elf ? o->lcm.startup_s : 0.2, o->elf != NULL) != 0) {
        die_cleanup(b);
        return 1;
    }
    return 0;
}

/* sil-ctl's part on LCM until the shutdown: 0, or 1 (printed). */
static int serve_lcm(pil_t *b, const args_t *o)
{
    lcm_t *lcm = ctl_lcm_create("sil-pil", o->lcm.url);
    if (!lcm) {
        die_cleanup(b);
        return 1;
    }
    ctl_lcm_attach(&b->lcm, lcm, &pil_ops, b, b->quiet, false);
    if (ctl_lcm_run(&b->lcm, o->lcm.startup_s, o->lcm.idle_s, PIL_SPIN_NS) != 0) {
        die_cleanup(b);
        return 1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    static pil_t b; /* static storage, owned by main */
    args_t o;
    int64_t t_start;
    int rc;
    memset(&o, 0, sizeof o);
    b.fd = -1;
    b.qemu_cpu0_ns = -1;
    b.try_s = -1.0; /* default per target, in parse_args */
    b.retries = -1;
    b.tick_us = (int32_t)CTL_TICK_US;
    if ((rc = parse_args(argc, argv, &b, &o)) != 0) return rc;
    signal(SIGPIPE, SIG_IGN);
    wire_rx_init(&b.rx);
    if (open_target(&b, &o) != 0) return 1;
    t_start = sil_now_ns();
    if (o.bench_ticks) {
        rc = bench(&b, o.bench_ticks);
        pil_report(&b, o.report_path, (double)(sil_now_ns() - t_start) * 1e-9);
        die_cleanup(&b);
        return rc || b.failed;
    }
    if (serve_lcm(&b, &o) != 0) return 1;
    pil_report(&b, o.report_path, (double)(sil_now_ns() - t_start) * 1e-9);
    die_cleanup(&b);
    free(b.rtt_us);
    return (b.failed || b.lcm.failed || b.unanswered || b.resets) ? 1 : 0;
}
