/* Push admission (R13, R15) and the capturability guard (R14); see admit.h and
 * docs/controller.md §8. */
#include "admit.h"

#include <math.h>

void admit_params_default(admit_params_t *p)
{
    p->swing_max_n = 5.0f;
    p->guard_margin_m = 0.03f;
    p->feed_until_gone = true;
    p->guard_capture = true;
}

bool admit_params_valid(const admit_params_t *p)
{
    return p->swing_max_n > 0.0f && isfinite(p->swing_max_n) &&
           isfinite(p->guard_margin_m) && p->guard_margin_m >= 0.0f &&
           p->guard_margin_m <= 0.2f;
}

void admit_init(const admit_params_t *p, float dt_s, admit_state_t *s)
{
    int a;
    (void)p;
    (void)dt_s;
    for (a = 0; a < CTL_AXES; a++) {
        s->y_applied[a] = 0.0f;
        s->guard_gain[a] = 1.0f;
    }
}

bool admit_swing_loaded(const admit_params_t *p, const ctl_sensors_t *in, uint8_t support)
{
    float swing = 0.0f;
    int k;
    int f0;
    if (support == (uint8_t)CTL_MODE_LEFT_SUPPORT) {
        f0 = (int)NAO_SIDE_RIGHT * NAO_FSR_PER_FOOT;
    } else if (support == (uint8_t)CTL_MODE_RIGHT_SUPPORT) {
        f0 = (int)NAO_SIDE_LEFT * NAO_FSR_PER_FOOT;
    } else {
        return false;
    }
    for (k = 0; k < NAO_FSR_PER_FOOT; k++) {
        swing += (in->fsr_n[f0 + k] > 0.0f) ? in->fsr_n[f0 + k] : 0.0f;
    }
    return swing > p->swing_max_n;
}

bool admit_step(const admit_params_t *p, admit_state_t *s, const ctl_sensors_t *in,
                uint8_t support, bool seq_admit, const est_out_t *eo, float rest_dz_m,
                mod_state_t *mod)
{
    const bool swing_loaded = admit_swing_loaded(p, in, support);
    int a;
    (void)s; /* the admission needs no state of its own since R11 went; R14's is admit_guard's */
    if (swing_loaded) {
        /* R13: the lifted foot landed: the single-support posture the pulse modulates is
         * gone (both feet carry load), so a running pulse returns to neutral now, and
         * none starts while it stays down */
        mod_abort(mod);
    }
    for (a = 0; a < CTL_AXES; a++) {
        /* R15: the pulse answers the push while it acts: once ZMP - PoG is back within the
         * rest dead zone (8 mm; the eq. 14 zone widens with the robot's own accelerations
         * and would end it early), the latched feed ends */
        if (p->feed_until_gone && mod->phase[a] == (uint8_t)MOD_PULSE) {
            const float dev = eo->zmp_m[a] - eo->pog_m[a];
            const float sgn = (mod->feed_latched_n[a] > 0.0f) ? 1.0f : -1.0f;
            if (!(sgn * dev > rest_dz_m)) {
                mod_feed_stop(mod, a);
            }
        }
    }
    return seq_admit && !swing_loaded;
}

/* R14 (docs/balance.md §3.7): in double support the pelvis shift of eq. 11 may move with a
 * push only while the robot stays capturable on that side: if the capture point
 * xi = PoG + v / omega (omega = sqrt(g / h_com)) is closer than guard_margin_m to the
 * support polygon's edge in the direction of the output and the applied output would
 * grow, the pulse's gain drops so that it does not (the rest of the pulse, its return and
 * its resisting undershoot, is scaled with it). Returns the new gain, in [0, gain]. */
float admit_guard_gain(const admit_params_t *p, const est_out_t *eo, uint8_t support,
                       int axis, float y_raw, float gain, float y_prev, float g_m_s2,
                       float h_com_m)
{
    float xi;
    float dist;
    const float y = gain * y_raw;
    if (support != (uint8_t)CTL_MODE_DOUBLE || !(p->guard_margin_m > 0.0f) || y == 0.0f ||
        fabsf(y) <= fabsf(y_prev)) {
        return gain;
    }
    xi = eo->pog_m[axis];
    if (p->guard_capture) {
        xi += eo->pog_rate_m_s[axis] / sqrtf(g_m_s2 / h_com_m);
    }
    if (y > 0.0f) {
        const float edge = (eo->sole_hi_m[0][axis] > eo->sole_hi_m[1][axis])
                               ? eo->sole_hi_m[0][axis] : eo->sole_hi_m[1][axis];
        dist = edge - xi;
    } else {
        const float edge = (eo->sole_lo_m[0][axis] < eo->sole_lo_m[1][axis])
                               ? eo->sole_lo_m[0][axis] : eo->sole_lo_m[1][axis];
        dist = xi - edge;
    }
    if (!(dist < p->guard_margin_m)) {
        return gain;
    }
    if ((y > 0.0f) != (y_prev > 0.0f) || y_prev == 0.0f) {
        return 0.0f; /* not affordable from the start: no pulse on this axis */
    }
    return y_prev / y_raw; /* |y_prev| < |gain y_raw|, same sign: in (0, gain) */
}

void admit_guard(const admit_params_t *p, admit_state_t *s, const est_out_t *eo,
                 uint8_t support, const mod_state_t *mod, float g_m_s2, float h_com_m,
                 float y[CTL_AXES])
{
    int a;
    for (a = 0; a < CTL_AXES; a++) {
        if (mod->phase[a] == (uint8_t)MOD_REST) {
            s->guard_gain[a] = 1.0f;
        }
        s->guard_gain[a] = admit_guard_gain(p, eo, support, a, y[a], s->guard_gain[a],
                                            s->y_applied[a], g_m_s2, h_com_m);
        y[a] *= s->guard_gain[a];
        s->y_applied[a] = y[a];
    }
}
