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
 *  - NAO_SERVO_REFERENCE: the paper's own simulator set-up (docs/model.md "The reference
 *    plant"): Webots' PID position control (P, I, D = 150, 30, 0.1) computed once per 10 ms
 *    world step, its target velocity enforced by ODE's joint motor (a velocity row bounded
 *    by maxTorque, CFM 1e-5), ODE's soft contact rows (softERP 0.2, softCFM 0.001 at 10 ms:
 *    20 kN/m and 800 N s/m per contact point), bounce 0.3 above 3 mm/s and Coulomb friction 7
 *    on the feet, no rotor inertia, no self-collision, Nao.proto's foot box.
 * stiffness_scale multiplies kp (motor) or P (webots, reference); damping_scale the back-EMF
 * b (motor) or the velocity-loop gain kv (webots; the reference has none); torque_scale every
 * torque limit. pid_i_scale, pid_d_scale (x I, x D; 0 = off) and contact_stiffness_scale,
 * contact_damping_scale (x the per-point spring and damper) belong to the reference plant.
 * NAO_SOLE_NAO: the NAO's sole outline (160 x 90 mm); NAO_SOLE_WEBOTS: Nao.proto's foot
 * collision box (147 x 89 mm, offset), both with the bottom face on the NAO's sole plane. */
typedef enum {
    NAO_SERVO_MOTOR = 0,
    NAO_SERVO_WEBOTS = 1,
    NAO_SERVO_REFERENCE = 2,
    NAO_SERVO_COUNT
} nao_servo_law_t;
typedef enum { NAO_SOLE_NAO = 0, NAO_SOLE_WEBOTS = 1, NAO_SOLE_COUNT } nao_sole_t;
#define NAO_SERVO_NAMES_INIT {"motor", "webots", "reference"}
#define NAO_SOLE_NAMES_INIT {"nao", "webots"}

typedef struct {
    nao_servo_law_t servo;
    double stiffness_scale; /* x kp (motor) or x P (webots); > 0                          */
    double damping_scale;   /* x back-EMF damping (motor) or x velocity-loop gain (webots) */
    double torque_scale;    /* x every torque limit (and the motor's stall torque)       */
    nao_sole_t sole;
    double timestep_s;      /* physics step; 0 = the servo law's own (docs/model.md)      */
    double pid_i_scale;     /* reference: x Webots' I (30 1/s^2); 0 = no integral term      */
    double pid_d_scale;     /* reference: x Webots' D (0.1); 0 = no derivative term          */
    double contact_stiffness_scale; /* reference: x 20 kN/m per contact point              */
    double contact_damping_scale;   /* reference: x 800 N s/m per contact point            */
} nao_plant_t;

/* The bench's default plant (docs/model.md "Plants": how it was chosen). */
#define NAO_PLANT_DEFAULT_INIT NAO_PLANT_REFERENCE_INIT
/* Today's motor-data servo, for comparison. */
#define NAO_PLANT_MOTOR_INIT {NAO_SERVO_MOTOR, 1.0, 1.0, 1.0, NAO_SOLE_NAO, 0.0, 1.0, 1.0, 1.0, 1.0}
/* The paper's own simulator set-up (docs/model.md "The reference plant"). */
#define NAO_PLANT_REFERENCE_INIT {NAO_SERVO_REFERENCE, 1.0, 1.0, 1.0, NAO_SOLE_WEBOTS, 0.0, 1.0, 1.0, 1.0, 1.0}

/* Each servo law's own physics step (s) and integrator: see docs/model.md. */
#define NAO_MOTOR_STEP_S 0.002
#define NAO_WEBOTS_STEP_S 0.002
/* The Webots law's velocity loop gain, N m s/rad (docs/model.md). */
#define NAO_WEBOTS_KV_NMS 100.0

/* The reference plant's numbers (docs/model.md "The reference plant", docs/sources.md: the
 * paper's Webots world, controller and Webots' defaults). */
#define NAO_REF_STEP_S 0.010        /* the world's basicTimeStep: physics and PID period  */
#define NAO_REF_PID_P 150.0         /* setControlPID on every joint, 1/s                   */
#define NAO_REF_PID_I 30.0          /* 1/s^2                                               */
#define NAO_REF_PID_D 0.1           /* -                                                   */
#define NAO_REF_SOFT_ERP 0.2        /* ContactProperties softERP (Webots' default)         */
#define NAO_REF_SOFT_CFM 0.001      /* ContactProperties softCFM (Webots' default), m/(N s) */
#define NAO_REF_WORLD_CFM 1e-5      /* WorldInfo CFM: joint motors and friction rows       */
#define NAO_REF_BOUNCE 0.3          /* foot material: restitution                          */
#define NAO_REF_BOUNCE_VEL_M_S 0.003 /* foot material: bounce only above this approach speed */
#define NAO_REF_FOOT_MU 7.0         /* foot material: Coulomb friction                     */
#define NAO_REF_MU 1.0              /* every other robot part (Webots' default material)   */
/* ODE's soft contact as a per-point spring and damper: k = ERP / (h CFM), c = (1 - ERP) / CFM
 * at the world's step h (20000 N/m and 800 N s/m). */
#define NAO_REF_CONTACT_K_N_M (NAO_REF_SOFT_ERP / (NAO_REF_STEP_S * NAO_REF_SOFT_CFM))
#define NAO_REF_CONTACT_C_N_S_M ((1.0 - NAO_REF_SOFT_ERP) / NAO_REF_SOFT_CFM)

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
