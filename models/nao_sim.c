/* Host-side wrapper of the MuJoCo NAO: see nao_sim.h and docs/model.md. */
#include "nao_sim.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static const char *const k_joint_names[NAO_JOINT_COUNT] = NAO_JOINT_NAMES_INIT;
static const char *const k_fsr_names[NAO_FSR_COUNT] = NAO_FSR_NAMES_INIT;
static const char *const k_foot_body[NAO_SIDE_COUNT] = {"l_ankle", "r_ankle"};
static const char *const k_sole_site[NAO_SIDE_COUNT] = {"l_sole", "r_sole"};

/* Newton iterations of the inverse bilinear map (converges in 3-5 for NAO's quads). */
#define NAO_SIM_BILINEAR_ITERS 30

static int fail(char *err, int err_len, const char *path, const char *what, const char *name)
{
    if (err && err_len > 0) {
        snprintf(err, (size_t)err_len, "%s: %s%s%s", path, what, name ? " " : "",
                 name ? name : "");
    }
    return -1;
}

/* The first problem nao_sim_open finds in a scene: what, and the name it concerns. */
typedef struct {
    const char *what;
    const char *name;
} sim_bad_t;

static int bad_model(sim_bad_t *b, const char *what, const char *name)
{
    b->what = what;
    b->name = name;
    return -1;
}

/* Every joint a hinge, every one but RHipYawPitch (coupled to LHipYawPitch) with an
 * actuator of its name on it. */
static int find_joints(nao_sim_t *s, sim_bad_t *b)
{
    for (int j = 0; j < NAO_JOINT_COUNT; j++) {
        s->joint_id[j] = mj_name2id(s->m, mjOBJ_JOINT, k_joint_names[j]);
        if (s->joint_id[j] < 0 || s->m->jnt_type[s->joint_id[j]] != mjJNT_HINGE)
            return bad_model(b, "missing hinge joint", k_joint_names[j]);
        if (j == NAO_R_HIP_YAW_PITCH) {
            s->actuator_id[j] = -1;
            continue;
        }
        s->actuator_id[j] = mj_name2id(s->m, mjOBJ_ACTUATOR, k_joint_names[j]);
        if (s->actuator_id[j] < 0 || s->m->actuator_trnid[2 * s->actuator_id[j]] != s->joint_id[j])
            return bad_model(b, "missing actuator (on the joint of the same name)", k_joint_names[j]);
    }
    return 0;
}

/* The torso, each foot's body and sole site, the FSR sites on their foot. */
static int find_bodies(nao_sim_t *s, sim_bad_t *b)
{
    s->torso_body = mj_name2id(s->m, mjOBJ_BODY, "torso");
    if (s->torso_body < 0) return bad_model(b, "missing body", "torso");
    for (int k = 0; k < NAO_SIDE_COUNT; k++) {
        s->foot_body[k] = mj_name2id(s->m, mjOBJ_BODY, k_foot_body[k]);
        s->sole_site[k] = mj_name2id(s->m, mjOBJ_SITE, k_sole_site[k]);
        if (s->foot_body[k] < 0) return bad_model(b, "missing body", k_foot_body[k]);
        if (s->sole_site[k] < 0) return bad_model(b, "missing site", k_sole_site[k]);
    }
    for (int i = 0; i < NAO_FSR_COUNT; i++) {
        int id = s->fsr_site[i] = mj_name2id(s->m, mjOBJ_SITE, k_fsr_names[i]);
        int side = i < NAO_FSR_PER_FOOT ? NAO_SIDE_LEFT : NAO_SIDE_RIGHT;
        if (id < 0 || s->m->site_bodyid[id] != s->foot_body[side])
            return bad_model(b, "missing FSR site on its foot body", k_fsr_names[i]);
    }
    return 0;
}

/* The IMU site with its accelerometer and gyro, and the floor. */
static int find_imu(nao_sim_t *s, sim_bad_t *b)
{
    s->imu_site = mj_name2id(s->m, mjOBJ_SITE, "imu");
    int acc = mj_name2id(s->m, mjOBJ_SENSOR, "imu_acc");
    int gyro = mj_name2id(s->m, mjOBJ_SENSOR, "imu_gyro");
    s->floor_geom = mj_name2id(s->m, mjOBJ_GEOM, "floor");
    if (s->imu_site < 0) return bad_model(b, "missing site", "imu");
    if (acc < 0 || s->m->sensor_type[acc] != mjSENS_ACCELEROMETER)
        return bad_model(b, "missing accelerometer sensor", "imu_acc");
    if (gyro < 0 || s->m->sensor_type[gyro] != mjSENS_GYRO)
        return bad_model(b, "missing gyro sensor", "imu_gyro");
    if (s->floor_geom < 0) return bad_model(b, "missing geom", "floor");
    s->acc_adr = s->m->sensor_adr[acc];
    s->gyro_adr = s->m->sensor_adr[gyro];
    return 0;
}

/* The step, the sizes, the keyframes and the actuators' numbers the wrapper relies on. */
static int check_model(nao_sim_t *s, sim_bad_t *b)
{
    double n = NAO_SIM_TICK_S / s->m->opt.timestep;
    s->steps_per_tick = (int)lround(n);
    if (s->steps_per_tick < 1 || fabs(n - (double)s->steps_per_tick) > 1e-9)
        return bad_model(b, "option timestep does not divide the 10 ms control tick", NULL);
    if (s->m->nq > NAO_SIM_MAX_NQ || s->m->nv > NAO_SIM_MAX_NV)
        return bad_model(b, "more degrees of freedom than NAO_SIM_MAX_NQ / NAO_SIM_MAX_NV", NULL);
    if (mj_name2id(s->m, mjOBJ_KEY, "straight") < 0 || mj_name2id(s->m, mjOBJ_KEY, "stance") < 0)
        return bad_model(b, "missing keyframe \"straight\" or \"stance\"", NULL);
    if (s->m->nuserdata < s->m->nu || s->m->nuser_actuator < 1)
        return bad_model(b, "size nuserdata must be >= the actuator count and nuser_actuator >= 1",
                         NULL);
    for (int a = 0; a < s->m->nu; a++) {
        if (!(s->m->actuator_user[a * s->m->nuser_actuator] > 0.0) ||
            !(s->m->actuator_gainprm[a * mjNGAIN] > 0.0))
            return bad_model(b, "actuator needs gainprm (kp) > 0 and user (stall torque, N m) > 0:",
                             mj_id2name(s->m, mjOBJ_ACTUATOR, a));
    }
    return 0;
}

int nao_sim_open(nao_sim_t *s, const char *scene_xml_path, char *err, int err_len)
{
    char mjerr[1000] = "";
    sim_bad_t b = {NULL, NULL};
    memset(s, 0, sizeof(*s));
    s->m = mj_loadXML(scene_xml_path, NULL, mjerr, (int)sizeof(mjerr));
    if (!s->m) {
        return fail(err, err_len, scene_xml_path, "MuJoCo could not load the model:", mjerr);
    }
    if (find_joints(s, &b) != 0 || find_bodies(s, &b) != 0 || find_imu(s, &b) != 0 ||
        check_model(s, &b) != 0) {
        fail(err, err_len, scene_xml_path, b.what, b.name);
        mj_deleteModel(s->m);
        s->m = NULL;
        return -1;
    }
    {
        const nao_plant_t xml_plant = NAO_PLANT_MOTOR_INIT;
        s->plant = xml_plant;
    }
    s->d = mj_makeData(s->m);
    if (!s->d) {
        mj_deleteModel(s->m);
        s->m = NULL;
        return fail(err, err_len, scene_xml_path, "mj_makeData failed", NULL);
    }
    nao_sim_reset(s);
    return 0;
}

/* ---- plants ---------------------------------------------------------------------------- */

/* Webots Nao.proto (V5) RotationalMotor numbers of the legs, docs/model.md "Plants":
 * maxVelocity (rad/s), maxTorque (N m); 0 = not a leg joint: the arm and head motors keep
 * the motor-data numbers (no-load speed = stall / back-EMF damping, torque = effort),
 * which matter little for balance. P = 10 (Webots' default controlPID; Nao.proto sets
 * none). */
#define WB_P_PER_S 10.0
static const double k_wb_vmax[NAO_JOINT_COUNT] = {
    0, 0, 0, 0, 0, 0, 0,
    4.16174, 4.16174, 6.40239, 6.40239, 6.40239, 4.16174,
    4.16174, 4.16174, 6.40239, 6.40239, 6.40239, 4.16174,
    0, 0, 0, 0, 0};
static const double k_wb_tau[NAO_JOINT_COUNT] = {
    0, 0, 0, 0, 0, 0, 0,
    14.8, 14.8, 9.8, 9.8, 9.8, 14.8,
    14.8, 14.8, 9.8, 9.8, 9.8, 14.8,
    0, 0, 0, 0, 0};
/* Nao.proto's foot collision box (the FSR solid), from the ankle: half sizes (m) and the
 * centre in x, and in y for the left foot (mirrored on the right). */
#define WB_SOLE_HX 0.0735
#define WB_SOLE_HY 0.0445
#define WB_SOLE_CX 0.020
#define WB_SOLE_CY_LEFT 0.007

/* The reference world steps at 10 ms (Webots' basicTimeStep): one physics step per tick when
 * the controller's tick is a multiple of it, else the largest step dividing both (2 ms for
 * LoLA's 12 ms tick); the PID runs every 10 ms of simulated time either way. */
static double ref_default_step_s(void)
{
    long a = CTL_TICK_US, b = lround(NAO_REF_STEP_S * 1e6);
    if (a % b == 0) return NAO_REF_STEP_S;
    while (b != 0) {
        long t = a % b;
        a = b;
        b = t;
    }
    return (double)a / 1e6;
}

static int scale_ok(double v) { return isfinite(v) && v > 0.0 && v <= 100.0; }
static int gain_ok(double v) { return isfinite(v) && v >= 0.0 && v <= 100.0; }

/* Actuator a's numbers in the model: gain, bias, force range, stall torque (user). */
typedef struct {
    double *gain;
    double *bias;
    double *range;
    double *stall;
} actuator_prm_t;

static actuator_prm_t actuator_prm(mjModel *m, int a)
{
    actuator_prm_t q;
    q.gain = m->actuator_gainprm + a * mjNGAIN;
    q.bias = m->actuator_biasprm + a * mjNBIAS;
    q.range = m->actuator_forcerange + 2 * a;
    q.stall = m->actuator_user + a * m->nuser_actuator;
    return q;
}

/* Joint j's speed limit on the Webots-like profiles: Nao.proto's for the legs, the
 * motor's no-load speed (stall / back-EMF damping) elsewhere. */
static double wb_vmax(int j, const actuator_prm_t *q)
{
    return k_wb_vmax[j] > 0.0 ? k_wb_vmax[j] : *q->stall / -q->bias[2];
}

/* Joint j's torque limit there, before torque_scale: Nao.proto's maxTorque for the legs,
 * the motor's effort elsewhere. */
static double wb_tau(int j, const actuator_prm_t *q)
{
    return k_wb_tau[j] > 0.0 ? k_wb_tau[j] : q->range[1];
}

/* The reference plant (docs/model.md "The reference plant"): every joint, RHipYawPitch
 * included (Webots gives it a motor of its own), is driven by a dof friction-loss row
 * bounded by its maxTorque whose reference acceleration nao_sim_step moves to ODE's motor
 * target; no actuator force, no rotor inertia, no coupling, no self-collision; the feet's
 * material (friction 7, bounce) on the sole boxes; elliptic cones, whose rows map one to one
 * onto ODE's normal and friction rows. */
static void ref_set_plant(nao_sim_t *s, const nao_plant_t *p)
{
    mjModel *m = s->m;
    for (int v = 0; v < m->nv; v++) {
        m->dof_armature[v] = 0.0;
        m->dof_damping[v] = 0.0;
        m->dof_frictionloss[v] = 0.0;
        s->joint_of_dof[v] = -1;
    }
    for (int j = 0; j < NAO_JOINT_COUNT; j++) {
        const actuator_prm_t q =
            actuator_prm(m, s->actuator_id[j != NAO_R_HIP_YAW_PITCH ? j : NAO_L_HIP_YAW_PITCH]);
        int dof = m->jnt_dofadr[s->joint_id[j]];
        s->servo_p[j] = NAO_REF_PID_P * p->stiffness_scale;
        s->pid_i[j] = NAO_REF_PID_I * p->pid_i_scale;
        s->pid_d[j] = NAO_REF_PID_D * p->pid_d_scale;
        s->servo_vmax[j] = wb_vmax(j, &q);
        s->servo_tau[j] = wb_tau(j, &q) * p->torque_scale;
        m->dof_frictionloss[dof] = s->servo_tau[j];
        s->joint_of_dof[dof] = j;
    }
    for (int e = 0; e < m->neq; e++) m->eq_active[e] = 0;
    m->opt.disableflags |= mjDSBL_ACTUATION;
    m->opt.integrator = mjINT_EULER;
    m->opt.cone = mjCONE_ELLIPTIC;
    s->ode.k_n_m = NAO_REF_CONTACT_K_N_M * p->contact_stiffness_scale;
    s->ode.c_n_s_m = NAO_REF_CONTACT_C_N_S_M * p->contact_damping_scale;
    s->ode.world_cfm = NAO_REF_WORLD_CFM;
    s->ode.bounce = NAO_REF_BOUNCE;
    s->ode.bounce_vel_m_s = NAO_REF_BOUNCE_VEL_M_S;
    for (int g = 0; g < m->ngeom; g++) {
        if (g == s->floor_geom || (m->geom_contype[g] == 0 && m->geom_conaffinity[g] == 0)) continue;
        m->geom_contype[g] = 2; /* touches the floor (contype 1), not the robot */
        m->geom_conaffinity[g] = 1;
        m->geom_friction[3 * g] = NAO_REF_MU;
    }
    m->geom_friction[3 * s->floor_geom] = NAO_REF_MU;
    for (int side = 0; side < NAO_SIDE_COUNT; side++) {
        int g = mj_name2id(m, mjOBJ_GEOM, side == NAO_SIDE_LEFT ? "l_sole_box" : "r_sole_box");
        s->ode.bounce_geom[side] = g;
        m->geom_friction[3 * g] = NAO_REF_FOOT_MU; /* the pair takes the larger: 7 */
    }
}

/* The profile's own step, or the plant's timestep_s. */
static double plant_step_s(const nao_plant_t *p)
{
    return p->timestep_s > 0.0 ? p->timestep_s
                               : (p->servo == NAO_SERVO_REFERENCE ? ref_default_step_s()
                                  : p->servo == NAO_SERVO_WEBOTS ? NAO_WEBOTS_STEP_S : NAO_MOTOR_STEP_S);
}

/* What is wrong with plant p for this model (NULL: nothing); sole_geom: the sole boxes. */
static const char *plant_check(const nao_sim_t *s, const nao_plant_t *p, int sole_geom[NAO_SIDE_COUNT])
{
    const mjModel *m = s->m;
    const char *bad = NULL;
    if ((int)p->servo < 0 || p->servo >= NAO_SERVO_COUNT) bad = "servo profile unknown";
    else if ((int)p->sole < 0 || p->sole >= NAO_SOLE_COUNT) bad = "sole unknown";
    else if (!scale_ok(p->stiffness_scale)) bad = "stiffness_scale must be in (0, 100]";
    else if (!scale_ok(p->damping_scale)) bad = "damping_scale must be in (0, 100]";
    else if (!scale_ok(p->torque_scale)) bad = "torque_scale must be in (0, 100]";
    else if (!(isfinite(p->timestep_s) && p->timestep_s >= 0.0 && p->timestep_s <= NAO_SIM_TICK_S))
        bad = "timestep_s must be 0 (the profile's own) or in (0, 0.01] s";
    else if (!gain_ok(p->pid_i_scale)) bad = "pid_i_scale must be in [0, 100]";
    else if (!gain_ok(p->pid_d_scale)) bad = "pid_d_scale must be in [0, 100]";
    else if (!scale_ok(p->contact_stiffness_scale)) bad = "contact_stiffness_scale must be in (0, 100]";
    else if (!scale_ok(p->contact_damping_scale)) bad = "contact_damping_scale must be in (0, 100]";
    else if (p->servo != NAO_SERVO_REFERENCE &&
             (p->pid_i_scale != 1.0 || p->pid_d_scale != 1.0 || p->contact_stiffness_scale != 1.0 ||
              p->contact_damping_scale != 1.0))
        bad = "pid_*_scale and contact_*_scale belong to the reference profile";
    else if (p->servo == NAO_SERVO_REFERENCE && p->damping_scale != 1.0)
        bad = "damping_scale has no meaning on the reference profile (no velocity loop): use "
              "pid_d_scale or contact_damping_scale";
    else if (p->servo == NAO_SERVO_REFERENCE && p->sole != NAO_SOLE_WEBOTS)
        bad = "the reference profile stands on Nao.proto's foot box (sole webots)";
    double dt = plant_step_s(p);
    double n = NAO_SIM_TICK_S / dt;
    if (!bad && fabs(n - (double)lround(n)) > 1e-6) bad = "timestep_s must divide the controller's tick";
    double np = NAO_REF_STEP_S / dt;
    if (!bad && p->servo == NAO_SERVO_REFERENCE && fabs(np - (double)lround(np)) > 1e-6)
        bad = "timestep_s must divide the reference world's 10 ms step too";
    if (!bad && s->plant_set) bad = "already set (nao_sim_set_plant edits the XML's values once)";
    for (int side = 0; side < NAO_SIDE_COUNT; side++) {
        sole_geom[side] = mj_name2id(m, mjOBJ_GEOM, side == NAO_SIDE_LEFT ? "l_sole_box" : "r_sole_box");
        if (!bad && p->sole == NAO_SOLE_WEBOTS &&
            (sole_geom[side] < 0 || m->geom_type[sole_geom[side]] != mjGEOM_BOX))
            bad = "no sole box geom (l_sole_box, r_sole_box) for the webots sole";
    }
    return bad;
}

/* The motor plant: the XML's actuators, scaled. */
static void motor_set_plant(nao_sim_t *s, const nao_plant_t *p)
{
    mjModel *m = s->m;
    for (int j = 0; j < NAO_JOINT_COUNT; j++) {
        if (s->actuator_id[j] < 0) continue;
        const actuator_prm_t q = actuator_prm(m, s->actuator_id[j]);
        q.gain[0] *= p->stiffness_scale;
        q.bias[1] *= p->stiffness_scale;
        q.bias[2] *= p->damping_scale;
        *q.stall *= p->torque_scale;
        q.range[0] *= p->torque_scale;
        q.range[1] *= p->torque_scale;
    }
}

/* Webots: tau = clamp(kv (v* - qdot), +-maxTorque), v* = clamp(P (target - q),
 * +-maxVelocity), computed by nao_sim_servo_update every step and applied as the
 * actuator's force (ctrl = force, no bias, no MuJoCo clamp: the clamp is ours).
 * The loop's damping is integrated implicitly through the armature h kv (docs/model.md
 * "Webots' law in MuJoCo"). No joint friction (Webots' default). */
static void webots_set_plant(nao_sim_t *s, const nao_plant_t *p)
{
    mjModel *m = s->m;
    for (int j = 0; j < NAO_JOINT_COUNT; j++) {
        const int a = s->actuator_id[j];
        if (a < 0) continue;
        const actuator_prm_t q = actuator_prm(m, a);
        int dof = m->jnt_dofadr[s->joint_id[j]];
        s->servo_p[j] = WB_P_PER_S * p->stiffness_scale;
        s->servo_vmax[j] = wb_vmax(j, &q);
        s->servo_kv[j] = NAO_WEBOTS_KV_NMS * p->damping_scale;
        s->servo_tau[j] = wb_tau(j, &q) * p->torque_scale;
        q.gain[0] = 1.0;
        q.bias[0] = q.bias[1] = q.bias[2] = 0.0;
        m->actuator_forcelimited[a] = 0; /* the clamp is nao_sim_servo_update's (servo_tau) */
        m->actuator_ctrllimited[a] = 0;
        s->servo_armature[j] = m->dof_armature[dof];
        m->dof_frictionloss[dof] = 0.0;
    }
    m->opt.integrator = mjINT_EULER;
    m->dof_frictionloss[m->jnt_dofadr[s->joint_id[NAO_R_HIP_YAW_PITCH]]] = 0.0;
}

/* Nao.proto's foot collision box on both soles. */
static void webots_soles(nao_sim_t *s, const int sole_geom[NAO_SIDE_COUNT])
{
    mjModel *m = s->m;
    for (int side = 0; side < NAO_SIDE_COUNT; side++) {
        int g = sole_geom[side];
        double *sz = m->geom_size + 3 * g, *pos = m->geom_pos + 3 * g;
        sz[0] = WB_SOLE_HX;
        sz[1] = WB_SOLE_HY;
        pos[0] = WB_SOLE_CX;
        pos[1] = side == NAO_SIDE_LEFT ? WB_SOLE_CY_LEFT : -WB_SOLE_CY_LEFT;
        m->geom_rbound[g] = sqrt(sz[0] * sz[0] + sz[1] * sz[1] + sz[2] * sz[2]);
    }
}

int nao_sim_set_plant(nao_sim_t *s, const nao_plant_t *p, char *err, int err_len)
{
    int sole_geom[NAO_SIDE_COUNT];
    const char *bad = plant_check(s, p, sole_geom);
    if (bad) {
        if (err && err_len > 0) snprintf(err, (size_t)err_len, "plant: %s", bad);
        return -1;
    }
    const double dt = plant_step_s(p);
    s->plant = *p;
    s->plant_set = 1;
    s->m->opt.timestep = dt;
    s->steps_per_tick = (int)lround(NAO_SIM_TICK_S / dt);
    s->steps_per_pid = (int)lround(NAO_REF_STEP_S / dt);
    if (p->servo == NAO_SERVO_MOTOR) motor_set_plant(s, p);
    if (p->servo == NAO_SERVO_REFERENCE) ref_set_plant(s, p);
    if (p->servo == NAO_SERVO_WEBOTS) webots_set_plant(s, p);
    if (p->sole == NAO_SOLE_WEBOTS) webots_soles(s, sole_geom);
    nao_sim_reset(s);
    return 0;
}

void nao_sim_close(nao_sim_t *s)
{
    if (s->d) {
        mj_deleteData(s->d);
    }
    if (s->m) {
        mj_deleteModel(s->m);
    }
    s->d = NULL;
    s->m = NULL;
}

int nao_sim_reset_key(nao_sim_t *s, const char *key_name)
{
    int key = mj_name2id(s->m, mjOBJ_KEY, key_name);
    if (key < 0) {
        return -1;
    }
    mj_resetDataKeyframe(s->m, s->d, key); /* qpos, qvel, act, ctrl of the keyframe */
    /* The keyframe's ctrl are the joint targets (kept in userdata, see step_tick). */
    mju_copy(s->d->userdata, s->d->ctrl, s->m->nu);
    for (int j = 0; j < NAO_JOINT_COUNT; j++) {
        int a = s->actuator_id[j != NAO_R_HIP_YAW_PITCH ? j : NAO_L_HIP_YAW_PITCH];
        s->target_rad[j] = s->d->ctrl[a];
        s->pid_integral[j] = 0.0; /* Webots resets the PID state with the world */
        s->pid_prev_err[j] = 0.0;
        s->servo_vstar[j] = 0.0;
    }
    s->pid_phase = 0;
    nao_sim_forward(s);
    return 0;
}

void nao_sim_reset(nao_sim_t *s)
{
    (void)nao_sim_reset_key(s, "straight");
}

/* Foot frame (body "l_ankle"/"r_ankle") coordinates of a world point. */
static void world_to_body(const mjData *d, int body, const double pw[3], double pb[3])
{
    const double *x = d->xpos + 3 * body;
    const double *r = d->xmat + 9 * body; /* row-major; columns = body axes in world */
    const double v[3] = {pw[0] - x[0], pw[1] - x[1], pw[2] - x[2]};
    for (int i = 0; i < 3; i++) {
        pb[i] = r[0 + i] * v[0] + r[3 + i] * v[1] + r[6 + i] * v[2];
    }
}

int nao_sim_fsr_weights(const double quad_xy[NAO_FSR_PER_FOOT][2], const double p_xy[2],
                        double w[NAO_FSR_PER_FOOT])
{
    /* Corners in enum order FL, FR, RL, RR. Parameters: u rear (0) -> front (1),
     * v right (0) -> left (1):  P(u,v) = (1-u)(1-v) RR + u(1-v) FR + u v FL + (1-u) v RL. */
    const double *fl = quad_xy[0], *fr = quad_xy[1], *rl = quad_xy[2], *rr = quad_xy[3];
    double u = 0.5, v = 0.5;
    int saturated = 0;
    for (int it = 0; it < NAO_SIM_BILINEAR_ITERS; it++) {
        double px = 0.0, py = 0.0;
        double c00 = (1 - u) * (1 - v), c10 = u * (1 - v), c11 = u * v, c01 = (1 - u) * v;
        px = c00 * rr[0] + c10 * fr[0] + c11 * fl[0] + c01 * rl[0];
        py = c00 * rr[1] + c10 * fr[1] + c11 * fl[1] + c01 * rl[1];
        double ex = px - p_xy[0], ey = py - p_xy[1];
        /* Jacobian dP/du, dP/dv. */
        double jux = (1 - v) * (fr[0] - rr[0]) + v * (fl[0] - rl[0]);
        double juy = (1 - v) * (fr[1] - rr[1]) + v * (fl[1] - rl[1]);
        double jvx = (1 - u) * (rl[0] - rr[0]) + u * (fl[0] - fr[0]);
        double jvy = (1 - u) * (rl[1] - rr[1]) + u * (fl[1] - fr[1]);
        double det = jux * jvy - jvx * juy;
        if (!(fabs(det) > 1e-12)) {
            break;
        }
        double du = (jvy * ex - jvx * ey) / det;
        double dv = (-juy * ex + jux * ey) / det;
        u -= du;
        v -= dv;
        if (!isfinite(u) || !isfinite(v)) {
            u = 0.5;
            v = 0.5;
            break;
        }
        if (fabs(du) + fabs(dv) < 1e-13) {
            break;
        }
    }
    /* Outside the sensor quadrilateral the reading saturates at its edge. */
    if (u < 0.0) { u = 0.0; saturated = 1; }
    if (u > 1.0) { u = 1.0; saturated = 1; }
    if (v < 0.0) { v = 0.0; saturated = 1; }
    if (v > 1.0) { v = 1.0; saturated = 1; }
    w[0] = u * v;             /* FL */
    w[1] = u * (1 - v);       /* FR */
    w[2] = (1 - u) * v;       /* RL */
    w[3] = (1 - u) * (1 - v); /* RR */
    return saturated;
}

/* Normal force and world position of contact i if it is between the floor and a geom of
 * body `body` (body < 0: any robot geom); returns 0 otherwise. */
static int floor_contact(const nao_sim_t *s, int i, int body, double *fn, double pos[3])
{
    const mjContact *c = s->d->contact + i;
    int other;
    if (c->geom1 == s->floor_geom) {
        other = c->geom2;
    } else if (c->geom2 == s->floor_geom) {
        other = c->geom1;
    } else {
        return 0;
    }
    if (body >= 0 && s->m->geom_bodyid[other] != body) {
        return 0;
    }
    mjtNum f[6];
    mj_contactForce(s->m, s->d, i, f);
    if (!(f[0] > 0.0)) {
        return 0;
    }
    *fn = f[0];
    pos[0] = c->pos[0];
    pos[1] = c->pos[1];
    pos[2] = c->pos[2];
    return 1;
}

static double foot_cop(const nao_sim_t *s, nao_side_t side, double cop_world[3])
{
    double sum = 0.0, acc[3] = {0.0, 0.0, 0.0};
    for (int i = 0; i < s->d->ncon; i++) {
        double fn, p[3];
        if (floor_contact(s, i, s->foot_body[side], &fn, p)) {
            sum += fn;
            for (int k = 0; k < 3; k++) {
                acc[k] += fn * p[k];
            }
        }
    }
    for (int k = 0; k < 3; k++) {
        cop_world[k] = sum > 0.0 ? acc[k] / sum : 0.0;
    }
    return sum;
}

double nao_sim_foot_force(const nao_sim_t *s, nao_side_t side)
{
    double cop[3];
    return foot_cop(s, side, cop);
}

int nao_sim_contact_cop(const nao_sim_t *s, double cop_world_m[2], double *fz_n)
{
    double sum = 0.0, ax = 0.0, ay = 0.0;
    for (int i = 0; i < s->d->ncon; i++) {
        double fn, p[3];
        if (floor_contact(s, i, -1, &fn, p)) {
            sum += fn;
            ax += fn * p[0];
            ay += fn * p[1];
        }
    }
    if (fz_n) {
        *fz_n = sum;
    }
    if (!(sum > 0.0)) {
        cop_world_m[0] = 0.0;
        cop_world_m[1] = 0.0;
        return 0;
    }
    cop_world_m[0] = ax / sum;
    cop_world_m[1] = ay / sum;
    return 1;
}

void nao_sim_fsr(const nao_sim_t *s, double fsr_n[NAO_FSR_COUNT])
{
    for (int side = 0; side < NAO_SIDE_COUNT; side++) {
        int first = side * NAO_FSR_PER_FOOT;
        double quad[NAO_FSR_PER_FOOT][2], w[NAO_FSR_PER_FOOT];
        for (int j = 0; j < NAO_FSR_PER_FOOT; j++) {
            int site = s->fsr_site[first + j];
            quad[j][0] = s->m->site_pos[3 * site];
            quad[j][1] = s->m->site_pos[3 * site + 1];
        }
        double cop_w[3], cop_f[3];
        double f = foot_cop(s, (nao_side_t)side, cop_w);
        if (!(f > 0.0)) {
            for (int j = 0; j < NAO_FSR_PER_FOOT; j++) {
                fsr_n[first + j] = 0.0;
            }
            continue;
        }
        world_to_body(s->d, s->foot_body[side], cop_w, cop_f);
        (void)nao_sim_fsr_weights((const double(*)[2])quad, cop_f, w);
        for (int j = 0; j < NAO_FSR_PER_FOOT; j++) {
            fsr_n[first + j] = f * w[j];
        }
    }
}

void nao_sim_torso_rpy(const nao_sim_t *s, double rpy_rad[3])
{
    const double *r = s->d->xmat + 9 * s->torso_body; /* R = Rz(yaw) Ry(pitch) Rx(roll) */
    double sp = -r[6];
    if (sp > 1.0) {
        sp = 1.0;
    }
    if (sp < -1.0) {
        sp = -1.0;
    }
    rpy_rad[0] = atan2(r[7], r[8]);
    rpy_rad[1] = asin(sp);
    rpy_rad[2] = atan2(r[3], r[0]);
}

void nao_sim_sense(const nao_sim_t *s, ctl_sensors_t *out)
{
    for (int j = 0; j < NAO_JOINT_COUNT; j++) {
        out->joint_rad[j] = (float)s->d->qpos[s->m->jnt_qposadr[s->joint_id[j]]];
    }
    double fsr[NAO_FSR_COUNT];
    nao_sim_fsr(s, fsr);
    for (int i = 0; i < NAO_FSR_COUNT; i++) {
        out->fsr_n[i] = (float)fsr[i];
    }
    for (int k = 0; k < 3; k++) {
        out->acc_m_s2[k] = (float)s->d->sensordata[s->acc_adr + k];
        out->gyro_rad_s[k] = (float)s->d->sensordata[s->gyro_adr + k];
    }
    double rpy[3];
    nao_sim_torso_rpy(s, rpy);
    out->torso_angle_rad[0] = (float)rpy[0];
    out->torso_angle_rad[1] = (float)rpy[1];
}

void nao_sim_command(nao_sim_t *s, const float joint_target_rad[NAO_JOINT_COUNT])
{
    for (int j = 0; j < NAO_JOINT_COUNT; j++) {
        if (!isfinite(joint_target_rad[j])) {
            continue; /* a non-finite target: keep the previous one */
        }
        /* the joint's range (the motor law's ctrlrange equals it; the webots law's ctrl is
         * a force) */
        const double *r = s->m->jnt_range + 2 * s->joint_id[j];
        double q = (double)joint_target_rad[j];
        s->target_rad[j] = q < r[0] ? r[0] : (q > r[1] ? r[1] : q);
        int a = s->actuator_id[j];
        if (a >= 0) s->d->userdata[a] = s->target_rad[j]; /* none: RHipYawPitch (coupled) */
    }
}

/* The webots loop in mode 0 (linear): force kv (v* - qdot) with the armature h kv, which
 * makes it kv (v* - qdot') at the end-of-step velocity (semi-implicit Euler); in mode +-1
 * (saturated): force +-maxTorque and no added armature. */
/* The webots loop's mode for the force kv (v* - qdot) it would need: linear within
 * +-maxTorque, else saturated on that side. */
static int wb_mode_for(double f, double tau) { return f > tau ? 1 : (f < -tau ? -1 : 0); }

static void wb_set_mode(nao_sim_t *s, int j, int mode)
{
    int a = s->actuator_id[j], dof = s->m->jnt_dofadr[s->joint_id[j]];
    s->servo_mode[j] = mode;
    s->m->dof_armature[dof] = s->servo_armature[j] + (mode ? 0.0 : s->m->opt.timestep * s->servo_kv[j]);
    s->d->ctrl[a] = mode ? mode * s->servo_tau[j] : s->servo_kv[j] * (s->servo_vstar[j] - s->d->qvel[dof]);
}

void nao_sim_servo_update(nao_sim_t *s)
{
    if (s->plant.servo == NAO_SERVO_REFERENCE) return; /* nao_sim_step runs the PID */
    if (s->plant.servo == NAO_SERVO_WEBOTS) {
        /* Webots position control: target velocity v* = P (target - q) within
         * +-maxVelocity, tracked by tau = clamp(kv (v* - qdot'), +-maxTorque) at the
         * end-of-step velocity qdot'. The loop mode is chosen at the current velocity. */
        const mjModel *m = s->m;
        for (int j = 0; j < NAO_JOINT_COUNT; j++) {
            int a = s->actuator_id[j];
            if (a < 0) continue;
            int dof = m->jnt_dofadr[s->joint_id[j]];
            double q = s->d->qpos[m->jnt_qposadr[s->joint_id[j]]];
            double vmax = s->servo_vmax[j];
            double v = s->servo_p[j] * (s->d->userdata[a] - q);
            v = v < -vmax ? -vmax : (v > vmax ? vmax : v);
            double f = s->servo_kv[j] * (v - s->d->qvel[dof]);
            s->servo_vstar[j] = v;
            wb_set_mode(s, j, wb_mode_for(f, s->servo_tau[j]));
        }
        return;
    }
    /* PWM duty saturation of the motor boards: the proportional term kp (target - q) can
     * not exceed the motor's stall torque (actuator user[0]), so ctrl is the target
     * clamped to q +- stall / kp. The back-EMF term and the current limit are in the
     * actuator itself (biasprm, forcerange). */
    const mjModel *m = s->m;
    for (int a = 0; a < m->nu; a++) {
        double q = s->d->qpos[m->jnt_qposadr[m->actuator_trnid[2 * a]]];
        double e_sat = m->actuator_user[a * m->nuser_actuator] / m->actuator_gainprm[a * mjNGAIN];
        double c = s->d->userdata[a];
        c = c < q - e_sat ? q - e_sat : (c > q + e_sat ? q + e_sat : c);
        s->d->ctrl[a] = c;
    }
}

/* ---- the reference plant's step (docs/model.md "The reference plant") ------------------ */

void nao_ode_contact_rows(const mjModel *m, mjData *d, const nao_ode_contact_t *c)
{
    const double h = m->opt.timestep;
    const double cfm = 1.0 / (c->k_n_m * h + c->c_n_s_m), erp = c->k_n_m * h * cfm;
    for (int i = 0; i < d->ncon; i++) {
        const mjContact *con = d->contact + i;
        int r = con->efc_address;
        if (r < 0 || d->efc_type[r] != mjCNSTR_CONTACT_ELLIPTIC) continue;
        /* normal row: J v(t+h) = target - CFM f; ODE's bounce raises the target */
        double vn = d->efc_vel[r], target = erp * (-con->dist) / h;
        int bouncy = con->geom1 == c->bounce_geom[0] || con->geom1 == c->bounce_geom[1] ||
                     con->geom2 == c->bounce_geom[0] || con->geom2 == c->bounce_geom[1];
        if (bouncy && -vn > c->bounce_vel_m_s && c->bounce * -vn > target) target = c->bounce * -vn;
        d->efc_R[r] = cfm / h;
        d->efc_D[r] = h / cfm;
        d->efc_aref[r] = (target - vn) / h;
        /* the solver's cone is the regularised one, mu sqrt(R_friction / R_normal) (MuJoCo's
         * mj_makeImpedance): with ODE's R it must be set again, else it is not mu's */
        d->contact[i].mu = con->friction[0] * sqrt(c->world_cfm / cfm);
        /* friction rows: no sliding, softened by the world's CFM */
        for (int k = 1; k < con->dim; k++) {
            d->efc_R[r + k] = c->world_cfm / h;
            d->efc_D[r + k] = h / c->world_cfm;
            d->efc_aref[r + k] = -d->efc_vel[r + k] / h;
        }
    }
}

/* ODE's joint motor: J v(t+h) = v* - CFM f with |f| <= maxTorque, as the dof's friction-loss
 * row (bounded by dof_frictionloss = maxTorque) with its reference moved to v*. */
static void ref_motor_rows(nao_sim_t *s)
{
    const mjModel *m = s->m;
    mjData *d = s->d;
    const double h = m->opt.timestep;
    for (int r = 0; r < d->nefc; r++) {
        if (d->efc_type[r] != mjCNSTR_FRICTION_DOF) continue;
        int j = s->joint_of_dof[d->efc_id[r]];
        if (j < 0) continue;
        d->efc_R[r] = NAO_REF_WORLD_CFM / h;
        d->efc_D[r] = h / NAO_REF_WORLD_CFM;
        d->efc_aref[r] = (s->servo_vstar[j] - d->efc_vel[r]) / h;
    }
}

void nao_ode_forward(const mjModel *m, mjData *d, const nao_ode_contact_t *c,
                     void (*more_rows)(void *ctx), void *ctx)
{
    mj_fwdPosition(m, d);
    mj_sensorPos(m, d);
    mj_fwdVelocity(m, d);
    mj_sensorVel(m, d);
    nao_ode_contact_rows(m, d, c);
    if (more_rows) more_rows(ctx);
    mj_fwdActuation(m, d);
    mj_fwdAcceleration(m, d);
    mj_fwdConstraint(m, d);
    mj_sensorAcc(m, d);
}

static void ref_motor_rows_cb(void *s) { ref_motor_rows((nao_sim_t *)s); }

/* mj_forward with ODE's rows in place of MuJoCo's (the reference plant), else mj_forward. */
void nao_sim_forward(nao_sim_t *s)
{
    if (s->plant.servo != NAO_SERVO_REFERENCE) mj_forward(s->m, s->d);
    else nao_ode_forward(s->m, s->d, &s->ode, ref_motor_rows_cb, s);
}

/* One world step from a forwarded state: the applied forces and v* may have changed since
 * the forward, so the smooth acceleration and the motor rows are redone, the constraints
 * solved, Euler integrates, and the new state is forwarded (its contacts, forces, sensors). */
static void ref_step(nao_sim_t *s)
{
    /* accounted as one step in MuJoCo's own step timer, as mj_step accounts itself */
    mjtNum t0 = mjcb_time ? mjcb_time() : 0.0;
    mj_fwdAcceleration(s->m, s->d);
    ref_motor_rows(s);
    mj_fwdConstraint(s->m, s->d);
    mj_Euler(s->m, s->d);
    nao_sim_forward(s);
    if (mjcb_time) s->d->timer[mjTIMER_STEP].duration += mjcb_time() - t0;
    s->d->timer[mjTIMER_STEP].number++;
}

void nao_sim_pid_update(nao_sim_t *s)
{
    if (s->plant.servo != NAO_SERVO_REFERENCE) return;
    const mjModel *m = s->m;
    const double ts = NAO_REF_STEP_S; /* the world step */
    for (int j = 0; j < NAO_JOINT_COUNT; j++) {
        double e = s->target_rad[j] - s->d->qpos[m->jnt_qposadr[s->joint_id[j]]];
        s->pid_integral[j] += e * ts;
        double v = s->servo_p[j] * e + s->pid_i[j] * s->pid_integral[j] +
                   s->pid_d[j] * (e - s->pid_prev_err[j]) / ts;
        s->pid_prev_err[j] = e;
        double vmax = s->servo_vmax[j];
        s->servo_vstar[j] = v < -vmax ? -vmax : (v > vmax ? vmax : v);
    }
}

void nao_sim_step(nao_sim_t *s)
{
    if (s->plant.servo == NAO_SERVO_REFERENCE) {
        if (s->pid_phase == 0) nao_sim_pid_update(s); /* every 10 ms of simulated time */
        s->pid_phase = (s->pid_phase + 1) % s->steps_per_pid;
        ref_step(s);
        return;
    }
    nao_sim_servo_update(s);
    if (s->plant.servo != NAO_SERVO_WEBOTS) {
        mj_step(s->m, s->d);
        return;
    }
    mjModel *m = s->m;
    mjData *d = s->d;
    /* The state mj_step reads (ctrl, userdata, mocap and applied forces are not changed). */
    mju_copy(s->wb_qpos, d->qpos, m->nq);
    mju_copy(s->wb_qvel, d->qvel, m->nv);
    mju_copy(s->wb_warm, d->qacc_warmstart, m->nv);
    double time_s = d->time;
    mj_step(m, d);
    /* Redo the step once if a loop's mode disagrees with its end-of-step velocity: a linear
     * loop that needed more than maxTorque, or a saturated one that reached its target. */
    int redo = 0;
    int mode[NAO_JOINT_COUNT];
    for (int j = 0; j < NAO_JOINT_COUNT; j++) {
        mode[j] = s->servo_mode[j];
        if (s->actuator_id[j] < 0) continue;
        double f = s->servo_kv[j] * (s->servo_vstar[j] - d->qvel[m->jnt_dofadr[s->joint_id[j]]]);
        double tau = s->servo_tau[j];
        int want = mode[j] == 0 ? wb_mode_for(f, tau) : (mode[j] * f > tau ? mode[j] : 0);
        if (want != mode[j]) {
            mode[j] = want;
            redo = 1;
        }
    }
    if (!redo) return;
    mju_copy(d->qpos, s->wb_qpos, m->nq);
    mju_copy(d->qvel, s->wb_qvel, m->nv);
    mju_copy(d->qacc_warmstart, s->wb_warm, m->nv);
    d->time = time_s;
    for (int j = 0; j < NAO_JOINT_COUNT; j++)
        if (s->actuator_id[j] >= 0) wb_set_mode(s, j, mode[j]);
    mj_step(m, d);
}

void nao_sim_step_tick(nao_sim_t *s)
{
    for (int i = 0; i < s->steps_per_tick; i++) nao_sim_step(s);
    /* Recompute positions, contacts, contact forces and sensors for the new state, so
     * that everything nao_sim_sense and friends read belongs to the same instant (the
     * reference plant's step ends with it already). */
    if (s->plant.servo != NAO_SERVO_REFERENCE) mj_forward(s->m, s->d);
}

void nao_sim_com(const nao_sim_t *s, double com_world_m[3])
{
    for (int k = 0; k < 3; k++) {
        com_world_m[k] = s->d->subtree_com[3 * s->torso_body + k];
    }
}

void nao_sim_fsr_site_world(const nao_sim_t *s, nao_fsr_t i, double p_world[3])
{
    for (int k = 0; k < 3; k++) {
        p_world[k] = s->d->site_xpos[3 * s->fsr_site[i] + k];
    }
}
