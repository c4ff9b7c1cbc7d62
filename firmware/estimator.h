/* Contact-force estimator (docs/sources.md §9.4, the paper's eqs. 13-15 corrected).
 *
 * One call per 10 ms tick:
 *   1. ZMP: force-weighted centre of the 8 FSRs at their docs/sources.md §4.2 positions, each
 *      foot placed by forward kinematics of the MEASURED leg joints, then rotated into the
 *      ground frame with the IMU's torso roll/pitch; first-order low-pass filtered.
 *   2. PoG: ground projection of the whole-body CoM (kin_com) of a joint vector chosen by
 *      the caller (measured joints by default), through the same torso->ground rotation,
 *      so it moves with every shift the controller commands (docs/controller.md, rule R3).
 *   3. Dead zone (eq. 14): half-width r * clamp(|a| h_com / (g r), 0.1, 1) per axis.
 *   4. Contact force (eq. 13): fc = m g (ZMP - PoG) / h outside the dead zone, else 0;
 *      then saturated to +-feed_limit_n (rule R1).
 *   5. Detection (rule R4): fc must stay non-zero with one sign for more than detect_s.
 *
 * Ground frame: origin on the floor under the midpoint of the two sole points, x/y
 * parallel to the torso's after removing yaw (ctl_io.h). m, N, s, rad. */
#ifndef FIRMWARE_ESTIMATOR_H
#define FIRMWARE_ESTIMATOR_H

#include <stdbool.h>
#include <stdint.h>

#include "ctl_io.h"
#include "kin.h"

typedef struct {
    float mass_kg;          /* m of eq. 13, 5.30539 (NAO H25 V5)                        */
    float g_m_s2;           /* 9.81                                                     */
    float h_m;              /* h of eq. 13, 0.230 (hip height, docs/sources.md §9.4)          */
    float h_com_m;          /* h_com of eq. 14, 0.2628                                  */
    float dz_r_m;           /* r of eq. 14, 0.080                                       */
    float dz_min_ratio;     /* lower clamp of eq. 14, 0.1                               */
    float dz_max_ratio;     /* upper clamp of eq. 14, 1.0                               */
    bool dz_gravity_comp;   /* false (paper): raw accelerometer axis; true: remove the
                               gravity component using the IMU roll/pitch first         */
    bool dz_subtract;       /* false (paper): fc from the full deviation outside the zone;
                               true: from the deviation beyond the zone edge (continuous) */
    float feed_limit_n;     /* |fc| saturation, 1.0 N (not in the paper; rule R1)       */
    float zmp_tau_s;        /* ZMP low-pass time constant, 0.02 s (0 = no filter)       */
    float min_force_n;      /* total FSR force below which there is no contact, 5 N     */
    float detect_s;         /* force must be seen this long before a pulse, 0.1 s      */
    float fsr_pos_m[NAO_FSR_COUNT][3]; /* FSR positions, foot (AnkleRoll) frame         */
    float sole_front_m;     /* sole outline about the ankle (docs/sources.md §4.1, the V6 URDF */
    float sole_back_m;      /* collision box, docs/model.md): 102.5 mm ahead, 57.5 mm    */
    float sole_outer_m;     /* behind, 52.5 mm outward, 37.5 mm inward (left foot; the   */
    float sole_inner_m;     /* right one mirrored); R14 support polygon                 */
} est_params_t;

/* The estimator's state, one small part per step of est_step that has state. */
typedef struct {
    bool valid;                     /* a filtered ZMP exists                           */
    float m[CTL_AXES];              /* filtered ZMP, ground frame                      */
} est_zmp_state_t;

typedef struct {
    bool prev_valid;                /* prev_m holds the last tick's PoG                */
    float prev_m[CTL_AXES];
    float rate_m_s[CTL_AXES];       /* PoG velocity, same low-pass as the ZMP          */
} est_pog_state_t;

typedef struct {
    uint32_t seen_ticks[CTL_AXES];  /* consecutive ticks with fc != 0 and one sign     */
    int8_t seen_sign[CTL_AXES];     /* sign of that run (0 = none)                     */
} est_detect_state_t;

typedef struct {
    uint32_t detect_ticks;          /* detect_s in ticks                               */
    float lpf_alpha;                /* dt / (tau + dt)                                 */
    float inv_dt;                   /* 1 / dt                                          */
    est_zmp_state_t zmp;            /* step 1                                          */
    est_pog_state_t pog;            /* step 2                                          */
    est_detect_state_t detect;      /* step 5                                          */
} est_state_t;

typedef struct {
    bool contact;                   /* total FSR force >= min_force_n                  */
    float fz_n;                     /* total FSR force                                 */
    float zmp_raw_m[CTL_AXES];      /* unfiltered CoP (held when no contact)           */
    float zmp_m[CTL_AXES];          /* filtered ZMP                                    */
    float pog_m[CTL_AXES];          /* CoM ground projection                           */
    float com_m[3];                 /* CoM, ground frame (z above the sole plane)      */
    float dead_zone_m[CTL_AXES];    /* eq. 14 half-width                               */
    float force_raw_n[CTL_AXES];    /* eq. 13 before dead zone and saturation:
                                       m g (ZMP - PoG) / h (0 without contact)          */
    float force_n[CTL_AXES];        /* eq. 13 after dead zone and saturation           */
    bool detected[CTL_AXES];        /* force seen for more than detect_s               */
    float pog_rate_m_s[CTL_AXES];   /* PoG velocity (finite difference, low-pass)      */
    float sole_lo_m[NAO_SIDE_COUNT][CTL_AXES]; /* each sole's outline (corners by FK of */
    float sole_hi_m[NAO_SIDE_COUNT][CTL_AXES]; /* the measured legs), ground frame      */
} est_out_t;

void est_params_default(est_params_t *p);
bool est_params_valid(const est_params_t *p, float dt_s);
void est_init(const est_params_t *p, float dt_s, est_state_t *s);

/* Eq. 14 half-width for one axis' acceleration a (m/s^2). */
float est_dead_zone_m(const est_params_t *p, float a_m_s2);

/* Eq. 13 with the dead zone and the saturation: deviation = ZMP - PoG. */
float est_contact_force_n(const est_params_t *p, float deviation_m, float dead_zone_m);

/* Torso-to-ground rotation (yaw removed): r = Ry(pitch) Rx(roll). */
void est_ground_rotation(float roll_rad, float pitch_rad, float r[3][3]);

/* One tick. joints_rad: measured joints (feet, FSR placement); pog_joints_rad: the joint
 * vector whose CoM is the PoG (measured, or the last command). */
void est_step(const est_params_t *p, const kin_params_t *kin, est_state_t *s,
              const ctl_sensors_t *in, const float pog_joints_rad[NAO_JOINT_COUNT],
              est_out_t *out);

#endif /* FIRMWARE_ESTIMATOR_H */
