# The port bench (tests/port, docs/port-bench.md): the stm32f4 port's own
# sources, the drive application and the control core compiled for the PC
# against register-level models of the MCU's peripherals, one build per chip
# (STM32F405 with the float core, STM32F205 with Q16.16), plus the fault
# scenario on the emulated MCU (QEMU).
#
#   make port-test   both benches, the stack-overflow scenario under QEMU and
#                    the receive ring's barriers and the fault entry's order
#                    in the images' machine code;
#                    writes $(BUILD)/port/scenarios.json
#   make port-doc    the results table of docs/port-bench.md from it
#
# The firmware objects are linked into one relocatable object (tests/port/fw.ld)
# whose .data/.bss the modelled resets re-initialise (startup.c's __data_start
# etc. renamed fw_*, the C library has its own __data_start); main becomes fw_main
# (the test program has its own), config.c's port_config_load becomes
# board_config_load (the bench supplies the configuration source).

PORT_OUT := $(BUILD)/port
PORT_DIR := tests/port
PORT_FW_SRC := $(filter-out fault_entry.c,$(notdir $(wildcard $(STM32_DIR)/*.c)))
PORT_BENCH_SRC := bench.c models.c model_rcc.c model_flash.c model_gpio.c model_usart.c model_tim.c \
                  model_exti.c model_spi_adxl.c model_iwdg.c model_bxcan.c canbus.c nodes.c bench_config.c \
                  test_port.c
PORT_FW_CFLAGS := $(filter-out -fPIC,$(FW_CFLAGS)) -fno-pie -DHAAC_PORT_BENCH=1 -Dmain=fw_main
PORT_BENCH_CFLAGS := -std=c99 -D_GNU_SOURCE -Wall -Wextra -Werror -Wno-unused-parameter -O2 -g -fno-pie -MMD -MP \
                     $(FW_INC) -I$(STM32_DIR) -I$(STM32_DRV_DIR) -I$(PORT_DIR) -I$(UNIT_DIR) -Ifirmware/canopen
PORT_CHIPS := f405 f205
f405_PORT_CHIP := 405
f405_PORT_FIXED := 0
f405_PORT_BACKEND := f32
f205_PORT_CHIP := 205
f205_PORT_FIXED := 1
f205_PORT_BACKEND := q16

define PORT_RULES
$(1)_POUT := $(PORT_OUT)/$(1)
# the bench runs the DBC protocol's drive (HAAC_CANOPEN=0: the stack is not in its objects)
$(1)_PDEFS := -DSTM32_CHIP=$$($(1)_PORT_CHIP) -DHAAC_NUM_FIXED=$$($(1)_PORT_FIXED) -DHAAC_CANOPEN=0
$(1)_FW_OBJ := $$(patsubst %.c,$$($(1)_POUT)/fw/core/%.o,$(filter-out ctrl_backend_find.c,$(CORE_NEUTRAL))) \
    $$(patsubst %.c,$$($(1)_POUT)/fw/core/%_$$($(1)_PORT_BACKEND).o,$(CORE_BACKEND) $$(CORE_NUM_$$($(1)_PORT_BACKEND))) \
    $$(patsubst %.c,$$($(1)_POUT)/fw/app/%.o,$(APP_SRC)) \
    $$(patsubst %.c,$$($(1)_POUT)/fw/proto/%.o,$(PROTO_SRC)) \
    $$(patsubst %.c,$$($(1)_POUT)/fw/port/%.o,$(PORT_FW_SRC)) \
    $$(patsubst %.c,$$($(1)_POUT)/fw/drivers/%.o,$(STM32_DRV_SRC))
$(1)_BENCH_OBJ := $$(patsubst %.c,$$($(1)_POUT)/bench/%.o,$(PORT_BENCH_SRC))

$$($(1)_POUT)/fw/core/%_$$($(1)_PORT_BACKEND).o: $(CORE_DIR)/%.c
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC bench $$@")
	$$(Q)$$(CC) $$(PORT_FW_CFLAGS) $$(FW_INC) $$($(1)_PDEFS) -c $$< -o $$@
$$($(1)_POUT)/fw/core/%.o: $(CORE_DIR)/%.c
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC bench $$@")
	$$(Q)$$(CC) $$(PORT_FW_CFLAGS) $$(FW_INC) $$($(1)_PDEFS) -c $$< -o $$@
$$($(1)_POUT)/fw/app/%.o: firmware/app/%.c
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC bench $$@")
	$$(Q)$$(CC) $$(PORT_FW_CFLAGS) $$(FW_INC) $$($(1)_PDEFS) -c $$< -o $$@
$$($(1)_POUT)/fw/proto/%.o: firmware/proto/%.c
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC bench $$@")
	$$(Q)$$(CC) $$(PORT_FW_CFLAGS) $$(FW_INC) $$($(1)_PDEFS) -c $$< -o $$@
$$($(1)_POUT)/fw/port/%.o: $(STM32_DIR)/%.c
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC bench $$@")
	$$(Q)$$(CC) $$(PORT_FW_CFLAGS) $$(FW_INC) -I$(STM32_DIR) -I$(STM32_DRV_DIR) $$($(1)_PDEFS) \
		$$(if $$(filter main.c,$$(<F)),-Wno-missing-prototypes) \
		$$(if $$(filter config.c,$$(<F)),-Dport_config_load=board_config_load) -c $$< -o $$@
$$($(1)_POUT)/fw/drivers/%.o: $(STM32_DRV_DIR)/%.c
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC bench $$@")
	$$(Q)$$(CC) $$(PORT_FW_CFLAGS) $$(FW_INC) -I$(STM32_DIR) -I$(STM32_DRV_DIR) $$($(1)_PDEFS) -c $$< -o $$@
$$($(1)_POUT)/fw.o: $$($(1)_FW_OBJ) $(PORT_DIR)/fw.ld
	@$$(if $$(Q),echo "  LD -r bench $$@")
	$$(Q)ld -r -T $(PORT_DIR)/fw.ld -o $$@.r $$($(1)_FW_OBJ)
	$$(Q)objcopy $$(foreach s,data_start data_end bss_start bss_end data_load,--redefine-sym __$$(s)=fw_$$(s)) $$@.r $$@
	$$(Q)rm -f $$@.r
$$($(1)_POUT)/bench/%.o: $(PORT_DIR)/%.c
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC bench $$@")
	$$(Q)$$(CC) $$(PORT_BENCH_CFLAGS) $$($(1)_PDEFS) -c $$< -o $$@
# the store and the dictionary (host objects) for the power-cut scenario on flash_nvm.c
$$($(1)_POUT)/test_port: $$($(1)_BENCH_OBJ) $$($(1)_POUT)/fw.o $(STORE_OBJ) $(CANOPEN_LIB)
	@$$(if $$(Q),echo "  LD bench $$@")
	$$(Q)$$(CC) -no-pie -o $$@ $$($(1)_BENCH_OBJ) $$($(1)_POUT)/fw.o $(STORE_OBJ) $(CANOPEN_LIB) \
		-Wl,--defsym=fw_data_load=bench_data_load -lcmocka -lm
endef
$(foreach c,$(PORT_CHIPS),$(eval $(call PORT_RULES,$(c))))

.PHONY: port-bench port-test
port-bench: $(foreach c,$(PORT_CHIPS),$(PORT_OUT)/$(c)/test_port)

PORT_BARRIER_OBJ := $(BUILD)/stm32f4/port/can_bxcan.o $(BUILD)/cortex-m3-fixed/port/can_bxcan.o
PORT_ENTRY_OBJ := $(BUILD)/stm32f4/port/fault_entry.o $(BUILD)/cortex-m3-fixed/port/fault_entry.o

port-test: port-bench $(PORT_BARRIER_OBJ) $(PORT_ENTRY_OBJ)
	$(Q)bash mk/run-port-test.sh $(PORT_OUT) $(foreach c,$(PORT_CHIPS),$(c)=$(PORT_OUT)/$(c)/test_port) \
		"stm32f4-qemu=bash mk/port-qemu-overflow.sh $(QEMU_ARM) $(PORT_QEMU_OUT)/haac-drive-overflow.elf" \
		"images=$(PYTHON3) $(PORT_DIR)/check_barriers.py --objdump $(TCROSS)objdump \
		stm32f4=$(BUILD)/stm32f4/port/can_bxcan.o cortex-m3-fixed=$(BUILD)/cortex-m3-fixed/port/can_bxcan.o" \
		"fault-entry=$(PYTHON3) $(PORT_DIR)/check_fault_entry.py --objdump $(TCROSS)objdump \
		stm32f4=$(BUILD)/stm32f4/port/fault_entry.o cortex-m3-fixed=$(BUILD)/cortex-m3-fixed/port/fault_entry.o"

-include $(shell find $(PORT_OUT) -name '*.d' 2>/dev/null)

# ---- the stack-overflow scenario on the emulated MCU ----
# The stm32f4 image with tests/port/qemu_overflow.c for config.c, booted on
# QEMU's netduinoplus2 (mk/port-qemu-overflow.sh).
PORT_QEMU_OUT := $(PORT_OUT)/qemu-overflow
PORT_QEMU_IMG_OBJ := $(filter-out %/port/config.o,$(stm32f4_IMG_OBJ)) $(PORT_QEMU_OUT)/qemu_overflow.o

$(PORT_QEMU_OUT)/qemu_overflow.o: $(PORT_DIR)/qemu_overflow.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC stm32f4  $@")
	$(Q)$(stm32f4_CC) $(TGT_CFLAGS) -Wno-infinite-recursion $(FW_INC) -I$(STM32_DIR) -DHAAC_NUM_FIXED=0 \
		-DSTM32_CHIP=405 -c $< -o $@
$(PORT_QEMU_OUT)/haac-drive-overflow.elf: $(PORT_QEMU_IMG_OBJ) $(STM32_DIR)/stm32f4.ld
	@$(if $(Q),echo "  LD stm32f4  $@")
	$(Q)$(stm32f4_CC) $(TGT_LDFLAGS) --specs=nano.specs -T$(STM32_DIR)/stm32f4.ld $(PORT_QEMU_IMG_OBJ) \
		-Wl,--start-group -lc -lgcc -Wl,--end-group -o $@

port-test: $(PORT_QEMU_OUT)/haac-drive-overflow.elf

# the results table of docs/port-bench.md from the last port-test
.PHONY: port-doc
port-doc:
	$(Q)$(PYTHON3) $(PORT_DIR)/scenario_table.py $(PORT_OUT)/scenarios.json docs/port-bench.md
