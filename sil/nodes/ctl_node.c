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
    if (n->lcm.lcm_tx && n->lcm.lcm_tx != n->lcm.lcm) lcm_destroy(n->lcm.lcm_tx);
    lcm_destroy(n->lcm.lcm);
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

typedef struct {
    ctl_lcm_opts_t lcm;         /* --lcm, --startup-timeout-s, --idle-timeout-s */
    const char *url_up, *hops_path;
    bool quiet;
} args_t;

/* 0 parsed; otherwise the exit status (usage: 2; --params: its own). */
static int parse_args(int argc, char **argv, args_t *a, bool *exit_now)
{
    ctl_lcm_opts_default(&a->lcm);
    for (int i = 1; i < argc; i++) {
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        int k = v ? ctl_lcm_opt(&a->lcm, argv[i], v) : 0;
        if (k < 0) return usage();
        if (k > 0) i++;
        else if (strcmp(argv[i], "--lcm-up") == 0 && v) a->url_up = argv[++i];
        else if (strcmp(argv[i], "--hops") == 0 && v) a->hops_path = argv[++i];
        else if (strcmp(argv[i], "--quiet") == 0) a->quiet = true;
        else if (strcmp(argv[i], "--params") == 0 && argc == 2) {
            *exit_now = true;
            return print_params();
        } else return usage();
    }
    return 0;
}

/* Both LCM instances, inside the bench's network namespace: 0, or 1 with the reason printed. */
static int open_lcm(sil_ctl_node_t *n, const args_t *a)
{
    if (ctl_lcm_check_url("sil-ctl", a->lcm.url) != 0 ||
        (a->url_up && ctl_lcm_check_url("sil-ctl", a->url_up) != 0))
        return 1;
    n->lcm.lcm = ctl_lcm_create("sil-ctl", a->lcm.url);
    if (!n->lcm.lcm) return 1;
    sil_ctl_node_attach(n, n->lcm.lcm, a->quiet, false);
    if (a->url_up) {
        n->lcm.lcm_tx = lcm_create(a->url_up); /* publish only: LCM opens no receive socket for it */
        if (!n->lcm.lcm_tx) {
            fprintf(stderr, "sil-ctl: cannot open LCM at %s (--lcm-up)\n", a->url_up);
            sil_ctl_close(n);
            return 1;
        }
    }
    return 0;
}

int main(int argc, char **argv)
{
    static sil_ctl_node_t n; /* large (the controller state): static storage, owned by main */
    const ctl_lcm_t *c = &n.lcm;
    args_t a = {0};
    bool exit_now = false;
    int rc = parse_args(argc, argv, &a, &exit_now);
    if (rc != 0 || exit_now) return rc;
    if (open_lcm(&n, &a) != 0) return 1;
    n.hops_path = a.hops_path;
    if (ctl_lcm_run(&n.lcm, a.lcm.startup_s, a.lcm.idle_s, 0) != 0) {
        sil_ctl_close(&n);
        return 1;
    }
    if (!c->quiet)
        fprintf(stderr, "sil-ctl: %lld frames, %lld with error status, ctl_step %.3f us/frame\n",
                (long long)c->frames, (long long)c->error_frames,
                c->frames ? (double)c->ctl_ns * 1e-3 / (double)c->frames : 0.0);
    sil_ctl_close(&n);
    return 0;
}
