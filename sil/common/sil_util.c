#define _POSIX_C_SOURCE 200809L
#include "sil_util.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

int sil_afile_open(sil_afile_t *a, const char *dir, const char *name, char *err, size_t errlen)
{
    int n = snprintf(a->path, sizeof a->path, "%s/%s", dir, name);
    a->f = NULL;
    if (n < 0 || (size_t)n >= sizeof a->path) {
        snprintf(err, errlen, "%s/%s: path too long", dir, name);
        return 1;
    }
    snprintf(a->tmp, sizeof a->tmp, "%s.tmp", a->path);
    a->f = fopen(a->tmp, "w");
    if (!a->f) {
        snprintf(err, errlen, "%s: cannot create: %s", a->tmp, strerror(errno));
        return 1;
    }
    return 0;
}

int sil_afile_commit(sil_afile_t *a, char *err, size_t errlen)
{
    int bad = ferror(a->f);
    if (fclose(a->f) != 0) bad = 1;
    a->f = NULL;
    if (bad) {
        snprintf(err, errlen, "%s: write error", a->tmp);
        unlink(a->tmp);
        return 1;
    }
    if (rename(a->tmp, a->path) != 0) {
        snprintf(err, errlen, "%s: cannot rename to %s: %s", a->tmp, a->path, strerror(errno));
        unlink(a->tmp);
        return 1;
    }
    return 0;
}

void sil_afile_abort(sil_afile_t *a)
{
    if (a->f) fclose(a->f);
    a->f = NULL;
    unlink(a->tmp);
}

int sil_mkdirs(const char *path)
{
    char buf[512];
    size_t n = strlen(path);
    if (n == 0 || n >= sizeof buf) return 1;
    memcpy(buf, path, n + 1);
    for (size_t i = 1; i <= n; i++) {
        if (buf[i] == '/' || buf[i] == '\0') {
            char c = buf[i];
            buf[i] = '\0';
            if (mkdir(buf, 0777) != 0 && errno != EEXIST) return 1;
            buf[i] = c;
        }
    }
    return 0;
}

void sil_json_str(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\') fprintf(f, "\\%c", c);
        else if (c == '\n') fputs("\\n", f);
        else if (c < 0x20) fprintf(f, "\\u%04x", c);
        else fputc(c, f);
    }
    fputc('"', f);
}

void sil_json_num(FILE *f, double v)
{
    if (isfinite(v)) fprintf(f, "%.9g", v);
    else fputs("null", f);
}

int64_t sil_now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

int64_t sil_cpu_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

int64_t sil_proc_cpu_ns(int pid)
{
    char path[64], buf[1024];
    FILE *f;
    size_t k;
    char *p;
    unsigned long ut = 0, stt = 0;
    if (pid <= 0) return 0;
    snprintf(path, sizeof path, "/proc/%d/stat", pid);
    f = fopen(path, "r");
    if (!f) return 0;
    k = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[k] = '\0';
    p = strrchr(buf, ')'); /* fields after the command name: state is field 3 */
    if (!p || sscanf(p + 2, "%*c %*d %*d %*d %*d %*d %*u %*u %*u %*u %*u %lu %lu", &ut, &stt) != 2)
        return 0;
    return (int64_t)((double)(ut + stt) * 1e9 / (double)sysconf(_SC_CLK_TCK));
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

void sil_sort_doubles(double *v, size_t n)
{
    qsort(v, n, sizeof *v, cmp_double);
}

double sil_quantile(const double *sorted, size_t n, double q)
{
    size_t i;
    if (n == 0) return NAN;
    i = (size_t)floor(q * (double)(n - 1) + 0.5);
    return sorted[i < n ? i : n - 1];
}

uint64_t sil_fnv1a(const void *data, size_t n, uint64_t h)
{
    const unsigned char *p = data;
    for (size_t i = 0; i < n; i++) {
        h ^= p[i];
        h *= 0x100000001b3ull;
    }
    return h;
}

int sil_netns_check(const char *url, char *err, size_t errlen)
{
    char line[256];
    FILE *f;
    int n = 0;
    if (strncmp(url, "udpm://", 7) != 0) return 0;
    f = fopen("/proc/net/dev", "r");
    if (!f) {
        snprintf(err, errlen, "cannot read /proc/net/dev to check the network namespace");
        return 1;
    }
    while (fgets(line, sizeof line, f)) {
        char name[64];
        if (++n <= 2) continue; /* two header lines */
        if (sscanf(line, " %63[^:]:", name) != 1) continue;
        if (strcmp(name, "lo") != 0) {
            snprintf(err, errlen, "refusing LCM multicast (%s) with network interface '%s' present: "
                     "run inside a private network namespace, as sil/analysis/sil-run does (docs/sil.md)",
                     url, name);
            fclose(f);
            return 1;
        }
    }
    fclose(f);
    return 0;
}
