/* qpos_csv: see qpos_csv.h. */
#define _POSIX_C_SOURCE 200809L

#include "qpos_csv.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int fail(qpos_csv_t *log, FILE *f, char *line, char *err, size_t err_len, const char *path,
                int line_no, const char *what)
{
    if (line_no > 0) {
        /* "what" may continue the location (", column C: ..."): "FILE: line L, column C: ..." */
        snprintf(err, err_len, "%s: line %d%s%s", path, line_no, what[0] == ',' ? "" : ": ", what);
    } else {
        snprintf(err, err_len, "%s: %s", path, what);
    }
    free(line);
    if (f != NULL) {
        fclose(f);
    }
    free(log->data);
    log->data = NULL;
    log->n_rows = 0;
    return -1;
}

/* Row line into row (n_cols numbers, comma-separated). Returns 0, or -1 with the reason in
 * msg (", column C: ..." continues the line's location). */
static int parse_row(const char *line, double *row, int n_cols, char *msg, size_t msg_len)
{
    const char *p = line;
    for (int c = 0; c < n_cols; c++) {
        char *end = NULL;
        errno = 0;
        double v = strtod(p, &end);
        if (end == p || errno != 0 || !isfinite(v)) {
            snprintf(msg, msg_len, ", column %d: not a finite number", c + 1);
            return -1;
        }
        row[c] = v;
        p = end;
        if (c + 1 < n_cols) {
            if (*p != ',') {
                snprintf(msg, msg_len, ", column %d: too few fields (%d wanted)", c + 1, n_cols);
                return -1;
            }
            p++;
        }
    }
    while (*p == ' ' || *p == '\r' || *p == '\n') {
        p++;
    }
    if (*p != '\0') {
        snprintf(msg, msg_len, "too many fields");
        return -1;
    }
    return 0;
}

int qpos_csv_load(const char *path, int nq, qpos_csv_t *log, char *err, size_t err_len)
{
    char msg[160];
    log->data = NULL;
    log->n_rows = 0;
    log->n_cols = 1 + nq;
    FILE *f = fopen(path, "r");
    if (f == NULL) {
        return fail(log, NULL, NULL, err, err_len, path, 0, strerror(errno));
    }
    char *line = NULL;
    size_t cap = 0;
    ssize_t len = getline(&line, &cap, f);
    if (len <= 0) {
        return fail(log, f, line, err, err_len, path, 0, "empty file (no header row)");
    }
    int header_cols = 1;
    for (ssize_t i = 0; i < len; i++) {
        header_cols += (line[i] == ',');
    }
    if (header_cols != log->n_cols) {
        snprintf(msg, sizeof msg, "header has %d columns, the model needs 1 + nq = %d", header_cols,
                 log->n_cols);
        return fail(log, f, line, err, err_len, path, 1, msg);
    }
    size_t cap_rows = 1024;
    log->data = malloc(cap_rows * (size_t)log->n_cols * sizeof(double));
    if (log->data == NULL) {
        return fail(log, f, line, err, err_len, path, 0, "out of memory");
    }
    int line_no = 1;
    while ((len = getline(&line, &cap, f)) > 0) {
        line_no++;
        if (len == 1 && line[0] == '\n') {
            continue;
        }
        if ((size_t)log->n_rows == cap_rows) {
            cap_rows *= 2;
            double *grown = realloc(log->data, cap_rows * (size_t)log->n_cols * sizeof(double));
            if (grown == NULL) {
                return fail(log, f, line, err, err_len, path, line_no, "out of memory");
            }
            log->data = grown;
        }
        double *row = log->data + (size_t)log->n_rows * (size_t)log->n_cols;
        if (parse_row(line, row, log->n_cols, msg, sizeof msg) != 0) {
            return fail(log, f, line, err, err_len, path, line_no, msg);
        }
        if (log->n_rows > 0 && !(row[0] > row[-log->n_cols])) {
            return fail(log, f, line, err, err_len, path, line_no, "t_s does not increase");
        }
        log->n_rows++;
    }
    free(line);
    fclose(f);
    if (log->n_rows == 0) {
        return fail(log, NULL, NULL, err, err_len, path, 0, "no data rows");
    }
    return 0;
}

void qpos_csv_free(qpos_csv_t *log)
{
    free(log->data);
    log->data = NULL;
    log->n_rows = 0;
}

const double *qpos_csv_row(const qpos_csv_t *log, int r)
{
    return log->data + (size_t)r * (size_t)log->n_cols;
}

int qpos_csv_nearest(const qpos_csv_t *log, double t_s)
{
    const int n = log->n_rows;
    const double t0 = qpos_csv_row(log, 0)[0];
    const double t1 = qpos_csv_row(log, n - 1)[0];
    const double tick = n > 1 ? (t1 - t0) / (double)(n - 1) : 0.0;
    if (!(t_s >= t0 - tick && t_s <= t1 + tick)) {
        return -1;
    }
    int lo = 0, hi = n - 1; /* first row with t >= t_s, by bisection */
    while (lo < hi) {
        const int mid = lo + (hi - lo) / 2;
        if (qpos_csv_row(log, mid)[0] < t_s) {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    if (lo > 0 && fabs(qpos_csv_row(log, lo - 1)[0] - t_s) <= fabs(qpos_csv_row(log, lo)[0] - t_s)) {
        lo--;
    }
    return lo;
}
