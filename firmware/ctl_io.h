/* Controller tick interface: what goes into ctl_step() every tick (CTL_TICK_US, 10 ms by
 * default) and what comes out.
 *
 * These structs are the contract between the firmware, the LCM adapter (sil/) and the
 * tests. Frames: torso frame, x forward, y left, z up; "ground" frame: origin at the
 * midpoint between the two ankle-roll axes projected on the floor, axes parallel to the
 * torso's x/y after removing its yaw (see docs/architecture.md). SI units everywhere. */
#ifndef FIRMWARE_CTL_IO_H
#define FIRMWARE_CTL_IO_H

#include <stdint.h>

#include "nao_joints.h"

/* The controller tick: the one constant every part uses (firmware, bench, model). The
 * others are derived from CTL_TICK_US: CTL_TICK_S here, the bench's and the model's
 * double-precision ticks as (double)CTL_TICK_US / 1e6 (the double nearest 0.01 s, which
 * (double)CTL_TICK_S is not).
 * A build choice: 10000 (100 Hz, the paper's) by default; `make CTL_TICK_US=12000` builds
 * everything at NAO V6 LoLA's 12 ms (83.3 Hz) into build/t12/ with -DCTL_TICK_US=12000u and
 * the CPG parameters designed for that step (cpg_params_tick.h). Every time constant of the
 * controller is a parameter in seconds, turned into ticks at ctl_init. */
#ifndef CTL_TICK_US
#define CTL_TICK_US 10000u
#endif
#define CTL_TICK_S ((float)CTL_TICK_US / 1e6f) /* 0.01f / 0.012f: a correctly rounded quotient */

/* Support mode the robot is asked to be in. The posture sequencer moves between them. */
typedef enum {
    CTL_MODE_DOUBLE = 0,    /* both feet on the ground, the paper's stance */
    CTL_MODE_LEFT_SUPPORT,  /* stand on the left foot (right foot lifted)   */
    CTL_MODE_RIGHT_SUPPORT, /* stand on the right foot (left foot lifted)   */
    CTL_MODE_COUNT
} ctl_mode_t;

/* Status of one tick. Non-zero values are errors; the command is still finite and safe. */
typedef enum {
    CTL_OK = 0,
    CTL_ERR_PARAMS,        /* params struct invalid (ctl_init)                         */
    CTL_ERR_SENSOR_NONFINITE, /* NaN or Inf in the sensor frame: posture held        */
    CTL_ERR_SENSOR_RANGE,  /* a sensor outside its physical range: posture held        */
    CTL_ERR_SEQ_SKIP,      /* sequence number jumped forward (tick(s) lost)            */
    CTL_ERR_SEQ_REPEAT,    /* sequence number repeated or went backwards               */
    CTL_ERR_MODE,          /* unknown mode request                                     */
    CTL_ERR_IK_UNREACHABLE /* a leg target was out of reach: closest posture commanded */
} ctl_status_t;

typedef struct {
    uint32_t seq;                          /* sensor frame number, +1 per tick           */
    float joint_rad[NAO_JOINT_COUNT];      /* measured joint angles, nao_joint_t order    */
    float fsr_n[NAO_FSR_COUNT];            /* foot sensor normal forces, N, >= 0          */
    float acc_m_s2[3];                     /* torso accelerometer, specific force, torso
                                              frame: (0, 0, +9.81) upright at rest        */
    float gyro_rad_s[3];                   /* torso angular rate, torso frame             */
    float torso_angle_rad[2];              /* IMU fused roll (AngleX), pitch (AngleY)     */
    uint8_t mode_request;                  /* ctl_mode_t                                  */
} ctl_sensors_t;

typedef struct {
    uint32_t seq;                          /* = the sensor seq this answers               */
    float joint_target_rad[NAO_JOINT_COUNT]; /* position targets; R HYP = L HYP           */
    int32_t status;                        /* ctl_status_t                                */
} ctl_command_t;

#define CTL_AXES 2 /* x (sagittal), y (lateral) */

/* Telemetry for logging; ground frame, m / N / unitless CPG quantities. */
typedef struct {
    float zmp_m[CTL_AXES];         /* filtered ZMP (centre of pressure of the 8 FSRs)     */
    float pog_m[CTL_AXES];         /* projection of the model CoM on the ground           */
    float dead_zone_m[CTL_AXES];   /* half-width of the eq. 14 dead zone                  */
    float contact_force_raw_n[CTL_AXES]; /* eq. 13 before dead zone and saturation:
                                       m g (ZMP - PoG) / h                                */
    float contact_force_n[CTL_AXES]; /* eq. 13 after dead zone and saturation             */
    float feed[CTL_AXES];          /* feed2 = -feed1 applied to each axis' CPG            */
    float cpg_state[CTL_AXES][4];  /* (u1, v1, u2, v2) of each axis' CPG                  */
    float cpg_out[CTL_AXES];       /* normalised CPG output y / free-pulse peak           */
    float pelvis_shift_m[CTL_AXES];/* commanded pelvis shift (double support)             */
    float hip_offset_rad[CTL_AXES];/* commanded support hip pitch, roll offsets (single)  */
    float com_m[3];                /* model CoM, ground frame                             */
    uint8_t pulse_phase[CTL_AXES]; /* modulator state per axis (see modulator.h)          */
    uint8_t posture_phase;         /* sequencer state (see sequencer.h)                   */
    uint8_t support;               /* ctl_mode_t actually in force                        */
} ctl_telemetry_t;

#endif /* FIRMWARE_CTL_IO_H */
