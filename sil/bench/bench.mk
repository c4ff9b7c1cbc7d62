# sil/bench/: the bench itself: sil-sim, the lockstep simulator node (the loop, its fault
# model, the pushes, the run record it writes), and the make targets that run it.
#   make sil        the paper's four runs into build/sil/<name>/ and the generalisation runs
#                   (sil/scenarios/extra/) into build/sil/extra/<name>/, then the report
#                   (as sil-report) and the videos; all of it over SIL_JOBS cores (default:
#                   all) as the jobs of one make -j, the runs in-process
#                   (SIL_RUN_FLAGS=--inproc; SIL_RUN_FLAGS= gives the two-process udpm runs)
#   make sil-runs   only the paper's four runs; make sil-extra only the generalisation runs
#   make sil-bench  (part of make bench) real-time factor and time split of a 10 s run in
#                   both modes (udpm, inproc) on every plant, written to build/sil-bench/
#                   (outside build/sil/, which the report reads); SIL_BENCH_REPEAT=N: best of N
#   make step-check, make plant-map: the plants' checks (docs/model.md, docs/calibration.md)

SIL_BENCH_SRCS := $(wildcard sil/bench/*.c)
ALL_TARGETS += $(SIL_SIM)

# sil-sim links the controller node's handlers too (--inproc: both nodes in one process).
$(SIL_SIM): $(patsubst sil/%.c,$(SIL_OBJ)/%.o,$(SIL_BENCH_SRCS)) $(SIL_CTL_NODE_OBJS) \
    $(SIL_SCENARIO_OBJS) $(SIL_TRANSPORT_OBJS) $(SIL_HOPS_OBJ) $(SIL_UTIL_OBJ) $(SIL_SIM_DEPS) $(SIL_CTL_DEPS)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) -o $@ $^ $(SIL_LIBS)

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
# (the videos, sil/analysis/analysis.mk, join)
SIL_PARALLEL_TARGETS :=

# A run is redone when its scenario, a node or the model changes; the .ok stamp exists only
# after a successful run (a failed run leaves its outputs for inspection but no stamp).
# The stem may hold a folder: build/sil/extra/X/.ok runs sil/scenarios/extra/X.ini.
# Progress: each run prints one line when it ends, [k/N]: in make sil, k runs of the N this
# make has to do (the stamps older than their inputs, counted first) are done, counted under a lock so that two runs
# that end together print two counts, not one twice; run directly (make sil-runs), how many
# of all the runs have stamps. A no-change make sil names no run (the sub-make's goal is the
# phony sil-run-stamps, not each stamp: no "is up to date" line per run).
$(SIL_DIR)/%/.ok: sil/scenarios/%.ini $(SIL_BINS) $(SIL_RUN_DEPS) $(SIL_SCENE_DEPS)
	@rm -f $@; mkdir -p $(dir $(@D))
	$(Q)$(SIL_RUN_ENV) $(PYTHON) $(SIL_RUN_CMD) $< $(SIL_RUN_FLAGS) --out $(@D) 2>$(@D).err || { cat $(@D).err; rm -f $(@D).err; exit 1; }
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

# One make -j over everything: the runs, then the report (sil-report-job, analysis.mk) as soon
# as the last run is done, and the videos (each as soon as its run is done and a job slot is
# free) alongside the report's figure workers, so that no core waits for a phase to end
# (the report's serial start, loading the runs, overlaps a video).
# sil/analysis/analysis.mk defines sil-report-job; CLAIMS=1 is passed through.
# The generalisation runs are part of make sil: the report reads build/sil/extra/ too, and a
# run left over from an older controller must never appear next to fresh ones (each run is
# redone only when its inputs changed, so this costs nothing when nothing changed).
sil: deps $(SIL_BINS) ## every push run (over all cores, in-process), then the report: build/sil/report.md, build/sil/figures/
	$(Q)for d in $(SIL_DIR)/extra/*/; do [ -d "$$d" ] || continue; \
	  [ -f "sil/scenarios/extra/$$(basename "$$d").ini" ] || { echo "  SIL     removing stale $$d"; rm -rf "$$d"; }; done
	$(Q)mkdir -p $(SIL_DIR) && echo 0 > $(SIL_DIR)/.progress; todo=0; \
	  for r in $(SIL_PAPER_RUNS) $(addprefix extra/,$(SIL_EXTRA_RUNS)); do ok=$(SIL_DIR)/$$r/.ok; \
	    if [ ! -f $$ok ] || [ -n "$$(find sil/scenarios/$$r.ini $(SIL_BINS) $(SIL_RUN_DEPS) \
	      $(SIL_SCENE_DEPS) -newer $$ok 2>/dev/null | head -1)" ]; then todo=$$((todo + 1)); fi; done; \
	  $(MAKE) --no-print-directory -j$(SIL_JOBS) SIL_RUNS_TODO=$$todo sil-run-stamps sil-report-job $(SIL_PARALLEL_TARGETS)

# ---- make step-check: each plant's physics step against an 8x finer one (docs/model.md) ---------
# Every scenario of make sil twice (own step, reference), tolerances in the tool; writes
# build/step_check/step_check.md. Exit 1 if a scenario is out of tolerance.
.PHONY: step-check
step-check: deps $(SIL_BINS) ## physics step vs an 8x finer reference on every scenario (docs/model.md "Physics step")
	$(Q)$(SIL_RUN_ENV) $(PYTHON) sil/analysis/step-check --out $(BUILD)/step_check

# ---- make plant-map: the baseline map (docs/calibration.md) -----------------------------------
# Both paper baselines (no CPG) on every plant of the grid, over every local core; writes
# build/plant_map/ (results.csv, results.json, plant_map.png) and docs/figures/plant_map.png.
PLANT_MAP_DIR := $(BUILD)/plant_map
plant-map: deps $(SIL_BINS) ## the baseline map of the plants (docs/calibration.md): docs/figures/plant_map.png
	$(Q)$(SIL_RUN_ENV) $(PYTHON) sil/analysis/plant-map --out $(PLANT_MAP_DIR)
	$(Q)cp $(PLANT_MAP_DIR)/plant_map.png docs/figures/plant_map.png.tmp && \
	  mv docs/figures/plant_map.png.tmp docs/figures/plant_map.png
	@echo "  wrote $(PLANT_MAP_DIR)/results.csv and docs/figures/plant_map.png"

# ---- make bench ------------------------------------------------------------------------------
sil-bench: deps $(SIL_BINS) ## (part of bench) SIL real-time factor of a 10 s run: both modes, every plant
	$(Q)$(SIL_RUN_ENV) $(PYTHON) sil/analysis/sil-bench --out $(BUILD)/sil-bench $(if $(SIL_BENCH_REPEAT),--repeat $(SIL_BENCH_REPEAT))
BENCH_TARGETS += sil-bench

