/* Fitness functions for the CPG pulse (docs/sources.md §9.2 and §9.3; docs/pso.md).
 *
 * Both integrate the free pulse with the firmware's own cpg_step() in float at
 * FIT_DT_S, so the optimiser scores exactly the signal the controller produces. The
 * scoring arithmetic on the float samples is in double. Higher fitness is better;
 * infeasible vectors get the negative scores of docs/sources.md §9.2-9.3. No allocation per
 * evaluation: the pulse fitness uses fixed arrays on the stack, the correlation
 * fitness a workspace (FFTW buffers and plans) made once per thread. */
#ifndef HOST_TOOLS_FITNESS_H
#define HOST_TOOLS_FITNESS_H

#include <stdbool.h>

#include "cpg.h"
#include "ctl_io.h"

#define FIT_DT_US         ((int)CTL_TICK_US) /* integration step: the controller tick, us */
#define FIT_DT_S          CTL_TICK_S         /* the same in s (ctl_io.h)                   */
/* The fitness's durations are in seconds (the pulse's defined shape is a continuous-time
 * one); in samples of the build's tick, rounded: 500, 100, 512 at 10 ms; 417, 83, 427 at 12 ms. */
#define FIT_TICKS_OF_US(us) (((us) + FIT_DT_US / 2) / FIT_DT_US)
#define FIT_PULSE_STEPS   FIT_TICKS_OF_US(5000000) /* hand-built fitness horizon: 5 s     */
#define FIT_WINDOW        FIT_TICKS_OF_US(1000000) /* cut-off window and direction samples (1 s) */
#define FIT_CORR_N        FIT_TICKS_OF_US(5120000) /* correlation fitness: samples (5.12 s) */
#ifndef FIT_LANES
#define FIT_LANES         4       /* free pulses integrated side by side (ILP)      */
#endif
#define FIT_CHUNK         8       /* steps between checks of the early-stop proof   */

/* Why a vector is infeasible (or FIT_OK). */
typedef enum {
    FIT_OK = 0,
    FIT_TINY_TIME_CONSTANT,  /* |Tu| or |Tv| < 1e-4                 -10 (both)   */
    FIT_NONFINITE,           /* NaN/Inf in the trajectory / params  -10 (both)   */
    FIT_PEAK_LOW,            /* max |y| < 0.01                       -5 (both)   */
    FIT_PEAK_HIGH,           /* max |y| > 100                        -2 (both)   */
    FIT_SLOPE,               /* normalised slope above the limit    -3.1 (pulse) */
    FIT_DIRECTION,           /* samples 1..100 mostly <= 0, tested  -1 / -20
                                once at the 100th (no running count)            */
    FIT_NO_CUTOFF,           /* no flat 1 s window within 5 s        -1 (pulse)  */
    FIT_NO_ZERO_CROSSING,    /* never below zero                     -1 / -20    */
    FIT_RADIUS,              /* a state difference above 1          -30 (corr)   */
    FIT_CORR_RATIO           /* xcorr/autocorr >= 1 or <= 0         (corr)       */
} fit_fail_t;

const char *fit_fail_name(fit_fail_t f);

/* FIT_OK if p can be integrated (cpg_params_integrable: the reference fitness scores
 * negative time constants; the firmware rejects them, so the CLIs refuse them unless
 * --allow-negative-tau is given), else why not:
 * FIT_NONFINITE (a non-finite parameter) or FIT_TINY_TIME_CONSTANT. Both score -10. */
fit_fail_t fit_params_check(const cpg_params_t *p);

/* Options of the hand-built fitness. */
typedef struct {
    double slope_factor; /* slope limit in multiples of max |d/dt sin(2 pi t / 3)|
                            = 2 pi / 3 per s; the paper uses 3 (limit 2 pi)       */
    bool full_horizon;   /* true: always integrate the whole 5 s (no proven early
                            stop of the peak search); for validation, same results */
    bool matrix_step;    /* true: one step = the exact RK4 map of the linear unit as a
                            4x4 float matrix and offset (measurement of the head-room,
                            docs/pso.md; not the firmware's rounding, so not default) */
} pulse_options_t;

#define PULSE_OPTIONS_DEFAULT { 3.0, false, false }

/* The slope limit of opt, 1/s: slope_factor * 2 pi / 3. */
double fit_pulse_slope_limit(const pulse_options_t *opt);

typedef struct {
    double fitness;     /* eq. 7, or the negative infeasibility score            */
    fit_fail_t fail;    /* FIT_OK when feasible                                  */
    double peak;        /* maxY = max |y| over the 5 s free pulse (t = 0 incl.)  */
    int peak_step;      /* the sample index where it occurs                      */
    double tc_s;        /* cut-off time Tc, s (time of the stopping sample)      */
    double terminal;    /* y at the cut-off ("terminal error")                   */
    double cumulated;   /* sum |y| / maxY up to and including the stopping sample */
    double max_slope;   /* largest |dy/dt| / maxY seen before stopping, 1/s      */
    int stop_step;      /* sample index (1-based) where the loop stopped, or 0   */
    int steps;          /* RK4 steps integrated (<= 500 + FIT_CHUNK; cost)        */
    bool crossed_zero;
    double f1, f2, f3, f4;
} pulse_result_t;

/* The hand-built pulse fitness of one vector (docs/sources.md §9.2). */
void fit_pulse(const cpg_params_t *p, const pulse_options_t *opt, pulse_result_t *r);

/* The same for n vectors: free pulses are integrated FIT_LANES at a time (independent
 * instruction streams); every result is identical to fit_pulse() on that vector. */
void fit_pulse_batch(const cpg_params_t *p, int n, const pulse_options_t *opt,
                     pulse_result_t *r);

/* Template f(t) = A exp(-tau t) sin(w t) of the correlation fitness. */
typedef struct {
    double tau_per_s;  /* decay rate, 1/s     */
    double w_rad_s;    /* angular rate, rad/s */
    double amp;        /* A (only scales)     */
} corr_template_t;

#define CORR_TEMPLATE_DEFAULT { 1.91387, 2.50499, 2.5386 }

typedef struct corr_workspace corr_workspace_t;  /* FFTW buffers + plans; one per thread */

/* Makes the plans (FFTW_ESTIMATE: deterministic, no timing) and the template's
 * spectrum and autocorrelation. Not thread-safe (FFTW planning): call from one thread.
 * NULL on allocation failure or a non-finite template. */
corr_workspace_t *corr_workspace_new(const corr_template_t *tem);
void corr_workspace_free(corr_workspace_t *ws);

typedef struct {
    double fitness;     /* score * exp(-|terminal| / 10), or negative if infeasible */
    fit_fail_t fail;
    double peak;        /* max |y| over samples 1..N                               */
    double ratio;       /* xcorr_max / autocorr_max                                */
    double score;       /* sqrt(ratio), negated if ratio >= 1                      */
    double terminal;    /* mean of the last 100 peak-normalised samples            */
    double max_radius;  /* largest of |u1-v1|, |u2-v2|, |u1-v2|, |u2-v1|           */
    double xcorr_max, autocorr_max;
} corr_result_t;

/* The correlation fitness of one vector (docs/sources.md §9.3). */
void fit_corr(corr_workspace_t *ws, const cpg_params_t *p, corr_result_t *r);

/* The score of eqs. 8-10 of a feasible signal s[FIT_CORR_N] (the free pulse after steps
 * 1..N, divided by its peak): sets terminal, ratio, score, xcorr_max, autocorr_max,
 * fitness and, for a ratio outside (0, 1), fail = FIT_CORR_RATIO. fit_corr() calls it
 * once its checks pass; exposed so that tests can score other readings of the checks. */
void fit_corr_score(corr_workspace_t *ws, const double *s, corr_result_t *r);

/* Samples of the template at t = k dt, k = 0..n-1 (for figures and tests). */
double corr_template_at(const corr_template_t *tem, double t_s);

#endif /* HOST_TOOLS_FITNESS_H */
