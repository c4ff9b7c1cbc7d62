/* The robot program's ramps and watchdog: see lola_safety.h. */
#include "lola_safety.h"

#include <math.h>
#include <string.h>

void lola_config_default(lola_config_t *c)
{
    c->ramp_up_s = 1.0f;
    c->ramp_down_s = 1.0f;
    c->stiffness_legs = 1.0f;
    c->stiffness_upper = 0.6f;
    c->stiffness_hands = 0.0f;
    c->packet_timeout_s = 0.036f;
    c->fault_hold_s = 0.036f;
    c->acc_sign = -1.0f;
    c->mode_request = 0.0f;
}

const char *lola_phase_name(lola_phase_t p)
{
    switch (p) {
    case LOLA_PHASE_RAMP_UP: return "ramp-up";
    case LOLA_PHASE_RUN: return "run";
    case LOLA_PHASE_RAMP_DOWN: return "ramp-down";
    case LOLA_PHASE_LIMP: return "limp";
    case LOLA_PHASE_DONE: return "done";
    default: return "?";
    }
}

static bool in01(float v) { return isfinite(v) && v >= 0.0f && v <= 1.0f; }

static uint32_t ticks_of(float t_s, float tick_s)
{
    float n = t_s / tick_s + 0.5f;
    return n < 1.0f ? 1u : (uint32_t)n;
}

int lola_safety_init(const lola_config_t *c, float tick_s, lola_safety_t *s, const char **bad)
{
    const char *why = NULL;
    memset(s, 0, sizeof *s);
    if (!(isfinite(c->ramp_up_s) && c->ramp_up_s >= 0.0f && c->ramp_up_s <= 60.0f))
        why = "lola.ramp_up_s must be in [0, 60] s";
    else if (!(isfinite(c->ramp_down_s) && c->ramp_down_s >= 0.0f && c->ramp_down_s <= 60.0f))
        why = "lola.ramp_down_s must be in [0, 60] s";
    else if (!in01(c->stiffness_legs)) why = "lola.stiffness_legs must be in [0, 1]";
    else if (!in01(c->stiffness_upper)) why = "lola.stiffness_upper must be in [0, 1]";
    else if (!in01(c->stiffness_hands)) why = "lola.stiffness_hands must be in [0, 1]";
    else if (!(isfinite(c->packet_timeout_s) && c->packet_timeout_s >= tick_s && c->packet_timeout_s <= 600.0f))
        why = "lola.packet_timeout_s must be in [one tick, 600] s";
    else if (!(isfinite(c->fault_hold_s) && c->fault_hold_s >= 0.0f && c->fault_hold_s <= 10.0f))
        why = "lola.fault_hold_s must be in [0, 10] s";
    else if (!(c->acc_sign == 1.0f || c->acc_sign == -1.0f)) why = "lola.acc_sign must be 1 or -1";
    else if (!(c->mode_request == 0.0f || c->mode_request == 1.0f || c->mode_request == 2.0f))
        why = "lola.mode_request must be 0 (double), 1 (left) or 2 (right support)";
    if (bad) *bad = why;
    if (why) return -1;
    s->phase = LOLA_PHASE_RAMP_UP;
    s->ramp_up_ticks = ticks_of(c->ramp_up_s, tick_s);
    s->ramp_down_ticks = ticks_of(c->ramp_down_s, tick_s);
    s->fault_hold_ticks = (uint32_t)(c->fault_hold_s / tick_s + 0.5f);
    for (int j = 0; j < LOLA_JOINTS; j++) {
        bool leg = j >= NAO_L_HIP_YAW_PITCH && j <= 17; /* LoLA 7..17: both legs */
        bool hand = j == LOLA_L_HAND || j == LOLA_R_HAND;
        s->target[j] = hand ? c->stiffness_hands : leg ? c->stiffness_legs : c->stiffness_upper;
    }
    return 0;
}

bool lola_status_is_fault(int32_t status)
{
    return status != CTL_OK && status != CTL_ERR_SEQ_SKIP;
}

static void go_limp(lola_safety_t *s, lola_limp_reason_t why)
{
    if (s->phase == LOLA_PHASE_LIMP || s->phase == LOLA_PHASE_DONE) return;
    s->phase = LOLA_PHASE_LIMP;
    s->limp_reason = why;
    s->phase_ticks = 0;
}

/* The answer of this tick from the positions in s->last and the phase's stiffness scale. */
static bool answer(lola_safety_t *s, lola_actuator_t *out)
{
    float scale = 0.0f;
    switch (s->phase) {
    case LOLA_PHASE_RAMP_UP:
        scale = (float)(s->phase_ticks + 1u) / (float)s->ramp_up_ticks;
        if (s->phase_ticks + 1u >= s->ramp_up_ticks) {
            scale = 1.0f;
            s->phase = LOLA_PHASE_RUN;
            s->phase_ticks = 0;
        } else {
            s->phase_ticks++;
        }
        break;
    case LOLA_PHASE_RUN:
        scale = 1.0f;
        s->phase_ticks++;
        break;
    case LOLA_PHASE_RAMP_DOWN:
        s->phase_ticks++;
        scale = s->scale_at_down *
                (1.0f - (float)s->phase_ticks / (float)s->ramp_down_ticks);
        if (s->phase_ticks >= s->ramp_down_ticks || !(scale > 0.0f)) {
            scale = 0.0f;
            s->phase = LOLA_PHASE_DONE;
        }
        break;
    case LOLA_PHASE_LIMP:
    case LOLA_PHASE_DONE:
    default:
        scale = 0.0f;
        s->phase_ticks++;
        break;
    }
    s->scale = scale;
    for (int j = 0; j < LOLA_JOINTS; j++) s->last.stiffness[j] = scale * s->target[j];
    s->last.have = LOLA_HAVE_POSITION | LOLA_HAVE_STIFFNESS;
    *out = s->last;
    return true;
}

bool lola_safety_step(lola_safety_t *s, const float position_rad[LOLA_JOINTS], int32_t status,
                      lola_actuator_t *out)
{
    bool moving = s->phase == LOLA_PHASE_RAMP_UP || s->phase == LOLA_PHASE_RUN;
    if (position_rad && (moving || !s->have_last)) {
        memcpy(s->last.position_rad, position_rad, sizeof s->last.position_rad);
        s->have_last = true;
    }
    if (!s->have_last) return false;
    if (lola_status_is_fault(status)) {
        if (++s->bad_run > s->fault_hold_ticks) go_limp(s, LOLA_LIMP_FAULTS);
    } else {
        s->bad_run = 0;
    }
    return answer(s, out);
}

bool lola_safety_bad_packet(lola_safety_t *s, lola_actuator_t *out)
{
    if (++s->bad_run > s->fault_hold_ticks) go_limp(s, LOLA_LIMP_FAULTS);
    if (!s->have_last) return false;
    return answer(s, out);
}

bool lola_safety_timeout(lola_safety_t *s, lola_actuator_t *out)
{
    go_limp(s, LOLA_LIMP_TIMEOUT);
    if (!s->have_last) {
        /* nothing commanded yet: stiffness 0 and positions 0 (ignored at stiffness 0) */
        memset(&s->last, 0, sizeof s->last);
        s->have_last = true;
    }
    return answer(s, out);
}

void lola_safety_stop(lola_safety_t *s)
{
    if (s->phase == LOLA_PHASE_RAMP_UP || s->phase == LOLA_PHASE_RUN) {
        s->scale_at_down = s->scale;
        s->phase = LOLA_PHASE_RAMP_DOWN;
        s->phase_ticks = 0;
        if (!(s->scale > 0.0f)) s->phase = LOLA_PHASE_DONE;
    }
}
