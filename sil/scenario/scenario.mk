# sil/scenario/: the scenario parser, in layers that call only downwards: the reader
# (scenario_ini.c: lines, section names, FILE:LINE errors; it hands each header and key to
# its caller) is below the keys (scenario_keys.c: the key tables and the sections, with
# scenario_values.c checking a value for its key), which are below the resolved scenario
# (scenario.c: defaults, loading, --set, the checks across keys; scenario_json.c: the run
# record's copy and the hash); tests and fuzz targets compile the same list.
SIL_SCENARIO_SRCS := sil/scenario/scenario.c sil/scenario/scenario_json.c sil/scenario/scenario_keys.c \
                     sil/scenario/scenario_values.c sil/scenario/scenario_ini.c
SIL_SCENARIO_OBJS := $(patsubst sil/%.c,$(SIL_OBJ)/%.o,$(SIL_SCENARIO_SRCS))
