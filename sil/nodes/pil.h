/* sil-pil's parts (sil/nodes/pil_node.c): the bridge's state, the serial link and its target
 * (pil_link.c), the timing report (pil_report.c). */
#ifndef SIL_PIL_H
#define SIL_PIL_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>

#include "ctl_lcm.h"
#include "wire.h"

#define PIL_MAX_QEMU_ARGS 16 /* --qemu-arg at most this many times */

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
    int32_t tick_us;            /* the target's, from its last configuration ack */
    long corrupt_tx_every, corrupt_rx_every;
    bool corrupt_rx_armed;
    bool quiet, failed;
    /* LCM side, as sil-ctl (sil/nodes/ctl_lcm.h) */
    ctl_lcm_t lcm;
    /* link statistics */
    int64_t tx_bytes, rx_bytes, tx_frames;
    int64_t retries_done, unanswered, stale, resets, corrupted_tx, corrupted_rx;
    wire_link_t last_link;      /* the target's counters, from its last telemetry */
    int64_t qemu_cpu0_ns;       /* QEMU's CPU time at the first tick (-1: not yet)  */
    int64_t step_cycles, proc_cycles;
    double *rtt_us;             /* per answered tick */
    size_t n_rtt, cap_rtt;
} pil_t;

/* ---- the target: QEMU or a serial port, and the link to it (pil_link.c) ---- */
int pil_start_qemu(pil_t *b, const char *qemu, const char *elf, const char *const *extra,
                   int n_extra);
int pil_open_tty(pil_t *b, const char *dev, long baud);
/* The target's HELLO (a serial port proceeds without one unless required): 0, or -1 printed. */
int pil_wait_hello(pil_t *b, double timeout_s, bool required);
void pil_stop_target(pil_t *b);
/* CPU time of the QEMU process so far (utime + stime), ns; 0 if unknown. */
int64_t pil_qemu_cpu_ns(const pil_t *b);
/* sil_ctl_configure over the link: BEGIN, the overrides in order, COMMIT. Returns the
 * ready_t status (0, 99, 100 + i, the ctl_init status) or INT32_MIN if the link failed. */
int32_t pil_configure_target(pil_t *b, const sil_config_t *cfg);
/* One tick over the link. Returns 0 with *c, *t, *st filled, -1 if unanswered. */
int pil_link_tick(pil_t *b, const ctl_sensors_t *in, ctl_command_t *c, ctl_telemetry_t *t,
                  int32_t *st);

/* ---- the report (pil_report.c): stderr, and path (NULL: none) as JSON ---- */
void pil_report(pil_t *b, const char *path, double wall_s);

#endif /* SIL_PIL_H */
