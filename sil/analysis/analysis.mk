# sil/analysis/: what drives and reads runs, apart from the bench: the nao_sil Python package
# (nao_sil/: the run folder's layout, the run supervisor, the report, the videos, sweeps,
# tuning and the inspection tools), its commands (the executables beside it: each a thin
# wrapper over one module) and the C programs that show a run (view/, view.mk).
#
#   make sil-report            read $(BUILD)/sil/*/ and $(BUILD)/sil/extra/*/, write
#                              $(BUILD)/sil/report.md and $(BUILD)/sil/figures/
#   make sil-report CLAIMS=1   also fail when one of the paper's claims does not hold
#   make nao-picture           docs/figures/nao_standing.png (keyframe "stance": 3/4,
#                              front and side views) and the robot's bounding box
#   make sil-docs-figures      copy the report's figures to docs/figures/sil_*.png
#   make sil-videos            an MP4 per paper run and one per experiment (without | with the
#                              CPG), build/sil/videos/; part of make sil unless VIDEO=0
#   make spy RUN=build/sil/<run>     lcm-spy decoding the run's log as lcm-logplayer plays it,
#                                    both in a private network namespace (SPEED=0.5 plays slower)
#   make replay RUN=build/sil/<run>  the run in the viewer (space pause, right arrow step, ...;
#                                    SPEED=0.25 slower, START=4.5 from 4.5 s)
#   make sweep, make sensitivity, make tune   the studies over many runs (docs/sil.md, docs/tune.md)
#
# The renderers use OSMesa (libosmesa6-dev): no display, no Xvfb, no GPU.

include sil/analysis/view/view.mk

# ---- the report ------------------------------------------------------------------------------
SIL_REPORT_MODEL  ?= models/scene.xml
SIL_REPORT_DIR    ?= $(BUILD)/sil
SIL_REPORT_FLAGS  ?=

.PHONY: sil-report nao-picture sil-docs-figures
sil-report: deps $(SIL_RENDER) ## the report from the runs in build/sil/ (CLAIMS=1: fail on a paper claim that does not hold)
	$(Q)$(PYTHON) sil/analysis/sil-report --sil-dir $(SIL_REPORT_DIR) --model $(SIL_REPORT_MODEL) \
	  --render $(SIL_RENDER) $(SIL_REPORT_FLAGS) $(if $(filter 1,$(CLAIMS)),--claims)

# make sil's report job (sil.mk): the same report, started by make sil's own make -j as soon
# as the last run is done, while the videos are still being made. The videos that make is
# making (SIL_VIDEOS of video.mk; none with VIDEO=0) are linked without waiting for them
# (--videos-made): make sil fails if one of them fails.
.PHONY: sil-report-job
sil-report-job: $(SIL_PAPER_OK) $(SIL_EXTRA_OK) $(SIL_RENDER) ## (part of make sil) the report as one of make sil's parallel jobs, after the runs
	$(Q)$(PYTHON) sil/analysis/sil-report --sil-dir $(SIL_REPORT_DIR) --model $(SIL_REPORT_MODEL) \
	  --render $(SIL_RENDER) $(SIL_REPORT_FLAGS) $(if $(filter 1,$(CLAIMS)),--claims) \
	  $(if $(filter-out 0,$(VIDEO)),--videos-made $(notdir $(SIL_VIDEOS)))

# The standing robot for the docs: rendered offscreen, recompressed through matplotlib.
nao-picture: deps $(SIL_RENDER) ## render docs/figures/nao_standing.png
	$(Q)$(SIL_RENDER) --model $(SIL_REPORT_MODEL) --key stance --views 150,180,90 --info 1 \
	  --width 360 --height 520 --elevation -8 --distance 1.0 --out $(BUILD)/nao_standing.raw.png
	$(Q)$(PYTHON) sil/analysis/sil-report --compress-png $(BUILD)/nao_standing.raw.png docs/figures/nao_standing.png
	@echo "  wrote docs/figures/nao_standing.png"

SIL_DOCS_FIGURES := $(foreach e,ds_push_x ss_left_push_y,$(foreach f,overlay snapshots nocpg_panels cpg_panels,$(e)_$(f).png))
# and, when present, each paper experiment on the plant it was judged on until 2026-12-21
SIL_DOCS_EXTRA_FIGURES := ds_push_x_webots_overlay.png ss_left_push_y_motor_overlay.png
# A committed figure that the new one matches within the rendering tolerance is kept
# (nao_sil/report/docs_figures.py: the snapshot strips differ between machines at edges).
sil-docs-figures: ## copy the report's figures to docs/figures/sil_*.png (kept where the same within the rendering tolerance)
	$(Q)$(PYTHON) sil/analysis/docs-figures \
	  $(foreach f,$(SIL_DOCS_FIGURES),$(SIL_REPORT_DIR)/figures/$(f)=docs/figures/sil_$(f)) \
	  --optional $(foreach f,$(SIL_DOCS_EXTRA_FIGURES),$(SIL_REPORT_DIR)/figures/$(f)=docs/figures/sil_$(f))

# Tests: fast, synthetic runs with known answers (tests/sil_report/).
TEST_SCRIPTS += "$(PYTHON) tests/sil_report/test_docs_figures.py" \
                "$(PYTHON) tests/sil_report/test_metrics.py" \
                "$(PYTHON) tests/sil_report/test_report.py $(SIL_RENDER)" \
                "$(PYTHON) tests/sil_report/test_render.py $(SIL_RENDER)" \
                "PYTHON=$(PYTHON) sh tests/sil_report/test_pyneeds.sh"

# ---- the videos ------------------------------------------------------------------------------
# Videos of the paper runs (docs/sil.md "Inspecting a run"): sil-video (nao_sil/report/video.py)
# drives the offscreen renderer build/sil/report/sil-video (view/video.c) into ffmpeg.
#   build/sil/videos/<run>.mp4                 each paper run, captions and the push arrow
#   build/sil/videos/<experiment>_side_by_side.mp4   without | with the CPG
#   make sil-videos    all six; make sil makes them (in parallel with the other work, each
#                      redone only when its run changed) unless VIDEO=0
SIL_VIDEO_DIR := $(SIL_DIR)/videos
VIDEO ?= 1
##> VIDEO=0             with sil: no videos (they add about 13 s on 2 idle cores)

SIL_VIDEO_EXPERIMENTS := $(sort $(patsubst %_nocpg,%,$(patsubst %_cpg,%,$(SIL_PAPER_RUNS))))
SIL_VIDEOS := $(patsubst %,$(SIL_VIDEO_DIR)/%.mp4,$(SIL_PAPER_RUNS)) \
              $(patsubst %,$(SIL_VIDEO_DIR)/%_side_by_side.mp4,$(SIL_VIDEO_EXPERIMENTS))

$(SIL_VIDEO_DIR)/%_side_by_side.mp4: $(SIL_VIDEO_DIR)/%_nocpg.mp4 $(SIL_VIDEO_DIR)/%_cpg.mp4 sil/analysis/sil-video
	@$(if $(Q),echo "  VIDEO   $@")
	$(Q)$(PYTHON) sil/analysis/sil-video --pair $(word 1,$^) $(word 2,$^) --out $@

$(SIL_VIDEO_DIR)/%.mp4: $(SIL_DIR)/%/.ok $(SIL_VIDEO_BIN) sil/analysis/sil-video $(SIL_SCENE_DEPS)
	@$(if $(Q),echo "  VIDEO   $@")
	$(Q)$(PYTHON) sil/analysis/sil-video $(SIL_DIR)/$* --out $@ --model $(SIL_SCENE) --video-bin $(SIL_VIDEO_BIN)

.PHONY: sil-videos
sil-videos: deps $(SIL_VIDEOS) ## an MP4 per paper run and one per experiment side by side: build/sil/videos/
	@:
ifneq ($(VIDEO),0)
SIL_PARALLEL_TARGETS += sil-videos
endif

# Captions, frame list and the report's links on synthetic runs (the rendering is tested on
# a real run by tests/sil/inspect.sh, below).
TEST_SCRIPTS += "$(PYTHON) tests/sil_report/test_video.py"

# ---- inspection: spy, replay ------------------------------------------------------------------
# The log check of the tests (tests/sil/inspect.sh): Java's LCM log reader and lcm-spy's own
# type database decode the first message of every channel.
SIL_JAVA_CHECK := $(BUILD)/tests/sil/java/LcmLogCheck.class
$(SIL_JAVA_CHECK): tests/sil/LcmLogCheck.java $(SIL_JAR)
	@mkdir -p $(@D)
	$(Q)$(JAVAC) -nowarn -encoding UTF-8 -cp $(LCM_JAVA_JAR):$(SIL_JAR) -d $(@D) $<
ALL_TARGETS += $(SIL_JAVA_CHECK)

.PHONY: spy replay
SPEED ?= 1
##> RUN=build/sil/<run> with spy or replay: the run folder
##> SPEED=X START=S     with spy or replay: play X times real time; replay from S seconds
spy: deps $(SIL_JAR) ## lcm-spy on a run's log as lcm-logplayer plays it, in a private namespace (RUN=build/sil/<run>)
	$(Q)LCM_JAVA_JAR=$(LCM_JAVA_JAR) JCHART2D_JAR=$(JCHART2D_JAR) SIL_JAR=$(CURDIR)/$(SIL_JAR) \
	  sh sil/analysis/sil-spy $(if $(RUN),"$(RUN)",) --speed $(SPEED)

replay: deps $(SIL_REPLAY_VIEW) ## play a run's qpos.csv in a viewer: space pause, arrows step (RUN=build/sil/<run>)
	@test -n "$(RUN)" || { echo "make replay: give the run folder, e.g. make replay RUN=build/sil/ds_push_x_cpg"; exit 2; }
	@test -f "$(RUN)/qpos.csv" || { echo "make replay: $(RUN)/qpos.csv not found (make sil-runs writes the paper runs)"; exit 2; }
	@if [ -z "$$DISPLAY" ] && [ -z "$$WAYLAND_DISPLAY" ]; then \
	  echo "make replay: DISPLAY is not set, so there is no display to open the viewer on."; \
	  echo "  Run it from a desktop session (or ssh -X), or watch the run's video (make sil-videos)."; exit 1; fi
	$(Q)site=$$($(PYTHON) -c 'import json, sys; p = json.load(open(sys.argv[1]))["scenario"].get("push") or {}; \
	  print(p.get("site") or "")' "$(RUN)/run.json" 2>/dev/null); \
	  $(SIL_REPLAY_VIEW) --model $(SIL_SCENE) --qpos "$(RUN)/qpos.csv" --speed $(SPEED) \
	  $(if $(START),--start $(START)) $${site:+--ticks "$(RUN)/ticks.csv" --push-site "$$site"}

# Tests (tests/sil/inspect.sh): a smoke run's log through the Python reader (vs ticks.csv) and
# the Java check; a 2 s video's frame count and size; spy and replay without a display.
SIL_INSPECT_ENV := SIL_BIN_DIR=$(CURDIR)/$(SIL_DIR) SIL_SCENE=$(CURDIR)/$(SIL_SCENE) PYTHON=$(PYTHON) \
                   SIL_TEST_OUT=$(CURDIR)/$(BUILD)/tests/sil LCM_JAVA_JAR=$(LCM_JAVA_JAR) \
                   SIL_JAR=$(CURDIR)/$(SIL_JAR) SIL_JAVA_CHECK_DIR=$(CURDIR)/$(dir $(SIL_JAVA_CHECK)) \
                   SIL_LCM_PY=$(CURDIR)/$(SIL_PY_DIR) SIL_VIDEO_BIN=$(CURDIR)/$(SIL_VIDEO_BIN)
TEST_SCRIPTS += "$(SIL_INSPECT_ENV) sh tests/sil/inspect.sh"

# ---- sil-sweep (sil/analysis/sil-sweep; docs/sil.md "Sweeps") ---------------------------------
# make sweep: the default push-recovery map (sil/sweeps/push_recovery_map.sweep: double and
# single support, 12 directions, with and without the CPG, the plants the scenarios name) into
# build/sweep/push_recovery_map/, and its polar figure to docs/figures/push_recovery_map.png.
# SWEEP=FILE runs another sweep file; SWEEP_ARGS passes options (--jobs N, --scheduler tcp://...).
##> SWEEP=FILE          with sweep: the sweep file (default sil/sweeps/push_recovery_map.sweep)
##> SWEEP_ARGS=...      with sweep: sil-sweep options (--jobs N, --scheduler tcp://HOST:PORT)
SWEEP      ?= sil/sweeps/push_recovery_map.sweep
SWEEP_ARGS ?=
.PHONY: sweep
sweep: deps $(SIL_BINS) ## push-recovery map by bisection (both supports, 12 directions, with/without CPG): docs/figures/push_recovery_map.png
	$(Q)$(SIL_RUN_ENV) $(PYTHON) sil/analysis/sil-sweep $(SWEEP) --out $(BUILD)/sweep/$(basename $(notdir $(SWEEP))) $(SWEEP_ARGS)
	$(Q)if [ -f $(BUILD)/sweep/$(basename $(notdir $(SWEEP)))/push_recovery_map.png ] && \
	  case "$(basename $(notdir $(SWEEP)))" in push_recovery_map*) true;; *) false;; esac; then \
	  cp $(BUILD)/sweep/$(basename $(notdir $(SWEEP)))/push_recovery_map.png docs/figures/push_recovery_map.png.tmp && \
	  mv docs/figures/push_recovery_map.png.tmp docs/figures/push_recovery_map.png && \
	  echo "  wrote docs/figures/push_recovery_map.png"; fi

# make sensitivity: the single-support result with its sensitivity (docs/calibration.md): the
# paper's single-support pair on the reference plant over push force x contact spring and
# damper x PID terms (792 runs, sil/sweeps/ss_sensitivity.sweep), its table and
# docs/figures/ss_sensitivity.png.
.PHONY: sensitivity
sensitivity: deps $(SIL_BINS) ## single-support touchdown against force x contact x PID (docs/figures/ss_sensitivity.png)
	$(Q)$(SIL_RUN_ENV) $(PYTHON) sil/analysis/sil-sweep sil/sweeps/ss_sensitivity.sweep --out $(BUILD)/sweep/ss_sensitivity $(SWEEP_ARGS)
	$(Q)$(PYTHON) sil/analysis/sensitivity-map $(BUILD)/sweep/ss_sensitivity/results.csv \
	  --table $(BUILD)/sweep/ss_sensitivity/sensitivity.md --figure docs/figures/ss_sensitivity.png
	@echo "  wrote $(BUILD)/sweep/ss_sensitivity/sensitivity.md and docs/figures/ss_sensitivity.png"

# The test (tests/sweep/sweep.sh): a 4-run threshold sweep on the local pool and through a
# Dask scheduler with two workers on 127.0.0.1; the same results.csv; rerun; bad files.
TEST_SCRIPTS += "$(SIL_RUN_ENV) PYTHON=$(PYTHON) SWEEP_TEST_OUT=$(CURDIR)/$(BUILD)/tests/sweep sh tests/sweep/sweep.sh"
# Its edges (tests/sweep/edges.sh, about 15 s): no scheduler, a bad --out, a byte-order mark,
# a repeated value, --fail-on-worse, SIGINT and SIGKILL of a running sweep.
TEST_SCRIPTS += "$(SIL_RUN_ENV) PYTHON=$(PYTHON) SWEEP_TEST_OUT=$(CURDIR)/$(BUILD)/tests/sweep sh tests/sweep/edges.sh"

# The test of make step-check's tolerances and of one real pair (tests/sil_tools/).
TEST_SCRIPTS += "$(SIL_RUN_ENV) $(PYTHON) tests/sil_tools/test_step_check.py"
TEST_SCRIPTS += "$(PYTHON) tests/sil_tools/test_sensitivity_map.py"

# ---- sil-tune (sil/analysis/sil-tune; docs/tune.md) ---------------------------------------
# make tune: the committed study (sil/tune/gains.study: the controller's gains against the
# training pushes, Optuna TPE, then the held-out validation) into build/tune/gains/; a killed
# study resumes. TUNE=FILE runs another study; TUNE_ARGS passes options (--emit writes the
# recommended point as firmware/ctl_gains.h and sil/tune/NAME.set; --scheduler tcp://...;
# --set model.profile=...; --plants ...).
##> TUNE=FILE           with tune: the study file (default sil/tune/gains.study)
##> TUNE_ARGS=...       with tune: sil-tune options (--emit, --jobs N, --scheduler tcp://HOST:PORT)
TUNE      ?= sil/tune/gains.study
TUNE_ARGS ?=
.PHONY: tune
tune: deps $(SIL_BINS) ## tune the controller's gains with Optuna on the bench (sil/tune/gains.study), validate on held-out pushes
	$(Q)$(SIL_RUN_ENV) $(PYTHON) sil/analysis/sil-tune $(TUNE) $(TUNE_ARGS)

# The test (tests/tune/tune.sh): the tiny study on the local pool and on a local Dask cluster,
# resume after a kill, determinism, --emit, bad study files.
TEST_SCRIPTS += "$(SIL_RUN_ENV) PYTHON=$(PYTHON) TUNE_TEST_OUT=$(CURDIR)/$(BUILD)/tests/tune FW_HOST_LIB=$(CURDIR)/$(FW_HOST_LIB) sh tests/tune/tune.sh"
