# Static analysis with cppcheck (docs/static-analysis.md).
#
#   make cppcheck       the gate: warning, style, performance, portability over
#                       firmware/ (the generated protocol code included), one
#                       configuration per program the tree builds, each with
#                       HAAC_NUM_FIXED=0 and 1:
#                         sil    core, app, proto, port/sil      (unix64)
#                         linux  core, app, proto, port/linux    (unix64, POSIX)
#                         mps2   core, port/mps2 (the QEMU unit-test runner, arm32)
#                       and one per Cortex-M target (mk/targets/<name>.mk) with its
#                       own defines: core, app, proto, port/cortex-m, its drivers
#                       and its board (arm32)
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
CPPCHECK_DRIVE_SRC := $(CPPCHECK_CORE_SRC) $(wildcard firmware/app/*.c) \
                      $(addprefix firmware/proto/,$(PROTO_SRC))
CPPCHECK_SRC_sil := $(CPPCHECK_DRIVE_SRC) $(wildcard firmware/port/sil/*.c)
CPPCHECK_OPT_sil := --platform=unix64 -D__GNUC__ -Ifirmware/port/sil -Ifirmware/port/linux
CPPCHECK_SRC_linux := $(CPPCHECK_DRIVE_SRC) $(wildcard firmware/port/linux/*.c)
CPPCHECK_OPT_linux := --platform=unix64 --library=posix -D__GNUC__ -D__linux__ -D_DEFAULT_SOURCE \
                      -Ifirmware/port/linux
CPPCHECK_SRC_mps2 := $(CPPCHECK_CORE_SRC) $(wildcard firmware/port/mps2/*.c)
CPPCHECK_OPT_mps2 := --platform=arm32-wchar_t4 -D__GNUC__ -D__arm__ -Ifirmware/port/mps2

CPPCHECK_KINDS := sil linux mps2
CPPCHECK_CONFIGS := $(foreach k,$(CPPCHECK_KINDS),$(k)-0 $(k)-1) $(TARGETS)
cppcheck_num = $(CORE_DIR)/$(if $(filter 0,$(1)),$(CORE_NUM_f32),$(CORE_NUM_q16))
# a target's configuration: its port sources and defines (mk/targets.mk)
$(foreach t,$(TARGETS),$(eval CPPCHECK_SRC_$(t) := $(CPPCHECK_DRIVE_SRC) $(wildcard firmware/port/cortex-m/*.c) \
    $(patsubst %,firmware/drivers/%.c,$($(t)_DRIVERS)) $(call board_paths,$(t))))
$(foreach t,$(TARGETS),$(eval CPPCHECK_NUM_$(t) := $(call cppcheck_num,$($(t)_FIXED))))
$(foreach t,$(TARGETS),$(eval CPPCHECK_ARGS_$(t) := --platform=arm32-wchar_t4 -D__GNUC__ -D__arm__ \
    -Ifirmware/port/cortex-m $(addprefix -Ifirmware/drivers/,$(sort $(patsubst %/,%,$(filter-out ./,$(dir $($(t)_DRIVERS)))))) \
    -Ifirmware/boards/$($(t)_BOARD) -I$(BOARD_COMMON_DIR) $($(t)_DEFS) $(CPPCHECK_INC)))
# a host kind's configuration kind-fixed
$(foreach k,$(CPPCHECK_KINDS),$(foreach f,0 1,$(eval CPPCHECK_SRC_$(k)-$(f) := $(CPPCHECK_SRC_$(k)))))
$(foreach k,$(CPPCHECK_KINDS),$(foreach f,0 1,$(eval CPPCHECK_NUM_$(k)-$(f) := $(call cppcheck_num,$(f)))))
$(foreach k,$(CPPCHECK_KINDS),$(foreach f,0 1,$(eval CPPCHECK_ARGS_$(k)-$(f) := $(CPPCHECK_OPT_$(k)) \
    -DHAAC_NUM_FIXED=$(f) $(CPPCHECK_INC))))
# everything cppcheck needs for configuration $(1), sources last
cppcheck_args = $(CPPCHECK_ARGS_$(1))

.PHONY: cppcheck misra-report $(addprefix cppcheck-,$(CPPCHECK_CONFIGS))
cppcheck: $(addprefix cppcheck-,$(CPPCHECK_CONFIGS))
	@echo "cppcheck: no unjustified findings in $(words $(CPPCHECK_CONFIGS)) configurations ($(CPPCHECK_SUPPR))"

# a static pattern rule: make does no implicit-rule search for .PHONY targets
$(addprefix cppcheck-,$(CPPCHECK_CONFIGS)): cppcheck-%:
	@mkdir -p $(CPPCHECK_OUT)/$*
	@echo "  CPPCHECK $*"
	$(Q)$(CPPCHECK) $(CPPCHECK_FLAGS) $(call cppcheck_args,$*) --cppcheck-build-dir=$(CPPCHECK_OUT)/$* \
	    $(CPPCHECK_SRC_$*) $(CPPCHECK_NUM_$*)

misra-report:
	$(Q)python3 mk/misra_report.py --cppcheck $(CPPCHECK) --out $(CPPCHECK_OUT)/misra --doc docs/static-analysis.md \
	    $(foreach c,$(CPPCHECK_CONFIGS),--config "$(c)|$(call cppcheck_args,$(c))|$(CPPCHECK_SRC_$(c)) $(CPPCHECK_NUM_$(c))")
