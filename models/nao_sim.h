/* Host-side wrapper of the MuJoCo NAO (models/nao.xml): loads the model, maps the
 * firmware's joint and sensor order onto MuJoCo ids, emulates the NAO's sensors
 * (joint encoders, the 8 foot FSRs, accelerometer, gyro, fused torso angles), applies
 * joint position targets and advances one 10 ms control tick.
 *
 * Used by the model tests and by the SIL simulator node. Double precision inside;
 * the narrowing to the firmware's float happens here, at the seam.
 * World frame: MuJoCo's, z up, floor at z = 0; the robot starts facing +x. */
#ifndef MODELS_NAO_SIM_H
#define MODELS_NAO_SIM_H

#include <mujoco/mujoco.h>

#include "ctl_io.h"

#define NAO_SIM_TICK_S ((double)CTL_TICK_US / 1e6) /* the controller tick (ctl_io.h) */

#include "nao_plant.h"

/* ODE's soft contact (docs/model.md "The reference plant"): each contact point's normal row
 * is J v(t+h) = max(ERP depth / h, bounce x approach speed) - CFM f, with ERP and CFM the
 * spring k and damper c at the step h (CFM = 1 / (k h + c), ERP = k h CFM); bounce only on
 * the geoms listed and above bounce_vel; the friction rows hold J v(t+h) = 0 - world_cfm f
 * inside the friction cone. */
typedef struct {
    double k_n_m;          /* per-point spring, N/m                                   */
    double c_n_s_m;        /* per-point damper, N s/m                                 */
    double world_cfm;      /* the friction rows' CFM, m/(N s)                         */
    double bounce;         /* restitution of the bouncing geoms                       */
    double bounce_vel_m_s; /* no bounce below this approach speed                     */
    int bounce_geom[2];    /* geom ids with the bouncing material (-1: none)          */
} nao_ode_contact_t;

/* Overwrite the contact rows MuJoCo made in mj_fwdPosition/mj_fwdVelocity (elliptic cones)
 * with ODE's: efc_R = CFM / h, efc_D = 1 / efc_R, efc_aref = (target - J v) / h, h the model's
 * step. Call between mj_fwdVelocity and mj_fwdConstraint. */
void nao_ode_contact_rows(const mjModel *m, mjData *d, const nao_ode_contact_t *c);

/* mj_forward with ODE's contact rows (and more_rows(ctx), if given, for rows of the caller's
 * own, e.g. the joint motors) set between the velocity and the constraint stages. A step of
 * ODE's kind is this forward, then mj_Euler. */
void nao_ode_forward(const mjModel *m, mjData *d, const nao_ode_contact_t *c,
                     void (*more_rows)(void *ctx), void *ctx);

/* Sizes of the NAO scene (nao_sim_open checks them). */
#define NAO_SIM_MAX_NQ 40
#define NAO_SIM_MAX_NV 40

typedef struct {
    mjModel *m;
    mjData *d;
    int steps_per_tick;                   /* physics steps in one controller tick      */
    int joint_id[NAO_JOINT_COUNT];        /* MuJoCo joint id per nao_joint_t           */
    int actuator_id[NAO_JOINT_COUNT];     /* -1 for RHipYawPitch (coupled to the left) */
    int torso_body;                       /* body id of "torso"                         */
    int foot_body[NAO_SIDE_COUNT];        /* body ids of "l_ankle" / "r_ankle" (foot)  */
    int sole_site[NAO_SIDE_COUNT];        /* sites "l_sole" / "r_sole"                 */
    int fsr_site[NAO_FSR_COUNT];          /* FSR sites "LFsrFL" ..., nao_fsr_t order    */
    int imu_site;                         /* site "imu"                                 */
    int acc_adr, gyro_adr;                /* sensordata addresses                       */
    int floor_geom;                       /* geom id of "floor"                         */
    nao_plant_t plant;                    /* the plant in force (nao_sim_set_plant)     */
    int plant_set;                        /* nao_sim_set_plant was called               */
    /* The webots law's numbers per joint (nao_sim_servo_update; docs/model.md "Plants"). */
    double servo_p[NAO_JOINT_COUNT];      /* P, 1/s                                      */
    double servo_vmax[NAO_JOINT_COUNT];   /* maxVelocity, rad/s                          */
    double servo_kv[NAO_JOINT_COUNT];     /* velocity-loop gain kv, N m s/rad            */
    double servo_tau[NAO_JOINT_COUNT];    /* maxTorque, N m                              */
    double servo_vstar[NAO_JOINT_COUNT];  /* this step's target velocity v*, rad/s        */
    int servo_mode[NAO_JOINT_COUNT];      /* this step's loop: 0 linear, +-1 at +-maxTorque */
    double servo_armature[NAO_JOINT_COUNT]; /* the XML's armature, kg m^2                */
    double wb_qpos[NAO_SIM_MAX_NQ], wb_qvel[NAO_SIM_MAX_NV], wb_warm[NAO_SIM_MAX_NV]; /* redo */
    /* The reference plant (docs/model.md "The reference plant"): Webots' PID per joint,
     * ODE's motor and contact rows. */
    double target_rad[NAO_JOINT_COUNT];   /* the commanded target of every joint          */
    double pid_i[NAO_JOINT_COUNT], pid_d[NAO_JOINT_COUNT]; /* I (1/s^2), D gains             */
    double pid_integral[NAO_JOINT_COUNT]; /* integral of the error, rad s                 */
    double pid_prev_err[NAO_JOINT_COUNT]; /* the previous world step's error, rad          */
    int steps_per_pid;                    /* physics steps per 10 ms world step (PID period) */
    int pid_phase;                        /* physics steps since the last PID update        */
    int joint_of_dof[NAO_SIM_MAX_NV];     /* nao_joint_t of a hinge dof, -1 for the free joint */
    nao_ode_contact_t ode;                /* the contact rows' numbers                    */
} nao_sim_t;

/* Load the scene XML; the plant is the XML's (motor servo, NAO sole, 2 ms) until
 * nao_sim_set_plant. On failure returns non-zero and writes a message naming the file
 * (and MuJoCo's reason) into err. */
int nao_sim_open(nao_sim_t *s, const char *scene_xml_path, char *err, int err_len);
void nao_sim_close(nao_sim_t *s);

/* Switch the loaded model to plant p (once, right after nao_sim_open; it edits the mjModel
 * from the XML's values). Returns 0, or -1 with a message naming the bad field in err
 * (scales must be finite and in (0, 100], the step must divide the 10 ms tick). Resets
 * the state to keyframe "straight". */
int nao_sim_set_plant(nao_sim_t *s, const nao_plant_t *p, char *err, int err_len);


/* mj_forward, on the reference plant with ODE's contact and motor rows (the v* in force):
 * positions, contacts, their forces and the sensors of the current state. */
void nao_sim_forward(nao_sim_t *s);

/* Reset to keyframe "straight" (legs straight, feet flat on the floor, arms as in the
 * stance) and run mj_forward. The controller stands up from here. */
void nao_sim_reset(nao_sim_t *s);

/* Fill joint_rad, fsr_n, acc_m_s2, gyro_rad_s, torso_angle_rad from the current state
 * (seq and mode_request are left untouched). Noise-free; the bench adds noise. */
void nao_sim_sense(const nao_sim_t *s, ctl_sensors_t *out);

/* Set actuator controls from joint targets (RHipYawPitch target ignored: coupled). */
void nao_sim_command(nao_sim_t *s, const float joint_target_rad[NAO_JOINT_COUNT]);

/* Advance one control tick (steps_per_tick calls to mj_step); xfrc_applied is left as
 * the caller set it. */
void nao_sim_step_tick(nao_sim_t *s);

/* Centre of pressure of all floor contacts, world frame, from MuJoCo's contact forces
 * (mj_contactForce); total normal force in fz_n. Returns 0 if there is no contact. */
int nao_sim_contact_cop(const nao_sim_t *s, double cop_world_m[2], double *fz_n);

/* Normal force under one foot from MuJoCo's contact forces, N. */
double nao_sim_foot_force(const nao_sim_t *s, nao_side_t side);

/* Whole-robot CoM, world frame (MuJoCo's subtree_com of the root). */
void nao_sim_com(const nao_sim_t *s, double com_world_m[3]);

/* Torso roll, pitch (rad) of the world-to-torso rotation (ZYX Euler, yaw removed). */
void nao_sim_torso_rpy(const nao_sim_t *s, double rpy_rad[3]);

/* ---- Additions (model engineer); declarations above are the original contract. ---- */

/* Reset to the named keyframe ("straight" or "stance"; ctrl = the keyframe's targets)
 * and run mj_forward. Returns -1 (state untouched) if the model has no such key. */
int nao_sim_reset_key(nao_sim_t *s, const char *key_name);

/* The 8 FSR readings (N, nao_fsr_t order), as nao_sim_sense reports them, in double.
 * Model (docs/model.md "FSR"): per foot, the normal force of all foot-floor contacts is
 * placed at their centre of pressure and split over the foot's 4 sensors with inverse
 * bilinear weights of the sensor quadrilateral, clamped to it. Hence the FSR-weighted
 * CoP equals MuJoCo's contact CoP whenever the latter lies inside the sensor
 * quadrilateral, and saturates at the quadrilateral's edge outside it. Not clipped at
 * the sensors' 25 N specification range. */
void nao_sim_fsr(const nao_sim_t *s, double fsr_n[NAO_FSR_COUNT]);

/* Inverse bilinear weights (FL, FR, RL, RR order) of point p in the quadrilateral of the
 * four sensor positions quad_xy (same order, foot frame). sum w = 1, w >= 0, and
 * sum w_j quad_j = p for p inside; outside, p is clamped to the edge. Returns 1 if p was
 * outside (clamped), 0 otherwise. */
int nao_sim_fsr_weights(const double quad_xy[NAO_FSR_PER_FOOT][2], const double p_xy[2],
                        double w[NAO_FSR_PER_FOOT]);

/* nao_sim_command: a non-finite target leaves that joint's previous target in force;
 * finite targets are clamped to the joint range. */

/* Servo model (docs/model.md "Servos"): nao_sim_command stores the joint targets in
 * d->userdata (one per actuator, clamped to ctrlrange); before every physics step
 * nao_sim_servo_update sets d->ctrl = target clamped to q +- stall_torque / kp (PWM duty
 * saturation). Write targets with nao_sim_command, not into d->ctrl. */
void nao_sim_servo_update(nao_sim_t *s);

/* One physics step of the plant: nao_sim_servo_update, mj_step and, on the webots law, the
 * step redone once with the loop modes its end-of-step velocities call for (docs/model.md
 * "Webots' law in MuJoCo"). nao_sim_step_tick is steps_per_tick of these. */
void nao_sim_step(nao_sim_t *s);

/* The reference plant's PID, once per 10 ms world step (nao_sim_step calls it every
 * steps_per_pid steps): per joint e = target - q, integral += e T, derivative = (e - previous
 * e) / T, v* = clamp(P e + I integral + D derivative, +-maxVelocity), T = 10 ms (Webots'
 * WbMotor). The v* is held over the physics steps in between. No-op on the other plants. */
void nao_sim_pid_update(nao_sim_t *s);

/* World position of FSR site i ("LFsrFL" ...). */
void nao_sim_fsr_site_world(const nao_sim_t *s, nao_fsr_t i, double p_world[3]);

/* Sign conventions of nao_sim_sense (all in the torso/IMU frame, x fwd, y left, z up):
 * acc_m_s2 = specific force (a - g): (0, 0, +9.81) upright at rest; gyro_rad_s = torso
 * angular velocity; torso_angle_rad = (roll, pitch) of nao_sim_torso_rpy, the TRUE
 * torso attitude (an ideal AngleX/AngleY fusion): roll > 0 = right-hand rotation about x
 * (left side up); pitch > 0 = right-hand rotation about y (leaning forward). */

#endif /* MODELS_NAO_SIM_H */
