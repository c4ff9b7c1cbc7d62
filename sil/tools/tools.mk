# sil/tools/: inspect a run with the tools LCM and MuJoCo users know (docs/sil.md "Inspecting a run").
#   build/sil/lcmtypes.jar       the bench's message types for Java and lcm-spy (lcm-gen --java,
#                                javac against Debian's liblcm-java)
#   build/sil/python/sil/        the message types for Python (lcm-gen --python); read a run's
#                                log with sil/tools/lcmlog.py
#   build/sil/sil-replay-view    a small GLFW viewer that plays a run's qpos.csv
#   make spy RUN=build/sil/<run>     lcm-spy decoding the run's log as lcm-logplayer plays it,
#                                    both in a private network namespace (SPEED=0.5 plays slower)
#   make replay RUN=build/sil/<run>  the run in the viewer (space pause, right arrow step, ...;
#                                    SPEED=0.25 slower, START=4.5 from 4.5 s)
#   make sil-videos              an MP4 per paper run and one per experiment (without | with the
#                                CPG), build/sil/videos/; part of make sil unless VIDEO=0

LCM_JAVA_JAR ?= /usr/share/java/lcm.jar
JCHART2D_JAR ?= /usr/share/java/jchart2d.jar
JAVAC        ?= javac
JAR          ?= jar
JAVA         ?= java

SIL_JAVA_DIR   := $(SIL_DIR)/java
SIL_JAR        := $(SIL_DIR)/lcmtypes.jar
SIL_PY_DIR     := $(SIL_DIR)/python
SIL_PY_STAMP   := $(SIL_PY_DIR)/.stamp
# A fixed entry date keeps the jar byte-identical from build to build.
SIL_JAR_DATE   := 1980-01-01T00:00:02Z

$(SIL_JAR): $(SIL_LCM)
	@rm -rf $(SIL_JAVA_DIR) && mkdir -p $(SIL_JAVA_DIR)/src $(SIL_JAVA_DIR)/classes
	@$(if $(Q),echo "  JAR     $@")
	@test -r $(LCM_JAVA_JAR) || { echo "tools.mk: $(LCM_JAVA_JAR) missing (Debian package liblcm-java; make deps)"; exit 1; }
	$(Q)lcm-gen --java --jpath $(SIL_JAVA_DIR)/src $(SIL_LCM)
	$(Q)$(JAVAC) -nowarn -encoding UTF-8 -cp $(LCM_JAVA_JAR) -d $(SIL_JAVA_DIR)/classes \
	  $(SIL_JAVA_DIR)/src/sil/*.java
	$(Q)$(JAR) --create --date=$(SIL_JAR_DATE) --file $@.tmp -C $(SIL_JAVA_DIR)/classes . && mv $@.tmp $@

# Python types: plain struct decoding, they import nothing from LCM (Debian ships no Python LCM).
$(SIL_PY_STAMP): $(SIL_LCM)
	@rm -rf $(SIL_PY_DIR) && mkdir -p $(SIL_PY_DIR)
	@$(if $(Q),echo "  LCMGEN  --python $(SIL_PY_DIR)")
	$(Q)lcm-gen --python --ppath $(SIL_PY_DIR) $(SIL_LCM)
	$(Q)touch $@

# The log check of the tests (tests/sil/inspect.sh): Java's LCM log reader and lcm-spy's own
# type database decode the first message of every channel.
SIL_JAVA_CHECK := $(BUILD)/tests/sil/java/LcmLogCheck.class
$(SIL_JAVA_CHECK): tests/sil/LcmLogCheck.java $(SIL_JAR)
	@mkdir -p $(@D)
	$(Q)$(JAVAC) -nowarn -encoding UTF-8 -cp $(LCM_JAVA_JAR):$(SIL_JAR) -d $(@D) $<

# The viewer: GLFW window, MuJoCo's own rendering (mjv_/mjr_).
SIL_REPLAY_VIEW := $(SIL_DIR)/sil-replay-view
$(SIL_REPLAY_VIEW): sil/tools/replay_view.c sil/report/qpos_csv.c sil/report/qpos_csv.h
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC      $@")
	$(Q)$(CC) -std=c99 -O2 -g -Wall -Wextra -Werror -Wshadow -Wconversion -Wstrict-prototypes \
	  -Wmissing-prototypes -Isil/report sil/tools/replay_view.c sil/report/qpos_csv.c -o $@ \
	  -lmujoco -lglfw -lm

ALL_TARGETS += $(SIL_JAR) $(SIL_PY_STAMP) $(SIL_JAVA_CHECK) $(SIL_REPLAY_VIEW)

.PHONY: spy replay
SPEED ?= 1
##> RUN=build/sil/<run> with spy or replay: the run folder
##> SPEED=X START=S     with spy or replay: play X times real time; replay from S seconds
spy: deps $(SIL_JAR) ## lcm-spy on a run's log as lcm-logplayer plays it, in a private namespace (RUN=build/sil/<run>)
	$(Q)LCM_JAVA_JAR=$(LCM_JAVA_JAR) JCHART2D_JAR=$(JCHART2D_JAR) SIL_JAR=$(CURDIR)/$(SIL_JAR) \
	  sh sil/tools/sil-spy $(if $(RUN),"$(RUN)",) --speed $(SPEED)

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

# ---- sil-sweep (sil/tools/sil_sweep.py; docs/sil.md "Sweeps") ---------------------------------
# make sweep: the default push-recovery map (sil/sweeps/push_recovery_map.sweep: double and
# single support, 12 directions, with and without the CPG, the plants the scenarios name) into
# build/sweep/push_recovery_map/, and its polar figure to docs/figures/push_recovery_map.png.
# SWEEP=FILE runs another sweep file; SWEEP_ARGS passes options (--jobs N, --scheduler tcp://...).
##> SWEEP=FILE          with sweep: the sweep file (default sil/sweeps/push_recovery_map.sweep)
##> SWEEP_ARGS=...      with sweep: sil_sweep.py options (--jobs N, --scheduler tcp://HOST:PORT)
SWEEP      ?= sil/sweeps/push_recovery_map.sweep
SWEEP_ARGS ?=
.PHONY: sweep
sweep: deps $(SIL_BINS) ## push-recovery map by bisection (both supports, 12 directions, with/without CPG): docs/figures/push_recovery_map.png
	$(Q)$(SIL_RUN_ENV) $(PYTHON) sil/tools/sil_sweep.py $(SWEEP) --out $(BUILD)/sweep/$(basename $(notdir $(SWEEP))) $(SWEEP_ARGS)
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
	$(Q)$(SIL_RUN_ENV) $(PYTHON) sil/tools/sil_sweep.py sil/sweeps/ss_sensitivity.sweep --out $(BUILD)/sweep/ss_sensitivity $(SWEEP_ARGS)
	$(Q)$(PYTHON) sil/tools/sensitivity_map.py $(BUILD)/sweep/ss_sensitivity/results.csv \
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

# ---- sil-tune (sil/tools/sil_tune.py; docs/tune.md) ---------------------------------------
# make tune: the committed study (sil/tune/gains.study: the controller's gains against the
# training pushes, Optuna TPE, then the held-out validation) into build/tune/gains/; a killed
# study resumes. TUNE=FILE runs another study; TUNE_ARGS passes options (--emit writes the
# recommended point as firmware/ctl_gains.h and sil/tune/NAME.set; --scheduler tcp://...;
# --set model.profile=...; --plants ...).
##> TUNE=FILE           with tune: the study file (default sil/tune/gains.study)
##> TUNE_ARGS=...       with tune: sil_tune.py options (--emit, --jobs N, --scheduler tcp://HOST:PORT)
TUNE      ?= sil/tune/gains.study
TUNE_ARGS ?=
.PHONY: tune
tune: deps $(SIL_BINS) ## tune the controller's gains with Optuna on the bench (sil/tune/gains.study), validate on held-out pushes
	$(Q)$(SIL_RUN_ENV) $(PYTHON) sil/tools/sil_tune.py $(TUNE) $(TUNE_ARGS)

# The test (tests/tune/tune.sh): the tiny study on the local pool and on a local Dask cluster,
# resume after a kill, determinism, --emit, bad study files.
TEST_SCRIPTS += "$(SIL_RUN_ENV) PYTHON=$(PYTHON) TUNE_TEST_OUT=$(CURDIR)/$(BUILD)/tests/tune FW_HOST_LIB=$(CURDIR)/$(FW_HOST_LIB) sh tests/tune/tune.sh"
