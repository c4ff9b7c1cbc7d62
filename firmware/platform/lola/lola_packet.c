/* LoLA's packets: see lola_packet.h. */
#include "lola_packet.h"

#include <math.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>

const char *lola_verdict_name(lola_verdict_t v)
{
    switch (v) {
    case LOLA_OK: return "ok";
    case LOLA_INCOMPLETE: return "incomplete";
    case LOLA_GARBLED: return "garbled (not a msgpack map with string keys)";
    case LOLA_MISSING_KEY: return "a required key is missing";
    case LOLA_BAD_SIZE: return "an array of the wrong size";
    case LOLA_NOT_A_NUMBER: return "an element that is not a number";
    default: return "unknown";
    }
}

int lola_joint_of(int nao_joint)
{
    if (nao_joint < 0 || nao_joint >= NAO_JOINT_COUNT) return -1;
    if (nao_joint < NAO_R_HIP_YAW_PITCH) return nao_joint;
    if (nao_joint == NAO_R_HIP_YAW_PITCH) return NAO_L_HIP_YAW_PITCH;
    return nao_joint - 1;
}

/* ---- decoding ----------------------------------------------------------------------------- */

/* One numeric field of a map: its key, element count, where it goes. */
typedef enum { F_FLOAT, F_DOUBLE, F_INT } ftype_t;
typedef struct {
    const char *key;
    uint32_t have;
    int count;
    ftype_t type;
    size_t offset;   /* into the target struct */
} field_t;

#define SF(k, bit, n, t, m) { k, bit, n, t, offsetof(lola_sensor_t, m) }
static const field_t sensor_fields[] = {
    SF("Position", LOLA_HAVE_POSITION, LOLA_JOINTS, F_FLOAT, position_rad),
    SF("Stiffness", LOLA_HAVE_STIFFNESS, LOLA_JOINTS, F_FLOAT, stiffness),
    SF("Current", LOLA_HAVE_CURRENT, LOLA_JOINTS, F_FLOAT, current_a),
    SF("Temperature", LOLA_HAVE_TEMPERATURE, LOLA_JOINTS, F_FLOAT, temperature_c),
    SF("Status", LOLA_HAVE_STATUS, LOLA_JOINTS, F_INT, status),
    SF("FSR", LOLA_HAVE_FSR, LOLA_FSRS, F_DOUBLE, fsr_kg),
    SF("Accelerometer", LOLA_HAVE_ACC, 3, F_FLOAT, acc),
    SF("Gyroscope", LOLA_HAVE_GYRO, 3, F_FLOAT, gyro_rad_s),
    SF("Angles", LOLA_HAVE_ANGLES, 2, F_FLOAT, angles_rad),
    SF("Battery", LOLA_HAVE_BATTERY, LOLA_BATTERY, F_FLOAT, battery),
    SF("Sonar", LOLA_HAVE_SONAR, LOLA_SONAR, F_FLOAT, sonar_m),
    SF("Touch", LOLA_HAVE_TOUCH, LOLA_TOUCH, F_FLOAT, touch),
};
#define AF(k, bit, m) { k, bit, LOLA_JOINTS, F_FLOAT, offsetof(lola_actuator_t, m) }
static const field_t actuator_fields[] = {
    AF("Position", LOLA_HAVE_POSITION, position_rad),
    AF("Stiffness", LOLA_HAVE_STIFFNESS, stiffness),
};

static bool key_is(const msgpack_object *k, const char *name)
{
    size_t n = strlen(name);
    return k->type == MSGPACK_OBJECT_STR && k->via.str.size == n && memcmp(k->via.str.ptr, name, n) == 0;
}

static bool number_of(const msgpack_object *o, double *v)
{
    switch (o->type) {
    case MSGPACK_OBJECT_FLOAT32:
    case MSGPACK_OBJECT_FLOAT64: *v = o->via.f64; return true;
    case MSGPACK_OBJECT_POSITIVE_INTEGER: *v = (double)o->via.u64; return true;
    case MSGPACK_OBJECT_NEGATIVE_INTEGER: *v = (double)o->via.i64; return true;
    case MSGPACK_OBJECT_BOOLEAN: *v = o->via.boolean ? 1.0 : 0.0; return true;
    default: return false;
    }
}

static lola_verdict_t fill_field(const field_t *f, const msgpack_object *val, void *dst,
                                 lola_decode_info_t *info)
{
    uint8_t *base = (uint8_t *)dst + f->offset;
    info->key = f->key;
    if (val->type != MSGPACK_OBJECT_ARRAY || (int)val->via.array.size != f->count) {
        info->index = val->type == MSGPACK_OBJECT_ARRAY ? (int)val->via.array.size : -1;
        return LOLA_BAD_SIZE;
    }
    for (int i = 0; i < f->count; i++) {
        double v;
        if (!number_of(&val->via.array.ptr[i], &v)) {
            info->index = i;
            return LOLA_NOT_A_NUMBER;
        }
        if (f->type == F_FLOAT) ((float *)(void *)base)[i] = (float)v;
        else if (f->type == F_DOUBLE) ((double *)(void *)base)[i] = v;
        else ((int32_t *)(void *)base)[i] = (v >= -2147483648.0 && v <= 2147483647.0) ? (int32_t)v : -1;
    }
    return LOLA_OK;
}

/* The extent of the msgpack object at buf[0..len): LOLA_OK with *size, LOLA_INCOMPLETE, or
 * LOLA_GARBLED. msgpack-c allocates an array's or a map's elements when it reads the
 * count, before they arrive, so a garbled count (array32 of 10^8) would allocate gigabytes:
 * msgpack_unpack is only given objects that this walk (no allocation, at most len steps)
 * found complete, whose counts are then bounded by the bytes present. Nesting deeper than
 * LOLA_MAX_DEPTH (LoLA's maps have 3 levels) and counts above LOLA_RX_BYTES are garbled. */
#define LOLA_MAX_DEPTH 8
static lola_verdict_t object_extent(const uint8_t *buf, size_t len, size_t *size)
{
    uint32_t left[LOLA_MAX_DEPTH + 1]; /* items still to come at each open level */
    int depth = 0;
    size_t pos = 0;
    left[0] = 1u;
    while (depth >= 0) {
        uint8_t c;
        size_t head = 1, body = 0;
        uint64_t items = 0;
        if (left[depth] == 0u) {
            depth--;
            continue;
        }
        if (pos >= len) return LOLA_INCOMPLETE;
        c = buf[pos];
        if (c <= 0x7fu || c >= 0xe0u || c == 0xc0u || c == 0xc2u || c == 0xc3u) {
            /* fixint, nil, bool */
        } else if (c <= 0x8fu) items = 2u * (uint64_t)(c & 0x0fu);
        else if (c <= 0x9fu) items = c & 0x0fu;
        else if (c <= 0xbfu) body = c & 0x1fu;
        else if (c == 0xc1u) return LOLA_GARBLED; /* never used */
        else {
            static const uint8_t lenbytes[] = {
                /* c4 bin8..c6 bin32, c7 ext8..c9 ext32 */ 1, 2, 4, 1, 2, 4,
                /* ca f32, cb f64, cc..cf uint, d0..d3 int */ 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
                /* d4..d8 fixext */ 0, 0, 0, 0, 0,
                /* d9 str8, da str16, db str32, dc arr16, dd arr32, de map16, df map32 */
                1, 2, 4, 2, 4, 2, 4};
            static const uint8_t fixed[] = {0, 0, 0, 0, 0, 0, 4, 8, 1, 2, 4, 8, 1, 2, 4, 8,
                                            2, 3, 5, 9, 17, 0, 0, 0, 0, 0, 0, 0};
            const unsigned k = (unsigned)(c - 0xc4u);
            const unsigned nb = lenbytes[k];
            uint64_t n = 0;
            if (pos + 1u + nb > len) return LOLA_INCOMPLETE;
            for (unsigned i = 0; i < nb; i++) n = (n << 8) | buf[pos + 1u + i];
            head = 1u + nb;
            body = fixed[k];
            if (c <= 0xc6u || (c >= 0xd9u && c <= 0xdbu)) body = (size_t)n;       /* bin, str */
            else if (c <= 0xc9u) body = (size_t)n + 1u;                            /* ext: type */
            else if (c == 0xdcu || c == 0xddu) items = n;                          /* array */
            else if (c == 0xdeu || c == 0xdfu) items = 2u * n;                     /* map */
            if (n > LOLA_RX_BYTES) return LOLA_GARBLED;
        }
        if (items > 2u * LOLA_RX_BYTES) return LOLA_GARBLED;
        if (len - pos < head || len - pos - head < body) return LOLA_INCOMPLETE;
        pos += head + body;
        left[depth]--;
        if (items > 0u) {
            if (depth == LOLA_MAX_DEPTH) return LOLA_GARBLED;
            left[++depth] = (uint32_t)items;
        }
    }
    *size = pos;
    return LOLA_OK;
}

/* Unpack one object and walk its map over the fields table. */
static lola_verdict_t decode_map(const uint8_t *buf, size_t len, msgpack_zone *zone,
                                 const field_t *fields, size_t n_fields, uint32_t required,
                                 void *dst, uint32_t *have, lola_decode_info_t *info)
{
    msgpack_object obj;
    size_t off = 0, size = 0;
    lola_verdict_t v;
    msgpack_unpack_return r;
    info->verdict = LOLA_OK;
    info->key = NULL;
    info->index = -1;
    info->used = 0;
    *have = 0;
    v = object_extent(buf, len, &size);
    if (v != LOLA_OK) {
        info->verdict = v;
        return v;
    }
    r = msgpack_unpack((const char *)buf, size, &off, zone, &obj);
    if (r != MSGPACK_UNPACK_SUCCESS) v = LOLA_GARBLED; /* e.g. deeper than msgpack-c's stack */
    else {
        info->used = off;
        if (obj.type != MSGPACK_OBJECT_MAP) v = LOLA_GARBLED;
        for (uint32_t i = 0; v == LOLA_OK && i < obj.via.map.size; i++) {
            const msgpack_object_kv *kv = &obj.via.map.ptr[i];
            if (kv->key.type != MSGPACK_OBJECT_STR) {
                v = LOLA_GARBLED;
                break;
            }
            for (size_t f = 0; f < n_fields; f++) {
                if (!key_is(&kv->key, fields[f].key)) continue;
                v = fill_field(&fields[f], &kv->val, dst, info);
                if (v == LOLA_OK) *have |= fields[f].have;
                break;
            }
        }
        if (v == LOLA_OK && (*have & required) != required) {
            for (size_t f = 0; f < n_fields; f++)
                if ((required & fields[f].have) && !(*have & fields[f].have)) {
                    info->key = fields[f].key;
                    break;
                }
            v = LOLA_MISSING_KEY;
        }
    }
    msgpack_zone_clear(zone);
    info->verdict = v;
    return v;
}

lola_verdict_t lola_decode_sensor(const uint8_t *buf, size_t len, msgpack_zone *zone,
                                  lola_sensor_t *out, lola_decode_info_t *info)
{
    uint32_t have;
    lola_verdict_t v = decode_map(buf, len, zone, sensor_fields,
                                  sizeof sensor_fields / sizeof sensor_fields[0], LOLA_HAVE_REQUIRED,
                                  out, &have, info);
    out->have = have;
    return v;
}

lola_verdict_t lola_decode_actuator(const uint8_t *buf, size_t len, msgpack_zone *zone,
                                    lola_actuator_t *out, lola_decode_info_t *info)
{
    uint32_t have;
    lola_verdict_t v = decode_map(buf, len, zone, actuator_fields,
                                  sizeof actuator_fields / sizeof actuator_fields[0],
                                  LOLA_HAVE_POSITION | LOLA_HAVE_STIFFNESS, out, &have, info);
    out->have = have;
    return v;
}

/* ---- encoding: msgpack-c's packer into a fixed buffer -------------------------------------- */

typedef struct {
    uint8_t *p;
    size_t cap, len;
    bool overflow;
} fixbuf_t;

static int fixbuf_write(void *data, const char *buf, size_t len)
{
    fixbuf_t *b = data;
    if (b->overflow || len > b->cap - b->len) {
        b->overflow = true;
        return -1;
    }
    memcpy(b->p + b->len, buf, len);
    b->len += len;
    return 0;
}

static void pack_key(msgpack_packer *pk, const char *k)
{
    size_t n = strlen(k);
    msgpack_pack_str(pk, n);
    msgpack_pack_str_body(pk, k, n);
}

static void pack_floats(msgpack_packer *pk, const char *k, const float *v, int n)
{
    pack_key(pk, k);
    msgpack_pack_array(pk, (size_t)n);
    for (int i = 0; i < n; i++) msgpack_pack_float(pk, v[i]);
}

size_t lola_encode_actuator(const lola_actuator_t *a, uint8_t *buf, size_t cap)
{
    fixbuf_t b = {buf, cap, 0, false};
    msgpack_packer pk;
    msgpack_packer_init(&pk, &b, fixbuf_write);
    msgpack_pack_map(&pk, 2);
    pack_floats(&pk, "Position", a->position_rad, LOLA_JOINTS);
    pack_floats(&pk, "Stiffness", a->stiffness, LOLA_JOINTS);
    return b.overflow ? 0 : b.len;
}

size_t lola_encode_sensor(const lola_sensor_t *s, bool fsr_as_double, uint32_t omit, uint8_t *buf,
                          size_t cap)
{
    static const char *const config[LOLA_CONFIG_STRINGS] = {"P0000073A07S94700017", "6.0.0",
                                                            "P0000074A05S93M00061", "6.0.0"};
    fixbuf_t b = {buf, cap, 0, false};
    msgpack_packer pk;
    uint32_t keys = 0;
    for (uint32_t bit = LOLA_HAVE_POSITION; bit <= LOLA_HAVE_CONFIG; bit <<= 1)
        if (!(omit & bit)) keys++;
    msgpack_packer_init(&pk, &b, fixbuf_write);
    /* the order of LoLA's own packets (docs/sources.md §3.5) */
    msgpack_pack_map(&pk, keys);
    if (!(omit & LOLA_HAVE_CONFIG)) {
        pack_key(&pk, "RobotConfig");
        msgpack_pack_array(&pk, LOLA_CONFIG_STRINGS);
        for (int i = 0; i < LOLA_CONFIG_STRINGS; i++) {
            size_t n = strlen(config[i]);
            msgpack_pack_str(&pk, n);
            msgpack_pack_str_body(&pk, config[i], n);
        }
    }
    if (!(omit & LOLA_HAVE_ACC)) pack_floats(&pk, "Accelerometer", s->acc, 3);
    if (!(omit & LOLA_HAVE_ANGLES)) pack_floats(&pk, "Angles", s->angles_rad, 2);
    if (!(omit & LOLA_HAVE_BATTERY)) pack_floats(&pk, "Battery", s->battery, LOLA_BATTERY);
    if (!(omit & LOLA_HAVE_CURRENT)) pack_floats(&pk, "Current", s->current_a, LOLA_JOINTS);
    if (!(omit & LOLA_HAVE_FSR)) {
        pack_key(&pk, "FSR");
        msgpack_pack_array(&pk, LOLA_FSRS);
        for (int i = 0; i < LOLA_FSRS; i++) {
            if (fsr_as_double) msgpack_pack_double(&pk, s->fsr_kg[i]);
            else msgpack_pack_float(&pk, (float)s->fsr_kg[i]);
        }
    }
    if (!(omit & LOLA_HAVE_GYRO)) pack_floats(&pk, "Gyroscope", s->gyro_rad_s, 3);
    if (!(omit & LOLA_HAVE_POSITION)) pack_floats(&pk, "Position", s->position_rad, LOLA_JOINTS);
    if (!(omit & LOLA_HAVE_SONAR)) pack_floats(&pk, "Sonar", s->sonar_m, LOLA_SONAR);
    if (!(omit & LOLA_HAVE_STIFFNESS)) pack_floats(&pk, "Stiffness", s->stiffness, LOLA_JOINTS);
    if (!(omit & LOLA_HAVE_TEMPERATURE)) pack_floats(&pk, "Temperature", s->temperature_c, LOLA_JOINTS);
    if (!(omit & LOLA_HAVE_TOUCH)) pack_floats(&pk, "Touch", s->touch, LOLA_TOUCH);
    if (!(omit & LOLA_HAVE_STATUS)) {
        pack_key(&pk, "Status");
        msgpack_pack_array(&pk, LOLA_JOINTS);
        for (int i = 0; i < LOLA_JOINTS; i++) msgpack_pack_int32(&pk, s->status[i]);
    }
    return b.overflow ? 0 : b.len;
}

/* ---- conversions ------------------------------------------------------------------------------ */

void lola_to_ctl_sensors(const lola_sensor_t *s, float acc_sign, uint32_t seq, uint8_t mode,
                         ctl_sensors_t *out)
{
    memset(out, 0, sizeof *out);
    out->seq = seq;
    for (int j = 0; j < NAO_JOINT_COUNT; j++) out->joint_rad[j] = s->position_rad[lola_joint_of(j)];
    for (int i = 0; i < NAO_FSR_COUNT; i++) {
        /* in double: kg sent as float64 by the bench come back to the exact newtons */
        double kg = s->fsr_kg[i] > 0.0 ? s->fsr_kg[i] : 0.0;
        out->fsr_n[i] = (float)(kg * LOLA_FSR_G_M_S2);
    }
    for (int i = 0; i < 3; i++) {
        out->acc_m_s2[i] = acc_sign * s->acc[i];
        out->gyro_rad_s[i] = s->gyro_rad_s[i];
    }
    out->torso_angle_rad[0] = s->angles_rad[0];
    out->torso_angle_rad[1] = s->angles_rad[1];
    out->mode_request = mode;
}

void lola_from_ctl_sensors(const ctl_sensors_t *in, float acc_sign, lola_sensor_t *out)
{
    for (int j = 0; j < NAO_JOINT_COUNT; j++)
        if (j != NAO_R_HIP_YAW_PITCH) out->position_rad[lola_joint_of(j)] = in->joint_rad[j];
    for (int i = 0; i < NAO_FSR_COUNT; i++) out->fsr_kg[i] = (double)in->fsr_n[i] / LOLA_FSR_G_M_S2;
    for (int i = 0; i < 3; i++) {
        out->acc[i] = acc_sign * in->acc_m_s2[i];
        out->gyro_rad_s[i] = in->gyro_rad_s[i];
    }
    out->angles_rad[0] = in->torso_angle_rad[0];
    out->angles_rad[1] = in->torso_angle_rad[1];
    out->have |= LOLA_HAVE_REQUIRED;
}

void lola_positions_from_ctl(const float target_rad[NAO_JOINT_COUNT], const float hands_rad[2],
                             float position_rad[LOLA_JOINTS])
{
    for (int j = 0; j < NAO_JOINT_COUNT; j++)
        if (j != NAO_R_HIP_YAW_PITCH) position_rad[lola_joint_of(j)] = target_rad[j];
    position_rad[LOLA_L_HAND] = hands_rad[0];
    position_rad[LOLA_R_HAND] = hands_rad[1];
}

void lola_positions_to_ctl(const float position_rad[LOLA_JOINTS], float target_rad[NAO_JOINT_COUNT])
{
    for (int j = 0; j < NAO_JOINT_COUNT; j++) target_rad[j] = position_rad[lola_joint_of(j)];
}

int lola_unix_addr(const char *path, struct sockaddr_un *a)
{
    size_t n = strlen(path);
    memset(a, 0, sizeof *a);
    a->sun_family = AF_UNIX;
    if (n >= sizeof a->sun_path) return -1;
    memcpy(a->sun_path, path, n + 1);
    return 0;
}

/* ---- the stream ------------------------------------------------------------------------------- */

void lola_rx_init(lola_rx_t *rx, int64_t stale_ns)
{
    memset(rx, 0, sizeof *rx);
    rx->stale_ns = stale_ns;
}

size_t lola_rx_prepare(lola_rx_t *rx, int64_t now_ns)
{
    if (rx->len > 0 && now_ns - rx->last_ns > rx->stale_ns) {
        /* an incomplete map nobody finished: a short packet */
        rx->short_dropped++;
        rx->len = 0;
    }
    if (rx->len == sizeof rx->buf) {
        rx->overflow_bytes += rx->len;
        rx->len = 0;
        return 0;
    }
    return sizeof rx->buf - rx->len;
}

void lola_rx_commit(lola_rx_t *rx, size_t n, int64_t now_ns)
{
    rx->len += n;
    rx->last_ns = now_ns;
}

static bool can_start_map(uint8_t c)
{
    return (c >= 0x80u && c <= 0x8fu) || c == 0xdeu || c == 0xdfu;
}

static void consume(lola_rx_t *rx, size_t n)
{
    memmove(rx->buf, rx->buf + n, rx->len - n);
    rx->len -= n;
}

lola_verdict_t lola_rx_next(lola_rx_t *rx, msgpack_zone *zone, lola_sensor_t *out,
                            lola_decode_info_t *info)
{
    lola_verdict_t v;
    if (rx->len == 0) {
        info->verdict = LOLA_INCOMPLETE;
        info->key = NULL;
        info->index = -1;
        info->used = 0;
        return LOLA_INCOMPLETE;
    }
    v = lola_decode_sensor(rx->buf, rx->len, zone, out, info);
    if (v == LOLA_INCOMPLETE) {
        /* bytes that cannot start a map can never complete one */
        if (can_start_map(rx->buf[0])) return v;
        v = LOLA_GARBLED;
        info->verdict = v;
    }
    if (v == LOLA_GARBLED) {
        size_t skip = 1;
        while (skip < rx->len && !can_start_map(rx->buf[skip])) skip++;
        rx->garbled_bytes += skip;
        consume(rx, skip);
    } else {
        consume(rx, info->used);
    }
    if (v == LOLA_OK) rx->packets++;
    else rx->rejected[v]++;
    return v;
}
