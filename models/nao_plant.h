/* The simulated robot's plant: the servo law, its scales, the sole, the physics step
 * (docs/model.md "Plants"). Plain C, no MuJoCo: the scenario parser uses it too. */
#ifndef MODELS_NAO_PLANT_H
#define MODELS_NAO_PLANT_H

#include <string.h>

/* ---- The plant: actuator profile, stiffness, sole (docs/model.md "Plants") ---------------
 * The servo law is the one modelling choice the bench's verdicts hinge on, so it is a
 * parameter of the simulation, chosen per scenario ([model] section, docs/sil.md):
 *  - NAO_SERVO_MOTOR: a voltage-driven DC motor from NAO motor data (the XML's actuators):
 *    torque = clamp(kp (target - q) - b qdot, +-effort), PWM duty saturation at stall.
 *  - NAO_SERVO_WEBOTS: the reference simulator's position control (Webots RotationalMotor
 *    with the Nao.proto numbers): target velocity = P (target - q) clamped to maxVelocity,
 *    tracked by a velocity loop of gain kv with at most maxTorque; the loop's damping is
 *    integrated implicitly (armature h kv, docs/model.md).
 * stiffness_scale multiplies kp (motor) or P (webots); damping_scale the back-EMF b (motor)
 * or the velocity-loop gain kv (webots); torque_scale every torque limit.
 * NAO_SOLE_NAO: the NAO's sole outline (160 x 90 mm); NAO_SOLE_WEBOTS: Nao.proto's foot
 * collision box (147 x 89 mm, offset), both with the bottom face on the NAO's sole plane. */
typedef enum { NAO_SERVO_MOTOR = 0, NAO_SERVO_WEBOTS = 1, NAO_SERVO_COUNT } nao_servo_law_t;
typedef enum { NAO_SOLE_NAO = 0, NAO_SOLE_WEBOTS = 1, NAO_SOLE_COUNT } nao_sole_t;
#define NAO_SERVO_NAMES_INIT {"motor", "webots"}
#define NAO_SOLE_NAMES_INIT {"nao", "webots"}

typedef struct {
    nao_servo_law_t servo;
    double stiffness_scale; /* x kp (motor) or x P (webots); > 0                          */
    double damping_scale;   /* x back-EMF damping (motor) or x velocity-loop gain (webots) */
    double torque_scale;    /* x every torque limit (and the motor's stall torque)       */
    nao_sole_t sole;
    double timestep_s;      /* physics step; 0 = the servo law's own (docs/model.md)      */
} nao_plant_t;

/* The bench's default plant (docs/model.md "Plants": how it was chosen). */
#define NAO_PLANT_DEFAULT_INIT {NAO_SERVO_WEBOTS, 1.0, 1.0, 1.0, NAO_SOLE_NAO, 0.0}
/* Today's motor-data servo, for comparison. */
#define NAO_PLANT_MOTOR_INIT {NAO_SERVO_MOTOR, 1.0, 1.0, 1.0, NAO_SOLE_NAO, 0.0}

/* Each servo law's own physics step (s) and integrator: see docs/model.md. */
#define NAO_MOTOR_STEP_S 0.002
#define NAO_WEBOTS_STEP_S 0.002
/* The Webots law's velocity loop gain, N m s/rad (docs/model.md). */
#define NAO_WEBOTS_KV_NMS 100.0

/* Name of a servo law / sole ("motor", "webots", "nao"); parse one back (-1: unknown). */
static inline const char *nao_servo_name(nao_servo_law_t v)
{
    static const char *const names[NAO_SERVO_COUNT] = NAO_SERVO_NAMES_INIT;
    return (int)v >= 0 && v < NAO_SERVO_COUNT ? names[v] : "?";
}

static inline const char *nao_sole_name(nao_sole_t v)
{
    static const char *const names[NAO_SOLE_COUNT] = NAO_SOLE_NAMES_INIT;
    return (int)v >= 0 && v < NAO_SOLE_COUNT ? names[v] : "?";
}

static inline int nao_servo_parse(const char *name)
{
    for (int i = 0; i < NAO_SERVO_COUNT; i++)
        if (strcmp(name, nao_servo_name((nao_servo_law_t)i)) == 0) return i;
    return -1;
}

static inline int nao_sole_parse(const char *name)
{
    for (int i = 0; i < NAO_SOLE_COUNT; i++)
        if (strcmp(name, nao_sole_name((nao_sole_t)i)) == 0) return i;
    return -1;
}

#endif /* MODELS_NAO_PLANT_H */
