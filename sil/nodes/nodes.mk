# sil/nodes/: the nodes that stand for a controller on the bench's LCM channels.
#   build/sil/sil-ctl          the firmware's ctl_step as a node (ctl_node.c; its handlers,
#                              ctl_node_core.c, also run inside sil-sim for --inproc)
#   build/sil/sil-pil          the Cortex-M4F image under QEMU behind a serial link (docs/pil.md):
#                              pil_node.c (LCM side, --bench, main), pil_link.c, pil_report.c
#   build/sil/sil-lola         LoLA's socket served to the NAO V6 program (docs/integration.md):
#                              lola_node.c (LCM side, --bench, main), lola_program.c, lola_report.c
# All three answer the bench through one LCM side, ctl_lcm.c (subscribe, decode, answer, the
# wait loop with its timeouts).
#   build/sil/sil-replay LOG   re-runs the controller on a run's LCM log
#   make pil, make lola-sil    the paper's four runs with the image / the robot program in the
#                              loop, each checked byte for byte against its SIL run
#                              (pil-check, lola-check)

SIL_CTL_LCM_OBJ   := $(SIL_OBJ)/nodes/ctl_lcm.o
SIL_CTL_NODE_OBJS := $(SIL_OBJ)/nodes/ctl_node_core.o $(SIL_CTL_LCM_OBJ) $(SIL_OBJ)/nodes/ctl_adapter.o
SIL_REPLAY := $(SIL_DIR)/sil-replay
ALL_TARGETS += $(SIL_CTL) $(SIL_REPLAY)

$(SIL_CTL): $(SIL_OBJ)/nodes/ctl_node.o $(SIL_CTL_NODE_OBJS) $(SIL_TRANSPORT_OBJS) $(SIL_HOPS_OBJ) \
    $(SIL_UTIL_OBJ) $(SIL_CTL_DEPS)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) -o $@ $^ $(SIL_LCM_LIBS) -lm

$(SIL_REPLAY): $(SIL_OBJ)/nodes/replay.o $(SIL_OBJ)/nodes/ctl_adapter.o $(SIL_TRANSPORT_OBJS) \
    $(SIL_UTIL_OBJ) $(SIL_CTL_DEPS)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) -o $@ $^ $(SIL_LCM_LIBS) -lm

# The processor-in-the-loop bridge (docs/pil.md): sil-ctl's LCM side, the firmware's wire
# protocol (firmware/wire.c, in the host library) to the target over a serial link.
SIL_PIL := $(SIL_DIR)/sil-pil
SIL_PIL_OBJS := $(addprefix $(SIL_OBJ)/nodes/,pil_node.o pil_link.o pil_report.o) $(SIL_CTL_LCM_OBJ)
$(SIL_PIL): $(SIL_PIL_OBJS) $(SIL_TRANSPORT_OBJS) $(SIL_HOPS_OBJ) $(SIL_UTIL_OBJ) $(SIL_CTL_DEPS)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) -o $@ $^ $(SIL_LCM_LIBS) -lm
ALL_TARGETS += $(SIL_PIL)

# ---- make pil: processor in the loop (docs/pil.md) ------------------------------------------
# The paper's four runs with the Cortex-M4F image under QEMU behind sil-pil, each against its
# SIL run (sil/nodes/pil-check): byte-identical ticks.csv, qpos.csv and LCM log, and the timing
# split. Results in build/pil/<run>/ and build/pil/summary.md.
PIL_OUT := $(BUILD)/pil
# PIL_TIMEOUT_S=S: a longer lockstep timeout for both runs of each pair, for a machine so
# loaded that an emulated tick can take longer than the scenarios' 2 s (docs/pil.md).
PIL_TIMEOUT_S ?=
##> PIL_TIMEOUT_S=S     with pil: lockstep timeout of both runs of each pair (a loaded machine)
PIL_ENV := SIL_BIN_DIR=$(CURDIR)/$(SIL_DIR) SIL_SCENE=$(CURDIR)/$(SIL_SCENE) \
           PIL_ELF=$(CURDIR)/$(PIL_ELF) QEMU=$(QEMU) PYTHON=$(PYTHON) \
           $(if $(PIL_TIMEOUT_S),PIL_SET=bench.timeout_s=$(PIL_TIMEOUT_S))
ALL_TARGETS += $(PIL_ELF)

.PHONY: pil pil-image pil-bench
pil-image: deps $(PIL_ELF) $(PIL_STACK_REPORT) ## the processor-in-the-loop image (STM32F405, serial link): build/arm/pil/firmware-pil.elf, size, stack
	@echo "pil-image: $(PIL_ELF) (STM32F405: serial link on USART1, ctl_step per sensor frame)"
	$(Q)$(ARM_SIZE) $(PIL_ELF)
	@cat $(PIL_STACK_REPORT)

pil: deps $(SIL_BINS) $(SIL_PIL) $(PIL_ELF) ## the paper's four runs with the image under QEMU in the loop, each byte-identical to SIL: build/pil/summary.md
	$(Q)mkdir -p $(PIL_OUT)
	$(Q)rc=0; for r in $(SIL_PAPER_RUNS); do \
	  $(PIL_ENV) sh sil/nodes/pil-check sil/scenarios/$$r.ini $(PIL_OUT)/$$r || rc=1; done; \
	  $(PYTHON) sil/analysis/pil-summary $(PIL_OUT) $(SIL_PAPER_RUNS) || rc=1; exit $$rc

# Frames per second the image sustains over the emulated serial link (no simulator), and
# the round-trip split; part of make bench (300 ticks; 1000 with BENCH_FULL=1).
pil-bench: deps $(SIL_PIL) $(PIL_ELF) ## (part of bench) frames/s the image sustains over the emulated serial link
	$(Q)mkdir -p $(BUILD)/pil-bench
	$(Q)$(SIL_PIL) --bench $(if $(filter full,$(BENCH_MODE)),1000,300) --qemu $(QEMU) --elf $(PIL_ELF) --report $(BUILD)/pil-bench/pil.json
	@$(PYTHON) -c 'import os; print("pil-bench: machine load average %.2f over 1 min on %d cores" % (os.getloadavg()[0], os.cpu_count()))'
BENCH_TARGETS += pil-bench

# ---- LoLA: the bench's LoLA endpoint (docs/integration.md "Tested in the bench"): sil-lola serves
# LoLA's socket and packets from the MuJoCo NAO to the robot program (build/lola/nao-cpg-lola).
#   make lola-sil     the paper's four runs at LoLA's 12 ms with the robot program in the loop,
#                     each byte-identical to sil-ctl's run at 12 ms: build/t12/lola-sil/summary.md
#   make lola-bench   (part of make bench) 10,000 packets of a standing robot: the program's
#                     time from packet received to answer sent (p50, p99, max)
SIL_LOLA := $(SIL_DIR)/sil-lola
SIL_LOLA_OBJS := $(addprefix $(SIL_OBJ)/nodes/,lola_node.o lola_program.o lola_report.o)
$(SIL_LOLA_OBJS): SIL_CFLAGS += -Ifirmware/platform/lola
$(SIL_OBJ)/nodes/lola_packet.o: firmware/platform/lola/lola_packet.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC      $<")
	$(Q)$(CC) $(LOLA_CFLAGS) -MMD -MP -c $< -o $@
$(SIL_LOLA): $(SIL_LOLA_OBJS) $(SIL_OBJ)/nodes/lola_packet.o $(SIL_CTL_LCM_OBJ) $(SIL_OBJ)/nodes/ctl_adapter.o \
    $(SIL_TRANSPORT_OBJS) $(SIL_HOPS_OBJ) $(SIL_UTIL_OBJ) $(SIL_CTL_DEPS)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) -o $@ $^ $(SIL_LCM_LIBS) $(LOLA_LIBS)
ALL_TARGETS += $(SIL_LOLA)

# ---- make lola-sil, lola-bench, tick-claims: at LoLA's tick, in its own build tree ---------------
LOLA_SIL_TICK_US := 12000
LOLA_SIL_RUN_ENV := SIL_BIN_DIR=$(CURDIR)/$(SIL_DIR) SIL_SCENE=$(CURDIR)/$(SIL_SCENE) PYTHON=$(PYTHON) \
                    LOLA_PROGRAM=$(CURDIR)/$(LOLA_BIN)
.PHONY: lola-sil lola-bench tick-claims
ifeq ($(CTL_TICK_US),$(LOLA_SIL_TICK_US))
lola-sil: deps $(SIL_BINS) $(SIL_LOLA) $(LOLA_BIN) ## the paper's four runs at 12 ms with the NAO V6 program in the loop, each byte-identical to sil-ctl: build/t12/lola-sil/summary.md
	$(Q)mkdir -p $(BUILD)/lola-sil
	$(Q)rc=0; for r in $(SIL_PAPER_RUNS); do \
	  $(LOLA_SIL_RUN_ENV) sh sil/nodes/lola-check sil/scenarios/$$r.ini $(BUILD)/lola-sil/$$r || rc=1; done; \
	  $(PYTHON) sil/analysis/lola-summary $(BUILD)/lola-sil $(SIL_PAPER_RUNS) || rc=1; exit $$rc

lola-bench: deps $(SIL_LOLA) $(LOLA_BIN) ## (part of bench) the NAO V6 program's time from packet received to answer sent, 10,000 packets at 12 ms
	$(Q)mkdir -p $(BUILD)/lola-bench
	$(Q)$(SIL_LOLA) --quiet --program $(LOLA_BIN) --bench 10000 --report $(BUILD)/lola-bench/lola.json
	@$(PYTHON) -c 'import json,os,sys; r=json.load(open(sys.argv[1])); l=r["latency_us"]; \
	  print("lola-bench: %d packets at %d us: received -> answered p50 %.1f us, p99 %.1f us, max %.1f us (%.1f %% of the tick); load average %.2f over 1 min on %d cores" \
	  % (l["n"], r["tick_us"], l["p50"], l["p99"], l["max"], 100 * l["max"] / r["tick_us"], os.getloadavg()[0], os.cpu_count()))' $(BUILD)/lola-bench/lola.json
else
lola-sil:
	$(Q)$(MAKE) --no-print-directory CTL_TICK_US=$(LOLA_SIL_TICK_US) lola-sil
lola-bench:
	$(Q)$(MAKE) --no-print-directory CTL_TICK_US=$(LOLA_SIL_TICK_US) lola-bench
endif
BENCH_TARGETS += lola-bench

ifeq ($(CTL_TICK_US),10000)
tick-claims: deps ## the paper's claims at 10 ms and at 12 ms side by side (make sil-runs at both): build/t12/tick_claims.md
	$(Q)$(MAKE) --no-print-directory sil-runs
	$(Q)$(MAKE) --no-print-directory CTL_TICK_US=12000 sil-runs
	$(Q)$(PYTHON) sil/analysis/tick-claims $(SIL_DIR) build/t12/sil build/t12/tick_claims.md
endif
