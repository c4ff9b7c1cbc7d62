/* sil-ctl: the controller node of the SIL bench. The firmware (every firmware/ source, compiled
 * unchanged for the host) behind a thin LCM adapter: configured once by a config_t from the
 * simulator, then one ctl_step() per sensor frame, the command and the telemetry published
 * at once. Protocol: docs/sil.md.
 *
 * usage: sil-ctl [--lcm URL [--lcm-up URL]] [--startup-timeout-s S] [--idle-timeout-s S] [--quiet]
 *                [--hops FILE] | --params
 * --lcm-up URL: publish the answers there rather than on --lcm (sil-run gives each direction its
 * own udpm port, so that no node's receive thread wakes up for its own datagrams).
 * --hops FILE: the per-frame timestamps of the round trip (sil/transport/sil_hops.h), written when the
 * run ends, for the simulator's run.json "transport_hops_us" (sil-run passes it to both).
 * --params: print every controller parameter (ctl_params_set names) and its default, one
 * "NAME VALUE" a line, and exit (sil-tune reads the defaults of the gains it tunes). */
#define _POSIX_C_SOURCE 200809L
#include <lcm/lcm.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ctl.h"
#include "ctl_node_core.h"
#include "sil_msg.h"
#include "sil_util.h"

static void sil_ctl_close(sil_ctl_node_t *n)
{
    if (n->lcm_tx && n->lcm_tx != n->lcm) lcm_destroy(n->lcm_tx);
    lcm_destroy(n->lcm);
}

static int usage(void)
{
    fprintf(stderr, "usage: sil-ctl [--lcm URL [--lcm-up URL]] [--startup-timeout-s S] [--idle-timeout-s S] "
                    "[--quiet] [--hops FILE] | --params\n");
    return 2;
}

/* Every parameter's default, "NAME VALUE" a line (%.9g: the float exactly). */
static int print_params(void)
{
    static ctl_params_t p;
    ctl_params_default(&p);
    for (unsigned i = 0; i < ctl_param_count(); i++) {
        float v = 0.0f;
        if (ctl_params_get(&p, ctl_param_name(i), &v) != 0) return 1;
        printf("%s %.9g\n", ctl_param_name(i), (double)v);
    }
    return fflush(stdout) == 0 ? 0 : 1;
}

int main(int argc, char **argv)
{
    static sil_ctl_node_t n; /* large (the controller state): static storage, owned by main */
    const char *url = SIL_DEFAULT_LCM_URL;
    const char *hops_path = NULL, *url_up = NULL;
    double startup_s = 10.0, idle_s = 10.0;
    for (int i = 1; i < argc; i++) {
        char *end;
        if (strcmp(argv[i], "--lcm") == 0 && i + 1 < argc) url = argv[++i];
        else if (strcmp(argv[i], "--lcm-up") == 0 && i + 1 < argc) url_up = argv[++i];
        else if (strcmp(argv[i], "--startup-timeout-s") == 0 && i + 1 < argc) {
            startup_s = strtod(argv[++i], &end);
            if (*end || !(startup_s > 0.0)) return usage();
        } else if (strcmp(argv[i], "--idle-timeout-s") == 0 && i + 1 < argc) {
            idle_s = strtod(argv[++i], &end);
            if (*end || !(idle_s > 0.0)) return usage();
        } else if (strcmp(argv[i], "--hops") == 0 && i + 1 < argc) hops_path = argv[++i];
        else if (strcmp(argv[i], "--quiet") == 0) n.quiet = true;
        else if (strcmp(argv[i], "--params") == 0 && argc == 2) return print_params();
        else return usage();
    }
    {
        char err[512];
        if (sil_netns_check(url, err, sizeof err) != 0 ||
            (url_up && sil_netns_check(url_up, err, sizeof err) != 0)) {
            fprintf(stderr, "sil-ctl: %s\n", err);
            return 1;
        }
    }
    n.lcm = lcm_create(url);
    if (!n.lcm) {
        fprintf(stderr, "sil-ctl: cannot open LCM at %s (inside the bench's network namespace? "
                        "see docs/sil.md)\n", url);
        return 1;
    }
    sil_ctl_node_attach(&n, n.lcm, n.quiet, false);
    if (url_up) {
        n.lcm_tx = lcm_create(url_up); /* publish only: LCM opens no receive socket for it */
        if (!n.lcm_tx) {
            fprintf(stderr, "sil-ctl: cannot open LCM at %s (--lcm-up)\n", url_up);
            sil_ctl_close(&n);
            return 1;
        }
    }
    n.hops_path = hops_path;
    while (!n.done) {
        /* Block until a message is queued (no polling: docs/sil.md "Round trip"); wake up at
         * least every 0.1 s for the timeouts below. */
        int rc = lcm_handle_timeout(n.lcm, 100);
        double quiet_s = (double)(sil_now_ns() - n.last_msg_ns) * 1e-9;
        if (rc < 0) {
            fprintf(stderr, "sil-ctl: LCM error while waiting for messages\n");
            sil_ctl_close(&n);
            return 1;
        }
        if (!n.configured && n.frames == 0 && quiet_s > startup_s) {
            fprintf(stderr, "sil-ctl: no valid configuration from the simulator within %g s\n",
                    startup_s);
            sil_ctl_close(&n);
            return 1;
        }
        if (n.configured && quiet_s > idle_s) {
            fprintf(stderr, "sil-ctl: no message from the simulator for %g s after %lld frames; "
                            "giving up\n", idle_s, (long long)n.frames);
            sil_ctl_close(&n);
            return 1;
        }
    }
    if (!n.quiet)
        fprintf(stderr, "sil-ctl: %lld frames, %lld with error status, ctl_step %.3f us/frame\n",
                (long long)n.frames, (long long)n.error_frames,
                n.frames ? (double)n.ctl_ns * 1e-3 / (double)n.frames : 0.0);
    sil_ctl_close(&n);
    return 0;
}
