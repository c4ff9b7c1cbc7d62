/* The robot program's parameter file: see lola_config.h. */
#define _POSIX_C_SOURCE 200809L
#include "lola_config.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    const char *name;
    size_t offset;
} lola_key_t;

#define K(n, m) { n, offsetof(lola_config_t, m) }
static const lola_key_t lola_keys[] = {
    K("lola.ramp_up_s", ramp_up_s),
    K("lola.ramp_down_s", ramp_down_s),
    K("lola.stiffness_legs", stiffness_legs),
    K("lola.stiffness_upper", stiffness_upper),
    K("lola.stiffness_hands", stiffness_hands),
    K("lola.packet_timeout_s", packet_timeout_s),
    K("lola.fault_hold_s", fault_hold_s),
    K("lola.acc_sign", acc_sign),
    K("lola.mode_request", mode_request),
};

int lola_config_set(ctl_params_t *p, lola_config_t *c, const char *name, float value)
{
    for (size_t i = 0; i < sizeof lola_keys / sizeof lola_keys[0]; i++)
        if (strcmp(name, lola_keys[i].name) == 0) {
            *(float *)(void *)((char *)c + lola_keys[i].offset) = value;
            return 0;
        }
    if (strncmp(name, "lola.", 5) == 0) return -1;
    return ctl_params_set(p, name, value); /* 0, -1 unknown, -2 a bad value */
}

int lola_config_load(const char *path, ctl_params_t *p, lola_config_t *c, char *err, size_t err_len)
{
    FILE *f = fopen(path, "r");
    char line[512];
    int lineno = 0, rc = 0;
    if (!f) {
        snprintf(err, err_len, "%s: %s", path, strerror(errno));
        return -1;
    }
    while (rc == 0 && fgets(line, sizeof line, f)) {
        char name[128], value[128], extra[2];
        char *hash = strchr(line, '#'), *end = NULL;
        size_t n = strlen(line);
        int k;
        float v;
        lineno++;
        if (n == sizeof line - 1 && line[n - 1] != '\n') {
            snprintf(err, err_len, "%s:%d: line longer than %zu characters", path, lineno, sizeof line - 2);
            rc = -1;
            break;
        }
        if (hash) *hash = '\0';
        k = sscanf(line, "%127s %127s %1s", name, value, extra);
        if (k <= 0) continue; /* blank or comment */
        if (k != 2) {
            snprintf(err, err_len, "%s:%d: expected `name value`", path, lineno);
            rc = -1;
            break;
        }
        errno = 0;
        v = strtof(value, &end);
        if (*end != '\0' || errno == ERANGE || !isfinite(v)) {
            snprintf(err, err_len, "%s:%d: %s: '%s' is not a finite number", path, lineno, name, value);
            rc = -1;
            break;
        }
        k = lola_config_set(p, c, name, v);
        if (k == -1) {
            snprintf(err, err_len, "%s:%d: unknown parameter '%s' (docs/controller.md §9, docs/integration.md)",
                     path, lineno, name);
            rc = -1;
        } else if (k == -2) {
            snprintf(err, err_len, "%s:%d: %s: the controller refuses %s", path, lineno, name, value);
            rc = -1;
        }
    }
    if (rc == 0 && ferror(f)) {
        snprintf(err, err_len, "%s: read error", path);
        rc = -1;
    }
    fclose(f);
    return rc;
}
