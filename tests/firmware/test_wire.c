/* Wire protocol of the serial link (firmware/wire.h): CRC-16/CCITT-FALSE against its
 * published check value and a bitwise reference, COBS against the published examples
 * (Cheshire and Baker; the Wikipedia table), the little-endian record layout byte by byte,
 * bit-exact round trips of every record, and the receiver's rejection of every malformed,
 * truncated, corrupted or foreign frame. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "wire.h"

/* Bitwise CRC-16/CCITT-FALSE straight from its definition (independent of the table). */
static uint16_t crc_bitwise(const uint8_t *d, size_t n)
{
    uint16_t c = 0xFFFFu;
    for (size_t i = 0; i < n; i++) {
        c ^= (uint16_t)(d[i] << 8);
        for (int b = 0; b < 8; b++)
            c = (c & 0x8000u) ? (uint16_t)((c << 1) ^ 0x1021u) : (uint16_t)(c << 1);
    }
    return c;
}

static void test_crc_check_value(void **st)
{
    const uint8_t *check = (const uint8_t *)"123456789";
    (void)st;
    /* the catalogue's check value of CRC-16/CCITT-FALSE (= CRC-16/IBM-3740) */
    assert_int_equal(wire_crc16(WIRE_CRC_INIT, check, 9), 0x29B1);
    assert_int_equal(crc_bitwise(check, 9), 0x29B1);
    /* empty input leaves the init value; running over pieces equals one pass */
    assert_int_equal(wire_crc16(WIRE_CRC_INIT, check, 0), 0xFFFF);
    assert_int_equal(wire_crc16(wire_crc16(WIRE_CRC_INIT, check, 4), check + 4, 5), 0x29B1);
    /* every single byte value against the bitwise definition (covers the whole table) */
    for (int v = 0; v < 256; v++) {
        uint8_t b[2] = {(uint8_t)v, (uint8_t)(255 - v)};
        assert_int_equal(wire_crc16(WIRE_CRC_INIT, b, 2), crc_bitwise(b, 2));
    }
}

typedef struct {
    const uint8_t *raw;
    size_t n;
    const uint8_t *enc;
    size_t m;
} cobs_case_t;

static void check_cobs(const uint8_t *raw, size_t n, const uint8_t *enc, size_t m)
{
    uint8_t out[600], back[600];
    size_t k = wire_cobs_encode(raw, n, out, sizeof out);
    assert_int_equal(k, m);
    assert_memory_equal(out, enc, m);
    for (size_t i = 0; i < k; i++) assert_int_not_equal(out[i], 0);
    assert_int_equal(wire_cobs_decode(out, k, back, sizeof back), (int32_t)n);
    if (n) assert_memory_equal(back, raw, n);
}

static void test_cobs_published_examples(void **st)
{
    static const uint8_t r1[] = {0x00}, e1[] = {0x01, 0x01};
    static const uint8_t r2[] = {0x00, 0x00}, e2[] = {0x01, 0x01, 0x01};
    static const uint8_t r3[] = {0x00, 0x11, 0x00}, e3[] = {0x01, 0x02, 0x11, 0x01};
    static const uint8_t r4[] = {0x11, 0x22, 0x00, 0x33}, e4[] = {0x03, 0x11, 0x22, 0x02, 0x33};
    static const uint8_t r5[] = {0x11, 0x22, 0x33, 0x44}, e5[] = {0x05, 0x11, 0x22, 0x33, 0x44};
    static const uint8_t r6[] = {0x11, 0x00, 0x00, 0x00}, e6[] = {0x02, 0x11, 0x01, 0x01, 0x01};
    uint8_t raw[256], enc[260];
    (void)st;
    check_cobs(r1, 1, e1, 2);
    check_cobs(r2, 2, e2, 3);
    check_cobs(r3, 3, e3, 4);
    check_cobs(r4, 4, e4, 5);
    check_cobs(r5, 4, e5, 5);
    check_cobs(r6, 4, e6, 5);
    /* 01 02 .. FE (254 bytes) -> FF 01 .. FE */
    for (int i = 0; i < 254; i++) raw[i] = (uint8_t)(i + 1);
    enc[0] = 0xFF;
    memcpy(enc + 1, raw, 254);
    check_cobs(raw, 254, enc, 255);
    /* 00 01 .. FE (255 bytes) -> 01 FF 01 .. FE */
    raw[0] = 0;
    for (int i = 1; i < 255; i++) raw[i] = (uint8_t)i;
    enc[0] = 0x01;
    enc[1] = 0xFF;
    memcpy(enc + 2, raw + 1, 254);
    check_cobs(raw, 255, enc, 256);
    /* 01 .. FF (255 bytes) -> FF 01 .. FE 02 FF */
    for (int i = 0; i < 255; i++) raw[i] = (uint8_t)(i + 1);
    enc[0] = 0xFF;
    memcpy(enc + 1, raw, 254);
    enc[255] = 0x02;
    enc[256] = 0xFF;
    check_cobs(raw, 255, enc, 257);
    /* 02 .. FF 00 (255 bytes) -> FF 02 .. FF 01 01 */
    for (int i = 0; i < 254; i++) raw[i] = (uint8_t)(i + 2);
    raw[254] = 0;
    enc[0] = 0xFF;
    memcpy(enc + 1, raw, 254);
    enc[255] = 0x01;
    enc[256] = 0x01;
    check_cobs(raw, 255, enc, 257);
    /* 03 .. FF 00 01 (255 bytes) -> FE 03 .. FF 02 01 */
    for (int i = 0; i < 253; i++) raw[i] = (uint8_t)(i + 3);
    raw[253] = 0;
    raw[254] = 1;
    enc[0] = 0xFE;
    memcpy(enc + 1, raw, 253);
    enc[254] = 0x02;
    enc[255] = 0x01;
    check_cobs(raw, 255, enc, 256);
}

static void test_cobs_rejects_invalid(void **st)
{
    static const uint8_t zero_inside[] = {0x03, 0x11, 0x00};
    static const uint8_t past_end[] = {0x05, 0x11, 0x22};
    static const uint8_t zero_code[] = {0x00};
    static const uint8_t ok[] = {0x05, 0x11, 0x22, 0x33, 0x44};
    uint8_t out[8], small[3];
    (void)st;
    assert_int_equal(wire_cobs_decode(zero_inside, 3, out, sizeof out), -1);
    assert_int_equal(wire_cobs_decode(past_end, 3, out, sizeof out), -1);
    assert_int_equal(wire_cobs_decode(zero_code, 1, out, sizeof out), -1);
    assert_int_equal(wire_cobs_decode(ok, 5, small, sizeof small), -1); /* does not fit */
    assert_int_equal(wire_cobs_encode(ok, 5, small, sizeof small), 0);
}

/* A sensor frame whose fields are all different and include special floats. */
static void sample_sensors(ctl_sensors_t *s)
{
    memset(s, 0, sizeof *s);
    s->seq = 0x04030201u;
    for (int j = 0; j < NAO_JOINT_COUNT; j++) s->joint_rad[j] = 0.01f * (float)j - 0.1f;
    for (int i = 0; i < NAO_FSR_COUNT; i++) s->fsr_n[i] = 6.5f + (float)i;
    s->joint_rad[0] = 1.0f;           /* 0x3F800000 */
    s->joint_rad[1] = -0.0f;
    s->joint_rad[2] = 1e-40f;         /* subnormal */
    s->joint_rad[3] = NAN;
    s->joint_rad[4] = -INFINITY;
    s->acc_m_s2[2] = 9.80665f;
    s->gyro_rad_s[1] = -0.25f;
    s->torso_angle_rad[0] = 0.125f;
    s->mode_request = 2;
}

static void test_layout_little_endian(void **st)
{
    ctl_sensors_t s;
    uint8_t p[WIRE_SENSOR_PAYLOAD], f[WIRE_MAX_FRAME], raw[WIRE_MAX_FRAME];
    size_t n;
    int32_t m;
    (void)st;
    sample_sensors(&s);
    wire_pack_sensor(&s, p);
    /* joint 0 = 1.0f = 0x3F800000 little-endian; the mode byte is the last one */
    assert_int_equal(p[0], 0x00);
    assert_int_equal(p[1], 0x00);
    assert_int_equal(p[2], 0x80);
    assert_int_equal(p[3], 0x3F);
    assert_int_equal(p[4 + 3], 0x80); /* -0.0f = 0x80000000 */
    assert_int_equal(p[WIRE_SENSOR_PAYLOAD - 1], 2);
    n = wire_encode(WIRE_T_SENSOR, s.seq, p, WIRE_SENSOR_PAYLOAD, f, sizeof f);
    assert_int_equal(f[n - 1], 0);
    m = wire_cobs_decode(f, n - 1, raw, sizeof raw);
    assert_int_equal(m, (int32_t)(WIRE_HEADER_BYTES + WIRE_SENSOR_PAYLOAD + WIRE_CRC_BYTES));
    assert_int_equal(raw[0], WIRE_VERSION);
    assert_int_equal(raw[1], WIRE_T_SENSOR);
    assert_int_equal(raw[2], 0x01); /* seq 0x04030201 */
    assert_int_equal(raw[3], 0x02);
    assert_int_equal(raw[4], 0x03);
    assert_int_equal(raw[5], 0x04);
    assert_memory_equal(raw + WIRE_HEADER_BYTES, p, WIRE_SENSOR_PAYLOAD);
    {
        uint16_t c = crc_bitwise(raw, (size_t)m - 2);
        assert_int_equal(raw[m - 2], c & 0xFF);
        assert_int_equal(raw[m - 1], c >> 8);
    }
}

/* The frame sizes docs/pil.md states (bytes on the wire, delimiter included). */
static void test_frame_sizes(void **st)
{
    uint8_t p[WIRE_MAX_PAYLOAD], f[WIRE_MAX_FRAME];
    (void)st;
    memset(p, 0x55, sizeof p);
    assert_int_equal(WIRE_SENSOR_PAYLOAD, 161);
    assert_int_equal(WIRE_COMMAND_PAYLOAD, 100);
    assert_int_equal(WIRE_TELEMETRY_PAYLOAD, 140);
    assert_int_equal(WIRE_CONFIG_PAYLOAD, 55);
    assert_int_equal(wire_encode(WIRE_T_SENSOR, 1, p, WIRE_SENSOR_PAYLOAD, f, sizeof f), 171);
    assert_int_equal(wire_encode(WIRE_T_COMMAND, 1, p, WIRE_COMMAND_PAYLOAD, f, sizeof f), 110);
    assert_int_equal(wire_encode(WIRE_T_TELEMETRY, 1, p, WIRE_TELEMETRY_PAYLOAD, f, sizeof f), 150);
    /* wrong payload size, unknown type, too small a buffer */
    assert_int_equal(wire_encode(WIRE_T_SENSOR, 1, p, 10, f, sizeof f), 0);
    assert_int_equal(wire_encode(0x7F, 1, p, 10, f, sizeof f), 0);
    assert_int_equal(wire_encode(WIRE_T_SENSOR, 1, p, WIRE_SENSOR_PAYLOAD, f, 100), 0);
}

/* Each record's pack writes every byte of its payload and none past it, and its unpack
 * reads every byte back: pack(unpack(bytes)) gives the bytes again whatever the struct held
 * before (the config name's last byte is forced to NUL both ways). Two fills of the
 * struct (0x00, 0xFF) and of the buffer (0xA5), so no byte can match by chance in both. */
#define CHECK_RECORD(type_t, LEN, prep, pack, unpack)                                     \
    do {                                                                                   \
        type_t r;                                                                          \
        uint8_t q[WIRE_MAX_PAYLOAD + 8u], b[WIRE_MAX_PAYLOAD];                             \
        size_t i;                                                                          \
        int fill;                                                                          \
        for (fill = 0; fill < 2; fill++) {                                                 \
            memset(&r, fill ? 0xFF : 0x00, sizeof r);                                      \
            prep;                                                                          \
            memset(q, 0xA5, sizeof q);                                                     \
            pack;                                                                          \
            for (i = 0; i < (LEN); i++) {                                                  \
                assert_true(q[i] == (fill ? 0xFF : 0x00) || q[i] == 0x00);                 \
            }                                                                              \
            for (i = (LEN); i < sizeof q; i++) assert_int_equal(q[i], 0xA5);              \
            for (i = 0; i < (LEN); i++) b[i] = (uint8_t)(0x11u + 7u * i);                 \
            memcpy(q, b, (LEN));                                                           \
            unpack;                                                                        \
            memset(q, 0xA5, sizeof q);                                                     \
            pack;                                                                          \
            for (i = 0; i < (LEN); i++) {                                                  \
                if (q[i] != b[i]) assert_int_equal(q[i], 0x00); /* the forced NUL */      \
            }                                                                              \
        }                                                                                  \
    } while (0)

static void test_records_cover_payload(void **st)
{
    int32_t status = 0;
    wire_link_t lk;
    (void)st;
    CHECK_RECORD(ctl_sensors_t, WIRE_SENSOR_PAYLOAD, (void)0, wire_pack_sensor(&r, q),
                 wire_unpack_sensor(q, 1u, &r));
    CHECK_RECORD(ctl_command_t, WIRE_COMMAND_PAYLOAD, (void)0, wire_pack_command(&r, q),
                 wire_unpack_command(q, 1u, &r));
    memset(&lk, 0, sizeof lk);
    CHECK_RECORD(ctl_telemetry_t, WIRE_TELEMETRY_PAYLOAD,
                 (memset(&lk, fill ? 0xFF : 0x00, sizeof lk), status = fill ? -1 : 0),
                 wire_pack_telemetry(&r, status, &lk, q), wire_unpack_telemetry(q, &r, &status, &lk));
    CHECK_RECORD(wire_config_t, WIRE_CONFIG_PAYLOAD, (void)0, wire_pack_config(&r, q),
                 wire_unpack_config(q, &r));
    CHECK_RECORD(wire_config_ack_t, WIRE_CONFIG_ACK_PAYLOAD, (void)0, wire_pack_config_ack(&r, q),
                 wire_unpack_config_ack(q, &r));
    CHECK_RECORD(wire_hello_t, WIRE_HELLO_PAYLOAD, (void)0, wire_pack_hello(&r, q),
                 wire_unpack_hello(q, &r));
}

static void feed_ok(wire_rx_t *rx, const uint8_t *f, size_t n, wire_frame_t *out)
{
    for (size_t i = 0; i + 1 < n; i++) assert_int_equal(wire_rx_push(rx, f[i], out, NULL), WIRE_RX_MORE);
    assert_int_equal(wire_rx_push(rx, f[n - 1], out, NULL), WIRE_RX_FRAME);
}

static void test_roundtrip_bit_exact(void **st)
{
    ctl_sensors_t s, s2;
    ctl_command_t c, c2;
    ctl_telemetry_t t, t2;
    wire_link_t lk = {7u, 8u, 123456u, 234567u}, lk2;
    wire_config_t cf, cf2;
    wire_config_ack_t a = {WIRE_CFG_PARAM, 5, 105, 10000u}, a2;
    wire_hello_t h = {WIRE_VERSION, 10000u, 168000000u, 0u}, h2;
    wire_rx_t rx;
    wire_frame_t fr;
    uint8_t p[WIRE_MAX_PAYLOAD], f[WIRE_MAX_FRAME];
    int32_t status = -3;
    size_t n;
    (void)st;
    wire_rx_init(&rx);
    sample_sensors(&s);
    wire_pack_sensor(&s, p);
    n = wire_encode(WIRE_T_SENSOR, s.seq, p, WIRE_SENSOR_PAYLOAD, f, sizeof f);
    feed_ok(&rx, f, n, &fr);
    assert_int_equal(fr.type, WIRE_T_SENSOR);
    assert_int_equal(fr.payload_len, WIRE_SENSOR_PAYLOAD);
    memset(&s2, 0, sizeof s2);
    wire_unpack_sensor(fr.payload, fr.seq, &s2);
    assert_memory_equal(&s, &s2, sizeof s); /* NaN, -0, subnormal: the same bits */

    memset(&c, 0, sizeof c);
    c.seq = 77u;
    c.status = CTL_ERR_SEQ_SKIP;
    for (int j = 0; j < NAO_JOINT_COUNT; j++) c.joint_target_rad[j] = -0.3f + 0.02f * (float)j;
    wire_pack_command(&c, p);
    n = wire_encode(WIRE_T_COMMAND, c.seq, p, WIRE_COMMAND_PAYLOAD, f, sizeof f);
    feed_ok(&rx, f, n, &fr);
    memset(&c2, 0, sizeof c2);
    wire_unpack_command(fr.payload, fr.seq, &c2);
    assert_memory_equal(&c, &c2, sizeof c);

    memset(&t, 0, sizeof t);
    for (int i = 0; i < 2; i++) {
        t.zmp_m[i] = 0.01f * (float)(i + 1);
        t.pog_m[i] = 0.02f * (float)(i + 1);
        t.dead_zone_m[i] = 0.005f;
        t.contact_force_raw_n[i] = 2.5f * (float)i + 0.5f;
        t.contact_force_n[i] = -1.5f * (float)i;
        t.feed[i] = 0.3f;
        for (int k = 0; k < 4; k++) t.cpg_state[i][k] = (float)(i * 4 + k) * 0.1f;
        t.cpg_out[i] = -0.7f;
        t.pelvis_shift_m[i] = 0.004f;
        t.hip_offset_rad[i] = 0.03f;
        t.pulse_phase[i] = (uint8_t)(i + 1);
    }
    t.com_m[2] = 0.27f;
    t.posture_phase = 3;
    t.support = 1;
    wire_pack_telemetry(&t, CTL_ERR_MODE, &lk, p);
    n = wire_encode(WIRE_T_TELEMETRY, 77u, p, WIRE_TELEMETRY_PAYLOAD, f, sizeof f);
    feed_ok(&rx, f, n, &fr);
    memset(&t2, 0, sizeof t2);
    wire_unpack_telemetry(fr.payload, &t2, &status, &lk2);
    assert_memory_equal(&t, &t2, sizeof t);
    assert_int_equal(status, CTL_ERR_MODE);
    assert_memory_equal(&lk, &lk2, sizeof lk);

    memset(&cf, 0, sizeof cf);
    cf.op = WIRE_CFG_PARAM;
    cf.cpg_enabled = 1;
    cf.index = 31;
    memset(cf.name, 'x', sizeof cf.name); /* not terminated: the packer terminates it */
    cf.value = 0.75f;
    wire_pack_config(&cf, p);
    n = wire_encode(WIRE_T_CONFIG, 9u, p, WIRE_CONFIG_PAYLOAD, f, sizeof f);
    feed_ok(&rx, f, n, &fr);
    wire_unpack_config(fr.payload, &cf2);
    assert_int_equal(cf2.op, WIRE_CFG_PARAM);
    assert_int_equal(cf2.index, 31);
    assert_int_equal(strlen(cf2.name), WIRE_NAME_LEN - 1);
    assert_true(cf2.value == 0.75f);

    wire_pack_config_ack(&a, p);
    n = wire_encode(WIRE_T_CONFIG_ACK, 9u, p, WIRE_CONFIG_ACK_PAYLOAD, f, sizeof f);
    feed_ok(&rx, f, n, &fr);
    wire_unpack_config_ack(fr.payload, &a2);
    assert_int_equal(a2.op, a.op);
    assert_int_equal(a2.index, a.index);
    assert_int_equal(a2.status, a.status);
    assert_int_equal(a2.tick_us, a.tick_us);

    wire_pack_hello(&h, p);
    n = wire_encode(WIRE_T_HELLO, 0u, p, WIRE_HELLO_PAYLOAD, f, sizeof f);
    feed_ok(&rx, f, n, &fr);
    wire_unpack_hello(fr.payload, &h2);
    assert_int_equal(h2.version, h.version);
    assert_int_equal(h2.tick_us, h.tick_us);
    assert_int_equal(h2.core_clock_hz, h.core_clock_hz);
    assert_int_equal(h2.resets, h.resets);
    assert_int_equal(rx.accepted, 6);
    assert_int_equal(wire_rx_rejected_total(&rx), 0);
}

/* Feed n bytes and a delimiter; return what the delimiter gave. */
static wire_rx_result_t feed_frame(wire_rx_t *rx, const uint8_t *b, size_t n, wire_reject_t *why)
{
    wire_frame_t fr;
    for (size_t i = 0; i < n; i++) {
        wire_rx_result_t r = wire_rx_push(rx, b[i], &fr, why);
        if (b[i] == 0) return r;
    }
    return wire_rx_push(rx, 0, &fr, why);
}

static size_t sensor_frame(uint8_t *f, uint32_t seq)
{
    ctl_sensors_t s;
    uint8_t p[WIRE_SENSOR_PAYLOAD];
    sample_sensors(&s);
    wire_pack_sensor(&s, p);
    return wire_encode(WIRE_T_SENSOR, seq, p, WIRE_SENSOR_PAYLOAD, f, WIRE_MAX_FRAME);
}

/* Every single-bit error anywhere in the encoded frame, and every 2-bit error within a
 * 32-bit window, is rejected (CRC-16 has Hamming distance 4 at this length; COBS errors
 * are caught too), and the receiver takes the next good frame. */
static void test_rx_rejects_corruption(void **st)
{
    uint8_t f[WIRE_MAX_FRAME], g[WIRE_MAX_FRAME];
    wire_rx_t rx;
    wire_reject_t why;
    size_t n = sensor_frame(f, 5);
    uint32_t rejected = 0;
    (void)st;
    wire_rx_init(&rx);
    for (size_t bit = 0; bit < 8 * (n - 1); bit++) {
        memcpy(g, f, n);
        g[bit / 8] ^= (uint8_t)(1u << (bit % 8));
        /* a flipped bit that makes a zero byte splits the frame in two: both rejected */
        if (g[bit / 8] == 0) {
            const size_t head = bit / 8, tail = n - 1 - head - 1; /* bytes either side */
            assert_int_equal(feed_frame(&rx, g, head + 1, &why),
                             head ? WIRE_RX_REJECTED : WIRE_RX_MORE);
            assert_int_equal(feed_frame(&rx, g + head + 1, tail, &why),
                             tail ? WIRE_RX_REJECTED : WIRE_RX_MORE);
            rejected += (head > 0) + (tail > 0);
        } else {
            assert_int_equal(feed_frame(&rx, g, n - 1, &why), WIRE_RX_REJECTED);
            rejected++;
        }
        for (size_t d = 1; d < 32 && bit + d < 8 * (n - 1); d++) {
            memcpy(g, f, n);
            g[bit / 8] ^= (uint8_t)(1u << (bit % 8));
            g[(bit + d) / 8] ^= (uint8_t)(1u << ((bit + d) % 8));
            if (memchr(g, 0, n - 1) != NULL) continue; /* split frames: covered above */
            assert_int_equal(feed_frame(&rx, g, n - 1, &why), WIRE_RX_REJECTED);
            rejected++;
        }
    }
    assert_int_equal(wire_rx_rejected_total(&rx), rejected);
    assert_int_equal(rx.accepted, 0);
    assert_int_equal(feed_frame(&rx, f, n - 1, &why), WIRE_RX_FRAME);
}

static void test_rx_rejects_truncated_and_long(void **st)
{
    uint8_t f[WIRE_MAX_FRAME], big[400];
    wire_rx_t rx;
    wire_reject_t why;
    size_t n = sensor_frame(f, 5);
    (void)st;
    wire_rx_init(&rx);
    /* every proper prefix of the frame, terminated early */
    for (size_t k = 1; k < n - 1; k++) {
        assert_int_equal(feed_frame(&rx, f, k, &why), WIRE_RX_REJECTED);
        assert_true(why == WIRE_REJ_COBS || why == WIRE_REJ_SHORT || why == WIRE_REJ_CRC);
    }
    /* more bytes than any frame: dropped up to the delimiter, counted once */
    memset(big, 0x42, sizeof big);
    assert_int_equal(feed_frame(&rx, big, sizeof big, &why), WIRE_RX_REJECTED);
    assert_int_equal(why, WIRE_REJ_LONG);
    assert_int_equal(rx.rejected[WIRE_REJ_LONG], 1);
    /* empty frames (delimiter padding) are neither frames nor errors */
    {
        wire_frame_t fr;
        uint32_t before = wire_rx_rejected_total(&rx);
        assert_int_equal(wire_rx_push(&rx, 0, &fr, NULL), WIRE_RX_MORE);
        assert_int_equal(wire_rx_push(&rx, 0, &fr, NULL), WIRE_RX_MORE);
        assert_int_equal(wire_rx_rejected_total(&rx), before);
    }
    /* garbage without a delimiter in front of a frame: that frame is lost (a receiver
       cannot tell where it starts), the one after is taken */
    {
        wire_frame_t fr;
        for (int i = 0; i < 7; i++) (void)wire_rx_push(&rx, (uint8_t)(0x30 + i), &fr, NULL);
        assert_int_equal(feed_frame(&rx, f, n - 1, &why), WIRE_RX_REJECTED);
        assert_int_equal(feed_frame(&rx, f, n - 1, &why), WIRE_RX_FRAME);
    }
    assert_int_equal(rx.accepted, 1);
}

/* A raw record with a valid CRC and COBS, but a wrong version, type or length. */
static wire_rx_result_t feed_raw(wire_rx_t *rx, uint8_t version, uint8_t type, size_t plen,
                                 wire_reject_t *why)
{
    uint8_t raw[300], enc[310];
    size_t n = WIRE_HEADER_BYTES + plen;
    uint16_t c;
    memset(raw, 0x11, sizeof raw);
    raw[0] = version;
    raw[1] = type;
    c = crc_bitwise(raw, n);
    raw[n] = (uint8_t)(c & 0xFF);
    raw[n + 1] = (uint8_t)(c >> 8);
    n = wire_cobs_encode(raw, n + 2, enc, sizeof enc);
    assert_true(n > 0);
    return feed_frame(rx, enc, n, why);
}

static void test_rx_rejects_foreign(void **st)
{
    wire_rx_t rx;
    wire_reject_t why;
    (void)st;
    wire_rx_init(&rx);
    assert_int_equal(feed_raw(&rx, WIRE_VERSION, WIRE_T_SENSOR, WIRE_SENSOR_PAYLOAD, &why), WIRE_RX_FRAME);
    assert_int_equal(feed_raw(&rx, 2, WIRE_T_SENSOR, WIRE_SENSOR_PAYLOAD, &why), WIRE_RX_REJECTED);
    assert_int_equal(why, WIRE_REJ_VERSION);
    assert_int_equal(feed_raw(&rx, WIRE_VERSION, 0x7E, WIRE_SENSOR_PAYLOAD, &why), WIRE_RX_REJECTED);
    assert_int_equal(why, WIRE_REJ_TYPE);
    assert_int_equal(feed_raw(&rx, WIRE_VERSION, WIRE_T_SENSOR, WIRE_SENSOR_PAYLOAD - 1, &why),
                     WIRE_RX_REJECTED);
    assert_int_equal(why, WIRE_REJ_LENGTH);
    assert_int_equal(feed_raw(&rx, WIRE_VERSION, WIRE_T_COMMAND, WIRE_SENSOR_PAYLOAD, &why),
                     WIRE_RX_REJECTED);
    assert_int_equal(why, WIRE_REJ_LENGTH);
    assert_int_equal(feed_raw(&rx, WIRE_VERSION, WIRE_T_HELLO, 0, &why), WIRE_RX_REJECTED);
    assert_int_equal(why, WIRE_REJ_LENGTH);
    {
        static const uint8_t tiny[] = {0x03, 0x01, 0x01}; /* 01 01 00: 3 bytes */
        assert_int_equal(feed_frame(&rx, tiny, 3, &why), WIRE_RX_REJECTED);
        assert_int_equal(why, WIRE_REJ_SHORT);
    }
    assert_int_equal(rx.rejected[WIRE_REJ_VERSION], 1);
    assert_int_equal(rx.rejected[WIRE_REJ_TYPE], 1);
    assert_int_equal(rx.rejected[WIRE_REJ_LENGTH], 3);
    assert_int_equal(rx.rejected[WIRE_REJ_SHORT], 1);
    assert_int_equal(rx.accepted, 1);
}

static void test_seq_classify(void **st)
{
    (void)st;
    assert_int_equal(wire_seq_classify(false, 0, 12345), WIRE_SEQ_NEW);
    assert_int_equal(wire_seq_classify(true, 10, 11), WIRE_SEQ_NEW);
    assert_int_equal(wire_seq_classify(true, 10, 15), WIRE_SEQ_NEW); /* gap */
    assert_int_equal(wire_seq_classify(true, 10, 10), WIRE_SEQ_REPEAT);
    assert_int_equal(wire_seq_classify(true, 10, 9), WIRE_SEQ_OLD);
    assert_int_equal(wire_seq_classify(true, 10, 0), WIRE_SEQ_OLD);
    /* modulo 2^32: 0xFFFFFFFF -> 0 is the next frame */
    assert_int_equal(wire_seq_classify(true, 0xFFFFFFFFu, 0), WIRE_SEQ_NEW);
    assert_int_equal(wire_seq_classify(true, 0, 0xFFFFFFFFu), WIRE_SEQ_OLD);
    assert_int_equal(wire_seq_classify(true, 0, 0x7FFFFFFFu), WIRE_SEQ_NEW);
    assert_int_equal(wire_seq_classify(true, 0, 0x80000000u), WIRE_SEQ_OLD);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_crc_check_value),
        cmocka_unit_test(test_cobs_published_examples),
        cmocka_unit_test(test_cobs_rejects_invalid),
        cmocka_unit_test(test_layout_little_endian),
        cmocka_unit_test(test_frame_sizes),
        cmocka_unit_test(test_roundtrip_bit_exact),
        cmocka_unit_test(test_records_cover_payload),
        cmocka_unit_test(test_rx_rejects_corruption),
        cmocka_unit_test(test_rx_rejects_truncated_and_long),
        cmocka_unit_test(test_rx_rejects_foreign),
        cmocka_unit_test(test_seq_classify),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
