# Cortex-M targets: the servo-drive images, their size and stack reports, the
# control-core unit tests on emulated Cortex-M3/M4, the boot smoke test and
# the instruction-count benchmark. Included by the top-level Makefile.
#
#   make TARGET=stm32f405-f32      drive image, STM32F405 (Cortex-M4F), float core
#   make TARGET=stm32f205-q16      drive image, STM32F205 (Cortex-M3), Q16.16 core
#                                  (or `make stm32f405-f32`; the old names stm32f4 and
#                                  cortex-m3-fixed still work)
#   make images                    every target's image (mk/targets/*.mk)
#   make size                      flash/RAM per target against the budgets
#   make stack                     worst-case stack per interrupt (control ISR <= 1 KiB)
#   make target-test               unit tests on each target's TEST_MACHINE (QEMU mps2-an386/385)
#   make target-boot               the images boot on their BOOT_MACHINE (netduinoplus2/netduino2)
#   make bench-target              instructions per control step (QEMU -icount, callgrind) and per
#                                  CANopen SYNC cycle (tests/bench/bench_sync.c),
#                                  writes docs/performance.md
#
# Output: $(BUILD)/<target>/ (image .elf/.bin/.map, objects with .su files,
# test and benchmark programs), $(BUILD)/cmocka-cross/ (cross-built cmocka).
# Variables: CROSS_COMPILE (arm-none-eabi- when empty), QEMU_ARM, V=1.

# The top-level Makefile sets CROSS_COMPILE ?= (empty) for the host build.
TCROSS := $(if $(strip $(CROSS_COMPILE)),$(CROSS_COMPILE),arm-none-eabi-)
TCC := $(TCROSS)gcc
TAR := $(TCROSS)ar
TOBJCOPY := $(TCROSS)objcopy
QEMU_ARM ?= qemu-system-arm
PYTHON3 ?= python3
CMOCKA_X := $(BUILD)/cmocka-cross
MPS2_DIR := firmware/port/mps2
BENCH_DIR := tests/bench
SIL_DIR := firmware/port/sil

# ---- per-target settings: mk/targets/<name>.mk (loaded by mk/targets.mk) ----
# The port's sources of target $(1): the Cortex-M core code, the drivers the
# target file lists, the board's folder over the boards' common folder
# (board_src etc., mk/targets.mk).
CORTEXM_DIR := firmware/port/cortex-m
DRIVERS_DIR := firmware/drivers
CORTEXM_SRC := $(notdir $(wildcard $(CORTEXM_DIR)/*.c))
port_inc = -I$(CORTEXM_DIR) $(addprefix -I$(DRIVERS_DIR)/,$(sort $(patsubst %/,%,$(filter-out ./,$(dir $($(1)_DRIVERS)))))) \
           -I$(call board_dir,$(1)) -I$(BOARD_COMMON_DIR)

# Sections per function/object so the linker drops what the image never
# calls; .su files for the stack report.
TGT_CFLAGS := $(FW_CFLAGS) -ffunction-sections -fdata-sections -fstack-usage -fno-common
TGT_LDFLAGS := -nostartfiles -Wl,--gc-sections -Wl,--no-warn-rwx-segments
TGT_TEST_CFLAGS := $(filter-out -Wdouble-promotion,$(TGT_CFLAGS)) -Wno-double-promotion \
                   -I$(UNIT_DIR) -I$(CMOCKA_X)/include -I$(MPS2_DIR)

# The drive application and its protocol code.
TGT_APP_SRC := $(strip $(APP_SRC))
TGT_PROTO_SRC := $(strip $(PROTO_SRC))

# The image's core: backend-neutral sources except the two-backend lookup
# (an image carries one backend), plus its own backend.
TGT_CORE_NEUTRAL := $(filter-out ctrl_backend_find.c,$(CORE_NEUTRAL))

TGT_UNIT_NEUTRAL := $(UNIT_NEUTRAL)

ifneq ($(TARGET),)
override TARGET := $(call target_of,$(TARGET))
ifeq ($(filter $(TARGET),$(TARGETS)),)
$(error TARGET must be one of: $(TARGETS) (or the old names $(TARGET_ALIASES)))
endif
.DEFAULT_GOAL := target-image
endif

.PHONY: images target-image size stack target-test target-boot bench-target target-help \
        cmocka-cross $(TARGETS) $(TARGET_ALIASES)

# an image is the drive linked for each slot, the bootloader and the signed .himg of both slots
# the image's main stack: the update's Ed25519 check takes 4.3 KiB of it (`make stack`, docs/mcu.md)
IMAGE_STACK_BYTES := 6656
target_files = $(addprefix $(BUILD)/$(1)/,haac-drive.elf haac-drive.bin haac-drive-b.elf haac-drive-b.bin \
               haac-boot.elf haac-drive.himg)
LD_DEFS_slot-a :=
LD_DEFS_slot-b := -DIMAGE_SLOT_B
LD_DEFS_boot := -DIMAGE_BOOTLOADER
LD_DEFS_bare := -DIMAGE_BARE
FIRMWARE_VERSION ?= $(shell sed -n 's/^__version__ = "\(.*\)"/\1/p' host/haac/__init__.py)
target-image: $(if $(TARGET),$(call target_files,$(TARGET)))
images: $(foreach t,$(TARGETS),$(call target_files,$(t)))
# `make stm32f405-f32` (or an old name, `make stm32f4`): one image
$(foreach t,$(TARGETS),$(eval $(t) $($(t)_ALIASES): $(call target_files,$(t))))

$(CMOCKA_X)/.stamp: mk/cmocka-cross.sh
	$(Q)bash mk/cmocka-cross.sh $(CMOCKA_X) $(TCROSS)
	@touch $@
cmocka-cross: $(CMOCKA_X)/.stamp

# ---- rules of one target ($(1)) ----
define TARGET_RULES
$(1)_OUT := $(BUILD)/$(1)
$(1)_CC := $(TCC) $$($(1)_ARCH)

$$($(1)_OUT)/core/%.o: $(CORE_DIR)/%.c $$($(1)_MKFILE)
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC $(1)  $$@")
	$$(Q)$$($(1)_CC) $$(TGT_CFLAGS) $$(FW_INC) -c $$< -o $$@
$$($(1)_OUT)/core/%_f32.o: $(CORE_DIR)/%.c
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC $(1)  $$@")
	$$(Q)$$($(1)_CC) $$(TGT_CFLAGS) $$(FW_INC) -DHAAC_NUM_FIXED=0 -c $$< -o $$@
$$($(1)_OUT)/core/%_q16.o: $(CORE_DIR)/%.c
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC $(1)  $$@")
	$$(Q)$$($(1)_CC) $$(TGT_CFLAGS) $$(FW_INC) -DHAAC_NUM_FIXED=1 -c $$< -o $$@
$(1)_PORT_INC := $$(call port_inc,$(1))
$(1)_PORT_OBJ := $$(patsubst %.c,$$($(1)_OUT)/cortex-m/%.o,$(CORTEXM_SRC)) \
    $$(patsubst %,$$($(1)_OUT)/drivers/%.o,$$($(1)_DRIVERS)) \
    $$(patsubst %.c,$$($(1)_OUT)/board/%.o,$$(call board_src,$(1)))
$$($(1)_OUT)/cortex-m/%.o: $(CORTEXM_DIR)/%.c $$($(1)_MKFILE)
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC $(1)  $$@")
	$$(Q)$$($(1)_CC) $$(TGT_CFLAGS) $$(FW_INC) $$($(1)_PORT_INC) $$($(1)_DEFS) -c $$< -o $$@
$$($(1)_OUT)/drivers/%.o: $(DRIVERS_DIR)/%.c $$($(1)_MKFILE)
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC $(1)  $$@")
	$$(Q)$$($(1)_CC) $$(TGT_CFLAGS) $$(FW_INC) $$($(1)_PORT_INC) $$($(1)_DEFS) -c $$< -o $$@
$$($(1)_OUT)/board/%.o: $$(call board_dir,$(1))/%.c $$($(1)_MKFILE)
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC $(1)  $$@")
	$$(Q)$$($(1)_CC) $$(TGT_CFLAGS) $$(FW_INC) $$($(1)_PORT_INC) $$($(1)_DEFS) -c $$< -o $$@
$$($(1)_OUT)/board/%.o: $(BOARD_COMMON_DIR)/%.c $$($(1)_MKFILE)
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC $(1)  $$@")
	$$(Q)$$($(1)_CC) $$(TGT_CFLAGS) $$(FW_INC) $$($(1)_PORT_INC) $$($(1)_DEFS) -c $$< -o $$@
$$($(1)_OUT)/app/%.o: firmware/app/%.c $$($(1)_MKFILE)
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC $(1)  $$@")
	$$(Q)$$($(1)_CC) $$(TGT_CFLAGS) $$(FW_INC) -DHAAC_NUM_FIXED=$$($(1)_FIXED) -DHAAC_CANOPEN=$$($(1)_CANOPEN) \
		$$($(1)_TRACE_DEFS) $$(if $$(filter $$(<F),$(APP_CANOPEN_SRC)),$$($(1)_CANOPEN_CFLAGS)) -c $$< -o $$@
$$($(1)_OUT)/canopen/%.o: $(CANOPEN_DIR)/%.c $$($(1)_MKFILE)
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC $(1)  $$@")
	$$(Q)$$($(1)_CC) $$(TGT_CFLAGS) $$($(1)_CANOPEN_CFLAGS) $$(FW_INC) -c $$< -o $$@
$$($(1)_OUT)/proto/%.o: firmware/proto/%.c $$($(1)_MKFILE)
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC $(1)  $$@")
	$$(Q)$$($(1)_CC) $$(TGT_CFLAGS) $$(FW_INC) -DHAAC_NUM_FIXED=$$($(1)_FIXED) -c $$< -o $$@
$$($(1)_OUT)/mps2/%.o: $(MPS2_DIR)/%.c $$($(1)_MKFILE)
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC $(1)  $$@")
	$$(Q)$$($(1)_CC) $$(TGT_CFLAGS) -I$(MPS2_DIR) -c $$< -o $$@

# the whole core, both backends (tests link what they use)
$(1)_CORE_ALL := $$(patsubst %.c,$$($(1)_OUT)/core/%.o,$(CORE_NEUTRAL)) \
                 $$(patsubst %.c,$$($(1)_OUT)/core/%_f32.o,$(CORE_BACKEND) $(CORE_NUM_f32)) \
                 $$(patsubst %.c,$$($(1)_OUT)/core/%_q16.o,$(CORE_BACKEND) $(CORE_NUM_q16))
$$($(1)_OUT)/libhaac_core.a: $$($(1)_CORE_ALL) mk/check_backend_symbols.sh
	@$$(if $$(Q),echo "  AR $(1)  $$@")
	$$(Q)sh mk/check_backend_symbols.sh $(TCROSS)nm $$(filter %_f32.o %_q16.o,$$^)
	$$(Q)rm -f $$@ && $(TAR) rcs $$@ $$(filter %.o,$$^)

# the application and protocol objects as an archive: a test pulls only
# the members it uses (test_sampler: sampler.o)
$(1)_APP_OBJ := $$(patsubst %.c,$$($(1)_OUT)/app/%.o,$(TGT_APP_SRC)) \
                $$(patsubst %.c,$$($(1)_OUT)/proto/%.o,$(TGT_PROTO_SRC))
$$($(1)_OUT)/libhaac_app.a: $$($(1)_APP_OBJ)
	@$$(if $$(Q),echo "  AR $(1)  $$@")
	$$(Q)rm -f $$@ && $(TAR) rcs $$@ $$^

# ---- the drive image ----
$(1)_IMG_OBJ := $$(patsubst %.c,$$($(1)_OUT)/core/%.o,$(TGT_CORE_NEUTRAL)) \
    $$(patsubst %.c,$$($(1)_OUT)/core/%_$$($(1)_BACKEND).o,$(CORE_BACKEND) $$(CORE_NUM_$$($(1)_BACKEND))) \
    $$($(1)_PORT_OBJ) \
    $$(patsubst %.c,$$($(1)_OUT)/app/%.o,$(TGT_APP_SRC) $(UPDATE_SRC)) \
    $$(patsubst %.c,$$($(1)_OUT)/bootloader/%.o,$(BOOT_SRC) sha256_pkg.c image_key.c) \
    $$(patsubst %.c,$$($(1)_OUT)/bootloader/ed25519/%.o,$(ED25519_SRC)) \
    $$(patsubst %.c,$$($(1)_OUT)/proto/%.o,$(TGT_PROTO_SRC)) \
    $$(if $$(filter 1,$$($(1)_CANOPEN)),$$(patsubst %.c,$$($(1)_OUT)/app/%.o,$(APP_CANOPEN_SRC)) \
        $$(patsubst %.c,$$($(1)_OUT)/canopen/%.o,$(CANOPEN_SRC)) \
        $$(patsubst %.c,$$($(1)_OUT)/proto/%.o,$(CANOPEN_GEN_SRC)))
# the linker script through the preprocessor, once per place (flash_layout.h):
# slot-a (haac-drive.elf), slot-b (haac-drive-b.elf), boot (haac-boot.elf), bare
$$($(1)_OUT)/ld/%.ld: $$(call board_ld,$(1)) $(DRIVERS_DIR)/stm32/flash_layout.h
	@mkdir -p $$(@D)
	$$(Q)$(TCC) -E -P -x c -I$(DRIVERS_DIR)/stm32 $$($(1)_CHIP_DEFS) $$(LD_DEFS_$$*) $$< -o $$@
$$($(1)_OUT)/haac-drive.elf: $$($(1)_IMG_OBJ) $$($(1)_OUT)/ld/slot-a.ld
$$($(1)_OUT)/haac-drive-b.elf: $$($(1)_IMG_OBJ) $$($(1)_OUT)/ld/slot-b.ld
$$($(1)_OUT)/haac-drive.elf $$($(1)_OUT)/haac-drive-b.elf:
	@$$(if $$(Q),echo "  LD $(1)  $$@")
	$$(Q)$$($(1)_CC) $$(TGT_LDFLAGS) --specs=nano.specs -T$$(lastword $$^) -Wl,--defsym=STACK_BYTES=$(IMAGE_STACK_BYTES) \
		-Wl,-Map=$$(@:.elf=.map) -Wl,--cref $$($(1)_IMG_OBJ) \
		-Wl,--start-group -lc -lgcc -Wl,--end-group -o $$@
	$$(Q)if $(TCROSS)nm $$@ | grep -qE ' (malloc|_malloc_r|_sbrk|_sbrk_r)$$$$'; then \
		echo "error: $$@ links a heap (malloc/_sbrk)" >&2; rm -f $$@; exit 1; fi
	$$(Q)$(PYTHON3) mk/ramfunc_check.py --expect flash_erase_wait $(TCROSS)objdump $(TCROSS)nm $$@ >/dev/null || { rm -f $$@; exit 1; }
$$($(1)_OUT)/%.bin: $$($(1)_OUT)/%.elf
	$$(Q)$(TOBJCOPY) -O binary $$< $$@

# ---- the bootloader (firmware/boards/common/bootloader, docs/update.md) ----
$(1)_BOOT_OBJ := $$($(1)_OUT)/bootloader/boot_main.o $$($(1)_OUT)/cortex-m/startup.o $$($(1)_OUT)/cortex-m/fault.o \
    $$($(1)_OUT)/cortex-m/assert_fail.o $$($(1)_OUT)/core/haac_err.o \
    $$(patsubst %,$$($(1)_OUT)/drivers/%.o,stm32/rcc stm32/usart stm32/flash_nvm stm32/flash_slot stm32/gpio_power) \
    $$(patsubst %.c,$$($(1)_OUT)/bootloader/%.o,$(BOOT_SRC)) $$($(1)_OUT)/bootloader/sha256_pkg.o \
    $$($(1)_OUT)/bootloader/image_key.o $$(patsubst %.c,$$($(1)_OUT)/bootloader/ed25519/%.o,$(ED25519_SRC))
$$($(1)_OUT)/bootloader/boot_main.o: $(BOARD_COMMON_DIR)/bootloader/boot_main.c $(TP_STAMP)
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC $(1)  $$@")
	$$(Q)$$($(1)_CC) $$(TGT_CFLAGS) -Os $$(FW_INC) $$($(1)_PORT_INC) $$(BOOT_INC) $$($(1)_DEFS) -c $$< -o $$@
$$($(1)_OUT)/bootloader/%.o: $(BOOT_DIR)/%.c $(TP_STAMP) $$($(1)_MKFILE)
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC $(1)  $$@")
	$$(Q)$$($(1)_CC) $$(TGT_CFLAGS) -Os $$(FW_INC) $$(BOOT_INC) -c $$< -o $$@
$$($(1)_OUT)/bootloader/sha256_pkg.o: $(BOOT_DIR)/sha256_pkg.c $(TP_STAMP)
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC $(1)  $$@")
	$$(Q)$$($(1)_CC) $$(TP_CFLAGS) -Os -ffunction-sections -fdata-sections -c $$< -o $$@
$$($(1)_OUT)/bootloader/image_key.o: $(KEY_C)
	@mkdir -p $$(@D)
	$$(Q)$$($(1)_CC) $$(TGT_CFLAGS) -Os $$(FW_INC) $$(BOOT_INC) -c $$< -o $$@
$$($(1)_OUT)/bootloader/ed25519/%.o: $(THIRD_PARTY)/ed25519/%.c $(TP_STAMP) $$($(1)_MKFILE)
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC $(1)  $$@")
	$$(Q)$$($(1)_CC) $$(TP_CFLAGS) -Os -ffunction-sections -fdata-sections -c $$< -o $$@
$$($(1)_OUT)/haac-boot.elf: $$($(1)_BOOT_OBJ) $$($(1)_OUT)/ld/boot.ld
	@$$(if $$(Q),echo "  LD $(1)  $$@")
	$$(Q)$$($(1)_CC) $$(TGT_LDFLAGS) --specs=nano.specs -T$$($(1)_OUT)/ld/boot.ld -Wl,--defsym=STACK_BYTES=12288 \
		-Wl,-Map=$$($(1)_OUT)/haac-boot.map $$($(1)_BOOT_OBJ) -Wl,--start-group -lc -lgcc -Wl,--end-group -o $$@
	$$(Q)if $(TCROSS)nm $$@ | grep -qE ' (malloc|_malloc_r|_sbrk|_sbrk_r)$$$$'; then \
		echo "error: $$@ links a heap (malloc/_sbrk)" >&2; rm -f $$@; exit 1; fi
	$$(Q)$(PYTHON3) mk/ramfunc_check.py $(TCROSS)objdump $(TCROSS)nm $$@ >/dev/null || { rm -f $$@; exit 1; }

# ---- the signed images of both slots: a development build's .himg (UPDATE_KEY's private half) ----
$$($(1)_OUT)/haac-drive.himg: $$($(1)_OUT)/haac-drive.bin $$($(1)_OUT)/haac-drive-b.bin $(DEV_KEY).pub
	$$(Q)$(VENV_PY) -m haac image sign --key $(DEV_KEY) --slot-a $$($(1)_OUT)/haac-drive.bin \
		--slot-b $$($(1)_OUT)/haac-drive-b.bin --board-id $$($(1)_IMAGE_BOARD_ID) --version $(FIRMWARE_VERSION) \
		--param-layout $$(shell sed -n 's/^\#define CTRL_PARAMS_LAYOUT_ID \(0x[0-9A-Fa-f]*\)u/\1/p' \
		firmware/proto/gen/ctrl_params_gen.h) --out $$@ >/dev/null

# ---- unit tests on the emulated core ----
$(1)_TESTS := $$(foreach t,$(UNIT_BACKEND),$$($(1)_OUT)/tests/$$(t)_$$($(1)_BACKEND).elf) \
              $$(foreach t,$(TGT_UNIT_NEUTRAL),$$($(1)_OUT)/tests/$$(t).elf)
$(1)_MPS2_OBJ := $$($(1)_OUT)/mps2/mps2_start.o
$(1)_TLINK = $$($(1)_MPS2_OBJ) $$(if $$($(1)_APP_OBJ),$$($(1)_OUT)/libhaac_app.a) \
             $$($(1)_OUT)/libhaac_core.a $(CMOCKA_X)/$$($(1)_CMOCKA)/libcmocka.a \
             -T$(MPS2_DIR)/mps2.ld $$(TGT_LDFLAGS) --specs=rdimon.specs -lm

$$($(1)_OUT)/tests/%_f32.elf: $(UNIT_DIR)/%.c $(UNIT_DIR)/test_support.h $$($(1)_OUT)/libhaac_core.a \
		$$(if $$($(1)_APP_OBJ),$$($(1)_OUT)/libhaac_app.a) \
		$$($(1)_MPS2_OBJ) $(CMOCKA_X)/.stamp $(MPS2_DIR)/mps2.ld
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  TEST $(1)  $$@")
	$$(Q)$$($(1)_CC) $$(TGT_TEST_CFLAGS) $$(FW_INC) -DHAAC_NUM_FIXED=0 $$< $$($(1)_TLINK) -o $$@
$$($(1)_OUT)/tests/%_q16.elf: $(UNIT_DIR)/%.c $(UNIT_DIR)/test_support.h $$($(1)_OUT)/libhaac_core.a \
		$$(if $$($(1)_APP_OBJ),$$($(1)_OUT)/libhaac_app.a) \
		$$($(1)_MPS2_OBJ) $(CMOCKA_X)/.stamp $(MPS2_DIR)/mps2.ld
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  TEST $(1)  $$@")
	$$(Q)$$($(1)_CC) $$(TGT_TEST_CFLAGS) $$(FW_INC) -DHAAC_NUM_FIXED=1 $$< $$($(1)_TLINK) -o $$@
$$($(1)_OUT)/tests/%.elf: $(UNIT_DIR)/%.c $(UNIT_DIR)/test_support.h $$($(1)_OUT)/libhaac_core.a \
		$$(if $$($(1)_APP_OBJ),$$($(1)_OUT)/libhaac_app.a) \
		$$($(1)_MPS2_OBJ) $(CMOCKA_X)/.stamp $(MPS2_DIR)/mps2.ld
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  TEST $(1)  $$@")
	$$(Q)$$($(1)_CC) $$(TGT_TEST_CFLAGS) $$(FW_INC) $$($(1)_TRACE_DEFS) $$< $$($(1)_TLINK) -o $$@

# ---- benchmark program on the emulated core ----
$$($(1)_OUT)/bench/bench.elf: $(BENCH_DIR)/bench.c $(BENCH_DIR)/bench_clock.h $(UNIT_DIR)/arm2_plant.h \
		$$($(1)_OUT)/libhaac_core.a $$($(1)_MPS2_OBJ) $(MPS2_DIR)/mps2.ld
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  BENCH $(1) $$@")
	$$(Q)$$($(1)_CC) $$(filter-out -Wdouble-promotion,$$(TGT_CFLAGS)) $$(FW_INC) -I$(UNIT_DIR) \
		-I$(MPS2_DIR) -DHAAC_NUM_FIXED=$$($(1)_FIXED) -DBENCH_TARGET_NAME='"$(1)"' $$< \
		$$($(1)_MPS2_OBJ) $$($(1)_OUT)/libhaac_core.a -T$(MPS2_DIR)/mps2.ld $$(TGT_LDFLAGS) \
		--specs=rdimon.specs -lm -o $$@
# the same, HAAC only, 24 steps: for the per-function profile
$$($(1)_OUT)/bench/bench_prof.elf: $(BENCH_DIR)/bench.c $(BENCH_DIR)/bench_clock.h $(UNIT_DIR)/arm2_plant.h \
		$$($(1)_OUT)/libhaac_core.a $$($(1)_MPS2_OBJ) $(MPS2_DIR)/mps2.ld
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  BENCH $(1) $$@")
	$$(Q)$$($(1)_CC) $$(filter-out -Wdouble-promotion,$$(TGT_CFLAGS)) $$(FW_INC) -I$(UNIT_DIR) \
		-I$(MPS2_DIR) -DHAAC_NUM_FIXED=$$($(1)_FIXED) -DBENCH_TARGET_NAME='"$(1)"' \
		-DBENCH_STEPS=24 -DBENCH_KINDS=1 -DBENCH_CHECK_CAL=0 $$< \
		$$($(1)_MPS2_OBJ) $$($(1)_OUT)/libhaac_core.a -T$(MPS2_DIR)/mps2.ld $$(TGT_LDFLAGS) \
		--specs=rdimon.specs -lm -o $$@
# the SYNC cycle of the drive on CANopen (targets with CANOPEN := 1): the
# image's application and stack objects, the HAL in memory (the SIL port's)
$$($(1)_OUT)/sil/%.o: $(SIL_DIR)/%.c $$($(1)_MKFILE)
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC $(1)  $$@")
	$$(Q)$$($(1)_CC) $$(TGT_CFLAGS) $$(FW_INC) -c $$< -o $$@
$(1)_SYNC_OBJ := $$(patsubst %.c,$$($(1)_OUT)/app/%.o,$(TGT_APP_SRC) $(APP_CANOPEN_SRC)) \
    $$(patsubst %.c,$$($(1)_OUT)/proto/%.o,$(TGT_PROTO_SRC) $(CANOPEN_GEN_SRC)) \
    $$(patsubst %.c,$$($(1)_OUT)/canopen/%.o,$(CANOPEN_SRC)) $$($(1)_OUT)/drivers/nvm_none.o \
    $$($(1)_OUT)/sil/hal_mem.o
$$($(1)_OUT)/bench/bench_sync.elf: $(BENCH_DIR)/bench_sync.c $(BENCH_DIR)/bench_clock.h $(UNIT_DIR)/arm2_plant.h \
		$$($(1)_SYNC_OBJ) $$($(1)_OUT)/libhaac_core.a $$($(1)_MPS2_OBJ) $(MPS2_DIR)/mps2.ld
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  BENCH $(1) $$@")
	$$(Q)$$($(1)_CC) $$(filter-out -Wdouble-promotion,$$(TGT_CFLAGS)) $$(FW_INC) -I$(UNIT_DIR) \
		-I$(MPS2_DIR) -I$(SIL_DIR) -DHAAC_NUM_FIXED=$$($(1)_FIXED) -DHAAC_CANOPEN=1 $$($(1)_TRACE_DEFS) \
		-DBENCH_TARGET_NAME='"$(1)"' $$< \
		$$($(1)_SYNC_OBJ) $$($(1)_MPS2_OBJ) $$($(1)_OUT)/libhaac_core.a -T$(MPS2_DIR)/mps2.ld $$(TGT_LDFLAGS) \
		--specs=rdimon.specs -lm -o $$@
endef
$(foreach t,$(TARGETS),$(eval $(call TARGET_RULES,$(t))))

TGT_ALL_TESTS := $(foreach t,$(TARGETS),$($(t)_TESTS))
TGT_RUN_ARGS := $(foreach t,$(TARGETS),$(foreach e,$($(t)_TESTS),$($(t)_TEST_MACHINE):$(e)))

# ---- reports ----
size: images
	$(Q)$(PYTHON3) mk/target_size.py --size $(TCROSS)size \
		$(foreach t,$(TARGETS),$(t)=$(BUILD)/$(t)/haac-drive.elf $(t)-boot=$(BUILD)/$(t)/haac-boot.elf)

stack: images
	$(Q)$(PYTHON3) mk/stack_usage.py --objdump $(TCROSS)objdump --nm $(TCROSS)nm \
		--hints mk/stack_hints.txt --hints firmware/proto/gen/registry_stack_hints.txt \
		$(foreach t,$(TARGETS),--target $(t)=$(BUILD)/$(t)/haac-drive.elf:$(BUILD)/$(t))

# ---- emulated runs ----
target-test: $(TGT_ALL_TESTS)
	$(Q)bash mk/run-target-tests.sh "$(QEMU_ARM)" $(TGT_RUN_ARGS)

target-boot: images
	$(Q)bash mk/target-boot.sh "$(QEMU_ARM)" .venv/bin/haac \
		$(foreach t,$(TARGETS),$(if $(filter-out none,$($(t)_BOOT_MACHINE)),$(t)=$($(t)_BOOT_MACHINE)=$(BUILD)/$(t)))

# Host build of the benchmark, run under callgrind (per-step dumps).
BENCH_HOST_OUT := $(BUILD)/bench-host
$(BENCH_HOST_OUT)/bench_%: $(BENCH_DIR)/bench.c $(BENCH_DIR)/bench_clock.h $(UNIT_DIR)/arm2_plant.h $(CORE_LIB)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  BENCH host $@")
	$(Q)$(CC) $(filter-out -Wdouble-promotion,$(HOST_CFLAGS)) $(FW_INC) -I$(UNIT_DIR) \
		-DHAAC_NUM_FIXED=$(if $(filter q16,$*),1,0) -DBENCH_HOST=1 -DBENCH_TARGET_NAME='"host"' \
		$< $(CORE_LIB) $(HOST_LDLIBS) -o $@

# the SYNC cycle's benchmark on the host: the host's application and stack objects, float
$(BENCH_HOST_OUT)/bench_sync_f32: $(BENCH_DIR)/bench_sync.c $(BENCH_DIR)/bench_clock.h $(UNIT_DIR)/arm2_plant.h \
		$(APP_OBJ) $(PROTO_OBJ) $(HAL_MEM_OBJ) $(OUT)/port/linux/nvm_file.o $(CANOPEN_LIB) $(CORE_LIB)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  BENCH host $@")
	$(Q)$(CC) $(filter-out -Wdouble-promotion,$(HOST_CFLAGS)) $(FW_INC) -I$(UNIT_DIR) -I$(SIL_DIR) \
		-DHAAC_NUM_FIXED=0 -DHAAC_CANOPEN=1 -DBENCH_HOST=1 -DBENCH_TARGET_NAME='"host"' $< $(APP_OBJ) \
		$(PROTO_OBJ) $(HAL_MEM_OBJ) $(OUT)/port/linux/nvm_file.o $(CANOPEN_LIB) $(CORE_LIB) $(HOST_LDLIBS) -o $@

bench-target: $(foreach t,$(TARGETS),$(BUILD)/$(t)/bench/bench.elf $(BUILD)/$(t)/bench/bench_prof.elf \
		$(if $(filter 1,$($(t)_CANOPEN)),$(BUILD)/$(t)/bench/bench_sync.elf)) \
		$(BENCH_HOST_OUT)/bench_f32 $(BENCH_HOST_OUT)/bench_q16 $(BENCH_HOST_OUT)/bench_sync_f32 images
	$(Q)bash mk/bench-target.sh "$(QEMU_ARM)" "$(BUILD)" "$(TCROSS)"

target-help:
	@sed -n '1,20p' mk/target.mk | sed 's/^# \{0,1\}//'

-include $(shell find $(foreach t,$(TARGETS),$(BUILD)/$(t)) -name '*.d' 2>/dev/null)
