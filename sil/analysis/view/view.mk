# sil/analysis/view/: the C programs that show a run, all on MuJoCo's own rendering, with one
# copy of the scene set-up and push arrow (mjscene.c), of the qpos.csv reader (qpos_csv.c), of
# the option table parser (view_args.c), and of the OSMesa context of the two headless ones
# (offscreen.c; the viewer's GL context is its GLFW window):
#   build/sil/report/render      offscreen snapshot strips and pictures (OSMesa: no display)
#   build/sil/report/sil-video   offscreen frames for the videos, piped into ffmpeg
#   build/sil/sil-replay-view    a small GLFW viewer that plays a run's qpos.csv

SIL_VIEW_CFLAGS := -std=c99 -O2 -g -Wall -Wextra -Werror -Wshadow -Wconversion -Wstrict-prototypes \
                   -Wmissing-prototypes -Isil/analysis/view
SIL_VIEW_COMMON := sil/analysis/view/mjscene.c sil/analysis/view/qpos_csv.c sil/analysis/view/view_args.c
SIL_VIEW_OSMESA := sil/analysis/view/offscreen.c
SIL_VIEW_HDRS   := $(wildcard sil/analysis/view/*.h)
SIL_RENDER      := $(BUILD)/sil/report/render
SIL_VIDEO_BIN   := $(BUILD)/sil/report/sil-video
SIL_REPLAY_VIEW := $(SIL_DIR)/sil-replay-view

$(SIL_RENDER): sil/analysis/view/render.c sil/analysis/view/png.c $(SIL_VIEW_COMMON) $(SIL_VIEW_OSMESA) $(SIL_VIEW_HDRS)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC      $@")
	$(Q)$(CC) $(SIL_VIEW_CFLAGS) $(filter %.c,$^) -o $@ -lmujoco -lOSMesa -lm

$(SIL_VIDEO_BIN): sil/analysis/view/video.c $(SIL_VIEW_COMMON) $(SIL_VIEW_OSMESA) $(SIL_VIEW_HDRS)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC      $@")
	$(Q)$(CC) $(SIL_VIEW_CFLAGS) $(filter %.c,$^) -o $@ -lmujoco -lOSMesa -lm

# The viewer: GLFW window, MuJoCo's own rendering (mjv_/mjr_).
$(SIL_REPLAY_VIEW): sil/analysis/view/replay_view.c $(SIL_VIEW_COMMON) $(SIL_VIEW_HDRS)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC      $@")
	$(Q)$(CC) $(SIL_VIEW_CFLAGS) $(filter %.c,$^) -o $@ -lmujoco -lglfw -lm

ALL_TARGETS += $(SIL_RENDER) $(SIL_VIDEO_BIN) $(SIL_REPLAY_VIEW)
