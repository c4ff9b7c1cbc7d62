/* sil-pil's report (sil/nodes/pil.h): frames, frame errors on both ends, retries and the
 * round-trip time split into target processing and serial transfer; on stderr, and as JSON. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pil.h"
#include "sil_util.h"

/* The figures both forms give. */
typedef struct {
    double *s;                  /* the round trips, sorted (NULL: none or out of memory) */
    double sum, clk, n, proc_us, step_us;
    uint32_t bridge_rej;
} figures_t;

static void figures(const pil_t *b, figures_t *g)
{
    g->s = NULL;
    g->sum = 0.0;
    g->clk = b->have_hello && b->hello.core_clock_hz ? (double)b->hello.core_clock_hz : NAN;
    g->n = (double)b->n_rtt;
    g->proc_us = g->n > 0 ? (double)b->proc_cycles / g->clk * 1e6 / g->n : NAN;
    g->step_us = g->n > 0 ? (double)b->step_cycles / g->clk * 1e6 / g->n : NAN;
    g->bridge_rej = wire_rx_rejected_total(&b->rx);
    if (b->n_rtt) {
        g->s = malloc(b->n_rtt * sizeof *g->s);
        if (g->s) {
            memcpy(g->s, b->rtt_us, b->n_rtt * sizeof *g->s);
            sil_sort_doubles(g->s, b->n_rtt);
        }
        for (size_t i = 0; i < b->n_rtt; i++) g->sum += b->rtt_us[i];
    }
}

static void print_line(const pil_t *b, const figures_t *g)
{
    const double *s = g->s, n = g->n, sum = g->sum;
    fprintf(stderr, "sil-pil: %lld ticks over the link, round trip mean %.0f us (median %.0f, "
                    "p99 %.0f, max %.0f): target %.0f us (ctl_step %.0f us), serial %.0f us; "
                    "%.0f frames/s; frame errors: target rejected %u, bridge rejected %u; "
                    "retries %lld, unanswered %lld, target resets %lld\n",
            (long long)b->n_rtt, n ? sum / n : NAN, s ? sil_quantile(s, b->n_rtt, 0.5) : NAN,
            s ? sil_quantile(s, b->n_rtt, 0.99) : NAN, s ? s[b->n_rtt - 1] : NAN, g->proc_us, g->step_us,
            n ? sum / n - g->proc_us : NAN, sum > 0 ? n / (sum * 1e-6) : NAN,
            (unsigned)b->last_link.rx_rejected, (unsigned)g->bridge_rej,
            (long long)b->retries_done, (long long)b->unanswered, (long long)b->resets);
}

/* The times: round trip, target, serial, QEMU's CPU, frames per second. */
static void json_times(FILE *f, const pil_t *b, const figures_t *g, double wall_s)
{
    const double *s = g->s, n = g->n, sum = g->sum;
    fprintf(f, "{\n  \"ticks\": %lld,\n  \"wall_s\": ", (long long)b->n_rtt);
    sil_json_num(f, wall_s);
    fputs(",\n  \"round_trip_us\": {\"mean\": ", f);
    sil_json_num(f, n ? sum / n : NAN);
    fputs(", \"median\": ", f);
    sil_json_num(f, s ? sil_quantile(s, b->n_rtt, 0.5) : NAN);
    fputs(", \"p99\": ", f);
    sil_json_num(f, s ? sil_quantile(s, b->n_rtt, 0.99) : NAN);
    fputs(", \"max\": ", f);
    sil_json_num(f, s ? s[b->n_rtt - 1] : NAN);
    fputs("},\n  \"target_us\": {\"processing\": ", f);
    sil_json_num(f, g->proc_us);
    fputs(", \"ctl_step\": ", f);
    sil_json_num(f, g->step_us);
    fputs("},\n  \"serial_us\": ", f);
    sil_json_num(f, n ? sum / n - g->proc_us : NAN);
    fputs(",\n  \"qemu_cpu_us_per_tick\": ", f);
    sil_json_num(f, b->qemu > 0 && n > 0 && b->qemu_cpu0_ns >= 0
                        ? (double)(pil_qemu_cpu_ns(b) - b->qemu_cpu0_ns) * 1e-3 / n : NAN);
    fputs(",\n  \"frames_per_s\": ", f);
    sil_json_num(f, sum > 0 ? n / (sum * 1e-6) : NAN);
}

/* The link's counters: bytes, frame errors by reason, retries, resets, injected faults. */
static void json_counts(FILE *f, const pil_t *b, const figures_t *g)
{
    fprintf(f, ",\n  \"wire_bytes\": {\"to_target\": %lld, \"from_target\": %lld},\n"
               "  \"frame_errors\": {\"target_rejected\": %u, \"target_rx_dropped\": %u, "
               "\"bridge_rejected\": %u, \"bridge_rejected_by_reason\": "
               "{\"cobs\": %u, \"long\": %u, \"short\": %u, \"crc\": %u, \"version\": %u, "
               "\"type\": %u, \"length\": %u}, \"stale\": %lld},\n"
               "  \"retries\": %lld,\n  \"unanswered\": %lld,\n  \"target_resets\": %lld,\n"
               "  \"injected\": {\"tx\": %lld, \"rx\": %lld},\n  \"target_clock_hz\": ",
            (long long)b->tx_bytes, (long long)b->rx_bytes,
            (unsigned)b->last_link.rx_rejected, (unsigned)b->last_link.rx_dropped,
            (unsigned)g->bridge_rej, (unsigned)b->rx.rejected[WIRE_REJ_COBS],
            (unsigned)b->rx.rejected[WIRE_REJ_LONG], (unsigned)b->rx.rejected[WIRE_REJ_SHORT],
            (unsigned)b->rx.rejected[WIRE_REJ_CRC], (unsigned)b->rx.rejected[WIRE_REJ_VERSION],
            (unsigned)b->rx.rejected[WIRE_REJ_TYPE], (unsigned)b->rx.rejected[WIRE_REJ_LENGTH],
            (long long)b->stale, (long long)b->retries_done, (long long)b->unanswered,
            (long long)b->resets, (long long)b->corrupted_tx, (long long)b->corrupted_rx);
    sil_json_num(f, g->clk);
    fputs(",\n  \"note\": \"wall-clock figures; serial = round trip - target processing "
          "(emulated UART, socket, wake-ups); target times from its SysTick at "
          "target_clock_hz (under QEMU without -icount: host time of the emulation)\"\n}\n", f);
}

/* path as JSON, through a temporary file: 0, or -1 with the reason printed. */
static int write_json(const pil_t *b, const char *path, double wall_s, const figures_t *g)
{
    const char *slash = strrchr(path, '/');
    char dir[512], err[256];
    sil_afile_t af;
    snprintf(dir, sizeof dir, "%.*s", slash ? (int)(slash - path) : 1, slash ? path : ".");
    if (sil_afile_open(&af, dir, slash ? slash + 1 : path, err, sizeof err) != 0) {
        fprintf(stderr, "sil-pil: %s\n", err);
        return -1;
    }
    json_times(af.f, b, g, wall_s);
    json_counts(af.f, b, g);
    if (sil_afile_commit(&af, err, sizeof err) != 0) {
        fprintf(stderr, "sil-pil: %s\n", err);
        return -1;
    }
    return 0;
}

void pil_report(pil_t *b, const char *path, double wall_s)
{
    figures_t g;
    figures(b, &g);
    if (!b->quiet || path == NULL) print_line(b, &g);
    if (path && write_json(b, path, wall_s, &g) != 0) b->failed = true;
    free(g.s);
}
