/* sil-sim: how a run fails and stops (sim_run.h). The first failure wins and names the node
 * that failed; SIGINT / SIGTERM / SIGHUP stop the run at the next wait. Below every other file
 * of the node: it calls none of them. */
#define _POSIX_C_SOURCE 200809L
#include <signal.h>
#include <stdio.h>
#include <string.h>

#include "sim_run.h"

/* SIGINT / SIGTERM / SIGHUP: the run stops at the next wait and writes its verdict (the
   partial outputs and run.json ok: false), instead of dying with .tmp files behind. */
static volatile sig_atomic_t g_stop_signal;
static void on_stop_signal(int sig) { g_stop_signal = sig; }

int sim_stop_signal(void) { return (int)g_stop_signal; }

void sim_fail(run_t *r, int status, const char *msg)
{
    if (r->error[0]) return;
    snprintf(r->error, sizeof r->error, "%s", msg);
    r->exit_status = status;
    r->failed_node = "sil-sim";
}

void sim_fail_ctl(run_t *r, int status, const char *msg)
{
    if (r->error[0]) return;
    sim_fail(r, status, msg);
    r->failed_node = "sil-ctl";
}

bool sim_stopped(run_t *r, int64_t k)
{
    char msg[128];
    if (!g_stop_signal) return false;
    snprintf(msg, sizeof msg, "interrupted by signal %d (%s) at tick %lld", (int)g_stop_signal,
             g_stop_signal == SIGINT ? "SIGINT" : g_stop_signal == SIGTERM ? "SIGTERM" : "SIGHUP",
             (long long)k);
    sim_fail(r, 1, msg);
    r->failed_node = NULL; /* whoever sent the signal knows why */
    return true;
}

void sim_install_stop_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_stop_signal; /* no SA_RESTART: a blocking wait returns at once */
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);
}

