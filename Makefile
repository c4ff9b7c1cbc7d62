# NAO compliant-resistant CPG balance controller: firmware, host tools, SIL bench.
#
# `make help` lists every target: it reads the `## text` after each target in this file and
# in the fragments, and the `##>` option lines below (one source of truth for both lists).
##> V=1                 show full command lines
##> CLAIMS=1            with sil or sil-report: fail when one of the paper's claims does not hold
##> PREFIX=DIR          with install: where to install (default /usr/local); DESTDIR is honoured
##> CROSS_PREFIX=...    the cross toolchain's prefix (default arm-none-eabi-)
##> PYTHON=...          the scripts' interpreter (default Debian's /usr/bin/python3)
##> PARAMS_DESIGNED=pso with params: the firmware flies the PSO vector, not the published one
##> BENCH_FULL=1        with bench: the long figures (minutes): 100 PSO seeds run to the end, every tick under callgrind, 1000 PIL ticks; the default takes under a minute
##> BENCH_SEEDS=N       with bench: seeds 1..N of the PSO's time to the goal (default 10; 100 with BENCH_FULL=1)
##> CTL_TICK_US=12000   build everything at NAO V6 LoLA's 12 ms tick, into build/t12/ (default 10000: build/)
#
# Each directory contributes a fragment (<dir>/<dir>.mk) that appends to the
# aggregate variables below; nothing in a fragment is built unless a target needs it.

.DEFAULT_GOAL := all
# The controller tick is a build choice (firmware/ctl_io.h): the default 10 ms builds into
# build/, any other tick into its own tree (12000 -> build/t12/), so that both coexist.
CTL_TICK_US ?= 10000
ifeq ($(CTL_TICK_US),10000)
BUILD   := build
TICK_CPPFLAGS :=
else
BUILD   := build/t$(patsubst %000,%,$(CTL_TICK_US))
TICK_CPPFLAGS := -DCTL_TICK_US=$(CTL_TICK_US)u
endif

ifeq ($(V),1)
Q :=
else
Q := @
endif

CC      ?= cc
CXX     ?= c++
# Debian's python, which has python3-numpy and python3-matplotlib (scripts check, pyneeds.py).
PYTHON  ?= /usr/bin/python3

# Strict flags required of every firmware translation unit (host and cross).
FW_WARN := -std=c99 -pedantic -Wall -Wextra -Werror -Wconversion \
           -Wdouble-promotion -Wshadow -Wstrict-prototypes -Wmissing-prototypes \
           -Wundef -Wcast-qual -Wvla
# Host builds of firmware code and its tests: sanitizers on.
SAN       := -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all
HOST_OPT  := -O2 -g
FW_INC    := -Ifirmware $(TICK_CPPFLAGS)

# make bench: quick by default, the long figures with BENCH_FULL=1 (each bench fragment reads it).
BENCH_MODE := $(if $(filter 1,$(BENCH_FULL)),full,quick)

# Aggregates filled by the fragments.
ALL_TARGETS     :=
TEST_PROGRAMS   :=   # executables run by tests/run_tests.sh (one per module)
TEST_SCRIPTS    :=   # extra test commands (shell), run after the programs
BENCH_TARGETS   :=
FIGURE_TARGETS  :=
CHECK_TARGETS   :=   # static checks (cppcheck, allocation scan, ...)

include mk/deps.mk
-include firmware/firmware.mk
-include host_tools/host_tools.mk
-include models/models.mk
-include sil/sil.mk
-include tests/tests.mk
include mk/install.mk
-include examples/examples.mk

.PHONY: all test bench figures check clean help
all: deps $(ALL_TARGETS) ## build every host program and library (the default)

check: deps $(CHECK_TARGETS) ## static checks: cppcheck; no heap, stdio or mutable data in firmware objects

# The test command named in README.md and run by .ci/run. The Python tests import the
# package that drives and reads runs (sil/analysis/nao_sil/) from this checkout.
test: deps all $(TEST_PROGRAMS) $(CHECK_TARGETS) ## build everything and run every test (CI runs this)
	$(Q)PYTHONPATH=$(CURDIR)/sil/analysis$${PYTHONPATH:+:$$PYTHONPATH} sh tests/run_tests.sh $(TEST_PROGRAMS) -- $(TEST_SCRIPTS)

bench: deps $(BENCH_TARGETS) ## tick cost, fitness throughput, PSO speed and quality, SIL real-time factor (under a minute; BENCH_FULL=1: minutes)

figures: deps $(FIGURE_TARGETS) ## redraw docs/figures/cpg_*.png, pso_*.png from the C tools (names each file)

clean: ## remove build/
	rm -rf $(BUILD)

help: ## list the targets and options
	@echo "Targets (those that build first run make deps, which installs missing Debian packages):"
	@awk '/^[a-zA-Z0-9_.-]+:.*## / { t = $$0; sub(/:.*/, "", t); d = $$0; sub(/^[^#]*## /, "", d); \
	  printf "  make %-17s %s\n", t, d }' $(filter-out %.d,$(MAKEFILE_LIST))
	@echo "Options:"
	@sed -n 's/^##> /  /p' $(filter-out %.d,$(MAKEFILE_LIST))

# Directory creation for any build output.
$(BUILD)/%/.dir:
	$(Q)mkdir -p $(@D) && touch $@
