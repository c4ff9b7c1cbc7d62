# sil/scenario/: the scenario parser. The reader (scenario_ini.c: lines, sections, FILE:LINE
# errors) is below the keys (scenario_keys.c: the key tables and their checks), which are
# below the resolved scenario (scenario.c: defaults, --set, the run record's copy); tests and
# fuzz targets compile the same list.
SIL_SCENARIO_SRCS := sil/scenario/scenario.c sil/scenario/scenario_json.c sil/scenario/scenario_keys.c \
                     sil/scenario/scenario_values.c sil/scenario/scenario_ini.c
SIL_SCENARIO_OBJS := $(patsubst sil/%.c,$(SIL_OBJ)/%.o,$(SIL_SCENARIO_SRCS))
