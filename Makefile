# HAAC joint drive - top-level Makefile.
#
#   make            build the host libraries, unit tests and Linux drive
#   make test       everything that is tested (bootstraps its dependencies)
#   make demo       the main job end to end (bootstraps its dependencies)
#   make unit       C unit tests with $(CC) only
#   make images     Cortex-M images (TARGET=stm32f405-f32 | stm32f205-q16 for one;
#                   one file per target in mk/targets/)
#   make size | stack | target-test | target-boot | bench-target
#                   flash/RAM, worst stack, unit tests and boot under QEMU, benchmark
#   make hil        the HIL suite over vcan (natively or in a QEMU guest)
#   make port-test  the MCU port on the PC against peripheral models, and its
#                   fault scenario under QEMU (build/port/scenarios.json)
#   make sanitize | fuzz-smoke | fuzz | cppcheck | misra-report
#                   ASan/UBSan unit tests, fuzzing (short / FUZZ_SECONDS), static analysis
#   make help       this list and the variables
#
# Variables: CC (default gcc), CROSS_COMPILE, BUILD (default build), JOBS (make
# test's parallel jobs, default the cores), V=1 for
# full command lines. Out-of-tree: everything goes to $(BUILD)/<target>/.

.DEFAULT_GOAL := all
.SUFFIXES:
.DELETE_ON_ERROR:

ifeq ($(origin CC),default)
CC = gcc
endif
CROSS_COMPILE ?=
BUILD ?= build
V ?= 0
ifeq ($(V),1)
Q :=
else
Q := @
endif

CCNAME := $(notdir $(firstword $(CC)))
OUT := $(BUILD)/host-$(CCNAME)

include mk/flags.mk
include mk/sources.mk
include mk/host.mk
include mk/proto.mk
include mk/canopen.mk
include mk/update.mk
include mk/fuzz.mk
include mk/sanitize.mk
include mk/targets.mk
include mk/cppcheck.mk
# Cortex-M targets (make TARGET=... , make size, make bench-target, target-test)
-include mk/target.mk
# The port bench: the MCU port against peripheral models (make port-test)
include mk/port.mk

.PHONY: all help test demo unit deps venv clean
all: host-all

help:
	@awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' Makefile

deps:
	$(Q)bash mk/bootstrap.sh

# The whole suite: unit tests with gcc and clang, then the later stages.
# Each stage says its time (mk/stage.sh); the list is printed at the end.
# A stage builds and runs its targets on JOBS cores; SYNCED keeps a recipe's output together
# (not for the pytest stages, whose progress would wait for their end).
STAGE = STAGES_FILE=$(BUILD)/test-stages.txt bash mk/stage.sh
JOBS ?= $(shell nproc)
SUBMAKE = $(MAKE) --no-print-directory -j$(JOBS)
SYNCED = --output-sync=target
test: deps
	@rm -f $(BUILD)/test-stages.txt
	$(Q)$(STAGE) "unit (gcc)" $(SUBMAKE) $(SYNCED) CC=gcc unit
	$(Q)$(STAGE) "unit (clang)" $(SUBMAKE) $(SYNCED) CC=clang unit
	$(Q)$(STAGE) "sanitize, fuzz-smoke, cppcheck" $(SUBMAKE) $(SYNCED) sanitize fuzz-smoke cppcheck
	$(Q)$(STAGE) "host tests" $(SUBMAKE) CC=gcc host-test
	$(Q)$(STAGE) "hil (vcan)" $(SUBMAKE) CC=gcc hil
	$(Q)$(STAGE) "images, size, stack, QEMU" $(SUBMAKE) $(SYNCED) images size stack target-test target-boot
	$(Q)$(STAGE) "port bench" $(SUBMAKE) $(SYNCED) CC=gcc port-test
	@cat $(BUILD)/test-stages.txt
	@echo "make test: all stages passed"

# The main job end to end into out/ (mk/demo.sh says what each step makes).
demo: deps
	$(Q)$(MAKE) --no-print-directory CC=gcc host-all
	$(Q)bash mk/demo.sh

clean:
	rm -rf $(BUILD) out
