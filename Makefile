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
# Variables: CC (default gcc), CROSS_COMPILE, BUILD (default build), V=1 for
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
STAGE = STAGES_FILE=$(BUILD)/test-stages.txt bash mk/stage.sh
test: deps
	@rm -f $(BUILD)/test-stages.txt
	$(Q)$(STAGE) "unit (gcc)" $(MAKE) --no-print-directory CC=gcc unit
	$(Q)$(STAGE) "unit (clang)" $(MAKE) --no-print-directory CC=clang unit
	$(Q)$(STAGE) "sanitize, fuzz-smoke, cppcheck" $(MAKE) --no-print-directory sanitize fuzz-smoke cppcheck
	$(Q)$(STAGE) "host tests" $(MAKE) --no-print-directory CC=gcc host-test
	$(Q)$(STAGE) "hil (vcan)" $(MAKE) --no-print-directory CC=gcc hil
	$(Q)$(STAGE) "images, size, stack, QEMU" $(MAKE) --no-print-directory images size stack target-test target-boot
	$(Q)$(STAGE) "port bench" $(MAKE) --no-print-directory CC=gcc port-test
	@cat $(BUILD)/test-stages.txt
	@echo "make test: all stages passed"

# The main job end to end into out/ (mk/demo.sh says what each step makes).
demo: deps
	$(Q)$(MAKE) --no-print-directory CC=gcc host-all
	$(Q)bash mk/demo.sh

clean:
	rm -rf $(BUILD) out
