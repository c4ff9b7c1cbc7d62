/* The 100 Hz controller tick: sensors in, joint position targets + status out.
 *
 * One ctl_step() per 10 ms sensor frame (docs/controller.md §1), as named stages:
 *   check frame  sequence number, NaN/Inf, physical ranges, mode request (ctl.c)
 *   estimate     ZMP, PoG, dead zone, contact force, detection (estimator.h)
 *   sequence     nominal sole targets, support, whether a pulse may start (sequencer.h)
 *   admit        R13 touchdown abort, R15 feed end, may a pulse start (admit.h)
 *   modulate     pulse state machine, one CPG per axis; output forced to 0 when
 *                cpg_enabled is false: the paper's "without CPG" baseline (modulator.h)
 *   guard        R14 capturability guard of the double-support output (admit.h)
 *   pose         eq. 11 pelvis shift + leg IK, or eq. 12 support hip, stance arms/head,
 *                safe start, every target finite and within the joint limits (ctl.c)
 *   publish      command and telemetry (ctl.c)
 * A bad sensor frame or a repeated/backward sequence number holds the last good command
 * (before any good frame: the neutral stance targets) and returns the error status.
 * No heap, no globals: params const, state the caller's. */
#ifndef FIRMWARE_CTL_H
#define FIRMWARE_CTL_H

#include <stdbool.h>
#include <stdint.h>

#include "admit.h"
#include "cpg.h"
#include "ctl_io.h"
#include "estimator.h"
#include "kin.h"
#include "modulator.h"
#include "sequencer.h"

/* Physical-range limits of a sensor frame (beyond them: CTL_ERR_SENSOR_RANGE). */
typedef struct {
    float fsr_min_n;        /* 0 N (an FSR cannot pull)                              */
    float fsr_max_n;        /* 500 N: physically impossible for one sensor of a 5.3 kg
                               robot (~10 m g); the spec range 0-25 N is a measuring
                               range, and an ideal simulated sensor exceeds it at a
                               landing (docs/controller.md §7)                       */
    float acc_max_m_s2;     /* 196.2 m/s^2 = 20 g per axis                           */
    float gyro_max_rad_s;   /* 20 rad/s per axis                                     */
    float joint_margin_rad; /* 0.2 rad beyond the joint limits                       */
    float angle_max_rad;    /* |torso roll|, |pitch| <= pi                           */
} ctl_safety_t;

typedef struct {
    est_params_t est;       /* contact-force estimator (eqs. 13-14)                  */
    mod_params_t mod;       /* pulse state machine and eqs. 11-12 gains              */
    seq_params_t seq;       /* posture sequencer                                     */
    ctl_safety_t safe;      /* sensor range checks                                   */
    bool pog_commanded;     /* false: PoG from the measured joints (default);
                               true: from the previous tick's command                */
    bool cpg_enabled;       /* false: CPG output forced to 0 ("without CPG")         */
    admit_params_t admit;   /* R13, R15 push admission, R14 guard (admit.h)          */
    cpg_params_t cpg;       /* CPG_PARAMS_DESIGNED (cpg_params.h)                    */
    kin_params_t kin;       /* kin_params_default()                                  */
    float stance_rad[NAO_JOINT_COUNT]; /* head/arm targets (leg entries unused)      */
} ctl_params_t;

typedef struct {
    est_state_t est;
    mod_state_t mod;
    seq_state_t seq;
    bool have_seq;                      /* a frame has set the sequence base          */
    uint32_t last_seq;
    uint8_t request;                    /* last valid mode request                    */
    float free_pulse_peak;              /* of p->cpg at CTL_TICK_S over 5 s           */
    float hold_rad[NAO_JOINT_COUNT];    /* last command (the held posture)            */
    ctl_telemetry_t tel;                /* last telemetry                             */
    uint32_t ticks;                     /* good ticks run                             */
    admit_state_t admit;                /* R14 guard (admit.h)                        */
} ctl_state_t;

/* The paper's values (docs/sources.md §9.4) and the design rules' defaults (docs/controller.md). */
void ctl_params_default(ctl_params_t *p);

/* CTL_ERR_PARAMS if any parameter is invalid (the state is then unusable). */
ctl_status_t ctl_init(const ctl_params_t *p, ctl_state_t *s);

/* One 10 ms tick. tel may be NULL. The command is always finite and within limits. */
ctl_status_t ctl_step(const ctl_params_t *p, ctl_state_t *s, const ctl_sensors_t *in,
                      ctl_command_t *out, ctl_telemetry_t *tel);

/* Named scalar parameters for host overrides ("cpg.kx_m", "est.feed_limit_n", ...).
 * Booleans: value != 0; integers: value rounded, must be in range. Returns 0 if the name
 * is known and the value fits its type, -1 for an unknown name, -2 for a bad value. */
int ctl_params_set(ctl_params_t *p, const char *name, float value);
/* Reads a named parameter into *value; 0 if known, -1 otherwise. */
int ctl_params_get(const ctl_params_t *p, const char *name, float *value);
unsigned ctl_param_count(void);
/* Name of parameter i, or NULL for i >= ctl_param_count(). */
const char *ctl_param_name(unsigned i);

#endif /* FIRMWARE_CTL_H */
