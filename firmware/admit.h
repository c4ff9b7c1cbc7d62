/* Push admission and the capturability guard (docs/controller.md §8): which detected
 * pushes may start or continue a pulse, and how far a double-support pulse may grow.
 *
 * Two stages of the tick (ctl.h), each called once per good frame:
 *   admit_step   after the sequencer, before the modulator:
 *                R13 a touchdown of the lifted foot (single support) aborts a running pulse;
 *                R15 a running pulse's latched feed ends once ZMP - PoG is back within the
 *                    rest dead zone (the push is gone);
 *                returns whether a new pulse may start: the sequencer admits it and the
 *                lifted foot carries no load (R13).
 *                (R10, no pulse while the torso tilts past 0.5 rad, and R11, no pulse for
 *                1 s after a touchdown, were removed on 2026-12-21: they changed no
 *                outcome on any plant, docs/balance.md §5.) 
 *   admit_guard  after the modulator: R14, in double support the pelvis shift does not grow
 *                toward a support edge closer than guard_margin_m to the capture point.
 * Params const, state the caller's; no heap, no globals. */
#ifndef FIRMWARE_ADMIT_H
#define FIRMWARE_ADMIT_H

#include <stdbool.h>
#include <stdint.h>

#include "ctl_io.h"
#include "estimator.h"
#include "modulator.h"

typedef struct {
    float swing_max_n;    /* R13: in single support the lifted foot's FSRs carrying more
                             than this is a touchdown, 5 N                            */
    float guard_margin_m; /* R14: in double support the pelvis shift does not grow
                             toward a support edge closer than this to the capture
                             point (0 = off), 0.03 m, <= 0.2 m                        */
    bool feed_until_gone; /* R15: the latched feed ends early once ZMP - PoG is back
                             within the rest dead zone (the push is gone), true       */
    bool guard_capture;   /* R14 distance from the capture point PoG + v/omega (true,
                             default) or from the PoG alone                           */
} admit_params_t;

typedef struct {
    float y_applied[CTL_AXES];   /* R14: output applied on the last tick              */
    float guard_gain[CTL_AXES];  /* R14: gain of the running pulse (1 at rest)        */
} admit_state_t;

void admit_params_default(admit_params_t *p);
bool admit_params_valid(const admit_params_t *p);
void admit_init(const admit_params_t *p, float dt_s, admit_state_t *s);

/* R13, R15, and whether a new pulse may start (R13, seq_admit from the sequencer).
 * rest_dz_m = the rest dead zone's half-width (est dz_r_m * dz_min_ratio). */
bool admit_step(const admit_params_t *p, admit_state_t *s, const ctl_sensors_t *in,
                uint8_t support, bool seq_admit, const est_out_t *eo, float rest_dz_m,
                mod_state_t *mod);

/* R14 on both axes: y (the modulator's output) scaled by each axis' guard gain; the gain
 * is reset to 1 while the axis' pulse is at rest. g_m_s2, h_com_m: the capture point's
 * omega = sqrt(g / h_com). */
void admit_guard(const admit_params_t *p, admit_state_t *s, const est_out_t *eo,
                 uint8_t support, const mod_state_t *mod, float g_m_s2, float h_com_m,
                 float y[CTL_AXES]);

/* R14: the pulse gain of one axis after the capturability guard (double support only):
 * gain, or less when the capture point is within guard_margin_m of the support edge that
 * gain * y_raw pushes toward and the applied output would grow beyond y_prev: then
 * y_prev / y_raw (0 when y_prev is 0 or of the other sign). */
float admit_guard_gain(const admit_params_t *p, const est_out_t *eo, uint8_t support,
                       int axis, float y_raw, float gain, float y_prev, float g_m_s2,
                       float h_com_m);

/* In single support (support = CTL_MODE_LEFT/RIGHT_SUPPORT): the lifted foot's FSRs sum
 * to more than swing_max_n (a touchdown). False in double support. */
bool admit_swing_loaded(const admit_params_t *p, const ctl_sensors_t *in, uint8_t support);

#endif /* FIRMWARE_ADMIT_H */
