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
        const char *p = line;
        for (int c = 0; c < log->n_cols; c++) {
            char *end = NULL;
            errno = 0;
            double v = strtod(p, &end);
            if (end == p || errno != 0 || !isfinite(v)) {
                snprintf(msg, sizeof msg, ", column %d: not a finite number", c + 1);
                return fail(log, f, line, err, err_len, path, line_no, msg);
            }
            row[c] = v;
            p = end;
            if (c + 1 < log->n_cols) {
                if (*p != ',') {
                    snprintf(msg, sizeof msg, ", column %d: too few fields (%d wanted)", c + 1,
                             log->n_cols);
                    return fail(log, f, line, err, err_len, path, line_no, msg);
                }
                p++;
            }
        }
        while (*p == ' ' || *p == '\r' || *p == '\n') {
            p++;
        }
        if (*p != '\0') {
            return fail(log, f, line, err, err_len, path, line_no, "too many fields");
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

void qpos_csv_push_arrow(const mjData *d, mjvScene *scn, int site, const double f_n[3],
                         double base_m, double m_per_n)
{
    const double mag = sqrt(f_n[0] * f_n[0] + f_n[1] * f_n[1] + f_n[2] * f_n[2]);
    if (scn->ngeom >= scn->maxgeom || !(mag > 0.0)) {
        return;
    }
    const double len = base_m + m_per_n * mag;
    const mjtNum *p = d->site_xpos + 3 * site;
    const float rgba[4] = {0.9f, 0.1f, 0.1f, 1.0f};
    const mjtNum zero[3] = {0.0, 0.0, 0.0};
    mjvGeom *g = scn->geoms + scn->ngeom;
    mjv_initGeom(g, mjGEOM_ARROW, zero, p, NULL, rgba);
    mjv_makeConnector(g, mjGEOM_ARROW, 0.025, p[0], p[1], p[2], p[0] + len * f_n[0] / mag,
                      p[1] + len * f_n[1] / mag, p[2] + len * f_n[2] / mag);
    g->category = mjCAT_DECOR;
    scn->ngeom++;
}
