# The port bench (tests/port, docs/port-bench.md): a target's port sources
# (port/cortex-m, its drivers, its board), the drive application and the
# control core compiled for the PC against register-level models of the MCU's
# peripherals, one build per target whose file names a PORT_BENCH (f405:
# stm32f405-f32, f205: stm32f205-q16), plus the fault scenarios on the emulated
# MCU (QEMU).
#
#   make port-test   both benches, the stack-overflow and the post-mortem
#                    after a HardFault scenarios under QEMU and
#                    the receive ring's barriers and the fault entry's order
#                    in the images' machine code;
#                    writes $(BUILD)/port/scenarios.json
#   make port-doc    the results table of docs/port-bench.md from it
#   PORT_CUT_STRIDE  update-power-cut-every-operation cuts the power at every
#                    operation of the erase, install and first boot and at
#                    every n-th data word (1: every one of the ~27,000 of the
#                    update, about a minute a bench); PORT_CUT_JOBS forked
#                    cuts at once (2)
#
# The firmware objects are linked into one relocatable object (tests/port/fw.ld)
# whose .data/.bss the modelled resets re-initialise (startup.c's __data_start
# etc. renamed fw_*, the C library has its own __data_start); main becomes fw_main
# (the test program has its own), config.c's port_config_load becomes
# board_config_load (the bench supplies the configuration source); the
# Cortex-M fault entry stub (assembly) is left out.

PORT_OUT := $(BUILD)/port
PORT_DIR := tests/port
PORT_BENCH_SRC := bench.c models.c model_rcc.c model_flash.c model_gpio.c model_usart.c model_tim.c \
                  model_exti.c model_spi_adxl.c model_iwdg.c model_bxcan.c canbus.c nodes.c bench_config.c \
                  test_port.c
PORT_FW_CFLAGS := $(filter-out -fPIC,$(FW_CFLAGS)) -fno-pie -DHAAC_PORT_BENCH=1 -Dmain=fw_main
PORT_BENCH_CFLAGS := -std=c99 -D_GNU_SOURCE -Wall -Wextra -Werror -Wno-unused-parameter -O2 -g -fno-pie -MMD -MP \
                     $(FW_INC) -I$(PORT_DIR) -I$(UNIT_DIR) -Ifirmware/canopen
# bench name -> target (the target file's PORT_BENCH)
PORT_TARGETS := $(foreach t,$(TARGETS),$(if $(filter-out none,$($(t)_PORT_BENCH)),$(t)))
PORT_CHIPS := $(foreach t,$(PORT_TARGETS),$($(t)_PORT_BENCH))
$(foreach t,$(PORT_TARGETS),$(eval $($(t)_PORT_BENCH)_PORT_TARGET := $(t)))
# the CANopen benches (<bench>-canopen): every benched target with CANOPEN := 1, its
# image built with the stack and the store (HAAC_CANOPEN=1), for the CANopen rows
PORT_CO_TARGETS := $(foreach t,$(PORT_TARGETS),$(if $(filter 1,$($(t)_CANOPEN)),$(t)))
$(foreach t,$(PORT_CO_TARGETS),$(eval $($(t)_PORT_BENCH)-canopen_PORT_TARGET := $(t)) \
    $(eval $($(t)_PORT_BENCH)-canopen_PORT_CANOPEN := 1))
PORT_CHIPS += $(foreach t,$(PORT_CO_TARGETS),$($(t)_PORT_BENCH)-canopen)

define PORT_RULES
$(1)_POUT := $(PORT_OUT)/$(1)
$(1)_PT := $$($(1)_PORT_TARGET)
$(1)_PORT_BACKEND := $$($$($(1)_PT)_BACKEND)
# the bench runs the DBC protocol's drive (HAAC_CANOPEN=0: the stack is not in its
# objects), the CANopen bench the image with the stack
$(1)_PCO := $$(if $$($(1)_PORT_CANOPEN),1,0)
$(1)_PDEFS := $$(filter-out -DHAAC_CANOPEN=%,$$($$($(1)_PT)_DEFS)) -DHAAC_CANOPEN=$$($(1)_PCO)
$(1)_PINC := $$(call port_inc,$$($(1)_PT))
$(1)_FW_OBJ := $$(patsubst %.c,$$($(1)_POUT)/fw/core/%.o,$(filter-out ctrl_backend_find.c,$(CORE_NEUTRAL))) \
    $$(patsubst %.c,$$($(1)_POUT)/fw/core/%_$$($(1)_PORT_BACKEND).o,$(CORE_BACKEND) $$(CORE_NUM_$$($(1)_PORT_BACKEND))) \
    $$(patsubst %.c,$$($(1)_POUT)/fw/app/%.o,$(APP_SRC) $(UPDATE_SRC)) \
    $$(patsubst %.c,$$($(1)_POUT)/fw/boot/%.o,$(BOOT_SRC) sha256_pkg.c image_key.c) \
    $$(patsubst %.c,$$($(1)_POUT)/fw/ed25519/%.o,$(ED25519_SRC)) \
    $$(patsubst %.c,$$($(1)_POUT)/fw/proto/%.o,$(PROTO_SRC)) \
    $$(patsubst %.c,$$($(1)_POUT)/fw/cortex-m/%.o,$(filter-out fault_entry.c,$(CORTEXM_SRC))) \
    $$(patsubst %,$$($(1)_POUT)/fw/drivers/%.o,$$($$($(1)_PT)_DRIVERS)) \
    $$(patsubst %.c,$$($(1)_POUT)/fw/board/%.o,$$(call board_src,$$($(1)_PT))) \
    $$(if $$(filter 1,$$($(1)_PCO)),$$(patsubst %.c,$$($(1)_POUT)/fw/app/%.o,$(APP_CANOPEN_SRC)) \
        $$(patsubst %.c,$$($(1)_POUT)/fw/canopen/%.o,$(CANOPEN_SRC)) \
        $$(patsubst %.c,$$($(1)_POUT)/fw/proto/%.o,$(CANOPEN_GEN_SRC)))
# the DBC benches take the store and the dictionary as host objects (the power-cut row)
$(1)_HOST_CO := $$(if $$(filter 1,$$($(1)_PCO)),,$(STORE_OBJ) $(CANOPEN_LIB))
$(1)_BENCH_OBJ := $$(patsubst %.c,$$($(1)_POUT)/bench/%.o,$(PORT_BENCH_SRC))

$$($(1)_POUT)/fw/core/%_$$($(1)_PORT_BACKEND).o: $(CORE_DIR)/%.c
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC bench $$@")
	$$(Q)$$(CC) $$(PORT_FW_CFLAGS) $$(FW_INC) $$($(1)_PDEFS) -c $$< -o $$@
$$($(1)_POUT)/fw/core/%.o: $(CORE_DIR)/%.c $$($$($(1)_PT)_MKFILE)
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC bench $$@")
	$$(Q)$$(CC) $$(PORT_FW_CFLAGS) $$(FW_INC) $$($(1)_PDEFS) -c $$< -o $$@
$$($(1)_POUT)/fw/app/%.o: firmware/app/%.c $$($$($(1)_PT)_MKFILE)
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC bench $$@")
	$$(Q)$$(CC) $$(PORT_FW_CFLAGS) $$(FW_INC) $$($(1)_PDEFS) -c $$< -o $$@
$(call PORT_UPDATE_RULES,$(1))
$$($(1)_POUT)/fw/canopen/%.o: $(CANOPEN_DIR)/%.c $$($$($(1)_PT)_MKFILE)
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC bench $$@")
	$$(Q)$$(CC) $$(PORT_FW_CFLAGS) $$(FW_INC) $$($(1)_PDEFS) -c $$< -o $$@
$$($(1)_POUT)/fw/proto/%.o: firmware/proto/%.c $$($$($(1)_PT)_MKFILE)
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC bench $$@")
	$$(Q)$$(CC) $$(PORT_FW_CFLAGS) $$(FW_INC) $$($(1)_PDEFS) -c $$< -o $$@
$$($(1)_POUT)/fw/cortex-m/%.o: $(CORTEXM_DIR)/%.c $$($$($(1)_PT)_MKFILE)
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC bench $$@")
	$$(Q)$$(CC) $$(PORT_FW_CFLAGS) $$(FW_INC) $$($(1)_PINC) $$($(1)_PDEFS) -c $$< -o $$@
$$($(1)_POUT)/fw/drivers/%.o: $(DRIVERS_DIR)/%.c $$($$($(1)_PT)_MKFILE)
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC bench $$@")
	$$(Q)$$(CC) $$(PORT_FW_CFLAGS) $$(FW_INC) $$($(1)_PINC) $$($(1)_PDEFS) -c $$< -o $$@
$$($(1)_POUT)/fw/board/%.o: $$(call board_dir,$$($(1)_PT))/%.c $$($$($(1)_PT)_MKFILE)
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC bench $$@")
	$$(Q)$$(CC) $$(PORT_FW_CFLAGS) $$(FW_INC) $$($(1)_PINC) $$($(1)_PDEFS) \
		$$(if $$(filter main.c,$$(<F)),-Wno-missing-prototypes) \
		$$(if $$(filter config.c,$$(<F)),-Dport_config_load=board_config_load) -c $$< -o $$@
$$($(1)_POUT)/fw/board/%.o: $(BOARD_COMMON_DIR)/%.c $$($$($(1)_PT)_MKFILE)
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC bench $$@")
	$$(Q)$$(CC) $$(PORT_FW_CFLAGS) $$(FW_INC) $$($(1)_PINC) $$($(1)_PDEFS) \
		$$(if $$(filter main.c,$$(<F)),-Wno-missing-prototypes) \
		$$(if $$(filter config.c,$$(<F)),-Dport_config_load=board_config_load) -c $$< -o $$@
$$($(1)_POUT)/fw.o: $$($(1)_FW_OBJ) $(PORT_DIR)/fw.ld
	@$$(if $$(Q),echo "  LD -r bench $$@")
	$$(Q)ld -r -T $(PORT_DIR)/fw.ld -o $$@.r $$($(1)_FW_OBJ)
	$$(Q)objcopy $$(foreach s,data_start data_end bss_start bss_end data_load,--redefine-sym __$$(s)=fw_$$(s)) $$@.r $$@
	$$(Q)rm -f $$@.r
$$($(1)_POUT)/bench/%.o: $(PORT_DIR)/%.c $$($$($(1)_PT)_MKFILE)
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC bench $$@")
	$$(Q)$$(CC) $$(PORT_BENCH_CFLAGS) $$($(1)_PINC) $$($(1)_PDEFS) -c $$< -o $$@
# the store and the dictionary (host objects) for the power-cut scenario on flash_nvm.c
$$($(1)_POUT)/test_port: $$($(1)_BENCH_OBJ) $$($(1)_POUT)/fw.o $$($(1)_HOST_CO)
	@$$(if $$(Q),echo "  LD bench $$@")
	$$(Q)$$(CC) -no-pie -o $$@ $$($(1)_BENCH_OBJ) $$($(1)_POUT)/fw.o $$($(1)_HOST_CO) \
		-Wl,--defsym=fw_data_load=bench_data_load -lcmocka -lm
endef
$(foreach c,$(PORT_CHIPS),$(eval $(call PORT_RULES,$(c))))

.PHONY: port-bench port-test
port-bench: $(foreach c,$(PORT_CHIPS),$(PORT_OUT)/$(c)/test_port)

# the machine-code checks run on the image objects: the bxCAN receive ring of
# every target that links it, the fault entry of every target
PORT_BXCAN_TARGETS := $(foreach t,$(TARGETS),$(if $(filter stm32/bxcan,$($(t)_DRIVERS)),$(t)))
PORT_BARRIER_OBJ := $(foreach t,$(PORT_BXCAN_TARGETS),$(BUILD)/$(t)/drivers/stm32/bxcan.o)
PORT_ENTRY_OBJ := $(foreach t,$(TARGETS),$(BUILD)/$(t)/cortex-m/fault_entry.o)
# the overflow scenario boots the first benched target's image on a machine
# that models its very chip (BOOT_MACHINE_EXACT)
PORT_QEMU_TARGET := $(firstword $(foreach t,$(PORT_TARGETS),$(if $(filter 1,$($(t)_BOOT_MACHINE_EXACT)),$(t))))

PORT_CUT_STRIDE ?= 1
PORT_CUT_JOBS ?= 2

port-test: port-bench $(PORT_BARRIER_OBJ) $(PORT_ENTRY_OBJ)
	$(Q)PORT_CUT_STRIDE=$(PORT_CUT_STRIDE) PORT_CUT_JOBS=$(PORT_CUT_JOBS) bash mk/run-port-test.sh $(PORT_OUT) $(foreach c,$(PORT_CHIPS),$(c)=$(PORT_OUT)/$(c)/test_port) \
		"$(PORT_QEMU_TARGET)-qemu=bash mk/port-qemu-overflow.sh $(QEMU_ARM) $(PORT_QEMU_TARGET) $(PORT_QEMU_OUT)/haac-drive-overflow.elf" \
		$(foreach t,$(PORT_HF_TARGETS),"$(t)-qemu-pm=$(PYTHON3) $(PORT_DIR)/run_qemu_hardfault.py --qemu $(QEMU_ARM) \
		--nm $(TCROSS)nm $(t) $(PORT_HF_OUT)/$(t)/haac-drive-hardfault.elf") \
		"images=$(PYTHON3) $(PORT_DIR)/check_barriers.py --objdump $(TCROSS)objdump \
		$(foreach t,$(PORT_BXCAN_TARGETS),$(t)=$(BUILD)/$(t)/drivers/stm32/bxcan.o)" \
		"fault-entry=$(PYTHON3) $(PORT_DIR)/check_fault_entry.py --objdump $(TCROSS)objdump \
		$(foreach t,$(TARGETS),$(t)=$(BUILD)/$(t)/cortex-m/fault_entry.o)"

-include $(shell find $(PORT_OUT) -name '*.d' 2>/dev/null)

# ---- the stack-overflow scenario on the emulated MCU ----
# The image of PORT_QEMU_TARGET (stm32f405-f32) with tests/port/qemu_overflow.c
# for config.c, booted on its BOOT_MACHINE (mk/port-qemu-overflow.sh).
PORT_QEMU_OUT := $(PORT_OUT)/qemu-overflow
PT_Q := $(PORT_QEMU_TARGET)
PORT_QEMU_IMG_OBJ := $(filter-out %/board/config.o,$($(PT_Q)_IMG_OBJ)) $(PORT_QEMU_OUT)/qemu_overflow.o

$(PORT_QEMU_OUT)/qemu_overflow.o: $(PORT_DIR)/qemu_overflow.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC $(PT_Q)  $@")
	$(Q)$($(PT_Q)_CC) $(TGT_CFLAGS) -Wno-infinite-recursion $(FW_INC) $($(PT_Q)_PORT_INC) $($(PT_Q)_DEFS) \
		-c $< -o $@
$(PORT_QEMU_OUT)/haac-drive-overflow.elf: $(PORT_QEMU_IMG_OBJ) $(BUILD)/$(PT_Q)/ld/bare.ld
	@$(if $(Q),echo "  LD $(PT_Q)  $@")
	$(Q)$($(PT_Q)_CC) $(TGT_LDFLAGS) --specs=nano.specs -T$(BUILD)/$(PT_Q)/ld/bare.ld $(PORT_QEMU_IMG_OBJ) \
		-Wl,--start-group -lc -lgcc -Wl,--end-group -o $@

port-test: $(PORT_QEMU_OUT)/haac-drive-overflow.elf

# ---- the post-mortem record after a HardFault on the emulated MCU ----
# The image of each benched target whose boot machine models its chip, with
# tests/port/qemu_hardfault.c (an in-image host) for bxcan.c: control steps in
# RUN, then a HardFault in the send of the PORT_HF_PERIOD-th Torque frame
# (tests/port/run_qemu_hardfault.py). Test-only: no product image links it.
PORT_HF_OUT := $(PORT_OUT)/qemu-hardfault
PORT_HF_PERIOD ?= 48
PORT_HF_TARGETS := $(foreach t,$(PORT_TARGETS),$(if $(filter 1,$($(t)_BOOT_MACHINE_EXACT)),$(t)))

define PORT_HF_RULES
$(1)_HF_OBJ := $$(filter-out %/drivers/stm32/bxcan.o,$$($(1)_IMG_OBJ)) $(PORT_HF_OUT)/$(1)/qemu_hardfault.o
$(PORT_HF_OUT)/$(1)/qemu_hardfault.o: $(PORT_DIR)/qemu_hardfault.c $$($(1)_MKFILE) mk/port.mk
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC $(1)  $$@")
	$$(Q)$$($(1)_CC) $$(TGT_CFLAGS) $$(FW_INC) $$($(1)_PORT_INC) $$($(1)_DEFS) \
		-DQEMU_PM_FAULT_PERIOD=$$(PORT_HF_PERIOD)u -c $$< -o $$@
$(PORT_HF_OUT)/$(1)/haac-drive-hardfault.elf: $$($(1)_HF_OBJ) $(BUILD)/$(1)/ld/bare.ld
	@$$(if $$(Q),echo "  LD $(1)  $$@")
	$$(Q)$$($(1)_CC) $$(TGT_LDFLAGS) --specs=nano.specs -T$(BUILD)/$(1)/ld/bare.ld $$($(1)_HF_OBJ) \
		-Wl,--start-group -lc -lgcc -Wl,--end-group -o $$@
port-test: $(PORT_HF_OUT)/$(1)/haac-drive-hardfault.elf
endef
$(foreach t,$(PORT_HF_TARGETS),$(eval $(call PORT_HF_RULES,$(t))))
# the update scenarios send the signed image of each benched target (tests/port/test_port.c)
port-test: $(foreach t,$(PORT_TARGETS),$(BUILD)/$(t)/haac-drive.himg)

# the results table of docs/port-bench.md from the last port-test
.PHONY: port-doc
port-doc:
	$(Q)$(PYTHON3) $(PORT_DIR)/scenario_table.py $(PORT_OUT)/scenarios.json docs/port-bench.md
