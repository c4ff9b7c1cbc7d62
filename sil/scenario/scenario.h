/* SIL scenario files (sil/scenarios/NAME.ini): format in docs/sil.md. Parsed with Debian's
 * libinih; every error names file:line (or the --set argument) and maps to exit status 2. */
#ifndef SIL_SCENARIO_H
#define SIL_SCENARIO_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "ctl_io.h"
#include "nao_plant.h"

#define SIL_MAX_PUSHES    4   /* [push] plus up to three [push.LABEL] sections      */
#define SIL_MAX_OVERRIDES 32  /* [controller] entries (= sil config_t MAX_OVERRIDES) */
#define SIL_NAME_LEN      48  /* names (= sil config_t NAME_LEN, NUL included)       */
#define SIL_TEXT_LEN      256
#define SIL_ERR_LEN       768
#define SIL_SCENARIO_TICK_S ((double)CTL_TICK_US / 1e6) /* the bench's tick: the controller's (ctl_io.h) */

typedef enum { SIL_SUPPORT_DOUBLE = 0, SIL_SUPPORT_LEFT = 1, SIL_SUPPORT_RIGHT = 2 } sil_support_t;
typedef enum { SIL_AT_NONE = 0, SIL_AT_SITE, SIL_AT_BODY, SIL_AT_POINT } sil_push_at_t;
typedef enum {
    SIL_NAN_NONE = 0, SIL_NAN_JOINT, SIL_NAN_FSR, SIL_NAN_ACC, SIL_NAN_GYRO, SIL_NAN_ANGLE
} sil_nan_field_t;

#define SIL_MAX_LATENCY_TICKS 10 /* [faults] sensor_latency_ticks: at most 0.1 s */

typedef enum { SIL_FSR_OK = 0, SIL_FSR_DEAD, SIL_FSR_STUCK } sil_fsr_fault_t;

/* [faults] (docs/sil.md "Faults"): applied by the simulator node; the defaults are no fault. */
typedef struct {
    int sensor_latency_ticks;       /* the controller gets the sensor frame of k - n ticks  */
    double command_loss_rate;       /* probability that a tick's command never reaches the
                                       servos (they keep the previous targets)             */
    uint64_t command_loss_seed;     /* its RNG's seed (not the noise's)                    */
    sil_fsr_fault_t fsr;            /* one FSR cell: ok, dead (0 N) or stuck (stuck_n)     */
    int fsr_foot;                   /* nao_side_t of that cell                              */
    int fsr_cell;                   /* 0..3: front-left, front-right, rear-left, rear-right */
    double fsr_stuck_n;             /* what a stuck cell reads, N                           */
    double acc_bias_m_s2[3];        /* added to the accelerometer, IMU frame               */
    double gyro_bias_rad_s[3];      /* added to the gyro, IMU frame                        */
    double torso_angle_bias_rad[2]; /* added to the torso roll and pitch                   */
    double mass_scale;              /* multiplies mass and inertia (of mass_body or all)   */
    char mass_body[SIL_NAME_LEN];   /* "" = every body                                     */
    int mass_body_line;             /* where mass_body was given (-1: --set)               */
    double floor_friction;          /* sliding friction of floor contacts (<0: the model's) */
} sil_faults_t;

typedef struct {
    char section[SIL_NAME_LEN]; /* "push" or "push.LABEL"                               */
    int line;                   /* line of the section header (0: created by --set)     */
    double force_n[3];          /* push force, N, world frame                           */
    sil_push_at_t at;           /* where it is applied                                  */
    char site[SIL_NAME_LEN];    /* SIL_AT_SITE: site name                               */
    char body[SIL_NAME_LEN];    /* SIL_AT_BODY: body (at its CoM); SIL_AT_POINT: body the
                                   point is attached to (default "torso")               */
    double point_m[3];          /* SIL_AT_POINT: world point (at start_s, or fixed), m  */
    int site_line, body_line;   /* where site / body were given, for model look-up errors */
    double start_s;             /* push start, s of simulation time                     */
    double duration_s;          /* total duration including ramps, s                    */
    double ramp_s;              /* linear ramp up and down, s (0: a step)               */
    bool point_fixed;           /* SIL_AT_POINT: the point stays fixed in the world (the
                                   lever arm follows the body, as ODE's dBodyAddForceAtPos
                                   each step); off: it moves with the body from start_s   */
    uint32_t seen;              /* bit per key: given (duplicate detection, required)   */
} sil_push_t;

typedef struct {
    char file[SIL_TEXT_LEN];        /* scenario path as given                          */
    char name[SIL_NAME_LEN];        /* [scenario] name; default: file basename          */
    char description[SIL_TEXT_LEN];
    double duration_s;              /* simulated time, s                                */
    sil_support_t support;          /* [support] mode                                   */
    double support_request_s;       /* when the mode request changes from double, s     */
    bool cpg_enabled;               /* [cpg] enabled                                    */
    int n_push;
    sil_push_t push[SIL_MAX_PUSHES];
    bool noise_enabled;             /* [noise]: Gaussian, per channel sigma             */
    uint64_t noise_seed;
    double noise_joint_rad, noise_fsr_n, noise_acc_m_s2, noise_gyro_rad_s, noise_angle_rad;
    int n_override;                 /* [controller] name = value                        */
    char override_name[SIL_MAX_OVERRIDES][SIL_NAME_LEN];
    float override_value[SIL_MAX_OVERRIDES];
    int override_line[SIL_MAX_OVERRIDES];
    double timeout_s;               /* [bench] lockstep answer timeout, wall s          */
    double fall_tilt_rad;           /* torso tilt from upright that counts as a fall    */
    double fall_com_z_m;            /* CoM height below which the robot has fallen      */
    double touchdown_n;             /* swing foot contact force that counts as touchdown */
    double liftoff_n;               /* below this for 0.1 s the swing foot has lifted off */
    bool stop_on_fall;
    bool one_hip_yaw_pitch;         /* [bench] RHipYawPitch senses LHipYawPitch (one encoder: NAO V6, LoLA) */
    nao_plant_t plant;              /* [model]: the simulated robot's plant (docs/model.md) */
    double nan_s;                   /* [inject] time of the one frame given a NaN (<0: none) */
    sil_nan_field_t nan_field;
    double garbage_s;               /* [inject] tick at which malformed messages are sent on
                                       SIL_SENSOR and SIL_CONFIG besides the frame (<0: none) */
    sil_faults_t faults;            /* [faults]                                         */
    /* bookkeeping of the parse */
    uint32_t seen[8];               /* per section, bit per key                         */
    int section_line[8];            /* header line of each fixed section (0: absent)     */
    int controller_line;            /* header line of [controller]                      */
    int n_lines;                    /* lines in the file                                */
} sil_scenario_t;

/* Defaults, then parse path. Returns 0, or 2 with a "file:line: ..." message in err. */
int sil_scenario_load(sil_scenario_t *sc, const char *path, char *err, size_t errlen);
/* Parse from a string (tests); label stands for the file name in messages. */
int sil_scenario_load_string(sil_scenario_t *sc, const char *label, const char *text,
                             char *err, size_t errlen);
/* Apply one "section.key=value" override (after load, before finish). 0 or 2. */
int sil_scenario_set(sil_scenario_t *sc, const char *assignment, char *err, size_t errlen);
/* Apply n overrides in order; a key given twice is an error (as a key repeated in a file
 * is), naming both. 0 or 2. */
int sil_scenario_sets(sil_scenario_t *sc, const char *const *assignments, int n, char *err,
                      size_t errlen);
/* Check required keys and consistency (and the controller parameters with ctl_init).
 * 0 or 2. */
int sil_scenario_finish(sil_scenario_t *sc, char *err, size_t errlen);

/* The scenario as a JSON object (the run's scenario echo; also hashed into the run id). */
void sil_scenario_json(const sil_scenario_t *sc, FILE *f);
uint64_t sil_scenario_hash(const sil_scenario_t *sc);

const char *sil_support_name(sil_support_t s);

/* The override that alone makes ctl_init reject the parameters (all others applied), or -1. */
int sil_scenario_rejected_override(const sil_scenario_t *sc);

/* True if any [faults] setting differs from "no fault" (the run.json echo and the run id of a
 * run without faults do not mention them). */
bool sil_faults_active(const sil_faults_t *f);

/* The tick of time t_s: round(t_s / SIL_SCENARIO_TICK_S) (one rule for pushes, the support
 * request, the NaN and garbage frames, the run's length). */
int64_t sil_ticks_of(double t_s);
/* A push is held on ticks k0 <= k < k1: its start and end rounded to ticks. */
void sil_push_ticks(const sil_push_t *p, int64_t *k0, int64_t *k1);

#endif /* SIL_SCENARIO_H */
