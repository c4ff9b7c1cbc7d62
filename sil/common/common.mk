# sil/common/: the host utilities every node links (sil_util.c: atomic files, JSON numbers,
# clocks, the private-namespace check, FNV-1a).
SIL_UTIL_OBJ := $(SIL_OBJ)/common/sil_util.o
