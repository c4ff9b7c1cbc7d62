# Host tools: CPG fitness functions, PSO, parameter header, figures (docs/pso.md).
#
#   build/host_tools/cpg-fitness   score one parameter vector (--json, --trace CSV)
#   build/host_tools/cpg-pso       particle swarm search, writes firmware/cpg_params.h
#   make params                    regenerate firmware/cpg_params.h (fixed seed)
#   make figures                   docs/figures/cpg_*.png, pso_*.png
#   make bench                     fitness throughput and PSO quality (bench-host-tools)
#
# The CPG is integrated by the firmware's own firmware/cpg.c, compiled here with the
# firmware's strict flags plus -flto so that cpg_step() inlines into the fitness loop;
# -ffp-contract=off keeps the float arithmetic exactly the firmware's (no FMA fusion).

HT_DIR    := $(BUILD)/host_tools
HT_CFLAGS := -std=c11 -Wall -Wextra -Werror -Wshadow -Wstrict-prototypes \
             -Wmissing-prototypes -ffp-contract=off $(FW_INC) -Ihost_tools
HT_OPT    := -O2 -g -flto
HT_LIBS   := -lfftw3 -lm -pthread

HT_LIB_SRCS := host_tools/fitness_pulse.c host_tools/fitness_corr.c host_tools/pso.c \
               host_tools/cli.c host_tools/cpg_objective.c host_tools/params_header.c
HT_LIB_OBJS := $(patsubst host_tools/%.c,$(HT_DIR)/obj/%.o,$(HT_LIB_SRCS)) \
               $(HT_DIR)/obj/fw_cpg.o
# Sanitized objects for the unit tests (firmware from $(FW_HOST_SAN_LIB)).
HT_SAN_OBJS := $(patsubst host_tools/%.c,$(HT_DIR)/san/%.o,$(HT_LIB_SRCS))

HT_FITNESS := $(HT_DIR)/cpg-fitness
HT_PSO     := $(HT_DIR)/cpg-pso

$(HT_DIR)/obj/%.o: host_tools/%.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC      $<")
	$(Q)$(CC) $(HT_CFLAGS) $(HT_OPT) -MMD -MP -c $< -o $@

$(HT_DIR)/obj/fw_cpg.o: firmware/cpg.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC(lto) $<")
	$(Q)$(CC) $(FW_WARN) -ffp-contract=off $(HT_OPT) $(FW_INC) -MMD -MP -c $< -o $@

$(HT_DIR)/san/%.o: host_tools/%.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC(san) $<")
	$(Q)$(CC) $(HT_CFLAGS) $(HOST_OPT) $(SAN) -MMD -MP -c $< -o $@

$(HT_FITNESS): $(HT_DIR)/obj/cpg_fitness_main.o $(HT_LIB_OBJS)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $(HT_OPT) $^ $(HT_LIBS) -o $@

$(HT_PSO): $(HT_DIR)/obj/cpg_pso_main.o $(HT_LIB_OBJS)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $(HT_OPT) $^ $(HT_LIBS) -o $@

ALL_TARGETS += $(HT_FITNESS) $(HT_PSO)

-include $(wildcard $(HT_DIR)/obj/*.d $(HT_DIR)/san/*.d)

# ---- make params -------------------------------------------------------------------
# The documented, fixed search that made firmware/cpg_params.h (docs/pso.md). The
# result does not depend on --threads. PARAMS_DESIGNED picks the vector the firmware
# flies: published (default, see docs/pso.md "Which parameters fly") or pso.
PARAMS_DESIGNED ?= published
PARAMS_OPTS := --fitness pulse --seed 1 --particles 256 --iterations 2000 \
               --neighbours 0 --restarts 1 \
               --designed $(PARAMS_DESIGNED)

.PHONY: params
# The header for the build's tick: firmware/cpg_params.h at 10 ms, cpg_params_12ms.h at 12 ms
# (make params CTL_TICK_US=12000; firmware/cpg_params_tick.h picks it).
PARAMS_HEADER := firmware/$(if $(filter 10000,$(CTL_TICK_US)),cpg_params.h,cpg_params_$(patsubst %000,%,$(CTL_TICK_US))ms.h)
params: deps $(HT_PSO) ## regenerate firmware/cpg_params.h with the PSO (fixed seed; CTL_TICK_US=12000: cpg_params_12ms.h)
	$(Q)before=$$(cksum < $(PARAMS_HEADER) 2>/dev/null); \
	  $(HT_PSO) $(PARAMS_OPTS) --threads 2 --out $(PARAMS_HEADER) --json && \
	  if [ "$$before" = "$$(cksum < $(PARAMS_HEADER))" ]; then \
	    echo "  $(PARAMS_HEADER) unchanged (the search found the same header; not rewritten)"; \
	  else echo "  wrote $(PARAMS_HEADER)"; fi

# ---- make bench --------------------------------------------------------------------
# bench-step: the step's head-room (firmware step against the 4x4 matrix step)
HT_BENCH_STEP := $(HT_DIR)/bench-step
$(HT_BENCH_STEP): $(HT_DIR)/obj/bench_step.o $(HT_LIB_OBJS)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $(HT_OPT) $^ $(HT_LIBS) -o $@

# BENCH_SEEDS: seeds 1..N of the default search (time to the goal, well under 1 s each;
# BENCH_FULL=1: 100, each run to its end for the final-best distribution, ~1-2 s each)
BENCH_SEEDS ?= $(if $(filter full,$(BENCH_MODE)),100,10)
.PHONY: bench-host-tools
bench-host-tools: deps $(HT_PSO) $(HT_FITNESS) $(HT_BENCH_STEP) ## (part of bench) 1 and 2 threads side by side, step head-room, PSO time to goal over BENCH_SEEDS seeds
	$(Q)sh host_tools/bench.sh $(HT_DIR) $(BENCH_SEEDS) $(BENCH_MODE)

BENCH_TARGETS += bench-host-tools

# ---- make figures ------------------------------------------------------------------
HT_FIG_CSV := $(HT_DIR)/figures
HT_FIGS := docs/figures/cpg_fig2_published.png docs/figures/cpg_fig2_pso.png \
           docs/figures/pso_fig3_slopes.png docs/figures/cpg_fig4_template.png \
           docs/figures/pso_convergence.png docs/figures/cpg_feed_response.png

$(HT_FIG_CSV)/.stamp: $(HT_PSO) $(HT_FITNESS) host_tools/figures.sh
	$(Q)sh host_tools/figures.sh $(HT_DIR) $(HT_FIG_CSV)
	$(Q)touch $@

# One plotting run draws every figure (a stamp, so parallel make runs it once).
$(HT_FIG_CSV)/.plotted: $(HT_FIG_CSV)/.stamp host_tools/plot_figures.py
	$(Q)MPLBACKEND=Agg $(PYTHON) host_tools/plot_figures.py $(HT_FIG_CSV) docs/figures
	$(Q)touch $@

$(HT_FIGS): $(HT_FIG_CSV)/.plotted
	@:

FIGURE_TARGETS += $(HT_FIGS)
