# Host (PC) build: the control core as static libraries, the C unit tests.
HOST_CFLAGS := $(FW_CFLAGS) -fPIC
HOST_LDLIBS := -lm

# object lists: neutral sources once, backend sources with a _f32/_q16 suffix
core_obj = $(patsubst %.c,$(OUT)/core/%$(2).o,$(1))
CORE_OBJ_NEUTRAL := $(call core_obj,$(CORE_NEUTRAL),)
CORE_OBJ_f32 := $(call core_obj,$(CORE_BACKEND) $(CORE_NUM_f32),_f32)
CORE_OBJ_q16 := $(call core_obj,$(CORE_BACKEND) $(CORE_NUM_q16),_q16)
CORE_LIB := $(OUT)/libhaac_core.a

$(OUT)/core/%.o: $(CORE_DIR)/%.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC      $@")
	$(Q)$(CC) $(HOST_CFLAGS) $(FW_INC) -c $< -o $@

$(OUT)/core/%_f32.o: $(CORE_DIR)/%.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC f32  $@")
	$(Q)$(CC) $(HOST_CFLAGS) $(FW_INC) -DHAAC_NUM_FIXED=0 -c $< -o $@

$(OUT)/core/%_q16.o: $(CORE_DIR)/%.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC q16  $@")
	$(Q)$(CC) $(HOST_CFLAGS) $(FW_INC) -DHAAC_NUM_FIXED=1 -c $< -o $@

# the archive holds both backends: each backend object must define only
# names with its suffix (names.h), or one backend would link the other's
$(CORE_LIB): $(CORE_OBJ_NEUTRAL) $(CORE_OBJ_f32) $(CORE_OBJ_q16) mk/check_backend_symbols.sh
	@$(if $(Q),echo "  AR      $@")
	$(Q)sh mk/check_backend_symbols.sh nm $(CORE_OBJ_f32) $(CORE_OBJ_q16)
	$(Q)rm -f $@ && ar rcs $@ $(filter %.o,$^)

# ---- drive application, protocol, ports ----
# the host drive carries both protocols: the CANopen stack (mk/canopen.mk
# builds the library) and the store
CANOPEN_OBJ := $(patsubst %.c,$(OUT)/canopen/%.o,$(CANOPEN_SRC)) \
               $(patsubst %.c,$(OUT)/proto/%.o,$(CANOPEN_GEN_SRC))
CANOPEN_LIB := $(OUT)/libhaac_canopen.a
APP_OBJ := $(patsubst %.c,$(OUT)/app/%.o,$(APP_SRC) $(APP_CANOPEN_SRC))
PROTO_OBJ := $(patsubst %.c,$(OUT)/proto/%.o,$(PROTO_SRC))
HAL_MEM_OBJ := $(OUT)/port/sil/hal_mem.o
SIL_OBJ := $(OUT)/port/sil/sil.o $(HAL_MEM_OBJ)
LINUX_SRC := main.c can_socketcan.c tick_timerfd.c accel_can.c wdg_alarm.c power_flag.c nvm_file.c slot_file.c
LINUX_OBJ := $(patsubst %.c,$(OUT)/port/linux/%.o,$(LINUX_SRC))
SIL_LIB := $(OUT)/libhaac_sil.so
SIL_LDFLAGS ?=
DRIVE_BIN := $(OUT)/haac-drive

$(OUT)/app/%.o: firmware/app/%.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC      $@")
	$(Q)$(CC) $(HOST_CFLAGS) $(FW_INC) -c $< -o $@

$(OUT)/proto/%.o: firmware/proto/%.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC      $@")
	$(Q)$(CC) $(HOST_CFLAGS) $(FW_INC) -c $< -o $@

$(OUT)/port/%.o: firmware/port/%.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC      $@")
	$(Q)$(CC) $(HOST_CFLAGS) $(FW_INC) -D_DEFAULT_SOURCE -c $< -o $@

# the drive as a library for the simulator (ctypes), both backends inside
# (with the Linux port's NVM on a file for the store); -z defs: a symbol
# the library needs and does not have is a link error here, not an
# "undefined symbol" when Python loads it
$(OUT)/port/sil/sil.o: FW_INC += -Ifirmware/port/linux
$(SIL_LIB): $(SIL_OBJ) $(APP_OBJ) $(PROTO_OBJ) $(OUT)/port/linux/nvm_file.o $(CANOPEN_LIB) $(CORE_LIB)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) -shared -Wl,-Bsymbolic -Wl,-z,defs $(SIL_LDFLAGS) -o $@ $(SIL_OBJ) $(APP_OBJ) $(PROTO_OBJ) \
		$(OUT)/port/linux/nvm_file.o $(CANOPEN_LIB) $(CORE_LIB) $(HOST_LDLIBS)

# the drive as a Linux process on SocketCAN
# (with the update: firmware/app/update.c and the boot library, mk/update.mk)
$(DRIVE_BIN): $(LINUX_OBJ) $(APP_OBJ) $(OUT)/app/update.o $(PROTO_OBJ) $(CANOPEN_LIB) $(BOOT_LIB) $(CORE_LIB)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) -o $@ $(LINUX_OBJ) $(APP_OBJ) $(OUT)/app/update.o $(PROTO_OBJ) $(CANOPEN_LIB) $(BOOT_LIB) $(CORE_LIB) \
		$(HOST_LDLIBS)

# ---- C unit tests (cmocka) ----
# Per-backend tests are built twice (test_x_f32, test_x_q16); neutral tests once.
UNIT_DIR := tests/unit
UNIT_BACKEND := test_num test_model test_ctrl test_traj
UNIT_NEUTRAL := test_params test_fixed_vs_float test_excite test_sampler test_trace
UNIT_BINS := $(foreach t,$(UNIT_BACKEND),$(OUT)/tests/$(t)_f32 $(OUT)/tests/$(t)_q16) \
             $(foreach t,$(UNIT_NEUTRAL),$(OUT)/tests/$(t))
UNIT_CFLAGS := $(HOST_CFLAGS) -Wno-double-promotion -I$(UNIT_DIR)

$(OUT)/tests/%_f32: $(UNIT_DIR)/%.c $(UNIT_DIR)/test_support.h $(CORE_LIB)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  TEST    $@")
	$(Q)$(CC) $(UNIT_CFLAGS) $(FW_INC) -DHAAC_NUM_FIXED=0 $< $(CORE_LIB) -lcmocka $(HOST_LDLIBS) -o $@

$(OUT)/tests/%_q16: $(UNIT_DIR)/%.c $(UNIT_DIR)/test_support.h $(CORE_LIB)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  TEST    $@")
	$(Q)$(CC) $(UNIT_CFLAGS) $(FW_INC) -DHAAC_NUM_FIXED=1 $< $(CORE_LIB) -lcmocka $(HOST_LDLIBS) -o $@

$(OUT)/tests/%: $(UNIT_DIR)/%.c $(UNIT_DIR)/test_support.h $(CORE_LIB) $(APP_OBJ)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  TEST    $@")
	$(Q)$(CC) $(UNIT_CFLAGS) $(FW_INC) $< $(CORE_LIB) $(OUT)/app/sampler.o $(OUT)/app/trace.o -lcmocka $(HOST_LDLIBS) -o $@

.PHONY: host-all unit
host-all: $(CORE_LIB) $(UNIT_BINS) $(SIL_LIB) $(DRIVE_BIN)

unit: $(UNIT_BINS)
	$(Q)bash mk/run-unit.sh "$(CCNAME)" $(UNIT_BINS)

-include $(shell find $(OUT) -name '*.d' 2>/dev/null)

# ---- host package tests (pytest) and the paper reproduction ----
PYTEST := .venv/bin/python -m pytest -q -p no:cacheprovider
.PHONY: host-test paper results
# the host tests in parallel, a file per worker (pytest-xdist): HOST_TEST_WORKERS=0 runs them in one process
HOST_TEST_WORKERS ?= $(shell nproc)
XDIST = $(if $(filter 0,$(HOST_TEST_WORKERS)),,-n $(HOST_TEST_WORKERS) --dist loadfile)
host-test: $(SIL_LIB) mypy
	$(Q)$(PYTEST) $(XDIST) tests/host
	$(Q)$(PYTEST) $(XDIST) tests/conformance

# the CANopen conformance suite (tests/conformance) on its targets (CONF_TARGETS): sil the in-process
# drive on python-can's virtual bus, vcan the Linux drive over vcan (hil/run-with-vcan: a QEMU guest
# where the kernel has no vcan, 5-15 s a drive boot under TCG: all cases, an hour); the results of the
# targets not run (make hil's vcan cases) are kept; merged into build/conformance/results.json,
# docs/conformance.md generated from it; fails if a case failed. make conformance CONF_TARGETS=sil
CONF_DIR := $(BUILD)/conformance
CONF_TARGETS ?= sil vcan
.PHONY: conformance
conformance: $(SIL_LIB) $(DRIVE_BIN)
	$(Q)mkdir -p $(CONF_DIR) && for t in $(CONF_TARGETS); do rm -f $(CONF_DIR)/results-$$t.json; done
	$(Q)st=0; \
	if echo " $(CONF_TARGETS) " | grep -q " sil "; then \
	    HAAC_CONFORMANCE_OUT=$(abspath $(CONF_DIR))/results-sil.json $(PYTEST) $(XDIST) tests/conformance || st=1; fi; \
	if echo " $(CONF_TARGETS) " | grep -q " vcan "; then $(call GUEST_PYC,tests/conformance); \
	    hil/run-with-vcan --timeout 3600 -- env HAAC_CONFORMANCE_TARGET=vcan HAAC_CONFORMANCE_FULL=1 \
	    HAAC_CONFORMANCE_OUT=$(abspath $(CONF_DIR))/results-vcan.json $(PYTEST) tests/conformance || st=1; fi; \
	$(VENV_PY) mk/conformance_report.py --dir $(CONF_DIR) --json $(CONF_DIR)/results.json \
	    --docs docs/conformance.md || st=1; \
	exit $$st

# static types (host/pyproject.toml [tool.mypy]): strict on haac.drive, haac.proto and the links, the
# default level on the rest of the package
.PHONY: mypy
mypy:
	$(Q)cd host && ../.venv/bin/python -m mypy --cache-dir ../$(BUILD)/mypy-cache

# bytecode made on the host before a guest boots, where the checkout is read-only (docs/testing.md "Time")
GUEST_PYC = $(VENV_PY) -m compileall -q host/haac tests/guest_stalls.py && env -u PYTHONDONTWRITEBYTECODE $(PYTEST) --collect-only $(1) >/dev/null 2>&1 || true

# HIL suite where vcan exists: natively in a network namespace of our own, or
# in a QEMU guest with Debian's kernel (hil/run-with-vcan, docs/hil-vm.md)
# then, in a guest boot of its own, the conformance suite's cases marked guest on the vcan target (a
# pytest session of their own: both directories have a conftest module the tests import by name; the
# results in build/conformance/results-vcan.json, which make conformance CONF_TARGETS=sil merges)
# HIL_CONFORMANCE=1 (the default): also those conformance cases (136, 2-4 min under TCG); 0 leaves them out
# Each session: a time limit per test (HIL_TEST_TIMEOUT_S, pytest-timeout: a hung test fails alone, with
# its stack) and one for the guest (HIL_TIMEOUT_S, CONF_GUEST_TIMEOUT_S); the slowest tests are listed, and
# how late the pytest process ran at worst (tests/guest_stalls.py).
HIL_CONFORMANCE ?= 1
HIL_TEST_TIMEOUT_S ?= 600
HIL_TIMEOUT_S ?= 2700
CONF_GUEST_TIMEOUT_S ?= 1500
GUEST_PYTEST = env PYTHONPATH=tests $(PYTEST) -p guest_stalls --timeout $(HIL_TEST_TIMEOUT_S) --durations 12
.PHONY: hil
hil: $(SIL_LIB) $(DRIVE_BIN) sanitize-drive
	$(Q)mkdir -p $(CONF_DIR)
	$(Q)$(call GUEST_PYC,tests/hil tests/conformance)
	$(Q)st=0; hil/run-with-vcan --timeout $(HIL_TIMEOUT_S) -- $(GUEST_PYTEST) tests/hil || st=1; \
	if [ "$(HIL_CONFORMANCE)" = 1 ]; then hil/run-with-vcan --timeout $(CONF_GUEST_TIMEOUT_S) -- \
	    env HAAC_CONFORMANCE_TARGET=vcan HAAC_CONFORMANCE_OUT=$(abspath $(CONF_DIR))/results-vcan.json \
	    $(GUEST_PYTEST) tests/conformance || st=1; fi; \
	exit $$st

paper: $(SIL_LIB)
	$(Q).venv/bin/haac paper --out out/paper

# regenerate docs/results.md (tables only) from a fresh reproduction
results: $(SIL_LIB)
	$(Q).venv/bin/haac paper --out out/paper --docs docs/results.md --quiet

# the section IV part of docs/results.md: calibration, ensemble, sensitivity (~15 min)
.PHONY: rig-results
rig-results: $(SIL_LIB)
	$(Q)nice -n 10 .venv/bin/haac rig calibrate --ensemble --sensitivity --check --out out/rig/calibration-full \
	    --docs docs/results.md

# the fault-injection table of docs/fault-injection.md, from a HIL run
.PHONY: fault-table
fault-table: $(SIL_LIB) $(DRIVE_BIN)
	$(Q)$(call GUEST_PYC,tests/hil/test_faults.py)
	$(Q)HAAC_FAULT_TABLE=$(abspath $(BUILD))/hil-faults.md hil/run-with-vcan --timeout 2400 -- \
	    $(PYTEST) tests/hil/test_faults.py
	$(Q){ echo "# HIL fault injection"; echo; \
	  echo "Generated by \`make fault-table\` (tests/hil/test_faults.py over vcan, lockstep, the firmware"; \
	  echo "process and python-can; scenarios in host/haac/sim/faults.py); do not edit by hand."; echo; \
	  echo "Watchdog rule: FAULT(CommTimeout) when 10 control periods pass without a complete, valid, new"; \
	  echo "sensor set, counted by the drive's timer and, in sensor sync, by the sequence numbers (a set"; \
	  echo "arriving more than 10 numbers after the last one). Sets lost below that are tolerated: the"; \
	  echo "step is skipped, the trajectory time follows the sequence numbers."; echo; \
	  cat build/hil-faults.md; } > docs/fault-injection.md
	@echo "wrote docs/fault-injection.md"

# the vcan runner's own checks (boots the guest five times, ~90 s)
.PHONY: hil-selftest
hil-selftest:
	$(Q)bash hil/vm/selftest.sh

# start-up time of the haac command (`haac --help`, target < 0.3 s): prints numbers
.PHONY: bench-startup
bench-startup:
	$(Q).venv/bin/python mk/bench_startup.py
