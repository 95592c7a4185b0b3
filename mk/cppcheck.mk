# Static analysis with cppcheck (docs/static-analysis.md).
#
#   make cppcheck       the gate: warning, style, performance, portability over
#                       firmware/ (the generated protocol code included), one
#                       configuration per program the tree builds, each with
#                       HAAC_NUM_FIXED=0 and 1:
#                         sil    core, app, proto, port/sil      (unix64)
#                         linux  core, app, proto, port/linux    (unix64, POSIX)
#                         stm32  core, app, proto, port/stm32f4  (arm32; STM32F405
#                                with the float backend, STM32F205 with Q16.16)
#                         mps2   core, port/mps2 (the QEMU unit-test runner, arm32)
#                       Exit status 1 on any finding that
#                       mk/cppcheck-suppressions.txt does not justify.
#   make misra-report   the MISRA C:2012 addon over the same configurations,
#                       counted per rule and area into docs/static-analysis.md
#                       (a report, not a gate: mk/misra_report.py)

CPPCHECK ?= cppcheck
CPPCHECK_OUT := $(BUILD)/cppcheck
CPPCHECK_SUPPR := mk/cppcheck-suppressions.txt
CPPCHECK_FLAGS := -q --std=c99 --enable=warning,style,performance,portability --inline-suppr \
                  --error-exitcode=1 --suppressions-list=$(CPPCHECK_SUPPR) \
                  --template='{file}:{line}:{column}: {severity}: {message} [{id}]'
CPPCHECK_INC := $(FW_INC)

# num_f32.c / num_q16.c: each only with its own backend, as mk/sources.mk builds them
CPPCHECK_CORE_SRC := $(filter-out %/num_f32.c %/num_q16.c,$(wildcard firmware/core/*.c))
CPPCHECK_DRIVE_SRC := $(CPPCHECK_CORE_SRC) $(wildcard firmware/app/*.c) firmware/proto/proto.c \
                      firmware/proto/gen/haac_can.c
CPPCHECK_SRC_sil := $(CPPCHECK_DRIVE_SRC) $(wildcard firmware/port/sil/*.c)
CPPCHECK_OPT_sil := --platform=unix64 -D__GNUC__ -Ifirmware/port/sil
CPPCHECK_SRC_linux := $(CPPCHECK_DRIVE_SRC) $(wildcard firmware/port/linux/*.c)
CPPCHECK_OPT_linux := --platform=unix64 --library=posix -D__GNUC__ -D__linux__ -D_DEFAULT_SOURCE \
                      -Ifirmware/port/linux
CPPCHECK_SRC_stm32 := $(CPPCHECK_DRIVE_SRC) $(wildcard firmware/port/stm32f4/*.c)
CPPCHECK_OPT_stm32 := --platform=arm32-wchar_t4 -D__GNUC__ -D__arm__ -Ifirmware/port/stm32f4
CPPCHECK_SRC_mps2 := $(CPPCHECK_CORE_SRC) $(wildcard firmware/port/mps2/*.c)
CPPCHECK_OPT_mps2 := --platform=arm32-wchar_t4 -D__GNUC__ -D__arm__ -Ifirmware/port/mps2

CPPCHECK_KINDS := sil linux stm32 mps2
CPPCHECK_CONFIGS := $(foreach k,$(CPPCHECK_KINDS),$(k)-0 $(k)-1)
cppcheck_kind = $(word 1,$(subst -, ,$(1)))
cppcheck_fixed = $(word 2,$(subst -, ,$(1)))
cppcheck_num = $(CORE_DIR)/$(if $(filter 0,$(1)),$(CORE_NUM_f32),$(CORE_NUM_q16))
# everything cppcheck needs for configuration $(1) = kind-fixed, sources last
cppcheck_args = $(CPPCHECK_OPT_$(call cppcheck_kind,$(1))) -DHAAC_NUM_FIXED=$(call cppcheck_fixed,$(1)) \
    $(if $(filter stm32,$(call cppcheck_kind,$(1))),-DSTM32_CHIP=$(if $(filter 0,$(call cppcheck_fixed,$(1))),405,205)) \
    $(CPPCHECK_INC)

.PHONY: cppcheck misra-report $(addprefix cppcheck-,$(CPPCHECK_CONFIGS))
cppcheck: $(addprefix cppcheck-,$(CPPCHECK_CONFIGS))
	@echo "cppcheck: no unjustified findings in $(words $(CPPCHECK_CONFIGS)) configurations ($(CPPCHECK_SUPPR))"

# a static pattern rule: make does no implicit-rule search for .PHONY targets
$(addprefix cppcheck-,$(CPPCHECK_CONFIGS)): cppcheck-%:
	@mkdir -p $(CPPCHECK_OUT)/$*
	@echo "  CPPCHECK $*"
	$(Q)$(CPPCHECK) $(CPPCHECK_FLAGS) $(call cppcheck_args,$*) --cppcheck-build-dir=$(CPPCHECK_OUT)/$* \
	    $(CPPCHECK_SRC_$(call cppcheck_kind,$*)) $(call cppcheck_num,$(call cppcheck_fixed,$*))

misra-report:
	$(Q)python3 mk/misra_report.py --cppcheck $(CPPCHECK) --out $(CPPCHECK_OUT)/misra --doc docs/static-analysis.md \
	    $(foreach c,$(CPPCHECK_CONFIGS),--config "$(c)|$(call cppcheck_args,$(c))|$(CPPCHECK_SRC_$(call cppcheck_kind,$(c))) $(call cppcheck_num,$(call cppcheck_fixed,$(c)))")
