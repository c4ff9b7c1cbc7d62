# Videos of the paper runs (docs/sil.md "Inspecting a run"): sil/report/video.py drives the
# offscreen renderer build/sil/report/sil-video (OSMesa, like render.c) into ffmpeg.
#   build/sil/videos/<run>.mp4                 each paper run, captions and the push arrow
#   build/sil/videos/<experiment>_side_by_side.mp4   without | with the CPG
#   make sil-videos    all six; make sil makes them (in parallel with the other work, each
#                      redone only when its run changed) unless VIDEO=0
SIL_VIDEO_BIN := $(BUILD)/sil/report/sil-video
SIL_VIDEO_DIR := $(SIL_DIR)/videos
VIDEO ?= 1
##> VIDEO=0             with sil: no videos (they add about 13 s on 2 idle cores)

$(SIL_VIDEO_BIN): sil/report/video.c sil/report/qpos_csv.c sil/report/qpos_csv.h
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC      $@")
	$(Q)$(CC) -std=c99 -O2 -g -Wall -Wextra -Werror -Wshadow -Wconversion -Wstrict-prototypes \
	  -Wmissing-prototypes -Isil/report sil/report/video.c sil/report/qpos_csv.c -o $@ \
	  -lmujoco -lOSMesa -lm
ALL_TARGETS += $(SIL_VIDEO_BIN)

SIL_VIDEO_EXPERIMENTS := $(sort $(patsubst %_nocpg,%,$(patsubst %_cpg,%,$(SIL_PAPER_RUNS))))
SIL_VIDEOS := $(patsubst %,$(SIL_VIDEO_DIR)/%.mp4,$(SIL_PAPER_RUNS)) \
              $(patsubst %,$(SIL_VIDEO_DIR)/%_side_by_side.mp4,$(SIL_VIDEO_EXPERIMENTS))

$(SIL_VIDEO_DIR)/%_side_by_side.mp4: $(SIL_VIDEO_DIR)/%_nocpg.mp4 $(SIL_VIDEO_DIR)/%_cpg.mp4 sil/report/video.py
	@$(if $(Q),echo "  VIDEO   $@")
	$(Q)$(PYTHON) sil/report/video.py --pair $(word 1,$^) $(word 2,$^) --out $@

$(SIL_VIDEO_DIR)/%.mp4: $(SIL_DIR)/%/.ok $(SIL_VIDEO_BIN) sil/report/video.py $(SIL_SCENE_DEPS)
	@$(if $(Q),echo "  VIDEO   $@")
	$(Q)$(PYTHON) sil/report/video.py $(SIL_DIR)/$* --out $@ --model $(SIL_SCENE) --video-bin $(SIL_VIDEO_BIN)

.PHONY: sil-videos
sil-videos: deps $(SIL_VIDEOS) ## an MP4 per paper run and one per experiment side by side: build/sil/videos/
	@:
ifneq ($(VIDEO),0)
SIL_PARALLEL_TARGETS += sil-videos
endif

# Captions, frame list and the report's links on synthetic runs (the rendering is tested on
# a real run by tests/sil/inspect.sh, sil/tools/tools.mk).
TEST_SCRIPTS += "$(PYTHON) tests/sil_report/test_video.py"
