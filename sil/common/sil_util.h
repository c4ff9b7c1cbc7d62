/* Small host helpers of the SIL bench: atomic output files, JSON strings, monotonic clock. */
#ifndef SIL_SIL_UTIL_H
#define SIL_SIL_UTIL_H

#include <stdint.h>
#include <stdio.h>

/* A file written to "<path>.tmp" and renamed over <path> only on sil_afile_commit(), so a
 * reader never sees it half-written. */
typedef struct {
    FILE *f;
    char path[512];
    char tmp[520];
} sil_afile_t;

int sil_afile_open(sil_afile_t *a, const char *dir, const char *name, char *err, size_t errlen);
/* Flush, fsync-free close and rename; returns 0 on success. */
int sil_afile_commit(sil_afile_t *a, char *err, size_t errlen);
/* Close and remove the temporary file (error paths). */
void sil_afile_abort(sil_afile_t *a);

/* mkdir -p; returns 0 on success. */
int sil_mkdirs(const char *path);

/* Write s as a JSON string literal (quotes included). */
void sil_json_str(FILE *f, const char *s);
/* Write a double as JSON: %.9g, or null when not finite. */
void sil_json_num(FILE *f, double v);

/* CLOCK_MONOTONIC in ns. Only for the real-time-factor measurement. */
int64_t sil_now_ns(void);

/* For a udpm:// URL: 0 if this process's network namespace has no interface but "lo"
 * (so multicast cannot leave the machine), else 1 with a message naming the interface.
 * Other URLs (memq://, file://) always pass. */
int sil_netns_check(const char *url, char *err, size_t errlen);

/* CLOCK_PROCESS_CPUTIME_ID in ns: CPU time of the whole process (all threads). */
int64_t sil_cpu_ns(void);

/* CPU time (user + system) of process pid so far, ns, from /proc; 0 if unknown. */
int64_t sil_proc_cpu_ns(int pid);

/* Sort v ascending in place; the q-quantile (0..1) of a sorted array, nearest rank (NaN when
   empty): the latency figures of sil-pil and sil-lola. */
void sil_sort_doubles(double *v, size_t n);
double sil_quantile(const double *sorted, size_t n, double q);

/* FNV-1a 64-bit hash. */
uint64_t sil_fnv1a(const void *data, size_t n, uint64_t h);
#define SIL_FNV_OFFSET 0xcbf29ce484222325ull

#endif /* SIL_SIL_UTIL_H */
