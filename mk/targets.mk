# The Cortex-M targets, one file each: mk/targets/<name>.mk, plain
# `KEY := value` lines (mk/targets.py reads the same files for the scripts).
#
#   ALIASES       old names accepted for TARGET= and as make goals
#   LABEL         one line for reports
#   CHIP, CHIP_DEFS   the MCU and the defines that select it in the drivers
#   BOARD         firmware/boards/<BOARD>/: board.h (pins, clock), over the boards'
#                 common folder (main.c, vectors, config, linker script)
#   CORE, FPU     -mcpu, -mfpu (empty: soft float)
#   BACKEND       numeric backend of the control core: f32 or q16
#   CLOCK_MHZ     SYSCLK (the board's clock choice; for the reports)
#   DRIVERS       firmware/drivers/<x>.c linked into the image
#   CANOPEN       1: the image carries the CANopen stack
#   CANOPEN_CFLAGS  extra flags of the CANopen objects (the stack, drive_canopen.c, store.c),
#                 e.g. -Os where the flash budget is tight (none is now); the control core keeps -O2
#   CMOCKA        the cross-built cmocka library (mk/cmocka-cross.sh)
#   TEST_MACHINE  QEMU machine of the unit tests and the benchmark
#   BOOT_MACHINE  QEMU machine of the boot test, or none
#   BOOT_MACHINE_EXACT  1: that machine models this very chip (the port bench's
#                 stack-overflow and post-mortem-after-HardFault scenarios run
#                 there), 0: a relative of it
#   PORT_BENCH    name of the port bench build (tests/port), or none
#   IRQ_PRIO      preemption levels: NAME=n, as -DPORT_PRIO_NAME=nu
#   IRQ_HANDLERS  handler=level name, for the stack report
#   TRACE         1: the trace in the image (HAAC_TRACE), 0: not (what the flash budget forbids)
#   TRACE_WORDS, TRACE_PM_SLOTS  the trace buffer (32-bit words) and the post-mortem record's
#                 periods (HAAC_TRACE_WORDS, HAAC_TRACE_PM_SLOTS): what the RAM budget leaves
#   STEP_GOAL     instructions per HAAC control step (docs/performance.md)
#   IMAGE_BOARD_ID  the board id of its signed images (chip << 16 | board, firmware/boot/image.h)
#   RAM_BUDGET_KIB  the size report's RAM budget (the flash budget is the slot's: flash_layout.h)
#   UPDATE_HOLD_KIB the update's data held in RAM while a slot is erased (HAAC_UPDATE_HOLD_BYTES,
#                 section .update_hold: CCM on the F405; reported apart from the budget); empty: none
#
# Defines TARGETS, <t>_<KEY> for every key, and per target <t>_FIXED,
# <t>_ARCH, <t>_DEFS, <t>_IRQ_LEVELS; target_of = the name of an alias.

TARGET_KEYS := ALIASES LABEL CHIP CHIP_DEFS BOARD CORE FPU BACKEND CLOCK_MHZ DRIVERS CANOPEN CANOPEN_CFLAGS CMOCKA \
               TEST_MACHINE BOOT_MACHINE BOOT_MACHINE_EXACT PORT_BENCH IRQ_PRIO IRQ_HANDLERS STEP_GOAL IMAGE_BOARD_ID \
               RAM_BUDGET_KIB TRACE TRACE_WORDS TRACE_PM_SLOTS UPDATE_HOLD_KIB
TARGETS := $(sort $(basename $(notdir $(wildcard mk/targets/*.mk))))

define LOAD_TARGET
$(foreach k,$(TARGET_KEYS),$(k) :=
)
include mk/targets/$(1).mk
$(foreach k,$(TARGET_KEYS),$(1)_$(k) := $$($(k))
)
$(1)_MKFILE := mk/targets/$(1).mk
$(1)_FIXED := $$(if $$(filter q16,$$($(1)_BACKEND)),1,0)
$(1)_ARCH := -mcpu=$$($(1)_CORE) -mthumb $$(if $$($(1)_FPU),-mfpu=$$($(1)_FPU) -mfloat-abi=hard,-mfloat-abi=soft)
$(1)_TRACE_DEFS := $$(if $$(filter 1,$$($(1)_TRACE)),-DHAAC_TRACE=1 -DHAAC_TRACE_WORDS=$$($(1)_TRACE_WORDS) \
    -DHAAC_TRACE_PM_SLOTS=$$($(1)_TRACE_PM_SLOTS),-DHAAC_TRACE=0)
$(1)_DEFS := $$($(1)_CHIP_DEFS) -DIMAGE_BOARD_ID=$$($(1)_IMAGE_BOARD_ID)u -DHAAC_NUM_FIXED=$$($(1)_FIXED) -DHAAC_CANOPEN=$$($(1)_CANOPEN) \
    $$($(1)_TRACE_DEFS) $$(if $$($(1)_UPDATE_HOLD_KIB),-DHAAC_UPDATE_HOLD_BYTES=$$($(1)_UPDATE_HOLD_KIB)*1024u) \
    $$(foreach p,$$($(1)_IRQ_PRIO),-DPORT_PRIO_$$(word 1,$$(subst =, ,$$(p)))=$$(word 2,$$(subst =, ,$$(p)))u)
$(1)_IRQ_LEVELS := $$(foreach h,$$($(1)_IRQ_HANDLERS),$$(word 1,$$(subst =, ,$$(h)))=$$(patsubst \
    $$(word 2,$$(subst =, ,$$(h)))=%,%,$$(filter $$(word 2,$$(subst =, ,$$(h)))=%,$$($(1)_IRQ_PRIO))))
$$(foreach a,$$($(1)_ALIASES),$$(eval TARGET_ALIAS_$$(a) := $(1)))
endef
$(foreach t,$(TARGETS),$(eval $(call LOAD_TARGET,$(t))))
$(foreach k,$(TARGET_KEYS),$(eval undefine $(k)))
# float targets first, then by name (the order of every report; mk/targets.py agrees)
TARGETS := $(strip $(foreach t,$(TARGETS),$(if $(filter f32,$($(t)_BACKEND)),$(t))) \
           $(foreach t,$(TARGETS),$(if $(filter f32,$($(t)_BACKEND)),,$(t))))

TARGET_ALIASES := $(foreach t,$(TARGETS),$($(t)_ALIASES))
target_of = $(or $(TARGET_ALIAS_$(1)),$(1))

# A board's sources: its folder (board.h: its facts) over the boards' common
# folder (main.c, vectors.c, irq.h, config, stm32f4.ld): a file of the
# board's own replaces the common one of that name, <board>.ld the linker
# script. board_src: file names; board_paths: where each comes from.
BOARDS_DIR := firmware/boards
BOARD_COMMON_DIR := $(BOARDS_DIR)/common
board_dir = $(BOARDS_DIR)/$($(1)_BOARD)
board_src = $(sort $(notdir $(wildcard $(call board_dir,$(1))/*.c $(BOARD_COMMON_DIR)/*.c)))
board_paths = $(foreach f,$(call board_src,$(1)),$(firstword $(wildcard $(call board_dir,$(1))/$(f)) \
              $(BOARD_COMMON_DIR)/$(f)))
board_ld = $(firstword $(wildcard $(call board_dir,$(1))/$($(1)_BOARD).ld) $(BOARD_COMMON_DIR)/stm32f4.ld)
