/* lola-decode: the LoLA packet code (firmware/platform/lola/lola_packet.c) as a command,
 * for tests/lola/packets.py, which builds LoLA's packets with an independent msgpack
 * implementation (Debian python3-msgpack) and checks what this makes of them.
 *
 *   lola-decode sensor FILE          decode one sensor map: JSON (verdict, key, the
 *                                    controller's frame) on stdout
 *   lola-decode stream MS FILE ...   feed the files as successive reads MS ms apart through
 *                                    the stream receiver (stale after 6 ms): one verdict a line
 *   lola-decode actuator OUT         write an actuator map: position 0.01 i - 0.1, stiffness i / 24
 *   lola-decode bench-sensor OUT     write the bench's sensor map of a known frame (FSR float64)
 * Exit 0, 2 on usage or an unreadable file. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lola_packet.h"

static size_t slurp(const char *path, uint8_t *buf, size_t cap)
{
    FILE *f = fopen(path, "rb");
    size_t n;
    if (!f) {
        fprintf(stderr, "lola-decode: %s: cannot open\n", path);
        exit(2);
    }
    n = fread(buf, 1, cap, f);
    fclose(f);
    return n;
}

static void put(const char *path, const uint8_t *buf, size_t n)
{
    FILE *f = fopen(path, "wb");
    if (!f || fwrite(buf, 1, n, f) != n || fclose(f) != 0) {
        fprintf(stderr, "lola-decode: %s: cannot write\n", path);
        exit(2);
    }
}

static void json_floats(const char *name, const float *v, int n, const char *sep)
{
    printf("\"%s\": [", name);
    for (int i = 0; i < n; i++) printf("%s%.9g", i ? ", " : "", (double)v[i]);
    printf("]%s", sep);
}

static void known_frame(ctl_sensors_t *s)
{
    memset(s, 0, sizeof *s);
    for (int j = 0; j < NAO_JOINT_COUNT; j++) s->joint_rad[j] = 0.01f * (float)j - 0.05f;
    s->joint_rad[NAO_R_HIP_YAW_PITCH] = s->joint_rad[NAO_L_HIP_YAW_PITCH];
    for (int i = 0; i < NAO_FSR_COUNT; i++) s->fsr_n[i] = 1.1f * (float)i + 0.3f;
    s->acc_m_s2[0] = 0.25f;
    s->acc_m_s2[1] = -0.5f;
    s->acc_m_s2[2] = 9.75f;
    s->gyro_rad_s[0] = 0.01f;
    s->gyro_rad_s[1] = -0.02f;
    s->gyro_rad_s[2] = 0.03f;
    s->torso_angle_rad[0] = 0.004f;
    s->torso_angle_rad[1] = -0.006f;
}

int main(int argc, char **argv)
{
    static uint8_t buf[1 << 16];
    msgpack_zone zone;
    if (argc < 3) {
        fprintf(stderr, "usage: lola-decode sensor FILE | stream MS FILE... | actuator OUT | bench-sensor OUT\n");
        return 2;
    }
    if (!msgpack_zone_init(&zone, 16384)) return 1;
    if (strcmp(argv[1], "sensor") == 0) {
        lola_sensor_t s;
        lola_decode_info_t info;
        ctl_sensors_t c;
        size_t n = slurp(argv[2], buf, sizeof buf);
        lola_verdict_t v;
        memset(&s, 0, sizeof s);
        v = lola_decode_sensor(buf, n, &zone, &s, &info);
        printf("{\"verdict\": %d, \"key\": \"%s\", \"index\": %d, \"used\": %zu, \"size\": %zu",
               (int)v, info.key ? info.key : "", info.index, info.used, n);
        if (v == LOLA_OK) {
            lola_to_ctl_sensors(&s, -1.0f, 7u, 0u, &c);
            printf(", \"have\": %u, ", (unsigned)s.have);
            json_floats("joint_rad", c.joint_rad, NAO_JOINT_COUNT, ", ");
            json_floats("fsr_n", c.fsr_n, NAO_FSR_COUNT, ", ");
            json_floats("acc_m_s2", c.acc_m_s2, 3, ", ");
            json_floats("gyro_rad_s", c.gyro_rad_s, 3, ", ");
            json_floats("torso_angle_rad", c.torso_angle_rad, 2, ", ");
            json_floats("stiffness", s.stiffness, LOLA_JOINTS, ", ");
            printf("\"status\": [");
            for (int i = 0; i < LOLA_JOINTS; i++) printf("%s%d", i ? ", " : "", (int)s.status[i]);
            printf("]");
        }
        printf("}\n");
    } else if (strcmp(argv[1], "stream") == 0 && argc >= 4) {
        static lola_rx_t rx;
        double ms = atof(argv[2]);
        int64_t t = 0;
        lola_rx_init(&rx, 6000000);
        for (int i = 3; i < argc; i++) {
            static uint8_t one[1 << 14];
            size_t n = slurp(argv[i], one, sizeof one), off = 0;
            t += (int64_t)(ms * 1e6);
            while (off < n) {
                size_t room;
                while ((room = lola_rx_prepare(&rx, t)) == 0) {
                }
                if (room > n - off) room = n - off;
                memcpy(rx.buf + rx.len, one + off, room);
                lola_rx_commit(&rx, room, t);
                off += room;
                for (;;) {
                    lola_sensor_t s;
                    lola_decode_info_t info;
                    lola_verdict_t v = lola_rx_next(&rx, &zone, &s, &info);
                    if (v == LOLA_INCOMPLETE) break;
                    printf("%s\n", v == LOLA_OK ? "ok" : v == LOLA_GARBLED ? "garbled"
                                                  : v == LOLA_MISSING_KEY ? "missing" : "other");
                }
            }
        }
        printf("short %llu\n", (unsigned long long)rx.short_dropped);
    } else if (strcmp(argv[1], "actuator") == 0) {
        lola_actuator_t a;
        size_t n;
        for (int i = 0; i < LOLA_JOINTS; i++) {
            a.position_rad[i] = 0.01f * (float)i - 0.1f;
            a.stiffness[i] = (float)i / 24.0f;
        }
        n = lola_encode_actuator(&a, buf, sizeof buf);
        put(argv[2], buf, n);
    } else if (strcmp(argv[1], "bench-sensor") == 0) {
        lola_sensor_t s;
        ctl_sensors_t c;
        size_t n;
        memset(&s, 0, sizeof s);
        known_frame(&c);
        lola_from_ctl_sensors(&c, -1.0f, &s);
        n = lola_encode_sensor(&s, true, 0u, buf, sizeof buf);
        put(argv[2], buf, n);
    } else {
        fprintf(stderr, "lola-decode: unknown command %s\n", argv[1]);
        return 2;
    }
    msgpack_zone_destroy(&zone);
    return 0;
}
