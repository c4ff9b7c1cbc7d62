/* NAO H25 V5 kinematics; see kin.h and docs/kinematics.md (docs/sources.md §1, §2, §6).
 *
 * Leg chain (s = +1 left, -1 right; all link frames aligned with the torso at zero):
 *   sole = T(0, s*Hy, -Hz) R(n_s, q1) Rx(q2) Ry(q3) T(0,0,-L1) Ry(q4) T(0,0,-L2)
 *          Ry(q5) Rx(q6) T(0,0,-F),      n_s = (0, 1, -s)/sqrt(2).
 * With Q = Rx(-s*pi/4):  Q R(n_s, q) Q^T = Rz(-s*q), so in the "de-tilted" hip frame the
 * tilted HipYawPitch is a plain yaw and the hip roll is shifted by -s*pi/4. */
#include "kin.h"

#include <math.h>
#include <stddef.h>

#define KIN_SQRT1_2   0.70710678f
#define KIN_PI_4      0.78539816f
/* A target farther than L1 + L2 + this is reported unreachable (absorbs float rounding
 * of targets made by forward kinematics with a straight knee). */
#define KIN_REACH_TOL_M 1e-6f
/* A joint beyond its limit by less than this is clamped without raising KIN_LIMITED. */
#define KIN_LIMIT_TOL_RAD 1e-5f
/* Ankle targets farther than this from the hip (any axis) are scaled back to it. */
#define KIN_FAR_M 10.0f

/* ---------------------------------------------------------------- default parameters */

typedef struct {
    float mass_kg;
    float com_mm[3];
} kin_mass_row_t;

/* docs/sources.md §2.2 (ROS-V5 URDF): index 0 torso, 1 + j the link moved by joint j. */
static const kin_mass_row_t kin_v5_mass[KIN_LINKS] = {
    { 1.04956f, { -4.13f, 0.00f, 43.42f } },    /* torso                       */
    { 0.07842f, { -0.01f, 0.00f, -27.42f } },   /* Neck        HeadYaw         */
    { 0.60533f, { -1.12f, 0.00f, 52.58f } },    /* Head        HeadPitch       */
    { 0.09304f, { -1.65f, -26.63f, 0.14f } },   /* LShoulder   LShoulderPitch  */
    { 0.15777f, { 24.55f, 5.63f, 3.30f } },     /* LBicep      LShoulderRoll   */
    { 0.06483f, { -27.44f, 0.00f, -0.14f } },   /* LElbow      LElbowYaw       */
    { 0.07761f, { 25.56f, 2.81f, 0.76f } },     /* LForeArm    LElbowRoll      */
    { 0.18533f, { 34.34f, -0.88f, 3.08f } },    /* l_wrist     LWristYaw       */
    { 0.06981f, { -7.81f, -11.14f, 26.61f } },  /* LPelvis     LHipYawPitch    */
    { 0.14053f, { -15.49f, 0.29f, -5.15f } },   /* LHip        LHipRoll        */
    { 0.38968f, { 1.38f, 2.21f, -53.73f } },    /* LThigh      LHipPitch       */
    { 0.30142f, { 4.53f, 2.25f, -49.36f } },    /* LTibia      LKneePitch      */
    { 0.13416f, { 0.45f, 0.29f, 6.85f } },      /* LAnklePitch LAnklePitch     */
    { 0.17184f, { 25.42f, 3.30f, -32.39f } },   /* l_ankle     LAnkleRoll      */
    { 0.06981f, { -7.81f, 11.14f, 26.61f } },   /* RPelvis     RHipYawPitch    */
    { 0.14053f, { -15.49f, -0.29f, -5.15f } },  /* RHip        RHipRoll        */
    { 0.38968f, { 1.38f, -2.21f, -53.73f } },   /* RThigh      RHipPitch       */
    { 0.30142f, { 4.53f, -2.25f, -49.36f } },   /* RTibia      RKneePitch      */
    { 0.13416f, { 0.45f, -0.29f, 6.85f } },     /* RAnklePitch RAnklePitch     */
    { 0.17184f, { 25.42f, -3.30f, -32.39f } },  /* r_ankle     RAnkleRoll      */
    { 0.09304f, { -1.65f, 26.63f, 0.14f } },    /* RShoulder   RShoulderPitch  */
    { 0.15777f, { 24.55f, -5.63f, 3.30f } },    /* RBicep      RShoulderRoll   */
    { 0.06483f, { -27.44f, 0.00f, -0.14f } },   /* RElbow      RElbowYaw       */
    { 0.07761f, { 25.56f, -2.81f, 0.76f } },    /* RForeArm    RElbowRoll      */
    { 0.18533f, { 34.34f, 0.88f, 3.08f } },     /* r_wrist     RWristYaw       */
};

/* docs/sources.md §3.1, rad, nao_joint_t order: { min, max }. */
static const float kin_v5_limits[NAO_JOINT_COUNT][2] = {
    { -2.0857f, 2.0857f },    /* HeadYaw         */
    { -0.6720f, 0.5149f },    /* HeadPitch       */
    { -2.0857f, 2.0857f },    /* LShoulderPitch  */
    { -0.3142f, 1.3265f },    /* LShoulderRoll   */
    { -2.0857f, 2.0857f },    /* LElbowYaw       */
    { -1.5446f, -0.0349f },   /* LElbowRoll      */
    { -1.8238f, 1.8238f },    /* LWristYaw       */
    { -1.14529f, 0.74072f },  /* LHipYawPitch    */
    { -0.37944f, 0.79046f },  /* LHipRoll        */
    { -1.53589f, 0.48398f },  /* LHipPitch       */
    { -0.09233f, 2.11255f },  /* LKneePitch      */
    { -1.18944f, 0.92258f },  /* LAnklePitch     */
    { -0.39776f, 0.76899f },  /* LAnkleRoll      */
    { -1.14529f, 0.74072f },  /* RHipYawPitch    */
    { -0.79046f, 0.37944f },  /* RHipRoll        */
    { -1.53589f, 0.48398f },  /* RHipPitch       */
    { -0.10308f, 2.12020f },  /* RKneePitch      */
    { -1.18630f, 0.93201f },  /* RAnklePitch     */
    { -0.76899f, 0.39776f },  /* RAnkleRoll      */
    { -2.0857f, 2.0857f },    /* RShoulderPitch  */
    { -1.3265f, 0.3142f },    /* RShoulderRoll   */
    { -2.0857f, 2.0857f },    /* RElbowYaw       */
    { 0.0349f, 1.5446f },     /* RElbowRoll      */
    { -1.8238f, 1.8238f },    /* RWristYaw       */
};

/* Joint axes of the body tree. */
typedef enum { AX_X = 0, AX_Y, AX_Z, AX_HYP_L, AX_HYP_R } kin_axis_t;

/* Per joint j (nao_joint_t order): its axis, and the link index (0 = torso, 1 + joint)
 * of its parent. Every parent index is smaller than 1 + j, so one forward pass places
 * every link and one backward pass accumulates every subtree. */
static const uint8_t kin_axis[NAO_JOINT_COUNT] = {
    AX_Z, AX_Y,                              /* head                     */
    AX_Y, AX_Z, AX_X, AX_Z, AX_X,            /* left arm                 */
    AX_HYP_L, AX_X, AX_Y, AX_Y, AX_Y, AX_X,  /* left leg                 */
    AX_HYP_R, AX_X, AX_Y, AX_Y, AX_Y, AX_X,  /* right leg                */
    AX_Y, AX_Z, AX_X, AX_Z, AX_X,            /* right arm                */
};
static const uint8_t kin_parent[NAO_JOINT_COUNT] = {
    0, 1,
    0, 3, 4, 5, 6,
    0, 8, 9, 10, 11, 12,
    0, 14, 15, 16, 17, 18,
    0, 20, 21, 22, 23,
};

void kin_params_default(kin_params_t *p)
{
    int i;
    int k;
    p->hip_offset_y_m = 0.050f;
    p->hip_offset_z_m = 0.085f;
    p->thigh_m = 0.100f;
    p->tibia_m = 0.1029f;
    p->foot_height_m = 0.04519f;
    for (i = 0; i < NAO_JOINT_COUNT; ++i) {
        p->q_min_rad[i] = kin_v5_limits[i][0];
        p->q_max_rad[i] = kin_v5_limits[i][1];
    }
    for (i = 0; i < KIN_LINKS; ++i) {
        p->link[i].mass_kg = kin_v5_mass[i].mass_kg;
        for (k = 0; k < 3; ++k) {
            p->link[i].com_m[k] = 0.001f * kin_v5_mass[i].com_mm[k];
        }
    }
    p->neck_offset_z_m = 0.1265f;
    p->shoulder_offset_y_m = 0.098f;
    p->shoulder_offset_z_m = 0.100f;
    p->upper_arm_m = 0.105f;
    p->elbow_offset_y_m = 0.015f;
    p->lower_arm_m = 0.05595f;
}

static bool pos_len(float x)
{
    return isfinite(x) && x > 0.0f;
}

static bool nonneg_len(float x)
{
    return isfinite(x) && x >= 0.0f;
}

bool kin_params_valid(const kin_params_t *p)
{
    bool ok = pos_len(p->thigh_m) && pos_len(p->tibia_m) && nonneg_len(p->hip_offset_y_m) &&
              nonneg_len(p->hip_offset_z_m) && nonneg_len(p->foot_height_m) &&
              nonneg_len(p->neck_offset_z_m) && nonneg_len(p->shoulder_offset_y_m) &&
              isfinite(p->shoulder_offset_z_m) && nonneg_len(p->upper_arm_m) &&
              nonneg_len(p->elbow_offset_y_m) && nonneg_len(p->lower_arm_m);
    float total = 0.0f;
    int i;
    int k;
    for (i = 0; i < NAO_JOINT_COUNT; ++i) {
        ok = ok && isfinite(p->q_min_rad[i]) && isfinite(p->q_max_rad[i]) &&
             p->q_min_rad[i] <= p->q_max_rad[i];
    }
    for (i = 0; i < KIN_LINKS; ++i) {
        ok = ok && isfinite(p->link[i].mass_kg) && p->link[i].mass_kg >= 0.0f;
        for (k = 0; k < 3; ++k) {
            ok = ok && isfinite(p->link[i].com_m[k]);
        }
        total += p->link[i].mass_kg;
    }
    return ok && total > 0.0f;
}

/* ---------------------------------------------------------------- float trig
 * Own sin/cos/atan2 for the bounded angles of this module: no libm calls (same results on
 * the host and the MCU, no large-argument reduction code on the stack path, and a few
 * times cheaper than newlib's). Polynomials: the classic Cephes single-precision minimax
 * coefficients; measured error: sin/cos <= 8e-8, atan2 <= 2.5e-7 (~1 ulp near pi). */

#define KIN_TRIG_MAX_RAD 1e6f /* larger |x| (meaningless in float) are read as 0 */

/* s = sin x, c = cos x (declared in kin.h). Reduction x = k pi/2 + r, |r| <= pi/4, pi/2 in three parts so
 * k * part is exact for |k| < 2^16. */
void kin_sincos(float x, float *s, float *c)
{
    const float dp1 = 1.5703125f;
    const float dp2 = 4.837512969970703125e-4f;
    const float dp3 = 7.54978995489188216e-8f;
    float r;
    float z;
    float sr;
    float cr;
    int k;
    if (!(fabsf(x) <= KIN_TRIG_MAX_RAD)) {
        x = 0.0f;
    }
    if (fabsf(x) <= 0.78539816f) { /* most joint angles: no reduction */
        k = 0;
        r = x;
    } else {
        float kf;
        k = (int)(x * 0.63661977f + ((x >= 0.0f) ? 0.5f : -0.5f));
        kf = (float)k;
        r = ((x - kf * dp1) - kf * dp2) - kf * dp3;
    }
    z = r * r;
    sr = ((-1.9515295891e-4f * z + 8.3321608736e-3f) * z - 1.6666654611e-1f) * z * r + r;
    cr = ((2.443315711809948e-5f * z - 1.388731625493765e-3f) * z + 4.166664568298827e-2f) *
             z * z - 0.5f * z + 1.0f;
    switch ((unsigned)k & 3u) {
    case 0u:
        *s = sr;
        *c = cr;
        break;
    case 1u:
        *s = cr;
        *c = -sr;
        break;
    case 2u:
        *s = -sr;
        *c = -cr;
        break;
    default:
        *s = -cr;
        *c = sr;
        break;
    }
}

/* n * pi/4 (n = 0..4) as a float plus its remainder. */
static const float kin_quarter_pi_hi[5] = { 0.0f, 0.78539818525f, 1.57079637051f,
                                            2.35619449615f, 3.14159274101f };
static const float kin_quarter_pi_lo[5] = { 0.0f, -2.1855695e-8f, -4.3711390e-8f,
                                            -5.9624403e-9f, -8.7422780e-8f };

/* atan2 for finite y, x; atan2(0, 0) = 0 (declared in kin.h). The octant and the pi/8
 * reduction are folded into one constant n * pi/4, so the result is that constant +- the
 * polynomial, rounded once. */
float kin_atan2(float y, float x)
{
    const float ax = fabsf(x);
    const float ay = fabsf(y);
    const bool swap = ay > ax;
    const float num = swap ? ax : ay;
    const float den = swap ? ay : ax;
    float t;
    float z;
    float poly;
    float a;
    int n = 0;
    int idx;
    bool neg;
    if (!(den > 0.0f)) {
        return 0.0f;
    }
    t = num / den; /* [0, 1] */
    if (t > 0.41421356f) { /* tan(pi/8): atan t = pi/4 + atan((t - 1)/(t + 1)) */
        n = 1;
        t = (t - 1.0f) / (t + 1.0f);
    }
    z = t * t;
    poly = (((8.05374449538e-2f * z - 1.38776856032e-1f) * z + 1.99777106478e-1f) * z -
            3.33329491539e-1f) * z * t + t;
    /* first-octant angle n pi/4 + poly; then pi/2 - . (swap), pi - . (x < 0) */
    if (!swap && !(x < 0.0f)) {
        idx = n;
        neg = false;
    } else if (swap && !(x < 0.0f)) {
        idx = 2 - n;
        neg = true;
    } else if (swap) {
        idx = 2 + n;
        neg = false;
    } else {
        idx = 4 - n;
        neg = true;
    }
    a = (neg ? (kin_quarter_pi_hi[idx] - poly) : (kin_quarter_pi_hi[idx] + poly)) +
        kin_quarter_pi_lo[idx];
    return (y < 0.0f) ? -a : a;
}

/* acos for c in [-1, 1] (callers clamp), via atan2 for accuracy near |c| = 1. */
static float kin_acos(float c)
{
    return kin_atan2(sqrtf((1.0f - c) * (1.0f + c)), c);
}

static float kin_maxf(float a, float b)
{
    return (a > b) ? a : b;
}

static float kin_minf(float a, float b)
{
    return (a < b) ? a : b;
}

/* ---------------------------------------------------------------- small helpers */

static float side_sign(nao_side_t side)
{
    return (side == NAO_SIDE_LEFT) ? 1.0f : -1.0f;
}

static float finite_or_zero(float x)
{
    return isfinite(x) ? x : 0.0f;
}

/* Clamp *q to [lo, hi]. Returns CLAMP_NONE if it was inside, CLAMP_TOL if it was beyond
 * a limit by less than KIN_LIMIT_TOL_RAD (rounding), CLAMP_LIMIT otherwise. */
enum { CLAMP_NONE = 0, CLAMP_TOL = 1, CLAMP_LIMIT = 2 };
static int clamp_angle(float *q, float lo, float hi)
{
    int res = CLAMP_NONE;
    if (*q < lo) {
        res = (*q < lo - KIN_LIMIT_TOL_RAD) ? CLAMP_LIMIT : CLAMP_TOL;
        *q = lo;
    } else if (*q > hi) {
        res = (*q > hi + KIN_LIMIT_TOL_RAD) ? CLAMP_LIMIT : CLAMP_TOL;
        *q = hi;
    } else {
        /* inside */
    }
    return res;
}

/* out = rotation about `axis` by the angle (c = cos, s = sin) applied to v (out may be v). */
static void rot_vec(kin_axis_t axis, float c, float s, const float v[3], float out[3])
{
    const float x = v[0];
    const float y = v[1];
    const float z = v[2];
    switch (axis) {
    case AX_X:
        out[0] = x;
        out[1] = c * y - s * z;
        out[2] = s * y + c * z;
        break;
    case AX_Y:
        out[0] = c * x + s * z;
        out[1] = y;
        out[2] = -s * x + c * z;
        break;
    case AX_Z:
        out[0] = c * x - s * y;
        out[1] = s * x + c * y;
        out[2] = z;
        break;
    case AX_HYP_L:
    case AX_HYP_R:
    default: {
        /* Rodrigues about n = (0, 1, -sg)/sqrt(2): c v + s (n x v) + (1 - c)(n . v) n. */
        const float sg = (axis == AX_HYP_L) ? 1.0f : -1.0f;
        const float ny = KIN_SQRT1_2;
        const float nz = -sg * KIN_SQRT1_2;
        const float nd = (1.0f - c) * (ny * y + nz * z);
        out[0] = c * x + s * (ny * z - nz * y);
        out[1] = c * y + s * (nz * x) + nd * ny;
        out[2] = c * z - s * (ny * x) + nd * nz;
        break;
    }
    }
}

/* r = r * Rot(axis, angle): each column of Rot mapped through r. */
static void mat_rot_post(float r[3][3], kin_axis_t axis, float c, float s)
{
    float col[3][3];
    int i;
    int k;
    for (k = 0; k < 3; ++k) {
        float e[3] = { 0.0f, 0.0f, 0.0f };
        e[k] = 1.0f;
        rot_vec(axis, c, s, e, e); /* column k of Rot */
        for (i = 0; i < 3; ++i) {
            col[k][i] = r[i][0] * e[0] + r[i][1] * e[1] + r[i][2] * e[2];
        }
    }
    for (i = 0; i < 3; ++i) {
        for (k = 0; k < 3; ++k) {
            r[i][k] = col[k][i];
        }
    }
}

static void mat_identity(float r[3][3])
{
    int i;
    int k;
    for (i = 0; i < 3; ++i) {
        for (k = 0; k < 3; ++k) {
            r[i][k] = (i == k) ? 1.0f : 0.0f;
        }
    }
}

void kin_rot_rpy(float roll_rad, float pitch_rad, float yaw_rad, float r[3][3])
{
    float cr, sr, cp, sp, cy, sy;
    kin_sincos(roll_rad, &sr, &cr);
    kin_sincos(pitch_rad, &sp, &cp);
    kin_sincos(yaw_rad, &sy, &cy);
    r[0][0] = cy * cp;
    r[0][1] = cy * sp * sr - sy * cr;
    r[0][2] = cy * sp * cr + sy * sr;
    r[1][0] = sy * cp;
    r[1][1] = sy * sp * sr + cy * cr;
    r[1][2] = sy * sp * cr - cy * sr;
    r[2][0] = -sp;
    r[2][1] = cp * sr;
    r[2][2] = cp * cr;
}

/* ---------------------------------------------------------------- leg forward kinematics */

void kin_leg_fk(const kin_params_t *p, nao_side_t side, const float q_rad[NAO_LEG_JOINTS],
                kin_pose_t *ankle, kin_pose_t *sole)
{
    const float sg = side_sign(side);
    const float q1 = finite_or_zero(q_rad[0]);
    const float q2 = finite_or_zero(q_rad[1]);
    const float q3 = finite_or_zero(q_rad[2]);
    const float q4 = finite_or_zero(q_rad[3]);
    const float q5 = finite_or_zero(q_rad[4]);
    const float q6 = finite_or_zero(q_rad[5]);
    float c1, s1, c2, s2, c3, s3, c34, s34, c345, s345, c6, s6;
    float rh[3][3];
    float r[3][3];
    float leg[3];
    float a[3];
    int i;
    int k;

    kin_sincos(q1, &s1, &c1);
    kin_sincos(q2, &s2, &c2);
    kin_sincos(q3, &s3, &c3);
    kin_sincos(q3 + q4, &s34, &c34);
    kin_sincos(q3 + q4 + q5, &s345, &c345);
    kin_sincos(q6, &s6, &c6);
    /* Hip rotation R(n_s, q1) Rx(q2) = Q^T Rz(-s q1) Rx(q2 - s pi/4), Q^T = Rx(s pi/4). */
    mat_identity(rh);
    mat_rot_post(rh, AX_X, KIN_SQRT1_2, sg * KIN_SQRT1_2);
    mat_rot_post(rh, AX_Z, c1, -sg * s1);
    mat_rot_post(rh, AX_X, KIN_SQRT1_2 * (c2 + sg * s2), KIN_SQRT1_2 * (s2 - sg * c2));

    /* Hip -> ankle in the hip frame (thigh and tibia in the pitch plane). */
    leg[0] = -p->thigh_m * s3 - p->tibia_m * s34;
    leg[1] = 0.0f;
    leg[2] = -p->thigh_m * c3 - p->tibia_m * c34;
    for (i = 0; i < 3; ++i) {
        a[i] = rh[i][0] * leg[0] + rh[i][2] * leg[2];
    }
    a[1] += sg * p->hip_offset_y_m;
    a[2] -= p->hip_offset_z_m;

    for (i = 0; i < 3; ++i) {
        for (k = 0; k < 3; ++k) {
            r[i][k] = rh[i][k];
        }
    }
    mat_rot_post(r, AX_Y, c345, s345);
    mat_rot_post(r, AX_X, c6, s6);

    if (ankle != NULL) {
        for (i = 0; i < 3; ++i) {
            for (k = 0; k < 3; ++k) {
                ankle->r[i][k] = r[i][k];
            }
            ankle->p_m[i] = a[i];
        }
    }
    if (sole != NULL) {
        for (i = 0; i < 3; ++i) {
            for (k = 0; k < 3; ++k) {
                sole->r[i][k] = r[i][k];
            }
            sole->p_m[i] = a[i] - p->foot_height_m * r[i][2];
        }
    }
}

/* ---------------------------------------------------------------- leg inverse kinematics */

/* A leg target in the de-tilted hip frame: rt = Q R, at = Q (ankle - hip). */
typedef struct {
    float rt[3][3];
    float at[3];
} kin_leg_target_t;

/* A usable target: every entry finite and r a proper rotation (columns orthonormal within
 * KIN_ROT_TOL, right-handed). Anything else is KIN_BAD_INPUT. */
#define KIN_ROT_TOL 1e-3f
static bool pose_valid(const kin_pose_t *t)
{
    /* NaN or Inf anywhere in r makes a dot product NaN, and every comparison with NaN is
     * false, so the orthonormality test also rejects non-finite rotations. */
    const float(*r)[3] = t->r;
    const float e00 = r[0][0] * r[0][0] + r[1][0] * r[1][0] + r[2][0] * r[2][0] - 1.0f;
    const float e11 = r[0][1] * r[0][1] + r[1][1] * r[1][1] + r[2][1] * r[2][1] - 1.0f;
    const float e22 = r[0][2] * r[0][2] + r[1][2] * r[1][2] + r[2][2] * r[2][2] - 1.0f;
    const float e01 = r[0][0] * r[0][1] + r[1][0] * r[1][1] + r[2][0] * r[2][1];
    const float e02 = r[0][0] * r[0][2] + r[1][0] * r[1][2] + r[2][0] * r[2][2];
    const float e12 = r[0][1] * r[0][2] + r[1][1] * r[1][2] + r[2][1] * r[2][2];
    /* (col0 x col1) . col2 */
    const float det = (r[1][0] * r[2][1] - r[2][0] * r[1][1]) * r[0][2] +
                      (r[2][0] * r[0][1] - r[0][0] * r[2][1]) * r[1][2] +
                      (r[0][0] * r[1][1] - r[1][0] * r[0][1]) * r[2][2];
    const bool rot_ok = (fabsf(e00) <= KIN_ROT_TOL) & (fabsf(e11) <= KIN_ROT_TOL) &
                        (fabsf(e22) <= KIN_ROT_TOL) & (fabsf(e01) <= KIN_ROT_TOL) &
                        (fabsf(e02) <= KIN_ROT_TOL) & (fabsf(e12) <= KIN_ROT_TOL) &
                        (det > 0.0f);
    return rot_ok && isfinite(t->p_m[0]) && isfinite(t->p_m[1]) && isfinite(t->p_m[2]);
}

/* De-tilt an ankle target (docs/sources.md §6.2 steps 2-3) and return the free-yaw HipYawPitch
 * of this leg (§6.3 step 1). The yaw only needs the ankle roll: the hip's second axis in the
 * foot frame is (0, cos q6, -sin q6), with (cos q6, sin q6) ~ (h_z, h_y), h = -rt^T at. */
static float leg_detilt(const kin_params_t *p, nao_side_t side, const kin_pose_t *ankle,
                        kin_leg_target_t *t)
{
    const float sg = side_sign(side);
    float rel[3];
    float h[3];
    float v[3];
    float sh;
    int i;
    int k;

    float big;
    rel[0] = ankle->p_m[0];
    rel[1] = ankle->p_m[1] - sg * p->hip_offset_y_m;
    rel[2] = ankle->p_m[2] + p->hip_offset_z_m;
    /* Far targets (unreachable anyway) are pulled in along their direction, so nothing
     * below can overflow; the closest reachable posture is unchanged. */
    big = kin_maxf(fabsf(rel[0]), kin_maxf(fabsf(rel[1]), fabsf(rel[2])));
    if (big > KIN_FAR_M) {
        const float sc = KIN_FAR_M / big;
        rel[0] *= sc;
        rel[1] *= sc;
        rel[2] *= sc;
    }
    /* Q v = (v0, (v1 + s v2)/sqrt2, (-s v1 + v2)/sqrt2) */
    t->at[0] = rel[0];
    t->at[1] = KIN_SQRT1_2 * (rel[1] + sg * rel[2]);
    t->at[2] = KIN_SQRT1_2 * (-sg * rel[1] + rel[2]);
    for (k = 0; k < 3; ++k) {
        t->rt[0][k] = ankle->r[0][k];
        t->rt[1][k] = KIN_SQRT1_2 * (ankle->r[1][k] + sg * ankle->r[2][k]);
        t->rt[2][k] = KIN_SQRT1_2 * (-sg * ankle->r[1][k] + ankle->r[2][k]);
    }
    for (k = 0; k < 3; ++k) {
        h[k] = -(t->rt[0][k] * t->at[0] + t->rt[1][k] * t->at[1] + t->rt[2][k] * t->at[2]);
    }
    /* The ankle roll is within +-90 deg (cos q6 > 0): if the hip is below the ankle in the
     * foot frame (h_z < 0, extreme ankle pitch), (cos q6, sin q6) = -(h_z, h_y)/|.|. */
    sh = (h[2] < 0.0f) ? -1.0f : 1.0f;
    for (i = 0; i < 3; ++i) {
        v[i] = sh * (h[2] * t->rt[i][1] - h[1] * t->rt[i][2]);
    }
    /* de-tilted yaw a = atan2(-v_x, v_y); HipYawPitch = -s a */
    return -sg * kin_atan2(-v[0], v[1]);
}

/* One leg's solve in progress: each step reads what the steps before it left. */
typedef struct {
    const kin_params_t *p;
    const float *lo;    /* the leg's joint ranges (6 each)     */
    const float *hi;
    float sg;           /* +1 left, -1 right                   */
    bool lim;           /* a joint stopped at its limit        */
    float a[3];         /* ankle, hip frame with the yaw removed */
    float r3[3];        /* the foot's z axis, same frame       */
    float w[3];         /* ankle in the leg's pitch plane      */
    float cb, sb;       /* hip roll b (cos, sin)               */
    float c4, s4;       /* knee                                */
    float c3, s3;       /* hip pitch                           */
} leg_solve_t;

/* a. remove the yaw: a'' = Rz(s q1) at, and the foot's z axis r3 = Rz(s q1) rt e_z */
static void leg_unyaw(leg_solve_t *ls, const kin_leg_target_t *t, float cy, float sy)
{
    const float szy = ls->sg * sy; /* Rz(s q1): cos cy, sin s*sy */
    ls->a[0] = cy * t->at[0] - szy * t->at[1];
    ls->a[1] = szy * t->at[0] + cy * t->at[1];
    ls->a[2] = t->at[2];
    ls->r3[0] = cy * t->rt[0][2] - szy * t->rt[1][2];
    ls->r3[1] = szy * t->rt[0][2] + cy * t->rt[1][2];
    ls->r3[2] = t->rt[2][2];
}

/* b. hip roll from the ankle direction in the y-z plane; returns q[1].
 * b is within +-90 deg (cos b > 0) for every in-limit hip roll, so the branch with
 * cos b = |a_z|/r is taken even when the ankle is above the hip (a_z > 0). */
static float leg_hip_roll(leg_solve_t *ls)
{
    const float *a = ls->a;
    const float ryz = sqrtf(a[1] * a[1] + a[2] * a[2]);
    float cb;
    float sb;
    float b;
    float q;
    int cl;
    if (ryz > 1e-9f) {
        const float sz = (a[2] > 0.0f) ? -1.0f : 1.0f;
        cb = -sz * a[2] / ryz;
        sb = sz * a[1] / ryz;
        b = kin_atan2(sb, cb);
    } else {
        cb = 1.0f;
        sb = 0.0f;
        b = 0.0f;
    }
    q = b + ls->sg * KIN_PI_4;
    cl = clamp_angle(&q, ls->lo[1], ls->hi[1]);
    ls->lim |= (cl == CLAMP_LIMIT);
    if (cl != CLAMP_NONE) {
        b = q - ls->sg * KIN_PI_4;
        kin_sincos(b, &sb, &cb);
    }
    /* ankle in the leg's pitch plane: w = Rx(-b) a'' (w_y = 0 unless the roll saturated) */
    ls->w[0] = a[0];
    ls->w[1] = cb * a[1] + sb * a[2];
    ls->w[2] = -sb * a[1] + cb * a[2];
    ls->cb = cb;
    ls->sb = sb;
    return q;
}

/* c. knee by the law of cosines on the in-plane distance; returns q[3], *flags gets
 * KIN_UNREACHABLE when the distance is out of reach. */
static float leg_knee(leg_solve_t *ls, uint32_t *flags)
{
    const float l1 = ls->p->thigh_m;
    const float l2 = ls->p->tibia_m;
    const float d2 = ls->w[0] * ls->w[0] + ls->w[2] * ls->w[2];
    float ck = (d2 - l1 * l1 - l2 * l2) / (2.0f * l1 * l2);
    float q4;
    float c4;
    float s4;
    int cl;
    if (d2 > (l1 + l2 + KIN_REACH_TOL_M) * (l1 + l2 + KIN_REACH_TOL_M) ||
        d2 < (l1 - l2) * (l1 - l2)) {
        *flags |= KIN_UNREACHABLE;
    }
    ck = (ck > 1.0f) ? 1.0f : ((ck < -1.0f) ? -1.0f : ck);
    q4 = kin_acos(ck);
    c4 = ck;
    s4 = sqrtf(1.0f - ck * ck);
    cl = clamp_angle(&q4, ls->lo[3], ls->hi[3]);
    ls->lim |= (cl == CLAMP_LIMIT);
    if (cl != CLAMP_NONE) {
        kin_sincos(q4, &s4, &c4);
    }
    ls->c4 = c4;
    ls->s4 = s4;
    return q4;
}

/* d. hip pitch: rotate the thigh+tibia vector u onto w about y; returns q[2]. */
static float leg_hip_pitch(leg_solve_t *ls)
{
    const float l1 = ls->p->thigh_m;
    const float l2 = ls->p->tibia_m;
    const float ux = -l2 * ls->s4;
    const float uz = -l1 - l2 * ls->c4;
    const float cr = uz * ls->w[0] - ux * ls->w[2];
    const float dt = ux * ls->w[0] + uz * ls->w[2];
    float q3 = kin_atan2(cr, dt);
    const float n = sqrtf(cr * cr + dt * dt);
    const int cl = clamp_angle(&q3, ls->lo[2], ls->hi[2]);
    float c3;
    float s3;
    ls->lim |= (cl == CLAMP_LIMIT);
    if (cl != CLAMP_NONE || !(n > 1e-12f)) {
        kin_sincos(q3, &s3, &c3);
    } else {
        c3 = dt / n;
        s3 = cr / n;
    }
    ls->c3 = c3;
    ls->s3 = s3;
    return q3;
}

/* e. ankle: k = (Rx(b) Ry(q3 + q4))^T r3 = (sin q5 cos q6, -sin q6, cos q5 cos q6) */
static void leg_ankle(leg_solve_t *ls, float q[NAO_LEG_JOINTS])
{
    const float *r3 = ls->r3;
    const float cf = ls->c3 * ls->c4 - ls->s3 * ls->s4;
    const float sf = ls->s3 * ls->c4 + ls->c3 * ls->s4;
    float tv[3];
    float k[3];
    tv[0] = r3[0];
    tv[1] = ls->cb * r3[1] + ls->sb * r3[2];
    tv[2] = -ls->sb * r3[1] + ls->cb * r3[2];
    k[0] = cf * tv[0] - sf * tv[2];
    k[1] = tv[1];
    k[2] = sf * tv[0] + cf * tv[2];
    q[4] = kin_atan2(k[0], k[2]);
    q[5] = kin_atan2(-k[1], sqrtf(k[0] * k[0] + k[2] * k[2]));
    ls->lim |= (clamp_angle(&q[4], ls->lo[4], ls->hi[4]) == CLAMP_LIMIT);
    ls->lim |= (clamp_angle(&q[5], ls->lo[5], ls->hi[5]) == CLAMP_LIMIT);
}

/* Solve one leg for a fixed HipYawPitch q1 (cos cy, sin sy): docs/sources.md §6.3 step 3, with
 * each joint clamped before the next is solved, so the later joints make the best of the
 * clamped ones (the ankle still reaches the sole orientation when a hip joint saturates):
 * the steps a-e above, in order. */
static uint32_t leg_solve5(const kin_params_t *p, nao_side_t side, const kin_leg_target_t *t,
                           float q1, float cy, float sy, float q[NAO_LEG_JOINTS])
{
    leg_solve_t ls = { 0 };
    uint32_t flags = KIN_OK;
    ls.p = p;
    ls.lo = &p->q_min_rad[NAO_LEG_FIRST_JOINT(side)];
    ls.hi = &p->q_max_rad[NAO_LEG_FIRST_JOINT(side)];
    ls.sg = side_sign(side);
    ls.lim = false;
    leg_unyaw(&ls, t, cy, sy);
    q[1] = leg_hip_roll(&ls);
    q[3] = leg_knee(&ls, &flags);
    q[2] = leg_hip_pitch(&ls);
    leg_ankle(&ls, q);
    q[0] = q1;
    return flags | (ls.lim ? KIN_LIMITED : KIN_OK);
}

static void leg_neutral(float q[NAO_LEG_JOINTS])
{
    int i;
    for (i = 0; i < NAO_LEG_JOINTS; ++i) {
        q[i] = 0.0f;
    }
}

uint32_t kin_legs_ik_ankle(const kin_params_t *p, const kin_pose_t *ankle_left,
                           const kin_pose_t *ankle_right, float yaw_ratio,
                           float q_left_rad[NAO_LEG_JOINTS], float q_right_rad[NAO_LEG_JOINTS])
{
    kin_leg_target_t tl;
    kin_leg_target_t tr;
    float yl;
    float yr;
    float lam;
    float q1;
    float lo;
    float hi;
    float cy;
    float sy;
    uint32_t flags = KIN_OK;

    if (!pose_valid(ankle_left) || !pose_valid(ankle_right) || !isfinite(yaw_ratio)) {
        leg_neutral(q_left_rad);
        leg_neutral(q_right_rad);
        return KIN_BAD_INPUT;
    }
    yl = leg_detilt(p, NAO_SIDE_LEFT, ankle_left, &tl);
    yr = leg_detilt(p, NAO_SIDE_RIGHT, ankle_right, &tr);
    lam = (yaw_ratio < 0.0f) ? 0.0f : ((yaw_ratio > 1.0f) ? 1.0f : yaw_ratio);
    q1 = lam * yl + (1.0f - lam) * yr;
    /* one motor: the intersection of both HipYawPitch ranges */
    lo = kin_maxf(p->q_min_rad[NAO_L_HIP_YAW_PITCH], p->q_min_rad[NAO_R_HIP_YAW_PITCH]);
    hi = kin_minf(p->q_max_rad[NAO_L_HIP_YAW_PITCH], p->q_max_rad[NAO_R_HIP_YAW_PITCH]);
    if (clamp_angle(&q1, lo, hi) == CLAMP_LIMIT) {
        flags |= KIN_LIMITED;
    }
    kin_sincos(q1, &sy, &cy);
    flags |= leg_solve5(p, NAO_SIDE_LEFT, &tl, q1, cy, sy, q_left_rad);
    flags |= leg_solve5(p, NAO_SIDE_RIGHT, &tr, q1, cy, sy, q_right_rad);
    return flags;
}

/* Sole target -> ankle target: the ankle is foot_height above the sole along the foot z. */
static void sole_to_ankle(const kin_params_t *p, const kin_pose_t *sole, kin_pose_t *ankle)
{
    int i;
    int k;
    for (i = 0; i < 3; ++i) {
        for (k = 0; k < 3; ++k) {
            ankle->r[i][k] = sole->r[i][k];
        }
        ankle->p_m[i] = sole->p_m[i] + p->foot_height_m * sole->r[i][2];
    }
}

uint32_t kin_legs_ik(const kin_params_t *p, const kin_pose_t *sole_left,
                     const kin_pose_t *sole_right, float yaw_ratio,
                     float q_left_rad[NAO_LEG_JOINTS], float q_right_rad[NAO_LEG_JOINTS])
{
    kin_pose_t al;
    kin_pose_t ar;
    sole_to_ankle(p, sole_left, &al);
    sole_to_ankle(p, sole_right, &ar);
    return kin_legs_ik_ankle(p, &al, &ar, yaw_ratio, q_left_rad, q_right_rad);
}

/* ---------------------------------------------------------------- whole body */

/* Origin of joint j's frame in its parent link frame (zero-posture axes). */
static void joint_origin(const kin_params_t *p, int j, float o[3])
{
    o[0] = 0.0f;
    o[1] = 0.0f;
    o[2] = 0.0f;
    switch (j) {
    case NAO_HEAD_YAW:
        o[2] = p->neck_offset_z_m;
        break;
    case NAO_L_SHOULDER_PITCH:
    case NAO_R_SHOULDER_PITCH:
        o[1] = (j == NAO_L_SHOULDER_PITCH) ? p->shoulder_offset_y_m : -p->shoulder_offset_y_m;
        o[2] = p->shoulder_offset_z_m;
        break;
    case NAO_L_ELBOW_YAW:
    case NAO_R_ELBOW_YAW:
        o[0] = p->upper_arm_m;
        o[1] = (j == NAO_L_ELBOW_YAW) ? p->elbow_offset_y_m : -p->elbow_offset_y_m;
        break;
    case NAO_L_WRIST_YAW:
    case NAO_R_WRIST_YAW:
        o[0] = p->lower_arm_m;
        break;
    case NAO_L_HIP_YAW_PITCH:
    case NAO_R_HIP_YAW_PITCH:
        o[1] = (j == NAO_L_HIP_YAW_PITCH) ? p->hip_offset_y_m : -p->hip_offset_y_m;
        o[2] = -p->hip_offset_z_m;
        break;
    case NAO_L_KNEE_PITCH:
    case NAO_R_KNEE_PITCH:
        o[2] = -p->thigh_m;
        break;
    case NAO_L_ANKLE_PITCH:
    case NAO_R_ANKLE_PITCH:
        o[2] = -p->tibia_m;
        break;
    default:
        break; /* coincident with the parent joint */
    }
}

void kin_body_fk(const kin_params_t *p, const float joint_rad[NAO_JOINT_COUNT],
                 kin_pose_t link[KIN_LINKS])
{
    int j;
    int i;
    int k;
    mat_identity(link[0].r);
    link[0].p_m[0] = 0.0f;
    link[0].p_m[1] = 0.0f;
    link[0].p_m[2] = 0.0f;
    for (j = 0; j < NAO_JOINT_COUNT; ++j) {
        const kin_pose_t *par = &link[kin_parent[j]];
        kin_pose_t *ch = &link[1 + j];
        const float q = finite_or_zero(joint_rad[j]);
        float o[3];
        joint_origin(p, j, o);
        for (i = 0; i < 3; ++i) {
            ch->p_m[i] = par->p_m[i] + par->r[i][0] * o[0] + par->r[i][1] * o[1] +
                         par->r[i][2] * o[2];
            for (k = 0; k < 3; ++k) {
                ch->r[i][k] = par->r[i][k];
            }
        }
        float cq;
        float sq;
        kin_sincos(q, &sq, &cq);
        mat_rot_post(ch->r, (kin_axis_t)kin_axis[j], cq, sq);
    }
}

/* First moment (sum of m * position) of a subtree about the origin of its root link's
 * frame, in that frame, and its mass. kin_com builds each chain from the distal end:
 * add a link, rotate by its joint, shift by the joint's origin in the parent frame. */
typedef struct {
    float w[3];
    float m;
} kin_moment_t;

static void mom_add(kin_moment_t *s, const kin_link_mass_t *lk)
{
    s->w[0] += lk->mass_kg * lk->com_m[0];
    s->w[1] += lk->mass_kg * lk->com_m[1];
    s->w[2] += lk->mass_kg * lk->com_m[2];
    s->m += lk->mass_kg;
}

static void mom_rot(kin_moment_t *s, kin_axis_t axis, float q_rad)
{
    const float q = finite_or_zero(q_rad);
    float c;
    float sn;
    kin_sincos(q, &sn, &c);
    rot_vec(axis, c, sn, s->w, s->w);
}

static void mom_shift(kin_moment_t *s, float ox, float oy, float oz)
{
    s->w[0] += s->m * ox;
    s->w[1] += s->m * oy;
    s->w[2] += s->m * oz;
}

static void leg_moment(const kin_params_t *p, nao_side_t side, const float *q,
                       kin_moment_t *s)
{
    const int j = NAO_LEG_FIRST_JOINT(side);
    const float sg = side_sign(side);
    const kin_link_mass_t *lk = &p->link[1 + j];
    mom_add(s, &lk[5]);
    mom_rot(s, AX_X, q[j + 5]);
    mom_add(s, &lk[4]);
    mom_rot(s, AX_Y, q[j + 4]);
    mom_shift(s, 0.0f, 0.0f, -p->tibia_m);
    mom_add(s, &lk[3]);
    mom_rot(s, AX_Y, q[j + 3]);
    mom_shift(s, 0.0f, 0.0f, -p->thigh_m);
    mom_add(s, &lk[2]);
    mom_rot(s, AX_Y, q[j + 2]);
    mom_add(s, &lk[1]);
    mom_rot(s, AX_X, q[j + 1]);
    mom_add(s, &lk[0]);
    mom_rot(s, (side == NAO_SIDE_LEFT) ? AX_HYP_L : AX_HYP_R, q[j]);
    mom_shift(s, 0.0f, sg * p->hip_offset_y_m, -p->hip_offset_z_m);
}

static void arm_moment(const kin_params_t *p, nao_side_t side, const float *q,
                       kin_moment_t *s)
{
    const int j = (side == NAO_SIDE_LEFT) ? NAO_L_SHOULDER_PITCH : NAO_R_SHOULDER_PITCH;
    const float sg = side_sign(side);
    const kin_link_mass_t *lk = &p->link[1 + j];
    mom_add(s, &lk[4]); /* hand, fixed to the WristYaw link */
    mom_rot(s, AX_X, q[j + 4]);
    mom_shift(s, p->lower_arm_m, 0.0f, 0.0f);
    mom_add(s, &lk[3]);
    mom_rot(s, AX_Z, q[j + 3]);
    mom_add(s, &lk[2]);
    mom_rot(s, AX_X, q[j + 2]);
    mom_shift(s, p->upper_arm_m, sg * p->elbow_offset_y_m, 0.0f);
    mom_add(s, &lk[1]);
    mom_rot(s, AX_Z, q[j + 1]);
    mom_add(s, &lk[0]);
    mom_rot(s, AX_Y, q[j]);
    mom_shift(s, 0.0f, sg * p->shoulder_offset_y_m, p->shoulder_offset_z_m);
}

void kin_com(const kin_params_t *p, const float joint_rad[NAO_JOINT_COUNT], float com_m[3],
             float *total_mass_kg)
{
    kin_moment_t body = { { 0.0f, 0.0f, 0.0f }, 0.0f };
    kin_moment_t ch;
    int c;
    int i;
    mom_add(&body, &p->link[0]);
    for (c = 0; c < 5; ++c) {
        ch.w[0] = 0.0f;
        ch.w[1] = 0.0f;
        ch.w[2] = 0.0f;
        ch.m = 0.0f;
        if (c == 0) {
            mom_add(&ch, &p->link[1 + NAO_HEAD_PITCH]);
            mom_rot(&ch, AX_Y, joint_rad[NAO_HEAD_PITCH]);
            mom_add(&ch, &p->link[1 + NAO_HEAD_YAW]);
            mom_rot(&ch, AX_Z, joint_rad[NAO_HEAD_YAW]);
            mom_shift(&ch, 0.0f, 0.0f, p->neck_offset_z_m);
        } else if (c <= 2) {
            arm_moment(p, (c == 1) ? NAO_SIDE_LEFT : NAO_SIDE_RIGHT, joint_rad, &ch);
        } else {
            leg_moment(p, (c == 3) ? NAO_SIDE_LEFT : NAO_SIDE_RIGHT, joint_rad, &ch);
        }
        for (i = 0; i < 3; ++i) {
            body.w[i] += ch.w[i];
        }
        body.m += ch.m;
    }
    for (i = 0; i < 3; ++i) {
        com_m[i] = (body.m > 0.0f) ? body.w[i] / body.m : 0.0f;
    }
    if (total_mass_kg != NULL) {
        *total_mass_kg = body.m;
    }
}

bool kin_clamp_joints(const kin_params_t *p, float joint_rad[NAO_JOINT_COUNT])
{
    bool any = false;
    int j;
    for (j = 0; j < NAO_JOINT_COUNT; ++j) {
        if (isnan(joint_rad[j])) {
            joint_rad[j] = 0.0f;
            any = true;
        }
        if (joint_rad[j] < p->q_min_rad[j]) {
            joint_rad[j] = p->q_min_rad[j];
            any = true;
        } else if (joint_rad[j] > p->q_max_rad[j]) {
            joint_rad[j] = p->q_max_rad[j];
            any = true;
        } else {
            /* inside */
        }
    }
    return any;
}
