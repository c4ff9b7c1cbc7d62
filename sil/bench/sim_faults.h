/* The bench's fault model (docs/sil.md "Noise", "Faults", [inject]): what sil-sim does to the
 * model, the sensed frames and the commands so that the controller meets an imperfect robot.
 * Its own state; the lockstep loop (sim_loop.c) calls it at fixed points of each tick:
 *   sim_faults_init       once, after the plant: model edits (mass, friction), the generators
 *   sim_faults_sense      on the sensed frame: noise, dead/stuck FSR cell, IMU biases, NaN
 *   sim_faults_delay      on the frame about to be sent: sensor latency
 *   sim_faults_garbage    just before the frame is published: malformed messages
 *   sim_faults_drop       on the answered command: command loss
 *   sim_faults_json       run.json's "faults" block (only when a fault is active) */
#ifndef SIM_FAULTS_H
#define SIM_FAULTS_H

#include <lcm/lcm.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "ctl.h"
#include "nao_sim.h"
#include "scenario.h"
#include "sil_rng.h"

typedef struct {
    const sil_scenario_t *sc;           /* [noise], [faults], [inject] of the run          */
    sil_rng_t noise_rng;                /* sensor noise: [noise] seed                      */
    sil_rng_t loss_rng;                 /* command loss: its own seed, one draw per tick   */
    ctl_sensors_t hist[SIL_MAX_LATENCY_TICKS + 1]; /* sensed frames, ring by tick         */
    int64_t nan_tick, garbage_tick;     /* [inject] ticks, -1: none                        */
    int64_t commands_dropped;
    double total_mass_kg;               /* sum of the bodies' masses after mass_scale      */
} sim_faults_t;

/* Edits the loaded model (after the plant) and seeds the generators. Returns false with a
 * one-line message in err if [faults] mass_body is not a body of the model (scene: its file). */
bool sim_faults_init(sim_faults_t *f, const sil_scenario_t *sc, nao_sim_t *sim, const char *scene,
                     char *err, size_t errlen);
/* Tick k's sensed frame, in this order: noise (if on), FSR cell, IMU biases, NaN at its tick. */
void sim_faults_sense(sim_faults_t *f, int64_t k, ctl_sensors_t *s);
/* Sensor latency n: frame k carries what was sensed at tick k - n (seq and mode stay k's). */
void sim_faults_delay(sim_faults_t *f, int64_t k, ctl_sensors_t *s);
/* At the [inject] garbage tick: malformed messages on both of the controller's channels. */
void sim_faults_garbage(const sim_faults_t *f, int64_t k, lcm_t *lcm, int64_t run_id,
                        const uint8_t *sensor, int sensor_len);
/* Command loss: true if this tick's command does not reach the servos (one draw per call). */
bool sim_faults_drop(sim_faults_t *f);
/* run.json: ",\n  \"faults\": {...}" when a fault is active, nothing otherwise. */
void sim_faults_json(const sim_faults_t *f, FILE *out);

#endif
