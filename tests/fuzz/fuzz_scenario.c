/* Fuzz target: the scenario parser (sil/scenario/scenario.c) on arbitrary text, then --set
 * assignments and the consistency checks. Input: the scenario text, optionally followed by
 * a line "%%" and one --set assignment per line. Properties: the parser returns 0 or 2,
 * every error names its place ("fuzz.ini:" or "--set "), and an accepted scenario is one
 * the bench can run (durations in range, at most 4 pushes, each covering a tick). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scenario.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void check(int cond, const char *what, const char *err)
{
    if (!cond) {
        fprintf(stderr, "fuzz_scenario: %s (%s)\n", what, err);
        abort();
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static sil_scenario_t sc;
    static char text[70000];
    char err[SIL_ERR_LEN];
    char *sets;
    int rc;
    if (size >= sizeof text) return 0;
    memcpy(text, data, size);
    text[size] = '\0';
    sets = strstr(text, "\n%%\n");
    if (sets) {
        *sets = '\0';
        sets += 4;
    }
    err[0] = '\0';
    rc = sil_scenario_load_string(&sc, "fuzz.ini", text, err, sizeof err);
    check(rc == 0 || rc == 2, "load returned neither 0 nor 2", err);
    check(rc == 0 || strncmp(err, "fuzz.ini:", 9) == 0, "load error without its place", err);
    while (rc == 0 && sets && *sets) {
        char *nl = strchr(sets, '\n');
        if (nl) *nl = '\0';
        rc = sil_scenario_set(&sc, sets, err, sizeof err);
        check(rc == 0 || rc == 2, "set returned neither 0 nor 2", err);
        check(rc == 0 || strncmp(err, "--set ", 6) == 0, "set error without its argument", err);
        sets = nl ? nl + 1 : NULL;
    }
    if (rc != 0) return 0;
    rc = sil_scenario_finish(&sc, err, sizeof err);
    check(rc == 0 || rc == 2, "finish returned neither 0 nor 2", err);
    check(rc == 0 || strncmp(err, "fuzz.ini", 8) == 0 || strncmp(err, "--set ", 6) == 0,
          "finish error without its place", err);
    if (rc != 0) return 0;
    check(sc.duration_s > 0.0 && sc.duration_s <= 600.0, "duration out of range", "");
    check(sc.n_push >= 0 && sc.n_push <= SIL_MAX_PUSHES, "push count", "");
    check(sc.n_override >= 0 && sc.n_override <= SIL_MAX_OVERRIDES, "override count", "");
    check(sc.timeout_s > 0.0 && isfinite(sc.timeout_s), "timeout", "");
    for (int i = 0; i < sc.n_push; i++) {
        int64_t k0, k1;
        sil_push_ticks(&sc.push[i], &k0, &k1);
        check(k1 > k0 && (double)k0 * SIL_SCENARIO_TICK_S < sc.duration_s, "a push covers no tick", "");
        check(sc.push[i].at != SIL_AT_NONE, "a push without its point", "");
    }
    {
        FILE *f = fopen("/dev/null", "w");
        if (f) {
            sil_scenario_json(&sc, f);
            fclose(f);
        }
        (void)sil_scenario_hash(&sc);
    }
    return 0;
}
