/* The round trip's hops (sil/transport/sil_hops.h). */
#define _POSIX_C_SOURCE 200809L
#include "sil_hops.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "sil_util.h"

#define HOPS_MAGIC "SILHOPS1"

int64_t sil_realtime_offset_ns(void)
{
    struct timespec r, m0, m1;
    clock_gettime(CLOCK_MONOTONIC, &m0);
    clock_gettime(CLOCK_REALTIME, &r);
    clock_gettime(CLOCK_MONOTONIC, &m1);
    return ((int64_t)r.tv_sec * 1000000000 + r.tv_nsec) -
           (((int64_t)m0.tv_sec * 1000000000 + m0.tv_nsec) +
            ((int64_t)m1.tv_sec * 1000000000 + m1.tv_nsec)) / 2;
}

int64_t sil_kernel_stamp_ns(int64_t recv_utime, int64_t offset_ns)
{
    return recv_utime > 0 ? recv_utime * 1000 - offset_ns : 0;
}

int sil_ctl_hops_push(sil_ctl_hop_t **arr, int64_t *n, int64_t *cap, const sil_ctl_hop_t *rec)
{
    if (*n == *cap) {
        int64_t c = *cap ? 2 * *cap : 4096;
        sil_ctl_hop_t *a = realloc(*arr, (size_t)c * sizeof *a);
        if (!a) return -1;
        *arr = a;
        *cap = c;
    }
    (*arr)[(*n)++] = *rec;
    return 0;
}

int sil_ctl_hops_write(const char *path, const sil_ctl_hop_t *recs, int64_t n)
{
    char tmp[1024];
    FILE *f;
    int ok;
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    f = fopen(tmp, "wb");
    if (!f) return -1;
    ok = fwrite(HOPS_MAGIC, 8, 1, f) == 1 && fwrite(&n, sizeof n, 1, f) == 1 &&
         (n == 0 || fwrite(recs, sizeof *recs, (size_t)n, f) == (size_t)n);
    ok = (fclose(f) == 0) && ok;
    if (!ok || rename(tmp, path) != 0) {
        remove(tmp);
        return -1;
    }
    return 0;
}

int64_t sil_ctl_hops_read(const char *path, sil_ctl_hop_t **recs)
{
    char magic[8];
    int64_t n = -1;
    FILE *f = fopen(path, "rb");
    *recs = NULL;
    if (!f) return -1;
    if (fread(magic, 8, 1, f) != 1 || memcmp(magic, HOPS_MAGIC, 8) != 0 ||
        fread(&n, sizeof n, 1, f) != 1 || n < 0 || n > ((int64_t)1 << 28)) {
        fclose(f);
        return -1;
    }
    *recs = malloc((size_t)(n ? n : 1) * sizeof **recs);
    if (!*recs || (n > 0 && fread(*recs, sizeof **recs, (size_t)n, f) != (size_t)n)) {
        free(*recs);
        *recs = NULL;
        fclose(f);
        return -1;
    }
    fclose(f);
    return n;
}

/* ---- the table ----------------------------------------------------------------------------- */

enum {
    H_ROUND_TRIP, H_SENSOR_PUBLISH, H_SENSOR_TO_CTL, H_SENSOR_TO_KERNEL, H_SENSOR_KERNEL_TO_HANDLER,
    H_CTL_HANDLER_TO_PUBLISH, H_CTL_STEP, H_COMMAND_PUBLISH, H_COMMAND_TO_SIM,
    H_COMMAND_TO_KERNEL, H_COMMAND_KERNEL_TO_HANDLER, H_TELEMETRY_PUBLISH,
    H_TELEMETRY_AFTER_COMMAND, H_TELEMETRY_WAIT, H_ANSWER_TO_RETURN, NHOPS
};
static const char *const hop_names[NHOPS] = {
    "round_trip", "sensor_publish", "sensor_to_ctl", "sensor_to_kernel",
    "sensor_kernel_to_handler", "ctl_handler_to_publish", "ctl_step", "command_publish",
    "command_to_sim", "command_to_kernel", "command_kernel_to_handler", "telemetry_publish",
    "telemetry_after_command", "telemetry_wait", "command_to_return"};

static int cmp_i64(const void *a, const void *b)
{
    int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

static void add(int64_t *v, int64_t *n, int64_t from, int64_t to)
{
    if (from > 0 && to > 0) v[(*n)++] = to - from;
}

static void stat_json(FILE *f, const char *name, int64_t *v, int64_t n, int first)
{
    double sum = 0.0;
    fprintf(f, "%s\"%s\": ", first ? "" : ", ", name);
    if (n == 0) {
        fputs("null", f);
        return;
    }
    qsort(v, (size_t)n, sizeof *v, cmp_i64);
    for (int64_t i = 0; i < n; i++) sum += (double)v[i];
    fprintf(f, "{\"n\": %lld, \"mean\": ", (long long)n);
    sil_json_num(f, sum / (double)n * 1e-3);
    fputs(", \"min\": ", f);
    sil_json_num(f, (double)v[0] * 1e-3);
    fputs(", \"p50\": ", f);
    sil_json_num(f, (double)v[(n - 1) / 2] * 1e-3);
    fputs(", \"p99\": ", f);
    sil_json_num(f, (double)v[(int64_t)ceil(0.99 * (double)n) - 1] * 1e-3);
    fputs(", \"max\": ", f);
    sil_json_num(f, (double)v[n - 1] * 1e-3);
    fputc('}', f);
}

void sil_hops_json(FILE *f, const sil_sim_hop_t *sim, int64_t nsim, const sil_ctl_hop_t *ctl,
                   int64_t nctl, int kernel)
{
    int64_t *v = NULL, *idx = NULL, cnt[NHOPS];
    memset(cnt, 0, sizeof cnt);
    if (nsim > 0) {
        v = malloc((size_t)nsim * NHOPS * sizeof *v);
        idx = malloc((size_t)nsim * sizeof *idx);
    }
    if (!v || !idx) {
        free(v);
        free(idx);
        fputs("null", f);
        return;
    }
    for (int64_t k = 0; k < nsim; k++) idx[k] = -1;
    for (int64_t i = 0; ctl && i < nctl; i++)
        if (ctl[i].seq >= 0 && ctl[i].seq < nsim && idx[ctl[i].seq] < 0) idx[ctl[i].seq] = i;
    for (int64_t k = 0; k < nsim; k++) {
        const sil_sim_hop_t *s = &sim[k];
#define ADD(h, a, b) add(v + (int64_t)(h) * nsim, &cnt[h], (a), (b))
        ADD(H_ROUND_TRIP, s->pub_ns, s->done_ns);
        ADD(H_SENSOR_PUBLISH, s->pub_ns, s->sent_ns);
        if (kernel) ADD(H_TELEMETRY_AFTER_COMMAND, s->cmd_kernel_ns, s->tm_kernel_ns);
        ADD(H_TELEMETRY_WAIT, 1, 1 + s->tm_wait_ns);
        ADD(H_ANSWER_TO_RETURN, s->cmd_ns, s->done_ns);
        if (kernel) ADD(H_COMMAND_KERNEL_TO_HANDLER, s->cmd_kernel_ns, s->cmd_ns);
        if (idx[k] >= 0) {
            const sil_ctl_hop_t *c = &ctl[idx[k]];
            ADD(H_SENSOR_TO_CTL, s->pub_ns, c->recv_ns);
            ADD(H_CTL_HANDLER_TO_PUBLISH, c->recv_ns, c->cmd_pub_ns);
            if (c->step_ns > 0) ADD(H_CTL_STEP, 1, 1 + c->step_ns);
            ADD(H_COMMAND_PUBLISH, c->cmd_pub_ns, c->cmd_sent_ns);
            ADD(H_COMMAND_TO_SIM, c->cmd_pub_ns, s->cmd_ns);
            ADD(H_TELEMETRY_PUBLISH, c->cmd_sent_ns, c->tm_sent_ns);
            if (kernel) {
                ADD(H_SENSOR_TO_KERNEL, s->pub_ns, c->kernel_ns);
                ADD(H_SENSOR_KERNEL_TO_HANDLER, c->kernel_ns, c->recv_ns);
                ADD(H_COMMAND_TO_KERNEL, c->cmd_pub_ns, s->cmd_kernel_ns);
            }
        }
#undef ADD
    }
    fputc('{', f);
    for (int h = 0; h < NHOPS; h++) stat_json(f, hop_names[h], v + (int64_t)h * nsim, cnt[h], h == 0);
    fputc('}', f);
    free(v);
    free(idx);
}
