/* Posture sequencer; see sequencer.h and docs/controller.md §6. */
#include "sequencer.h"

#include <math.h>

void seq_params_default(seq_params_t *p)
{
    p->start_height_m = 0.24809f; /* thigh + tibia + foot height: straight legs */
    p->stand_height_m = 0.230f;
    p->stand_s = 2.0f;
    p->sole_x_m = -0.020f;
    p->sole_y_m = 0.050f;
    p->shift_y_m = 0.050f;
    p->shift_s = 1.0f;
    p->lift_m = 0.020f;
    p->lift_s = 1.0f;
    p->linear_ramps = false;
    p->settle_s = 0.5f;
    p->start_speed_rad_s = 1.5f;
}

static uint32_t to_ticks(float t_s, float dt_s)
{
    return (uint32_t)(t_s / dt_s + 0.5f);
}

static bool in_range(float x, float lo, float hi)
{
    return isfinite(x) && x >= lo && x <= hi;
}

bool seq_params_valid(const seq_params_t *p, float dt_s)
{
    if (!(dt_s > 0.0f) || !isfinite(dt_s)) {
        return false;
    }
    return in_range(p->start_height_m, 0.15f, 0.26f) &&
           in_range(p->stand_height_m, 0.15f, 0.26f) &&
           in_range(p->stand_s, dt_s, 60.0f) && in_range(p->sole_x_m, -0.1f, 0.1f) &&
           in_range(p->sole_y_m, 0.0f, 0.15f) && in_range(p->shift_y_m, 0.0f, 0.1f) &&
           in_range(p->shift_s, dt_s, 60.0f) && in_range(p->lift_m, 0.0f, 0.1f) &&
           in_range(p->lift_s, dt_s, 60.0f) && in_range(p->settle_s, 0.0f, 60.0f) &&
           in_range(p->start_speed_rad_s, 0.1f, 10.0f);
}

void seq_init(const seq_params_t *p, float dt_s, seq_state_t *s)
{
    int j;
    s->phase = (uint8_t)SEQ_STAND_UP;
    s->side = (uint8_t)NAO_SIDE_LEFT;
    s->ticks = 0u;
    s->stand_ticks = to_ticks(p->stand_s, dt_s);
    s->shift_ticks = to_ticks(p->shift_s, dt_s);
    s->lift_ticks = to_ticks(p->lift_s, dt_s);
    s->settle_ticks = to_ticks(p->settle_s, dt_s);
    s->started = false;
    s->start_done = false;
    s->start_lag = false;
    s->start_ticks = 0u;
    s->blend_ticks = s->stand_ticks;
    for (j = 0; j < NAO_JOINT_COUNT; j++) {
        s->start_offset_rad[j] = 0.0f;
    }
}

/* Cubic smoothstep of ticks / n, in [0, 1]. */
static float smooth(uint32_t ticks, uint32_t n)
{
    float s = (ticks >= n) ? 1.0f : (float)ticks / (float)n;
    return s * s * (3.0f - 2.0f * s);
}

/* A transition's progress: the smoothstep, or linear (seq.linear_ramps, the reference
 * simulator's ramps). */
static float ramp(const seq_params_t *p, uint32_t ticks, uint32_t n)
{
    if (p->linear_ramps) {
        return (ticks >= n) ? 1.0f : (float)ticks / (float)n;
    }
    return smooth(ticks, n);
}

/* Sole targets for hip height h, sole x, pelvis y offset py, swing lift on one side. */
static void targets(const seq_params_t *p, const kin_params_t *kin, float h, float x, float py,
                    int lift_side, float lift, seq_out_t *out)
{
    int side;
    int i;
    int k;
    for (side = 0; side < NAO_SIDE_COUNT; side++) {
        kin_pose_t *t = &out->sole[side];
        const float sy = (side == NAO_SIDE_LEFT) ? p->sole_y_m : -p->sole_y_m;
        for (i = 0; i < 3; i++) {
            for (k = 0; k < 3; k++) {
                t->r[i][k] = (i == k) ? 1.0f : 0.0f;
            }
        }
        t->p_m[0] = x;
        t->p_m[1] = sy - py;
        t->p_m[2] = -(kin->hip_offset_z_m + h) + ((side == lift_side) ? lift : 0.0f);
    }
    out->hip_height_m = h;
    out->pelvis_y_m = py;
}

void seq_start_targets(const seq_params_t *p, const kin_params_t *kin, seq_out_t *out)
{
    targets(p, kin, p->start_height_m, 0.0f, 0.0f, -1, 0.0f, out);
    out->support = (uint8_t)CTL_MODE_DOUBLE;
    out->admit = false;
}

void seq_start_capture(const seq_params_t *p, float dt_s, seq_state_t *s,
                       const float meas_rad[NAO_JOINT_COUNT],
                       const float nominal_rad[NAO_JOINT_COUNT])
{
    float worst = 0.0f;
    float t_s;
    int j;
    for (j = 0; j < NAO_JOINT_COUNT; j++) {
        const float d = meas_rad[j] - nominal_rad[j];
        s->start_offset_rad[j] = isfinite(d) ? d : 0.0f;
        if (fabsf(s->start_offset_rad[j]) > worst) {
            worst = fabsf(s->start_offset_rad[j]);
        }
    }
    /* the fade's peak speed is 1.5 max|offset| / T <= start_speed / 2: the other half is
       for the nominal trajectory (and the bound below holds whatever happens) */
    t_s = 3.0f * worst / p->start_speed_rad_s;
    s->blend_ticks = (t_s > p->stand_s) ? to_ticks(t_s, dt_s) : s->stand_ticks;
    s->start_ticks = 0u;
    s->start_lag = false;
    s->start_done = false;
    s->started = true;
}

void seq_start_shape(const seq_params_t *p, float dt_s, seq_state_t *s,
                     const float prev_rad[NAO_JOINT_COUNT], float q_rad[NAO_JOINT_COUNT])
{
    const float step = p->start_speed_rad_s * dt_s;
    float w;
    bool lag = false;
    int j;
    if (!s->started || s->start_done) {
        return;
    }
    if (s->start_ticks < s->blend_ticks) {
        s->start_ticks++;
    }
    w = 1.0f - smooth(s->start_ticks, s->blend_ticks);
    for (j = 0; j < NAO_JOINT_COUNT; j++) {
        const float want = q_rad[j] + w * s->start_offset_rad[j];
        const float d = want - prev_rad[j];
        if (d > step) {
            q_rad[j] = prev_rad[j] + step;
            lag = true;
        } else if (d < -step) {
            q_rad[j] = prev_rad[j] - step;
            lag = true;
        } else {
            q_rad[j] = want;
        }
    }
    s->start_lag = lag;
    if (!lag && s->start_ticks >= s->blend_ticks && s->phase != (uint8_t)SEQ_STAND_UP) {
        s->start_done = true;
    }
}

void seq_stance(const seq_params_t *p, const kin_params_t *kin, seq_out_t *out)
{
    targets(p, kin, p->stand_height_m, p->sole_x_m, 0.0f, -1, 0.0f, out);
    out->support = (uint8_t)CTL_MODE_DOUBLE;
    out->admit = false;
}

static uint8_t side_mode(uint8_t side)
{
    return (side == (uint8_t)NAO_SIDE_LEFT) ? (uint8_t)CTL_MODE_LEFT_SUPPORT
                                            : (uint8_t)CTL_MODE_RIGHT_SUPPORT;
}

/* Steady phases: start a transition on request, only with the CPG at rest. */
static void start_transition(seq_state_t *s, uint8_t request, bool mod_rest)
{
    if (s->phase == (uint8_t)SEQ_DOUBLE && mod_rest &&
        (request == (uint8_t)CTL_MODE_LEFT_SUPPORT || request == (uint8_t)CTL_MODE_RIGHT_SUPPORT)) {
        s->phase = (uint8_t)SEQ_SHIFT_OUT;
        s->side = (request == (uint8_t)CTL_MODE_LEFT_SUPPORT) ? (uint8_t)NAO_SIDE_LEFT
                                                              : (uint8_t)NAO_SIDE_RIGHT;
        s->ticks = 1u; /* this tick is the transition's first */
    } else if (s->phase == (uint8_t)SEQ_SINGLE && mod_rest && request != side_mode(s->side)) {
        s->phase = (uint8_t)SEQ_LOWER;
        s->ticks = 1u;
    }
}

/* Where the phase goes once it has lasted `ticks` (next == the phase: it stays). */
typedef struct {
    uint8_t next;
    uint32_t ticks;
} seq_move_t;

/* The current phase's targets (out), and its move. */
static seq_move_t phase_targets(const seq_params_t *p, const kin_params_t *kin, seq_state_t *s,
                                seq_out_t *out)
{
    const float h1 = p->stand_height_m;
    const float sgn = (s->side == (uint8_t)NAO_SIDE_LEFT) ? 1.0f : -1.0f; /* pelvis toward support */
    seq_move_t mv;
    float u;
    mv.next = s->phase;
    mv.ticks = 1u;
    out->support = (uint8_t)CTL_MODE_DOUBLE;
    out->admit = false;
    switch (s->phase) {
    case SEQ_STAND_UP:
        mv.ticks = s->stand_ticks;
        u = ramp(p, s->ticks, mv.ticks);
        targets(p, kin, p->start_height_m + (h1 - p->start_height_m) * u, p->sole_x_m * u, 0.0f,
                -1, 0.0f, out);
        /* the stand-up ends once the start offset has faded and the command caught up */
        /* (seq_start_shape runs after this step: the fade completes in this tick when
           start_ticks + 1 reaches blend_ticks, as the nominal does at stand_ticks) */
        mv.next = (s->started && (s->start_lag || s->start_ticks + 1u < s->blend_ticks))
                      ? s->phase : (uint8_t)SEQ_DOUBLE;
        break;
    case SEQ_SHIFT_OUT:
        mv.ticks = s->shift_ticks;
        targets(p, kin, h1, p->sole_x_m, sgn * p->shift_y_m * ramp(p, s->ticks, mv.ticks), -1,
                0.0f, out);
        mv.next = (uint8_t)SEQ_LIFT;
        break;
    case SEQ_LIFT:
        mv.ticks = s->lift_ticks;
        targets(p, kin, h1, p->sole_x_m, sgn * p->shift_y_m, 1 - (int)s->side,
                p->lift_m * ramp(p, s->ticks, mv.ticks), out);
        out->support = side_mode(s->side);
        mv.next = (uint8_t)SEQ_SINGLE;
        break;
    case SEQ_SINGLE:
        targets(p, kin, h1, p->sole_x_m, sgn * p->shift_y_m, 1 - (int)s->side, p->lift_m, out);
        out->support = side_mode(s->side);
        out->admit = (s->ticks >= s->settle_ticks);
        break;
    case SEQ_LOWER:
        mv.ticks = s->lift_ticks;
        targets(p, kin, h1, p->sole_x_m, sgn * p->shift_y_m, 1 - (int)s->side,
                p->lift_m * (1.0f - ramp(p, s->ticks, mv.ticks)), out);
        out->support = side_mode(s->side);
        mv.next = (uint8_t)SEQ_SHIFT_BACK;
        break;
    case SEQ_SHIFT_BACK:
        mv.ticks = s->shift_ticks;
        targets(p, kin, h1, p->sole_x_m,
                sgn * p->shift_y_m * (1.0f - ramp(p, s->ticks, mv.ticks)), -1, 0.0f, out);
        mv.next = (uint8_t)SEQ_DOUBLE;
        break;
    default: /* SEQ_DOUBLE (and any corrupted value: fall back to the stance) */
        s->phase = (uint8_t)SEQ_DOUBLE;
        targets(p, kin, h1, p->sole_x_m, 0.0f, -1, 0.0f, out);
        out->admit = (s->ticks >= s->settle_ticks);
        break;
    }
    return mv;
}

void seq_step(const seq_params_t *p, const kin_params_t *kin, seq_state_t *s,
              uint8_t request, bool mod_rest, seq_out_t *out)
{
    seq_move_t mv;
    if (s->ticks < UINT32_MAX) {
        s->ticks++;
    }
    start_transition(s, request, mod_rest);
    mv = phase_targets(p, kin, s, out);
    if (mv.next != s->phase && s->ticks >= mv.ticks) {
        s->phase = mv.next;
        s->ticks = 0u;
    }
}
