/* What the robot program sends, tick by tick: the stiffness ramp at the start, the
 * watchdog and the ramp-down at the end (docs/integration.md "What it does on a fault").
 * Pure logic, no I/O: lola_main.c feeds it the events, the tests drive it directly.
 *
 *   RAMP_UP   stiffness from 0 to the targets, linearly over lola.ramp_up_s, the positions
 *             the controller's from the first packet (it starts from the measured posture)
 *   RUN       the controller's positions at the target stiffnesses
 *   RAMP_DOWN (SIGINT, SIGTERM, "stop") the last positions held, stiffness linearly to 0
 *             over lola.ramp_down_s from where it was; then DONE
 *   LIMP      (the watchdog) stiffness 0 on every joint, latched until the program ends
 *
 * The watchdog: a tick is bad when its packet was rejected (garbled, short, a missing key,
 * a wrong size) or the controller's status is an error other than CTL_ERR_SEQ_SKIP (a lost
 * packet, counted as the rejected one already). A bad tick is answered with the last
 * command (or the controller's, which is safe: posture held); more than
 * lola.fault_hold_s of consecutive bad ticks, or no packet for lola.packet_timeout_s,
 * goes LIMP. */
#ifndef LOLA_SAFETY_H
#define LOLA_SAFETY_H

#include <stdbool.h>
#include <stdint.h>

#include "lola_packet.h"

typedef struct {
    float ramp_up_s;         /* 0 -> target stiffness at the start            (1.0 s)  */
    float ramp_down_s;       /* -> 0 on a stop                                (1.0 s)  */
    float stiffness_legs;    /* LoLA 7..17                                     (1.0)   */
    float stiffness_upper;   /* head and arms, LoLA 0..6, 18..22               (0.6)   */
    float stiffness_hands;   /* LoLA 23, 24 (held where they were)             (0.0)   */
    float packet_timeout_s;  /* no packet this long: limp                      (0.036) */
    float fault_hold_s;      /* bad ticks held this long, then limp            (0.036) */
    float acc_sign;          /* LoLA's accelerometer times this = specific force (-1)  */
    float mode_request;      /* ctl_mode_t at the start (0 double, 1 left, 2 right)    */
} lola_config_t;

void lola_config_default(lola_config_t *c);

typedef enum {
    LOLA_PHASE_RAMP_UP = 0,
    LOLA_PHASE_RUN,
    LOLA_PHASE_RAMP_DOWN,
    LOLA_PHASE_LIMP,
    LOLA_PHASE_DONE
} lola_phase_t;

const char *lola_phase_name(lola_phase_t p);

typedef enum {
    LOLA_LIMP_NONE = 0,
    LOLA_LIMP_FAULTS,        /* bad ticks for longer than fault_hold_s  */
    LOLA_LIMP_TIMEOUT        /* no packet for packet_timeout_s          */
} lola_limp_reason_t;

typedef struct {
    lola_phase_t phase;
    lola_limp_reason_t limp_reason;
    uint32_t ramp_up_ticks, ramp_down_ticks, fault_hold_ticks;
    uint32_t phase_ticks;        /* answers sent in the current phase */
    uint32_t bad_run;            /* consecutive bad ticks */
    float scale;                 /* stiffness scale of the last answer, 0..1 */
    float scale_at_down;         /* the scale when RAMP_DOWN began */
    float target[LOLA_JOINTS];   /* stiffness at scale 1 */
    lola_actuator_t last;        /* the last answer */
    bool have_last;
} lola_safety_t;

/* Ticks of tick_s; returns -1 if a value is out of its range (which is then named in
 * *bad: a static string), else 0. */
int lola_safety_init(const lola_config_t *c, float tick_s, lola_safety_t *s, const char **bad);

/* A packet decoded and the controller stepped: position_rad its command (LoLA order),
 * status its status. Fills *out with the answer; returns true if there is one to send. */
bool lola_safety_step(lola_safety_t *s, const float position_rad[LOLA_JOINTS], int32_t status,
                      lola_actuator_t *out);

/* A packet rejected: the last answer again (none before the first good packet). */
bool lola_safety_bad_packet(lola_safety_t *s, lola_actuator_t *out);

/* No packet for packet_timeout_s: limp. Returns true with the stiffness-0 answer. */
bool lola_safety_timeout(lola_safety_t *s, lola_actuator_t *out);

/* A stop request: RAMP_DOWN from the current stiffness (LIMP and DONE stay). */
void lola_safety_stop(lola_safety_t *s);

/* The status counts as bad for the watchdog (not CTL_OK, not CTL_ERR_SEQ_SKIP). */
bool lola_status_is_fault(int32_t status);

#endif /* LOLA_SAFETY_H */
