# SIL report: per-run metrics, paper-style plots, offscreen snapshot strips, report.md.
#
#   make sil-report            read $(BUILD)/sil/*/ and $(BUILD)/sil/extra/*/, write
#                              $(BUILD)/sil/report.md and $(BUILD)/sil/figures/
#   make sil-report CLAIMS=1   also fail when one of the paper's claims does not hold
#   make nao-picture           docs/figures/nao_standing.png (keyframe "stance": 3/4,
#                              front and side views) and the robot's bounding box
#   make sil-docs-figures      copy the report's figures to docs/figures/sil_*.png
#
# The renderer uses OSMesa (libosmesa6-dev): no display, no Xvfb, no GPU.

SIL_RENDER        := $(BUILD)/sil/report/render
SIL_REPORT_DIR    ?= $(BUILD)/sil
SIL_REPORT_MODEL  ?= models/scene.xml
SIL_REPORT_FLAGS  ?=

$(SIL_RENDER): sil/report/render.c sil/report/qpos_csv.c sil/report/qpos_csv.h
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC      $@")
	$(Q)$(CC) -std=c99 -O2 -g -Wall -Wextra -Werror -Wshadow -Wconversion -Wstrict-prototypes \
	  -Wmissing-prototypes -Isil/report sil/report/render.c sil/report/qpos_csv.c -o $@ \
	  -lmujoco -lOSMesa -lm

ALL_TARGETS += $(SIL_RENDER)

.PHONY: sil-report nao-picture sil-docs-figures
sil-report: deps $(SIL_RENDER) ## the report from the runs in build/sil/ (CLAIMS=1: fail on a paper claim that does not hold)
	$(Q)$(PYTHON) sil/report/report.py --sil-dir $(SIL_REPORT_DIR) --model $(SIL_REPORT_MODEL) \
	  --render $(SIL_RENDER) $(SIL_REPORT_FLAGS) $(if $(filter 1,$(CLAIMS)),--claims)

# make sil's report job (sil.mk): the same report, started by make sil's own make -j as soon
# as the last run is done, while the videos are still being made. The videos that make is
# making (SIL_VIDEOS of video.mk; none with VIDEO=0) are linked without waiting for them
# (--videos-made): make sil fails if one of them fails.
.PHONY: sil-report-job
sil-report-job: $(SIL_PAPER_OK) $(SIL_EXTRA_OK) $(SIL_RENDER) ## (part of make sil) the report as one of make sil's parallel jobs, after the runs
	$(Q)$(PYTHON) sil/report/report.py --sil-dir $(SIL_REPORT_DIR) --model $(SIL_REPORT_MODEL) \
	  --render $(SIL_RENDER) $(SIL_REPORT_FLAGS) $(if $(filter 1,$(CLAIMS)),--claims) \
	  $(if $(filter-out 0,$(VIDEO)),--videos-made $(notdir $(SIL_VIDEOS)))

# The standing robot for the docs: rendered offscreen, recompressed through matplotlib.
nao-picture: deps $(SIL_RENDER) ## render docs/figures/nao_standing.png
	$(Q)$(SIL_RENDER) --model $(SIL_REPORT_MODEL) --key stance --views 150,180,90 --info 1 \
	  --width 360 --height 520 --elevation -8 --distance 1.0 --out $(BUILD)/nao_standing.raw.png
	$(Q)$(PYTHON) -c "import sys; sys.path.insert(0, 'sil/report'); import report; \
	  report.compress_png('$(BUILD)/nao_standing.raw.png', 'docs/figures/nao_standing.png')"
	@echo "  wrote docs/figures/nao_standing.png"

SIL_DOCS_FIGURES := $(foreach e,ds_push_x ss_left_push_y,$(foreach f,overlay snapshots nocpg_panels cpg_panels,$(e)_$(f).png))
# and, when present, each paper experiment on the plant it was judged on until 2026-12-21
SIL_DOCS_EXTRA_FIGURES := ds_push_x_webots_overlay.png ss_left_push_y_motor_overlay.png
# A committed figure that the new one matches within the rendering tolerance is kept
# (sil/report/docs_figures.py: the snapshot strips differ between machines at edges).
sil-docs-figures: ## copy the report's figures to docs/figures/sil_*.png (kept where the same within the rendering tolerance)
	$(Q)$(PYTHON) sil/report/docs_figures.py \
	  $(foreach f,$(SIL_DOCS_FIGURES),$(SIL_REPORT_DIR)/figures/$(f)=docs/figures/sil_$(f)) \
	  --optional $(foreach f,$(SIL_DOCS_EXTRA_FIGURES),$(SIL_REPORT_DIR)/figures/$(f)=docs/figures/sil_$(f))

# Tests: fast, synthetic runs with known answers (tests/sil_report/).
TEST_SCRIPTS += "$(PYTHON) tests/sil_report/test_docs_figures.py" \
                "$(PYTHON) tests/sil_report/test_metrics.py" \
                "$(PYTHON) tests/sil_report/test_report.py $(SIL_RENDER)" \
                "$(PYTHON) tests/sil_report/test_render.py $(SIL_RENDER)" \
                "PYTHON=$(PYTHON) sh tests/sil_report/test_pyneeds.sh"
