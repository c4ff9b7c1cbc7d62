# sil/: the lockstep LCM SIL bench (docs/sil.md).
#   build/sil/sil-sim, build/sil/sil-ctl   the two nodes; sil/sil-run runs one scenario
#   build/sil/sil-replay LOG                re-runs the controller on a run's LCM log
#   make sil        the paper's four runs into build/sil/<name>/ and the generalisation runs
#                   (sil/scenarios/extra/) into build/sil/extra/<name>/, then the report
#                   (as sil-report) and the videos; all of it over SIL_JOBS cores (default:
#                   all) as the jobs of one make -j, the runs in-process
#                   (SIL_RUN_FLAGS=--inproc; SIL_RUN_FLAGS= gives the two-process udpm runs)
#   make sil-runs   only the paper's four runs; make sil-extra only the generalisation runs
#   make sil-bench  (part of make bench) real-time factor and time split of a 10 s run in
#                   both modes (udpm, inproc) on both plants (webots, motor), written to
#                   build/sil-bench/ (outside build/sil/, which the report reads);
#                   SIL_BENCH_REPEAT=N: best of N runs per case

SIL_DIR      := $(BUILD)/sil
SIL_GEN      := $(SIL_DIR)/gen
SIL_OBJ      := $(SIL_DIR)/obj
SIL_LCM      := $(wildcard sil/lcmtypes/*.lcm)
SIL_GEN_SRCS := $(patsubst sil/lcmtypes/%.lcm,$(SIL_GEN)/sil_%.c,$(SIL_LCM))
SIL_GEN_OBJS := $(patsubst $(SIL_GEN)/%.c,$(SIL_OBJ)/gen/%.o,$(SIL_GEN_SRCS))
SIL_GEN_STAMP := $(SIL_GEN)/.stamp

# LCM's .pc file requires glib's development files only for LCM's own glib-based API,
# which the bench does not use; fall back to plain -llcm when pkg-config cannot resolve it.
SIL_LCM_CFLAGS := $(shell pkg-config --cflags lcm 2>/dev/null)
SIL_LCM_LIBS   := $(or $(shell pkg-config --libs lcm 2>/dev/null),-llcm)
SIL_INIH_LIBS  := $(or $(shell pkg-config --libs inih 2>/dev/null),-linih)
SIL_MJ_LIBS    := -lmujoco

# The controller (every firmware/ source, as the host library) and the model wrapper
# (models/models.mk) are linked as they are; the scene is the model's.
SIL_CTL_INC      := $(FW_INC)
SIL_CTL_DEPS     := $(FW_HOST_LIB)
SIL_CTL_SAN_DEPS := $(FW_HOST_SAN_LIB)
SIL_SIM_DEPS     := $(NAO_SIM_LIB)
SIL_SCENE        ?= $(or $(NAO_SIM_SCENE),models/scene.xml)
SIL_SCENE_DEPS   := $(wildcard models/*.xml)

SIL_CFLAGS := -std=c99 -O2 -g -Wall -Wextra -Werror -Wshadow -Wstrict-prototypes -Wno-format-truncation \
              -Isil -I$(SIL_GEN) $(SIL_CTL_INC) -Imodels -Ifirmware $(SIL_LCM_CFLAGS)
SIL_LIBS   := $(SIL_LCM_LIBS) $(SIL_INIH_LIBS) $(SIL_MJ_LIBS) -lm

# The scenario parser: reader (scenario_ini.c), key tables and their checks (scenario_keys.c),
# the resolved scenario (scenario.c); tests and fuzz targets compile the same list.
SIL_SCENARIO_SRCS := sil/scenario.c sil/scenario_ini.c sil/scenario_keys.c
SIL_COMMON_OBJS := $(patsubst sil/%.c,$(SIL_OBJ)/%.o,$(SIL_SCENARIO_SRCS)) $(SIL_OBJ)/push.o $(SIL_OBJ)/sil_msg.o $(SIL_OBJ)/sil_rng.o \
                   $(SIL_OBJ)/sil_util.o $(SIL_OBJ)/sil_hops.o $(SIL_GEN_OBJS)
SIL_SIM := $(SIL_DIR)/sil-sim
SIL_CTL := $(SIL_DIR)/sil-ctl
SIL_REPLAY := $(SIL_DIR)/sil-replay
SIL_BINS := $(SIL_SIM) $(SIL_CTL)

ALL_TARGETS += $(SIL_BINS) $(SIL_REPLAY)

# Generated message code: lcm-gen -c, at build time.
$(SIL_GEN_STAMP): $(SIL_LCM)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  LCMGEN  $(SIL_LCM)")
	$(Q)lcm-gen -c --c-cpath $(SIL_GEN) --c-hpath $(SIL_GEN) $(SIL_LCM)
	$(Q)touch $@
$(SIL_GEN_SRCS): $(SIL_GEN_STAMP)
	@test -f $@ || { echo "sil.mk: lcm-gen did not write $@"; exit 1; }

$(SIL_OBJ)/gen/%.o: $(SIL_GEN)/%.c $(SIL_GEN_STAMP)
	@mkdir -p $(@D)
	$(Q)$(CC) -std=c99 -O2 -g -I$(SIL_GEN) $(SIL_LCM_CFLAGS) -c $< -o $@

$(SIL_OBJ)/%.o: sil/%.c $(SIL_GEN_STAMP)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC      $<")
	$(Q)$(CC) $(SIL_CFLAGS) -MMD -MP -c $< -o $@

$(SIL_SIM): $(SIL_OBJ)/sim_node.o $(SIL_OBJ)/ctl_node_core.o $(SIL_OBJ)/ctl_adapter.o \
    $(SIL_COMMON_OBJS) $(SIL_SIM_DEPS) $(SIL_CTL_DEPS)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) -o $@ $^ $(SIL_LIBS)

$(SIL_CTL): $(SIL_OBJ)/ctl_node.o $(SIL_OBJ)/ctl_node_core.o $(SIL_OBJ)/ctl_adapter.o $(SIL_OBJ)/sil_msg.o \
    $(SIL_OBJ)/sil_util.o $(SIL_OBJ)/sil_hops.o $(SIL_GEN_OBJS) $(SIL_CTL_DEPS)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) -o $@ $^ $(SIL_LCM_LIBS) -lm

# The processor-in-the-loop bridge (docs/pil.md): sil-ctl's LCM side, the firmware's wire
# protocol (firmware/wire.c, in the host library) to the target over a serial link.
SIL_PIL := $(SIL_DIR)/sil-pil
$(SIL_PIL): $(SIL_OBJ)/pil_node.o $(SIL_OBJ)/sil_msg.o $(SIL_OBJ)/sil_util.o $(SIL_GEN_OBJS) \
    $(SIL_CTL_DEPS)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) -o $@ $^ $(SIL_LCM_LIBS) -lm
ALL_TARGETS += $(SIL_PIL)

$(SIL_REPLAY): $(SIL_OBJ)/replay.o $(SIL_OBJ)/ctl_adapter.o $(SIL_OBJ)/sil_msg.o \
    $(SIL_OBJ)/sil_util.o $(SIL_GEN_OBJS) $(SIL_CTL_DEPS)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) -o $@ $^ $(SIL_LCM_LIBS) -lm

-include $(wildcard $(SIL_OBJ)/*.d)

# ---- make sil: the paper's four runs -------------------------------------------------------
# Timing (docs/sil.md): the controller stands up from t = 0 to 2 s. ds_*: push at 5.00 s,
# i.e. 3.00 s after the stance is reached. ss_*: single-support request at 3.00 s, pelvis
# over the foot by 4.00 s, foot up by 5.00 s, push from 6.00 s.
SIL_PAPER_RUNS := ds_push_x_cpg ds_push_x_nocpg ss_left_push_y_cpg ss_left_push_y_nocpg
SIL_EXTRA_RUNS := $(basename $(notdir $(wildcard sil/scenarios/extra/*.ini)))
SIL_RUN_ENV    := SIL_BIN_DIR=$(CURDIR)/$(SIL_DIR) SIL_SCENE=$(CURDIR)/$(SIL_SCENE)
# make sil's runs: in-process (memq://; byte-identical outputs to the udpm runs, tests/sil/smoke.sh)
SIL_RUN_FLAGS  ?= --inproc
SIL_JOBS       ?= $(shell nproc 2>/dev/null || echo 2)
# what make sil runs besides the runs and the report, as parallel jobs in the same make
# (the videos, sil/report/video.mk, join)
SIL_PARALLEL_TARGETS :=

# A run is redone when its scenario, a node or the model changes; the .ok stamp exists only
# after a successful run (a failed run leaves its outputs for inspection but no stamp).
# The stem may hold a folder: build/sil/extra/X/.ok runs sil/scenarios/extra/X.ini.
# Progress: each run prints one line when it ends, [k/N]: in make sil, k runs of the N this
# make has to do (the stamps older than their inputs, counted first) are done, counted under a lock so that two runs
# that end together print two counts, not one twice; run directly (make sil-runs), how many
# of all the runs have stamps. A no-change make sil names no run (the sub-make's goal is the
# phony sil-run-stamps, not each stamp: no "is up to date" line per run).
$(SIL_DIR)/%/.ok: sil/scenarios/%.ini $(SIL_BINS) sil/sil-run sil/sil_run.py $(SIL_SCENE_DEPS)
	@rm -f $@; mkdir -p $(dir $(@D))
	$(Q)$(SIL_RUN_ENV) sh sil/sil-run $< $(SIL_RUN_FLAGS) --out $(@D) 2>$(@D).err || { cat $(@D).err; rm -f $(@D).err; exit 1; }
	$(Q)for f in ticks.csv qpos.csv run.log.lcm run.json; do \
	  test -s $(@D)/$$f || { echo "sil: $* did not write $$f"; exit 1; }; done
	@rm -f $(@D).err; touch $@; \
	  n=$$(flock $(SIL_DIR)/.progress.lock sh -c 'if [ -n "$$2" ]; then n=$$(( $$(cat "$$1" 2>/dev/null || echo 0) + 1 )); \
	    echo $$n > "$$1"; echo $$n; else shift 2; ls "$$@" 2>/dev/null | wc -l; fi' \
	    sh $(SIL_DIR)/.progress "$(SIL_RUNS_TODO)" $(SIL_PAPER_OK) $(SIL_EXTRA_OK)) || n=?; \
	  $(PYTHON) -c 'import json,sys; r=json.load(open(sys.argv[1])); \
	  print("  SIL     [%3s/%s] %-44s %5.1fx real time" % (sys.argv[2], sys.argv[3], sys.argv[4], r["real_time_factor"]))' \
	  $(@D)/run.json $$n $(or $(SIL_RUNS_TODO),$(words $(SIL_PAPER_OK) $(SIL_EXTRA_OK))) $*
SIL_PAPER_OK := $(patsubst %,$(SIL_DIR)/%/.ok,$(SIL_PAPER_RUNS))
SIL_EXTRA_OK := $(patsubst %,$(SIL_DIR)/extra/%/.ok,$(SIL_EXTRA_RUNS))

.PHONY: sil sil-runs sil-extra sil-run-stamps sil-bench plant-map
sil-run-stamps: $(SIL_PAPER_OK) $(SIL_EXTRA_OK) ## (part of make sil) the run folders only, as parallel jobs with -j
	@:
sil-runs: deps $(SIL_PAPER_OK) ## only the paper's four push runs, into build/sil/<run>/
sil-extra: deps $(SIL_EXTRA_OK) ## only the generalisation runs (sil/scenarios/extra/), into build/sil/extra/

# One make -j over everything: the runs, then the report (sil-report-job, report.mk) as soon
# as the last run is done, and the videos (each as soon as its run is done and a job slot is
# free) alongside the report's figure workers, so that no core waits for a phase to end
# (the report's serial start, loading the runs, overlaps a video).
# The report fragment (sil/report/report.mk) defines sil-report; CLAIMS=1 is passed through.
# The generalisation runs are part of make sil: the report reads build/sil/extra/ too, and a
# run left over from an older controller must never appear next to fresh ones (each run is
# redone only when its inputs changed, so this costs nothing when nothing changed).
sil: deps $(SIL_BINS) ## every push run (over all cores, in-process), then the report: build/sil/report.md, build/sil/figures/
	$(Q)for d in $(SIL_DIR)/extra/*/; do [ -d "$$d" ] || continue; \
	  [ -f "sil/scenarios/extra/$$(basename "$$d").ini" ] || { echo "  SIL     removing stale $$d"; rm -rf "$$d"; }; done
ifneq ($(wildcard sil/report/report.mk),)
	$(Q)mkdir -p $(SIL_DIR) && echo 0 > $(SIL_DIR)/.progress; todo=0; \
	  for r in $(SIL_PAPER_RUNS) $(addprefix extra/,$(SIL_EXTRA_RUNS)); do ok=$(SIL_DIR)/$$r/.ok; \
	    if [ ! -f $$ok ] || [ -n "$$(find sil/scenarios/$$r.ini $(SIL_BINS) sil/sil-run sil/sil_run.py \
	      $(SIL_SCENE_DEPS) -newer $$ok 2>/dev/null | head -1)" ]; then todo=$$((todo + 1)); fi; done; \
	  $(MAKE) --no-print-directory -j$(SIL_JOBS) SIL_RUNS_TODO=$$todo sil-run-stamps sil-report-job $(SIL_PARALLEL_TARGETS)
else
	$(Q)$(MAKE) --no-print-directory -j$(SIL_JOBS) sil-run-stamps $(SIL_PARALLEL_TARGETS)
	@echo "sil: runs in $(SIL_DIR)/; no report fragment (sil/report/report.mk) yet"
endif

# ---- make step-check: each plant's physics step against an 8x finer one (docs/model.md) ---------
# Every scenario of make sil twice (own step, reference), tolerances in the tool; writes
# build/step_check/step_check.md. Exit 1 if a scenario is out of tolerance.
.PHONY: step-check
step-check: deps $(SIL_BINS) ## physics step vs an 8x finer reference on every scenario (docs/model.md "Physics step")
	$(Q)$(SIL_RUN_ENV) $(PYTHON) sil/tools/step_check.py --out $(BUILD)/step_check

# ---- make plant-map: the baseline map (docs/calibration.md) -----------------------------------
# Both paper baselines (no CPG) on every plant of the grid, over every local core; writes
# build/plant_map/ (results.csv, results.json, plant_map.png) and docs/figures/plant_map.png.
PLANT_MAP_DIR := $(BUILD)/plant_map
plant-map: deps $(SIL_BINS) ## the baseline map of the plants (docs/calibration.md): docs/figures/plant_map.png
	$(Q)$(SIL_RUN_ENV) $(PYTHON) sil/tools/plant_map.py --out $(PLANT_MAP_DIR)
	$(Q)cp $(PLANT_MAP_DIR)/plant_map.png docs/figures/plant_map.png.tmp && \
	  mv docs/figures/plant_map.png.tmp docs/figures/plant_map.png
	@echo "  wrote $(PLANT_MAP_DIR)/results.csv and docs/figures/plant_map.png"

# ---- make bench ------------------------------------------------------------------------------
sil-bench: deps $(SIL_BINS) ## (part of bench) SIL real-time factor of a 10 s run: both modes, every plant
	$(Q)$(SIL_RUN_ENV) $(PYTHON) sil/tools/sil_bench.py --out $(BUILD)/sil-bench $(if $(SIL_BENCH_REPEAT),--repeat $(SIL_BENCH_REPEAT))
BENCH_TARGETS += sil-bench

# ---- make pil: processor in the loop (docs/pil.md) ------------------------------------------
# The paper's four runs with the Cortex-M4F image under QEMU behind sil-pil, each against its
# SIL run (sil/pil-check): byte-identical ticks.csv, qpos.csv and LCM log, and the timing
# split. Results in build/pil/<run>/ and build/pil/summary.md.
PIL_OUT := $(BUILD)/pil
# PIL_TIMEOUT_S=S: a longer lockstep timeout for both runs of each pair, for a machine so
# loaded that an emulated tick can take longer than the scenarios' 2 s (docs/pil.md).
PIL_TIMEOUT_S ?=
##> PIL_TIMEOUT_S=S     with pil: lockstep timeout of both runs of each pair (a loaded machine)
PIL_ENV := SIL_BIN_DIR=$(CURDIR)/$(SIL_DIR) SIL_SCENE=$(CURDIR)/$(SIL_SCENE) \
           PIL_ELF=$(CURDIR)/$(PIL_ELF) QEMU=$(QEMU) PYTHON=$(PYTHON) \
           $(if $(PIL_TIMEOUT_S),PIL_SET=bench.timeout_s=$(PIL_TIMEOUT_S))
ALL_TARGETS += $(PIL_ELF)

.PHONY: pil pil-image pil-bench
pil-image: deps $(PIL_ELF) $(PIL_STACK_REPORT) ## the processor-in-the-loop image (STM32F405, serial link): build/arm/pil/firmware-pil.elf, size, stack
	@echo "pil-image: $(PIL_ELF) (STM32F405: serial link on USART1, ctl_step per sensor frame)"
	$(Q)$(ARM_SIZE) $(PIL_ELF)
	@cat $(PIL_STACK_REPORT)

pil: deps $(SIL_BINS) $(SIL_PIL) $(PIL_ELF) ## the paper's four runs with the image under QEMU in the loop, each byte-identical to SIL: build/pil/summary.md
	$(Q)mkdir -p $(PIL_OUT)
	$(Q)rc=0; for r in $(SIL_PAPER_RUNS); do \
	  $(PIL_ENV) sh sil/pil-check sil/scenarios/$$r.ini $(PIL_OUT)/$$r || rc=1; done; \
	  $(PYTHON) sil/pil_summary.py $(PIL_OUT) $(SIL_PAPER_RUNS) || rc=1; exit $$rc

# Frames per second the image sustains over the emulated serial link (no simulator), and
# the round-trip split; part of make bench (300 ticks; 1000 with BENCH_FULL=1).
pil-bench: deps $(SIL_PIL) $(PIL_ELF) ## (part of bench) frames/s the image sustains over the emulated serial link
	$(Q)mkdir -p $(BUILD)/pil-bench
	$(Q)$(SIL_PIL) --bench $(if $(filter full,$(BENCH_MODE)),1000,300) --qemu $(QEMU) --elf $(PIL_ELF) --report $(BUILD)/pil-bench/pil.json
	@$(PYTHON) -c 'import os; print("pil-bench: machine load average %.2f over 1 min on %d cores" % (os.getloadavg()[0], os.cpu_count()))'
BENCH_TARGETS += pil-bench
-include sil/lola.mk
