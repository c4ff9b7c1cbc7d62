/* sil-lola's report (sil/nodes/lola_node.h): ticks, answers, the program's latency from
 * packet received to answer sent (its telemetry), the round trip, the stiffness ramp, the
 * program's exit status; and --ticks-csv. */
#define _GNU_SOURCE
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "lola_node.h"
#include "sil_util.h"

/* ---- report ------------------------------------------------------------------------------------ */

/* p50, p99, max of v (sorted in place) */
static void stats3(double *v, size_t n, double out[3])
{
    if (n == 0) {
        out[0] = out[1] = out[2] = NAN;
        return;
    }
    sil_sort_doubles(v, n);
    out[0] = sil_quantile(v, n, 0.5);
    out[1] = sil_quantile(v, n, 0.99);
    out[2] = v[n - 1];
}

void lola_report(lola_node_t *n, const char *path, double wall_s)
{
    double lat[3], rtt[3];
    int code = n->exit_status >= 0 && WIFEXITED(n->exit_status) ? WEXITSTATUS(n->exit_status) : -1;
    stats3(n->lat_us, n->n_lat, lat);
    stats3(n->rtt_us, n->n_rtt, rtt);
    if (!n->quiet || !path)
        fprintf(stderr, LN ": %lld ticks, %zu answered; program: packet received -> answer sent p50 %.1f us, "
                        "p99 %.1f us, max %.1f us over %zu; round trip p50 %.1f us, p99 %.1f us, max %.1f us; "
                        "stiffness ramp: %.4f first, full after %lld answers; ramp-down %lld answers, %s; "
                        "program exit %d\n",
                (long long)n->n_recs, n->n_rtt, lat[0], lat[1], lat[2], n->n_lat, rtt[0], rtt[1], rtt[2],
                (double)n->first_leg_stiffness, (long long)n->ramp_up_ticks, (long long)n->down_answers,
                n->down_monotonic && n->down_to_zero ? "monotonic to 0" : "NOT monotonic to 0", code);
    if (path) {
        const char *slash = strrchr(path, '/');
        char dir[512], err[256];
        sil_afile_t af;
        snprintf(dir, sizeof dir, "%.*s", slash ? (int)(slash - path) : 1, slash ? path : ".");
        if (sil_afile_open(&af, dir, slash ? slash + 1 : path, err, sizeof err) != 0) {
            fprintf(stderr, LN ": %s\n", err);
            n->failed = true;
            return;
        }
        fprintf(af.f, "{\n  \"ticks\": %lld,\n  \"answered\": %zu,\n  \"tick_us\": %u,\n  \"wall_s\": ",
                (long long)n->n_recs, n->n_rtt, (unsigned)n->tick_us);
        sil_json_num(af.f, wall_s);
        fputs(",\n  \"latency_us\": {\"what\": \"the program's time from the sensor packet's last byte "
              "read to its answer written (its telemetry)\", \"p50\": ", af.f);
        sil_json_num(af.f, lat[0]);
        fputs(", \"p99\": ", af.f);
        sil_json_num(af.f, lat[1]);
        fputs(", \"max\": ", af.f);
        sil_json_num(af.f, lat[2]);
        fprintf(af.f, ", \"n\": %zu},\n  \"round_trip_us\": {\"p50\": ", n->n_lat);
        sil_json_num(af.f, rtt[0]);
        fputs(", \"p99\": ", af.f);
        sil_json_num(af.f, rtt[1]);
        fputs(", \"max\": ", af.f);
        sil_json_num(af.f, rtt[2]);
        fputs("},\n  \"stiffness\": {\"first_legs\": ", af.f);
        sil_json_num(af.f, (double)n->first_leg_stiffness);
        fprintf(af.f, ", \"full_after_answers\": %lld, \"ramp_down_answers\": %lld, "
                      "\"ramp_down_monotonic_to_zero\": %s},\n  \"program_exit\": %d,\n"
                      "  \"unanswered\": %lld,\n  \"load_avg_1min\": ",
                (long long)n->ramp_up_ticks, (long long)n->down_answers,
                n->down_monotonic && n->down_to_zero ? "true" : "false", code, (long long)n->unanswered);
        {
            double la[1];
            sil_json_num(af.f, getloadavg(la, 1) == 1 ? la[0] : NAN);
        }
        fputs("\n}\n", af.f);
        if (sil_afile_commit(&af, err, sizeof err) != 0) {
            fprintf(stderr, LN ": %s\n", err);
            n->failed = true;
        }
    }
}

int lola_write_ticks_csv(const lola_node_t *n, const char *path)
{
    FILE *f = fopen(path, "w");
    if (!f) return -1;
    fputs("tick,answered,held,leg_stiffness,status,latency_us\n", f);
    for (size_t i = 0; i < n->n_recs; i++) {
        const tick_rec_t *r = &n->recs[i];
        fprintf(f, "%lld,%d,%d,%.6g,%d,%.1f\n", (long long)r->tick, r->answered, r->held,
                (double)r->leg_stiffness, (int)r->status, r->latency_us);
    }
    return fclose(f);
}
