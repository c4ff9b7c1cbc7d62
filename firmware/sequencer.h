/* Posture sequencer: nominal sole targets (torso frame, torso upright) for the paper's
 * stance and the single-support transitions (docs/sources.md §9.4, §5).
 *
 *   SEQ_STAND_UP   from straight legs (hip-to-sole start_height_m = 248.09 mm, soles
 *                  under the hips) to hip stand_height_m = 230 mm above the soles and
 *                  soles at x = sole_x_m, over stand_s = 2 s (from the measured joints:
 *                  the safe start below)
 *   SEQ_DOUBLE     double support stance; CPG admitted after settle_s
 *   SEQ_SHIFT_OUT  pelvis (hip midpoint) moved shift_y_m = 50 mm toward the support foot
 *                  over shift_s = 1 s
 *   SEQ_LIFT       the other foot raised lift_m = 20 mm over lift_s = 1 s
 *   SEQ_SINGLE     single support; CPG admitted after settle_s
 *   SEQ_LOWER      the lifted foot lowered over lift_s
 *   SEQ_SHIFT_BACK pelvis back to the centre over shift_s, then SEQ_DOUBLE
 * Every transition uses the cubic smoothstep 3s^2 - 2s^3 of s = t / T (zero velocity at
 * both ends), or s itself with linear_ramps (the paper's Webots controller ramps linearly).
 *
 * Safe start: the stand-up's nominal trajectory starts from straight legs, but the robot may
 * be anywhere within its limits (crouching, sitting, arms down). At the first good frame the
 * controller captures the measured joints (seq_start_capture); from then on the command is
 * the nominal posture plus the start offset (measured - the nominal start posture, straight
 * legs) fading with a smoothstep
 * over max(stand_s, 3 max|offset| / start_speed_rad_s), and no joint's command moves faster
 * than start_speed_rad_s (seq_start_shape). SEQ_STAND_UP ends only once the offset has faded
 * and the command has caught up with the nominal stance. From the straight start the offset
 * is ~0 and the stance is reached at stand_s as before. A transition starts only when the modulator is at rest, and a request that
 * changes during a transition is served after it. Time is ticks * dt. */
#ifndef FIRMWARE_SEQUENCER_H
#define FIRMWARE_SEQUENCER_H

#include <stdbool.h>
#include <stdint.h>

#include "ctl_io.h"
#include "kin.h"

typedef enum {
    SEQ_STAND_UP = 0,
    SEQ_DOUBLE,
    SEQ_SHIFT_OUT,
    SEQ_LIFT,
    SEQ_SINGLE,
    SEQ_LOWER,
    SEQ_SHIFT_BACK,
    SEQ_PHASE_COUNT
} seq_phase_t;

typedef struct {
    float start_height_m; /* hip-to-sole height at start, 0.24809 (straight legs)        */
    float stand_height_m; /* stance hip-to-sole height, 0.230                            */
    float stand_s;        /* stand-up duration, 2.0 s                                    */
    float sole_x_m;       /* stance sole x in the torso frame, -0.020 (docs/sources.md §6.2/§8) */
    float sole_y_m;       /* |sole y| in the torso frame, 0.050                          */
    float shift_y_m;      /* pelvis shift toward the support foot, 0.050                 */
    float shift_s;        /* 1.0 s                                                       */
    float lift_m;         /* swing-foot lift, 0.020                                      */
    float lift_s;         /* 1.0 s                                                       */
    float settle_s;       /* wait after a transition before the CPG is admitted, 0.5 s   */
    float start_speed_rad_s; /* bound on each joint's commanded speed during the start,
                                1.5 rad/s (the nominal stand-up peaks at 0.64, the knee) */
    bool linear_ramps;    /* transitions linear in time (the reference simulator's), not
                             the smoothstep; false                                       */
} seq_params_t;

typedef struct {
    uint8_t phase;        /* seq_phase_t                                                 */
    uint8_t side;         /* support side of the single-support excursion (nao_side_t)   */
    uint32_t ticks;       /* ticks spent in the phase                                    */
    uint32_t stand_ticks, shift_ticks, lift_ticks, settle_ticks;
    bool started;         /* the start posture was captured (first good frame)           */
    bool start_done;      /* offset faded, command caught up, stance reached             */
    bool start_lag;       /* the speed bound held the command back on the last tick      */
    uint32_t start_ticks; /* ticks since the capture                                     */
    uint32_t blend_ticks; /* duration of the offset's fade                               */
    float start_offset_rad[NAO_JOINT_COUNT]; /* measured - nominal start posture after the
                             capture; before it, the caller may keep the nominal start
                             posture here (seq_init zeroes it) and pass it to the capture */
} seq_state_t;

typedef struct {
    kin_pose_t sole[NAO_SIDE_COUNT]; /* nominal sole targets, torso frame               */
    uint8_t support;                 /* ctl_mode_t in force (single once the lift starts) */
    bool admit;                      /* the CPG may start a pulse                       */
    float hip_height_m;              /* commanded hip-to-sole height (support sole)     */
    float pelvis_y_m;                /* commanded pelvis y offset (+ = toward +y)       */
} seq_out_t;

void seq_params_default(seq_params_t *p);
bool seq_params_valid(const seq_params_t *p, float dt_s);
void seq_init(const seq_params_t *p, float dt_s, seq_state_t *s);

/* One tick: request = ctl_mode_t (must be valid), mod_rest = modulator at rest. */
void seq_step(const seq_params_t *p, const kin_params_t *kin, seq_state_t *s,
              uint8_t request, bool mod_rest, seq_out_t *out);

/* The stand-up's start targets (straight legs, soles under the hips): the nominal posture
 * the start offset is measured from. */
void seq_start_targets(const seq_params_t *p, const kin_params_t *kin, seq_out_t *out);

/* Safe start, at the first good frame: meas_rad = the measured joints (within the limits),
 * nominal_rad = the nominal posture of seq_start_targets (may be s->start_offset_rad). */
void seq_start_capture(const seq_params_t *p, float dt_s, seq_state_t *s,
                       const float meas_rad[NAO_JOINT_COUNT],
                       const float nominal_rad[NAO_JOINT_COUNT]);

/* Safe start, every good tick after seq_step: q_rad (the nominal command) gets the fading
 * offset and is moved at most start_speed_rad_s * dt_s from prev_rad (the last command).
 * Nothing once the start is done. */
void seq_start_shape(const seq_params_t *p, float dt_s, seq_state_t *s,
                     const float prev_rad[NAO_JOINT_COUNT], float q_rad[NAO_JOINT_COUNT]);

/* The stance targets (end of SEQ_STAND_UP), for the pre-first-frame safe posture. */
void seq_stance(const seq_params_t *p, const kin_params_t *kin, seq_out_t *out);

#endif /* FIRMWARE_SEQUENCER_H */
