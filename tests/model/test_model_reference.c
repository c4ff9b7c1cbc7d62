/* The reference plant (docs/model.md "The reference plant") element by element, each against
 * its closed form:
 *  - ODE's soft contact: the standing robot rests on 8 points, each carrying k x depth, so
 *    the mean sink is m g / (8 k) (0.33 mm at 20 kN/m);
 *  - bounce: a box (tests/model/box_drop.xml) that hits the floor faster than the bounce
 *    velocity leaves it at the solution of ODE's rows with the target 0.3 x its approach
 *    speed (0.3 minus the CFM's softening); slower, with the target ERP depth / h: no bounce;
 *  - friction: the box sticks below mu m g and slides above it with mu times the normal force
 *    (the solver's regularised cone set consistently with ODE's rows);
 *  - the joint motor: a loaded joint is held while the load is below maxTorque, and slips
 *    with the motor row at exactly maxTorque above it;
 *  - the PID: the joint's discrete step response equals Webots' formula stepped by hand. */
#include <math.h>
#include <string.h>

#include "model_test.h"

#define G 9.81

static void open_reference(nao_sim_t *s, const nao_plant_t *p)
{
    char err[256];
    open_or_die(s);
    CHECK(nao_sim_set_plant(s, p, err, (int)sizeof err) == 0, "set_plant: %s", err);
    CHECK(nao_sim_reset_key(s, "stance") == 0, "stance key");
}

static void hold_stance(nao_sim_t *s, int ticks, float target[NAO_JOINT_COUNT])
{
    for (int j = 0; j < NAO_JOINT_COUNT; j++) target[j] = (float)s->d->qpos[7 + j];
    for (int k = 0; k < ticks; k++) {
        nao_sim_command(s, target);
        nao_sim_step_tick(s);
    }
}

/* The standing robot's sink against m g / (n k), and each point's force against k depth. */
static void test_sink(double k_scale)
{
    nao_sim_t s;
    nao_plant_t p = NAO_PLANT_REFERENCE_INIT;
    p.contact_stiffness_scale = k_scale;
    open_reference(&s, &p);
    float target[NAO_JOINT_COUNT];
    hold_stance(&s, 300, target);
    double k = NAO_REF_CONTACT_K_N_M * k_scale, depth = 0.0, worst = 0.0;
    int n = 0;
    for (int i = 0; i < s.d->ncon; i++) {
        const mjContact *c = s.d->contact + i;
        if (c->geom1 != s.floor_geom && c->geom2 != s.floor_geom) continue;
        mjtNum f[6];
        mj_contactForce(s.m, s.d, i, f);
        n++;
        depth += -c->dist;
        worst = fmax(worst, fabs(f[0] - k * -c->dist) / (k * -c->dist));
    }
    double w = mj_getTotalmass(s.m) * G, expect = w / (n > 0 ? n * k : 1.0);
    depth /= n > 0 ? n : 1;
    printf("reference contact k x%g: %d points, mean sink %.4f mm, m g / (n k) = %.4f mm; "
           "worst |f - k depth| / (k depth) = %.2g\n", k_scale, n, 1e3 * depth, 1e3 * expect, worst);
    CHECK(n == 8, "the feet rest on %d points, not 8 (4 corners of each sole box)", n);
    CHECK(fabs(depth - expect) < 0.05 * expect, "mean sink %.4f mm vs m g / (n k) %.4f mm", 1e3 * depth,
          1e3 * expect);
    CHECK(worst < 0.05, "a point's force differs from k x depth by %.1f %%", 100.0 * worst);
    nao_sim_close(&s);
}

/* One drop of the box: it starts at height z0 (bottom face) moving at vz0; returns the approach
 * speed a of the impact step and the velocity after it, and the closed form of that velocity
 * for 4 symmetric points: vz' = target - CFM f, vz' = vz + h (4 f / m - g). */
static void drop(double z0, double vz0, double g, double *a, double *vz_after, double *vz_formula,
                 int *bounced_target)
{
    char err[1000];
    mjModel *m = mj_loadXML("tests/model/box_drop.xml", NULL, err, (int)sizeof err);
    CHECK(m != NULL, "box_drop.xml: %s", err);
    if (!m) return;
    mjData *d = mj_makeData(m);
    m->opt.gravity[2] = -g;
    nao_ode_contact_t c = {NAO_REF_CONTACT_K_N_M, NAO_REF_CONTACT_C_N_S_M, NAO_REF_WORLD_CFM,
                           NAO_REF_BOUNCE, NAO_REF_BOUNCE_VEL_M_S,
                           {mj_name2id(m, mjOBJ_GEOM, "box"), -1}};
    const double h = m->opt.timestep, mass = 1.0;
    const double cfm = 1.0 / (c.k_n_m * h + c.c_n_s_m), erp = c.k_n_m * h * cfm;
    d->qpos[2] = z0 + 0.015;
    d->qvel[2] = vz0;
    *a = -1.0;
    for (int k = 0; k < 400 && *a < 0.0; k++) {
        nao_ode_forward(m, d, &c, NULL, NULL);
        if (d->ncon > 0) {
            CHECK(d->ncon == 4, "box on %d points, not its 4 corners", d->ncon);
            double vz = d->qvel[2], depth = -d->contact[0].dist;
            *a = -vz;
            double target = erp * depth / h;
            *bounced_target = *a > c.bounce_vel_m_s && c.bounce * *a > target;
            if (*bounced_target) target = c.bounce * *a;
            double f = (target - vz + g * h) / (4.0 * h / mass + cfm);
            *vz_formula = target - cfm * f;
        }
        mj_Euler(m, d);
        if (*a >= 0.0) *vz_after = d->qvel[2];
    }
    CHECK(*a >= 0.0, "the box never reached the floor");
    mj_deleteData(d);
    mj_deleteModel(m);
}

static void test_bounce(void)
{
    double a, v, vf;
    int bounced;
    /* dropped from 50 mm: impact near 1 m/s */
    drop(0.05, 0.0, G, &a, &v, &vf, &bounced);
    printf("box dropped 50 mm: impact %.4f m/s, leaves at %.5f m/s (formula %.5f, %.3f x impact)\n",
           a, v, vf, v / a);
    CHECK(bounced, "a %.3f m/s impact did not bounce", a);
    CHECK(fabs(v - vf) < 1e-6, "rebound %.6f m/s vs ODE's rows %.6f m/s", v, vf);
    CHECK(v / a > 0.25 && v / a <= 0.3, "rebound ratio %.3f, not 0.3 less the CFM's softening", v / a);
    /* without gravity, either side of the bounce velocity (3 mm/s) */
    drop(1e-4, -0.004, 0.0, &a, &v, &vf, &bounced);
    printf("box at %.4f m/s: leaves at %.6f m/s (formula %.6f)\n", a, v, vf);
    CHECK(bounced && fabs(v - vf) < 1e-7, "4 mm/s: bounced %d, %.7f vs %.7f m/s", bounced, v, vf);
    CHECK(v > 0.0, "4 mm/s: the box does not leave the floor (%.6f m/s)", v);
    drop(1e-4, -0.002, 0.0, &a, &v, &vf, &bounced);
    printf("box at %.4f m/s: leaves at %.6f m/s (formula %.6f)\n", a, v, vf);
    CHECK(!bounced && fabs(v - vf) < 1e-7, "2 mm/s: bounced %d, %.7f vs %.7f m/s", bounced, v, vf);
    CHECK(v < 0.3 * a, "2 mm/s: rebound %.6f m/s (no bounce below the bounce velocity)", v);
}

/* The box resting on the floor, pulled along x at its CoM by load x mu m g: it sticks below
 * mu (the friction rows carry the load), and above it slides with the friction force on the
 * cone, mu times the normal force. mu = 0.5 here: at the feet's 7 the pull would tip the box
 * over its edge (at 48 N) before it slides. */
static void test_friction(void)
{
    char err[1000];
    mjModel *m = mj_loadXML("tests/model/box_drop.xml", NULL, err, (int)sizeof err);
    CHECK(m != NULL, "box_drop.xml: %s", err);
    if (!m) return;
    nao_ode_contact_t c = {NAO_REF_CONTACT_K_N_M, NAO_REF_CONTACT_C_N_S_M, NAO_REF_WORLD_CFM,
                           NAO_REF_BOUNCE, NAO_REF_BOUNCE_VEL_M_S, {-1, -1}};
    const double mu = 0.5, w = 1.0 * G;
    m->geom_friction[3 * mj_name2id(m, mjOBJ_GEOM, "box")] = mu;
    m->geom_friction[3 * mj_name2id(m, mjOBJ_GEOM, "floor")] = mu;
    for (int pass = 0; pass < 2; pass++) {
        mjData *d = mj_makeData(m);
        double load = pass == 0 ? 0.9 : 1.1;
        d->qpos[2] = 0.015 - 0.0003;
        for (int k = 0; k < 100; k++) { /* settle */
            nao_ode_forward(m, d, &c, NULL, NULL);
            mj_Euler(m, d);
        }
        d->xfrc_applied[6 * 1 + 0] = load * mu * w;
        double x0 = d->qpos[0], worst = 0.0, ft = 0.0, fn = 0.0;
        int airborne = 0;
        for (int k = 0; k < 30; k++) {
            nao_ode_forward(m, d, &c, NULL, NULL);
            ft = fn = 0.0;
            for (int i = 0; i < d->ncon; i++) {
                mjtNum f[6];
                mj_contactForce(m, d, i, f);
                fn += f[0];
                ft += hypot(f[1], f[2]);
            }
            if (d->ncon == 0) airborne++;
            else if (k > 0) /* its first step still carries the start */
                worst = fmax(worst, pass == 0 ? fabs(ft - load * mu * w) / (load * mu * w)
                                              : fabs(ft - mu * fn) / (mu * fn));
            mj_Euler(m, d);
        }
        double dx = d->qpos[0] - x0;
        printf("box pulled at %.1f x mu m g: worst friction error %.2g (of the load sticking, of mu x "
               "normal sliding), moved %.4f m in 0.3 s, %d of 30 steps without contact\n", load, worst,
               dx, airborne);
        if (pass == 0) {
            CHECK(worst < 0.01, "sticking: friction off the load by %.2g", worst);
            CHECK(fabs(dx) < 1e-4, "sticking box moved %.5f m", dx);
        } else {
            /* sliding box: a = (1.1 - 1) mu g, 22 mm in 0.3 s */
            CHECK(worst < 1e-6, "sliding: friction off mu x normal by %.2g", worst);
            CHECK(fabs(dx - 0.5 * 0.1 * mu * G * 0.09) < 0.005, "the box slid %.4f m, not 22 mm", dx);
        }
        mj_deleteData(d);
    }
    mj_deleteModel(m);
}

/* The motor row of HeadYaw on the standing robot against an external torque. */
static void test_motor(void)
{
    nao_sim_t s;
    nao_plant_t p = NAO_PLANT_REFERENCE_INIT;
    open_reference(&s, &p);
    float target[NAO_JOINT_COUNT];
    hold_stance(&s, 100, target);
    int j = NAO_HEAD_YAW, dof = s.m->jnt_dofadr[s.joint_id[j]];
    double tau_max = s.servo_tau[j];
    CHECK(fabs(s.m->dof_frictionloss[s.m->jnt_dofadr[s.joint_id[NAO_L_KNEE_PITCH]]] - 9.8) < 1e-12 &&
              fabs(s.m->dof_frictionloss[s.m->jnt_dofadr[s.joint_id[NAO_R_HIP_YAW_PITCH]]] - 14.8) < 1e-12,
          "leg motor bounds are not Nao.proto's maxTorque");
    for (int pass = 0; pass < 2; pass++) {
        double load = (pass == 0 ? 0.5 : 1.5) * tau_max, q0 = s.d->qpos[7 + j], f = 0.0;
        s.d->qfrc_applied[dof] = load;
        for (int k = 0; k < 20; k++) {
            nao_sim_command(&s, target);
            nao_sim_step_tick(&s);
        }
        for (int r = 0; r < s.d->nefc; r++)
            if (s.d->efc_type[r] == mjCNSTR_FRICTION_DOF && s.d->efc_id[r] == dof) f = s.d->efc_force[r];
        double dq = s.d->qpos[7 + j] - q0;
        printf("HeadYaw load %.3f N m (maxTorque %.3f): motor %.6f N m, moved %.5f rad in 0.2 s\n",
               load, tau_max, f, dq);
        if (pass == 0) {
            CHECK(fabs(f + load) < 0.01 * load, "held: motor %.5f vs load %.5f N m", f, load);
            CHECK(fabs(dq) < 1e-3, "held joint moved %.5f rad", dq);
        } else {
            CHECK(fabs(fabs(f) - tau_max) < 1e-9 * tau_max, "slipping: motor %.9f vs maxTorque %.9f", f,
                  tau_max);
            CHECK(dq > 0.01, "the overloaded joint did not slip (%.5f rad)", dq);
        }
        s.d->qfrc_applied[dof] = 0.0;
        nao_sim_reset_key(&s, "stance");
        hold_stance(&s, 100, target);
    }
    nao_sim_close(&s);
}

/* HeadYaw's response to a target step against Webots' PID stepped by hand with an ideal motor
 * (the joint moves at v* over the step: e' = e - T v*), and the v* the plant used against the
 * formula on the measured error. */
static void test_pid(double i_scale, double d_scale)
{
    nao_sim_t s;
    nao_plant_t p = NAO_PLANT_REFERENCE_INIT;
    p.pid_i_scale = i_scale;
    p.pid_d_scale = d_scale;
    open_reference(&s, &p);
    float target[NAO_JOINT_COUNT];
    hold_stance(&s, 100, target);
    const int j = NAO_HEAD_YAW, qa = s.m->jnt_qposadr[s.joint_id[j]];
    const double T = 0.01, P = NAO_REF_PID_P, I = NAO_REF_PID_I * i_scale, D = NAO_REF_PID_D * d_scale;
    const double step = 0.02, goal = s.d->qpos[qa] + step;
    /* the formula's state starts from the plant's own (the hold left a tiny error) */
    double e = goal - s.d->qpos[qa], integ = s.pid_integral[j], prev = s.pid_prev_err[j];
    double e_meas_prev = prev, integ_meas = integ, worst_traj = 0.0, worst_v = 0.0;
    target[j] = (float)goal;
    for (int k = 0; k < 40; k++) {
        double em = goal - s.d->qpos[qa];
        /* the formula on the measured error: exactly what the plant must compute */
        integ_meas += em * T;
        double v_meas = P * em + I * integ_meas + D * (em - e_meas_prev) / T;
        e_meas_prev = em;
        /* the formula alone (ideal motor) */
        integ += e * T;
        double v = P * e + I * integ + D * (e - prev) / T;
        prev = e;
        nao_sim_command(&s, target);
        nao_sim_step_tick(&s);
        worst_v = fmax(worst_v, fabs(s.servo_vstar[j] - v_meas));
        e -= T * v;
        worst_traj = fmax(worst_traj, fabs((goal - s.d->qpos[qa]) - e));
    }
    printf("PID I x%g D x%g: HeadYaw 0.02 rad step, v* vs formula %.2g rad/s, trajectory vs the "
           "ideal-motor formula %.2g rad over 0.4 s\n", i_scale, d_scale, worst_v, worst_traj);
    CHECK(worst_v < 1e-4, "v* %.3g rad/s from the formula (target as float)", worst_v);
    CHECK(worst_traj < 2e-4, "step response %.3g rad from the formula", worst_traj);
    nao_sim_close(&s);
}

int main(void)
{
    test_sink(1.0);
    test_sink(2.0);
    test_bounce();
    test_friction();
    test_motor();
    test_pid(1.0, 1.0);
    test_pid(0.0, 0.0);
    return finish("test_model_reference");
}
