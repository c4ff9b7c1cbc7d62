/* GENERATED FILE - do not edit. Made by host_tools/cpg-pso 1.0 (`make params`).
 *
 * CPG parameters for the firmware (cpg_params_t initializers, see cpg.h).
 * CPG_PARAMS_DESIGNED is what the controller runs: the published values (Table 1), CPG_PARAMS_PUBLISHED.
 * Why: docs/pso.md ("Which parameters fly").
 *
 * fitness: pulse
 *   PSO optimum: 0.369562; published parameters (Table 1): 0.277158
 * seed: 1
 * options: fitness=pulse particles=256 iterations=2000 w=0.7298 c1=1.49618 c2=1.49618 vmax=0.2 lo=0.01,0.01,-20,0.01,-10 hi=10,10,20,20,10 slope_factor=3 template=1.91387,2.50499,2.5386 rectified=0
 * evaluations: 512000
 * tool: cpg-pso 1.0; integration: firmware cpg_step(), RK4, float, dt = 12000 us
 */
#ifndef FIRMWARE_CPG_PARAMS_H
#define FIRMWARE_CPG_PARAMS_H

#include <stdbool.h>

/* { Tu [s], Tv [s], s0, b, wfe, rectified } */
#define CPG_PARAMS_PSO_OPTIMUM { 5.7343245f, 0.32438654f, -13.477897f, 16.309004f, -2.8466969f, false }
#define CPG_PARAMS_PSO_FITNESS 0.369561901
#define CPG_PARAMS_PSO_FREE_PULSE_PEAK 0.08849907f

/* The parameters the controller uses (published, Table 1). */
#define CPG_PARAMS_DESIGNED { 3.10412f, 0.424391f, 9.28835f, 9.31659f, -2.99902f, false }
#define CPG_PARAMS_DESIGNED_IS_PSO 0

/* Integration step the parameters were designed for (one RK4 step per tick). */
#define CPG_PARAMS_DT_US 12000
#define CPG_PARAMS_DT_S 0.012f

/* max |y| of the free pulse of CPG_PARAMS_DESIGNED from (0, 0, 0, -0.2) over 5 s
 * at CPG_PARAMS_DT_S, for normalising the controller's output. */
#define CPG_PARAMS_FREE_PULSE_PEAK 0.09643543f

#endif /* FIRMWARE_CPG_PARAMS_H */
