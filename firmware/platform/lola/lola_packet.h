/* LoLA's packets (NAO V6): msgpack maps over the Unix stream socket /tmp/robocup, one
 * sensor map from LoLA every 12 ms, one actuator map back (docs/integration.md §4, field
 * names and sizes from the RoboCup SPL teams' public LoLA clients, docs/sources.md §3.5).
 * Decoding and encoding use msgpack-c (Debian libmsgpack-dev); the robot program
 * (lola_main.c) and the bench's LoLA endpoint (sil/nodes/lola_node.c) share this file.
 *
 * Sensor map keys and element counts (LoLA's joint order, lola_joint below):
 *   Position 25, Stiffness 25, Current 25, Temperature 25, Status 25 (joints),
 *   FSR 8 (kg: left foot FL FR RL RR, then the right foot), Accelerometer 3, Gyroscope 3,
 *   Angles 2 (AngleX, AngleY), Battery 4, Sonar 2, Touch 14, RobotConfig 4 (strings).
 * The controller needs Position, FSR, Accelerometer, Gyroscope and Angles; a map without
 * one of them, or with one of another size or with a non-number in it, is rejected. Other
 * keys are ignored (and so are keys of a later firmware). Numbers may be any msgpack
 * number (LoLA sends float32; the bench sends the FSRs as float64 so that the kg <-> N
 * conversion is exact, docs/integration.md).
 * Actuator map written here: Position 25 (rad), Stiffness 25 (0..1), nothing else (LoLA
 * keeps the LEDs and the sonar as they are). */
#ifndef LOLA_PACKET_H
#define LOLA_PACKET_H

#include <msgpack.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "ctl_io.h"

#define LOLA_JOINTS 25
#define LOLA_FSRS 8
#define LOLA_TOUCH 14
#define LOLA_BATTERY 4
#define LOLA_SONAR 2
#define LOLA_CONFIG_STRINGS 4
#define LOLA_L_HAND 23
#define LOLA_R_HAND 24
#define LOLA_FSR_G_M_S2 9.81   /* kg of the FSRs -> N (docs/integration.md §4) */
#define LOLA_DEFAULT_SOCKET "/tmp/robocup"
/* Room for several packets (LoLA's sensor packet is under 1 kB). */
#define LOLA_RX_BYTES 8192
#define LOLA_ACTUATOR_MAX_BYTES 512 /* a Position + Stiffness map: 273 bytes */
#define LOLA_SENSOR_MAX_BYTES 2048  /* the bench's sensor map: about 1 kB    */

/* LoLA index of controller joint j (nao_joint_t): the same for 0..12, RHipYawPitch (13)
 * has none (LoLA has one HipYawPitch, 7), 14..23 are LoLA 13..22; hands LoLA 23, 24. */
int lola_joint_of(int nao_joint);

typedef struct {
    float position_rad[LOLA_JOINTS];
    float stiffness[LOLA_JOINTS];
    float current_a[LOLA_JOINTS];
    float temperature_c[LOLA_JOINTS];
    int32_t status[LOLA_JOINTS];
    double fsr_kg[LOLA_FSRS];       /* double: a float64 sent by the bench stays exact */
    float acc[3];                   /* LoLA's raw accelerometer, m/s^2 (sign: lola.acc_sign) */
    float gyro_rad_s[3];
    float angles_rad[2];            /* AngleX (roll), AngleY (pitch) */
    float battery[LOLA_BATTERY];
    float sonar_m[LOLA_SONAR];
    float touch[LOLA_TOUCH];
    uint32_t have;                  /* LOLA_HAVE_* bits of the keys the map had */
} lola_sensor_t;

enum {
    LOLA_HAVE_POSITION = 1u << 0, LOLA_HAVE_STIFFNESS = 1u << 1, LOLA_HAVE_CURRENT = 1u << 2,
    LOLA_HAVE_TEMPERATURE = 1u << 3, LOLA_HAVE_STATUS = 1u << 4, LOLA_HAVE_FSR = 1u << 5,
    LOLA_HAVE_ACC = 1u << 6, LOLA_HAVE_GYRO = 1u << 7, LOLA_HAVE_ANGLES = 1u << 8,
    LOLA_HAVE_BATTERY = 1u << 9, LOLA_HAVE_SONAR = 1u << 10, LOLA_HAVE_TOUCH = 1u << 11,
    LOLA_HAVE_CONFIG = 1u << 12
};
#define LOLA_HAVE_REQUIRED (LOLA_HAVE_POSITION | LOLA_HAVE_FSR | LOLA_HAVE_ACC | LOLA_HAVE_GYRO | \
                            LOLA_HAVE_ANGLES)

typedef struct {
    float position_rad[LOLA_JOINTS];
    float stiffness[LOLA_JOINTS];
    uint32_t have;                  /* LOLA_HAVE_POSITION, LOLA_HAVE_STIFFNESS */
} lola_actuator_t;

/* Why a packet was not used. */
typedef enum {
    LOLA_OK = 0,
    LOLA_INCOMPLETE,     /* not a whole msgpack object yet (more bytes may follow)           */
    LOLA_GARBLED,        /* not msgpack, or msgpack that is not a map with string keys        */
    LOLA_MISSING_KEY,    /* a map without one of the required keys                            */
    LOLA_BAD_SIZE,       /* a known key whose array has the wrong number of elements          */
    LOLA_NOT_A_NUMBER,   /* an element of a numeric key that is not a number                  */
    LOLA_ERR_COUNT
} lola_verdict_t;

const char *lola_verdict_name(lola_verdict_t v);

/* Decoding detail for the log: which key, which element. */
typedef struct {
    lola_verdict_t verdict;
    const char *key;     /* the key concerned (a static string), or NULL */
    int index;           /* the element, or -1 */
    size_t used;         /* bytes the object took (0 for LOLA_INCOMPLETE / LOLA_GARBLED) */
} lola_decode_info_t;

/* Decode one sensor map from the start of buf. zone is the caller's msgpack zone (made
 * once, msgpack_zone_init; cleared here after every call, so no allocation per packet once
 * its first chunk holds a packet's objects). Returns the verdict (also in info). */
lola_verdict_t lola_decode_sensor(const uint8_t *buf, size_t len, msgpack_zone *zone,
                                  lola_sensor_t *out, lola_decode_info_t *info);

/* The same for an actuator map (the bench's side): Position and Stiffness, both required. */
lola_verdict_t lola_decode_actuator(const uint8_t *buf, size_t len, msgpack_zone *zone,
                                    lola_actuator_t *out, lola_decode_info_t *info);

/* Encode an actuator map (Position, Stiffness) into buf; returns its length, 0 if cap is
 * too small. No allocation. */
size_t lola_encode_actuator(const lola_actuator_t *a, uint8_t *buf, size_t cap);

/* Encode a sensor map with every LoLA key (the bench's side; the fields not in *s are
 * written as LoLA writes them: RobotConfig strings, the rest numbers). fsr_as_double: the
 * FSRs as float64 (the bench's default, exact kg <-> N), else float32 as LoLA sends them.
 * omit: LOLA_HAVE_* bits of keys to leave out (fault injection; 0 normally). Returns the
 * length, 0 if cap is too small. */
size_t lola_encode_sensor(const lola_sensor_t *s, bool fsr_as_double, uint32_t omit, uint8_t *buf,
                          size_t cap);

/* The controller's sensor frame from a LoLA sensor map: joints in nao_joint_t order
 * (RHipYawPitch = LoLA's one HipYawPitch), FSRs max(0, kg) * 9.81 N, the accelerometer
 * times acc_sign (+1 or -1), gyroscope and angles as they are. */
void lola_to_ctl_sensors(const lola_sensor_t *s, float acc_sign, uint32_t seq, uint8_t mode,
                         ctl_sensors_t *out);

/* The inverse, for the bench: a LoLA sensor map's fields from a controller frame (FSR
 * N / 9.81 kg, the accelerometer times acc_sign). Fields LoLA has and the frame has not
 * (hands, currents, ...) are left as *out has them. */
void lola_from_ctl_sensors(const ctl_sensors_t *in, float acc_sign, lola_sensor_t *out);

/* Controller targets (nao_joint_t order) into LoLA's 25 positions; the hands keep
 * hands_rad[0] (left), [1] (right). */
void lola_positions_from_ctl(const float target_rad[NAO_JOINT_COUNT], const float hands_rad[2],
                             float position_rad[LOLA_JOINTS]);

/* LoLA's 25 positions into controller targets: RHipYawPitch = LoLA 7 (the one motor). */
void lola_positions_to_ctl(const float position_rad[LOLA_JOINTS], float target_rad[NAO_JOINT_COUNT]);

/* A Unix socket address for path; -1 if the path is too long for one. */
struct sockaddr_un;
int lola_unix_addr(const char *path, struct sockaddr_un *a);

/* ---- the receive side of the stream: packets out of bytes ------------------------------ */

/* LoLA writes one map per cycle; the stream is cut into maps by msgpack itself. After a
 * fault: bytes that are not msgpack are skipped up to the next byte that can start a map
 * (0x80..0x8f, 0xde, 0xdf); bytes of an incomplete map that saw no new byte for
 * stale_ns (half a tick) are dropped when new bytes arrive (a short packet: LoLA's next
 * packet starts a new map). */
typedef struct {
    uint8_t buf[LOLA_RX_BYTES];
    size_t len;
    int64_t last_ns;         /* arrival of the last byte in buf */
    int64_t stale_ns;
    /* counters */
    uint64_t packets, rejected[LOLA_ERR_COUNT], short_dropped, garbled_bytes, overflow_bytes;
} lola_rx_t;

void lola_rx_init(lola_rx_t *rx, int64_t stale_ns);

/* Room for incoming bytes: call with now before reading into rx->buf + rx->len (drops a
 * stale incomplete map first); returns the free space (0: the buffer was full of
 * unparseable bytes and was emptied, call again). */
size_t lola_rx_prepare(lola_rx_t *rx, int64_t now_ns);

/* n bytes were read into rx->buf + rx->len at now_ns. */
void lola_rx_commit(lola_rx_t *rx, size_t n, int64_t now_ns);

/* The next complete map in the buffer: LOLA_OK with *out filled, a rejection verdict (the
 * object or the garbage was consumed; info says why), or LOLA_INCOMPLETE when the buffer
 * holds no complete map (wait for more bytes). */
lola_verdict_t lola_rx_next(lola_rx_t *rx, msgpack_zone *zone, lola_sensor_t *out,
                            lola_decode_info_t *info);

#endif /* LOLA_PACKET_H */
