/* Every plant the bench offers (docs/model.md "Plants") stands: servos holding the stance
 * keyframe for 10 s, no controller, for each servo profile x sole. Checked against the
 * simulator's own contact forces: the feet carry the robot's weight, they do not slip,
 * the torso stays upright. The Webots law is checked against its definition: a small
 * HeadYaw step moves the joint at P x error, a large one at maxVelocity. Bad plants are
 * refused with a message naming the field. */
#include <math.h>
#include <string.h>

#include "model_test.h"

static void stand(nao_servo_law_t servo, nao_sole_t sole)
{
    nao_sim_t s;
    char err[256];
    open_or_die(&s);
    nao_plant_t p = NAO_PLANT_MOTOR_INIT;
    p.servo = servo;
    p.sole = sole;
    CHECK(nao_sim_set_plant(&s, &p, err, (int)sizeof err) == 0, "set_plant: %s", err);
    CHECK(nao_sim_reset_key(&s, "stance") == 0, "stance key");
    float target[NAO_JOINT_COUNT];
    for (int j = 0; j < NAO_JOINT_COUNT; j++) target[j] = (float)s.d->qpos[7 + j];
    double l0[2] = {s.d->site_xpos[3 * s.sole_site[0]], s.d->site_xpos[3 * s.sole_site[0] + 1]};
    double max_tilt = 0.0, max_slip = 0.0;
    for (int k = 0; k < 1000; k++) {
        nao_sim_command(&s, target);
        nao_sim_step_tick(&s);
        double rpy[3];
        nao_sim_torso_rpy(&s, rpy);
        max_tilt = fmax(max_tilt, fmax(fabs(rpy[0]), fabs(rpy[1])));
        const double *l = s.d->site_xpos + 3 * s.sole_site[0];
        if (k >= 50) max_slip = fmax(max_slip, hypot(l[0] - l0[0], l[1] - l0[1]));
        else { l0[0] = l[0]; l0[1] = l[1]; }
    }
    double fz = 0.0, cop[2];
    (void)nao_sim_contact_cop(&s, cop, &fz);
    double w = mj_getTotalmass(s.m) * 9.81;
    printf("plant %s servo, %s sole (step %.1f ms): 10 s tilt max %.4f rad, slip %.3f mm, feet %.2f N "
           "(weight %.2f)\n", nao_servo_name(servo), nao_sole_name(sole), 1e3 * s.m->opt.timestep,
           max_tilt, 1e3 * max_slip, fz, w);
    CHECK(max_tilt < 0.05, "%s/%s: tilt %.3f rad", nao_servo_name(servo), nao_sole_name(sole), max_tilt);
    CHECK(max_slip < 1e-3, "%s/%s: slip %.3f mm", nao_servo_name(servo), nao_sole_name(sole), 1e3 * max_slip);
    CHECK(fabs(fz - w) < 0.02 * w, "%s/%s: feet carry %.2f of %.2f N", nao_servo_name(servo),
          nao_sole_name(sole), fz, w);
    nao_sim_close(&s);
}

/* Peak HeadYaw speed after a step of size step_rad on the standing robot. */
static double head_step_speed(double step_rad, double *p_per_s, double *vmax)
{
    nao_sim_t s;
    char err[256];
    open_or_die(&s);
    nao_plant_t p = NAO_PLANT_MOTOR_INIT;
    p.servo = NAO_SERVO_WEBOTS;
    CHECK(nao_sim_set_plant(&s, &p, err, (int)sizeof err) == 0, "set_plant: %s", err);
    CHECK(nao_sim_reset_key(&s, "stance") == 0, "stance key");
    float target[NAO_JOINT_COUNT];
    for (int j = 0; j < NAO_JOINT_COUNT; j++) target[j] = (float)s.d->qpos[7 + j];
    for (int k = 0; k < 50; k++) {
        nao_sim_command(&s, target);
        nao_sim_step_tick(&s);
    }
    target[NAO_HEAD_YAW] += (float)step_rad;
    nao_sim_command(&s, target);
    int dof = s.m->jnt_dofadr[s.joint_id[NAO_HEAD_YAW]];
    double peak = 0.0;
    for (int i = 0; i < (int)lround(0.1 / s.m->opt.timestep); i++) { /* physics steps, 0.1 s */
        nao_sim_step(&s);
        peak = fmax(peak, fabs(s.d->qvel[dof]));
    }
    *p_per_s = s.servo_p[NAO_HEAD_YAW];
    *vmax = s.servo_vmax[NAO_HEAD_YAW];
    nao_sim_close(&s);
    return peak;
}

int main(void)
{
    for (int servo = 0; servo < NAO_SERVO_COUNT; servo++)
        for (int sole = 0; sole < NAO_SOLE_COUNT; sole++)
            if (servo != NAO_SERVO_REFERENCE || sole == NAO_SOLE_WEBOTS) /* its only sole */
                stand((nao_servo_law_t)servo, (nao_sole_t)sole);

    double pgain, vmax;
    double v_small = head_step_speed(0.05, &pgain, &vmax);
    double v_large = head_step_speed(1.5, &pgain, &vmax);
    printf("webots law, HeadYaw: step 0.05 rad -> peak %.3f rad/s (P x error = %.3f); step 1.5 rad -> "
           "%.3f rad/s (maxVelocity %.3f)\n", v_small, pgain * 0.05, v_large, vmax);
    CHECK(fabs(v_small - pgain * 0.05) < 0.1 * pgain * 0.05, "small step speed %.3f", v_small);
    /* A large step saturates the torque, then the speed: the joint reaches maxVelocity and
     * holds it (within 2 %). */
    CHECK(fabs(v_large - vmax) < 0.02 * vmax, "large step speed %.3f (maxVelocity %.3f)", v_large, vmax);

    /* refused plants name their field */
    {
        nao_sim_t s;
        char err[256] = "";
        open_or_die(&s);
        nao_plant_t p = NAO_PLANT_MOTOR_INIT;
        p.stiffness_scale = -1.0;
        CHECK(nao_sim_set_plant(&s, &p, err, (int)sizeof err) != 0 && strstr(err, "stiffness_scale"),
              "negative stiffness accepted (%s)", err);
        p.stiffness_scale = 1.0;
        p.timestep_s = 0.003;
        CHECK(nao_sim_set_plant(&s, &p, err, (int)sizeof err) != 0 && strstr(err, "timestep_s"),
              "3 ms step accepted (%s)", err);
        p.timestep_s = 0.0;
        p.torque_scale = NAN;
        CHECK(nao_sim_set_plant(&s, &p, err, (int)sizeof err) != 0 && strstr(err, "torque_scale"),
              "NaN torque scale accepted (%s)", err);
        p.torque_scale = 1.0;
        CHECK(nao_sim_set_plant(&s, &p, err, (int)sizeof err) == 0, "valid plant refused: %s", err);
        CHECK(nao_sim_set_plant(&s, &p, err, (int)sizeof err) != 0 && strstr(err, "already set"),
              "a second set_plant accepted (%s)", err);
        nao_sim_close(&s);
    }
    CHECK(nao_servo_parse("webots") == NAO_SERVO_WEBOTS && nao_servo_parse("rigid") < 0, "servo names");
    CHECK(nao_servo_parse("reference") == NAO_SERVO_REFERENCE, "servo names");
    CHECK(nao_sole_parse("nao") == NAO_SOLE_NAO && nao_sole_parse("") < 0, "sole names");
    return finish("test_model_plants");
}
