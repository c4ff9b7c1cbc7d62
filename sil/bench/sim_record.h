/* The run record's per-tick files (docs/sil.md "Outputs"): ticks.csv, one row per tick in
 * the columns below, and qpos.csv, the model's generalized coordinates per tick. A tick's row
 * is filled as the tick goes (the true state, then the controller's telemetry) and written
 * while the next round trip is in flight (sim_rows_write). run.json: sim_record.c too. */
#ifndef SIM_RECORD_H
#define SIM_RECORD_H

#include <stdbool.h>
#include <stdint.h>

#include "nao_sim.h"
#include "sil_msg.h"
#include "sil_util.h"

/* Per-tick CSV columns, in file order (docs/sil.md describes each). */
#define TICK_COLUMNS(X) \
    X(t_s) X(seq) X(status) X(push_fx_n) X(push_fy_n) X(push_fz_n) \
    X(torso_roll_rad) X(torso_pitch_rad) X(com_x_m) X(com_y_m) X(com_z_m) X(cop_x_m) X(cop_y_m) \
    X(lfoot_fz_n) X(rfoot_fz_n) X(lfoot_z_m) X(rfoot_z_m) \
    X(zmp_x_m) X(zmp_y_m) X(pog_x_m) X(pog_y_m) X(dz_x_m) X(dz_y_m) X(fc_raw_x_n) X(fc_raw_y_n) X(fc_x_n) X(fc_y_n) \
    X(feed_x) X(feed_y) X(cpg_x) X(cpg_y) X(pelvis_dx_m) X(pelvis_dy_m) \
    X(hip_dpitch_rad) X(hip_droll_rad) X(pulse_phase_x) X(pulse_phase_y) X(posture_phase) \
    X(support) \
    X(mode_request) X(torso_yaw_rad) X(torso_tilt_rad) X(contact_fz_n) \
    X(lfoot_x_m) X(lfoot_y_m) X(rfoot_x_m) X(rfoot_y_m) \
    X(imu_roll_rad) X(imu_pitch_rad) X(ctl_com_x_m) X(ctl_com_y_m) X(ctl_com_z_m)
#define COL_ENUM(n) COL_##n,
enum { TICK_COLUMNS(COL_ENUM) NCOLS };

typedef struct {
    sil_afile_t ticks, qpos;            /* written to .tmp, renamed on commit             */
    double row[NCOLS];                  /* the pending tick's ticks.csv row               */
    double *qpos_row;                   /* its nq values                                  */
    int nq;
    bool pending;                       /* a row waits to be written                      */
} sim_rows_t;

/* ticks.csv and qpos.csv in dir (temporary files), with their headers and 1 MiB buffers.
   Returns 0, or 2 with a one-line message on stderr (nothing left behind). */
int sim_rows_open(sim_rows_t *w, const mjModel *m, const char *dir);
/* The tick's true state at t_k (after the command and pushes are applied) into the row. */
void sim_rows_state(sim_rows_t *w, const nao_sim_t *sim, int64_t k, int32_t status, int mode,
                    const double push_n[3], const double imu_angle_rad[2]);
/* The controller's telemetry answering the tick into the row; the row is then complete. */
void sim_rows_telemetry(sim_rows_t *w, const sil_telemetry_t *tm);
/* Format and write the pending row (if any) to both files (buffered: no flush per tick). */
void sim_rows_write(sim_rows_t *w);

#endif
