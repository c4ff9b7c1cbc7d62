/* qpos_csv: a SIL run's qpos.csv in memory, for the programs that show a run with MuJoCo's
 * renderer (render.c, video.c, replay_view.c in sil/analysis/view/).
 *
 * qpos.csv (written by sil-sim): a header row "t_s,<qpos names>", then one row per control
 * tick, t_s increasing, 1 + nq finite numbers. */
#ifndef SIL_QPOS_CSV_H
#define SIL_QPOS_CSV_H

#include <stddef.h>

typedef struct {
    int n_rows;
    int n_cols;   /* 1 + nq */
    double *data; /* n_rows x n_cols, row-major; column 0 is t_s */
} qpos_csv_t;

/* Load path for a model with nq coordinates. Returns 0, or -1 with a message naming the file
 * (and line) in err; on failure nothing is left allocated. */
int qpos_csv_load(const char *path, int nq, qpos_csv_t *log, char *err, size_t err_len);
void qpos_csv_free(qpos_csv_t *log);

/* Row r: t_s, then the nq qpos values. */
const double *qpos_csv_row(const qpos_csv_t *log, int r);

/* Index of the row nearest to t_s, or -1 if t_s lies outside the log by more than one row
 * interval. */
int qpos_csv_nearest(const qpos_csv_t *log, double t_s);

#endif
