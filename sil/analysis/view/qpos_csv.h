/* qpos_csv: a SIL run's qpos.csv in memory, and the push arrow, for the programs that show
 * a run with MuJoCo's renderer (sil/analysis/view/video.c, sil/analysis/view/replay_view.c).
 *
 * qpos.csv (written by sil-sim): a header row "t_s,<qpos names>", then one row per control
 * tick, t_s increasing, 1 + nq finite numbers. */
#ifndef SIL_QPOS_CSV_H
#define SIL_QPOS_CSV_H

#include <stddef.h>

#include <mujoco/mujoco.h>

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

/* Append a red arrow from site `site` along the world force f_n (N) to the scene, of length
 * base_m + m_per_n * |f| (so that a small push still shows outside the body); nothing for a
 * zero force or a full scene. The tail marks the point of application, as in the report's
 * snapshot strips (render.c). */
void qpos_csv_push_arrow(const mjData *d, mjvScene *scn, int site, const double f_n[3],
                         double base_m, double m_per_n);

#endif
