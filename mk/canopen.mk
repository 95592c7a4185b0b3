# CANopen (CiA 301 + CiA 402): the stack in firmware/canopen, the object
# dictionary generated from firmware/proto/haac_od.toml. Included by the
# top-level Makefile after mk/sources.mk.
#
#   make gen       (mk/proto.mk; `make od` is the same) regenerates, with
#                  the rest, the dictionary's tables (firmware/proto/gen/
#                  haac_od.{h,c}), the EDS (firmware/proto/haac_drive.eds) and
#                  docs/canopen-od.md; tests/host/test_canopen_od.py checks
#                  that the committed files are fresh
# (the source lists are in mk/sources.mk, the library's name in mk/host.mk)

# ---- host build: the stack as a static library, its unit tests ----

$(OUT)/canopen/%.o: $(CANOPEN_DIR)/%.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC      $@")
	$(Q)$(CC) $(HOST_CFLAGS) $(FW_INC) -c $< -o $@

$(CANOPEN_LIB): $(CANOPEN_OBJ)
	@$(if $(Q),echo "  AR      $@")
	$(Q)rm -f $@ && ar rcs $@ $^

# the persistent-parameter store (firmware/app/store.c) is tested with them:
# it stores the dictionary's objects
# and so is the Linux port's file under it (test_nvm_file)
# and the drive on CANopen (test_drive_canopen: the application over the stack)
CANOPEN_UNIT := test_canopen test_canopen402 test_canopen_block test_canopen_lss test_canopen_store test_nvm_file \
                test_drive_canopen test_drive_trace
CANOPEN_UNIT_BINS := $(patsubst %,$(OUT)/tests/%,$(CANOPEN_UNIT))
STORE_OBJ := $(OUT)/app/store.o
NVM_FILE_OBJ := $(OUT)/port/linux/nvm_file.o
$(OUT)/tests/test_nvm_file: $(NVM_FILE_OBJ)
$(OUT)/tests/test_drive_canopen $(OUT)/tests/test_drive_trace: $(APP_OBJ) $(PROTO_OBJ) $(NVM_FILE_OBJ) $(HAL_MEM_OBJ)

$(CANOPEN_UNIT_BINS): $(OUT)/tests/%: $(UNIT_DIR)/%.c $(UNIT_DIR)/test_support.h $(CANOPEN_LIB) $(STORE_OBJ) \
		$(CORE_LIB)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  TEST    $@")
	$(Q)$(CC) $(UNIT_CFLAGS) $(FW_INC) $(if $(filter test_nvm_file,$*),-Ifirmware/port/linux) \
		$(if $(filter test_drive_canopen test_drive_trace,$*),-Ifirmware/port/sil -Ifirmware/port/linux) $< \
		$(if $(filter test_canopen_store test_nvm_file,$*),$(STORE_OBJ)) $(if $(filter test_nvm_file,$*),$(NVM_FILE_OBJ)) \
		$(if $(filter test_drive_canopen test_drive_trace,$*),$(APP_OBJ) $(PROTO_OBJ) $(NVM_FILE_OBJ) $(HAL_MEM_OBJ)) $(CANOPEN_LIB) \
		$(CORE_LIB) -lcmocka $(HOST_LDLIBS) -o $@

UNIT_BINS += $(CANOPEN_UNIT_BINS)
unit host-all: $(CANOPEN_UNIT_BINS)

# ---- fuzzing the stack's receive paths (tests/fuzz/fuzz_canopen.c) ----
# The same flags as mk/fuzz.mk (ASan + UBSan, coverage on the stack only);
# fuzz-smoke replays tests/fuzz/corpus-canopen and runs a fixed-seed pass.
#   make fuzz-canopen   fuzz for FUZZ_SECONDS
CO_FUZZ_OUT := $(BUILD)/fuzz
CO_FUZZ_BIN := $(CO_FUZZ_OUT)/fuzz_canopen
CO_FUZZ_CORPUS_SEED := tests/fuzz/corpus-canopen
CO_FUZZ_OBJ := $(patsubst %.c,$(CO_FUZZ_OUT)/canopen/%.o,$(CANOPEN_SRC)) $(CO_FUZZ_OUT)/proto/gen/haac_od.o \
               $(CO_FUZZ_OUT)/fuzz_canopen.o

$(CO_FUZZ_OUT)/canopen/%.o: $(CANOPEN_DIR)/%.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  FUZZCC  $@")
	$(Q)$(FUZZ_CC) $(FUZZ_CFLAGS) $(FW_INC) -c $< -o $@

$(CO_FUZZ_OUT)/fuzz_canopen.o: tests/fuzz/fuzz_canopen.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  FUZZCC  $@")
	$(Q)$(FUZZ_CC) $(filter-out -fsanitize=fuzzer-no-link,$(FUZZ_CFLAGS)) $(FW_INC) -c $< -o $@

$(CO_FUZZ_BIN): $(CO_FUZZ_OBJ)
	@$(if $(Q),echo "  FUZZLD  $@")
	$(Q)$(FUZZ_CC) $(FUZZ_SAN) -fsanitize=fuzzer -o $@ $(CO_FUZZ_OBJ)

.PHONY: fuzz-canopen fuzz-canopen-smoke fuzz-canopen-corpus
fuzz-canopen: $(CO_FUZZ_BIN)
	@mkdir -p $(CO_FUZZ_OUT)/corpus-canopen $(CO_FUZZ_OUT)/artifacts
	$(Q)$(CO_FUZZ_BIN) -max_total_time=$(FUZZ_SECONDS) -max_len=$(FUZZ_MAX_LEN) -print_final_stats=1 \
	    -artifact_prefix=$(CO_FUZZ_OUT)/artifacts/ $(FUZZ_FLAGS) $(CO_FUZZ_OUT)/corpus-canopen $(CO_FUZZ_CORPUS_SEED)

fuzz-canopen-smoke: $(CO_FUZZ_BIN)
	@rm -rf $(CO_FUZZ_OUT)/smoke-canopen && mkdir -p $(CO_FUZZ_OUT)/smoke-canopen $(CO_FUZZ_OUT)/artifacts
	$(Q)$(CO_FUZZ_BIN) -artifact_prefix=$(CO_FUZZ_OUT)/artifacts/ $(wildcard $(CO_FUZZ_CORPUS_SEED)/*) \
	    2>$(CO_FUZZ_OUT)/replay-canopen.log || { tail -40 $(CO_FUZZ_OUT)/replay-canopen.log; exit 1; }
	@echo "fuzz-smoke: replayed $(words $(wildcard $(CO_FUZZ_CORPUS_SEED)/*)) committed CANopen stack inputs"
	$(Q)$(CO_FUZZ_BIN) -seed=1 -runs=$(FUZZ_SMOKE_RUNS) -max_len=$(FUZZ_MAX_LEN) -print_final_stats=1 \
	    -artifact_prefix=$(CO_FUZZ_OUT)/artifacts/ $(CO_FUZZ_OUT)/smoke-canopen $(CO_FUZZ_CORPUS_SEED) \
	    2>$(CO_FUZZ_OUT)/smoke-canopen.log || { tail -40 $(CO_FUZZ_OUT)/smoke-canopen.log; exit 1; }
	@grep -E '^(#[0-9]+ +DONE|Done [0-9]+ runs|stat::number_of_executed_units|stat::average_exec_per_sec)' \
	    $(CO_FUZZ_OUT)/smoke-canopen.log | sed 's/^/fuzz-smoke canopen: /'

fuzz-smoke: fuzz-canopen-smoke

fuzz-canopen-corpus:
	$(Q)python3 tests/fuzz/gen_corpus_canopen.py $(CO_FUZZ_CORPUS_SEED)

# Line/branch coverage of the stack by the committed corpus (and the
# generated one in $(CO_FUZZ_OUT)/corpus-canopen if any): clang source-based
# coverage, no sanitizers, the replay main (tests/fuzz/replay_main.c). The
# 402 state machine (co402.c) is the application's, not a receive path of the
# stack: left out (tests/unit/test_canopen402.c checks every cell of it).
#   make fuzz-canopen-coverage   $(CO_FUZZ_COV_OUT)/report.txt, functions.txt
CO_FUZZ_COV_OUT := $(BUILD)/fuzz-cov-canopen
CO_FUZZ_COV_SRC := $(addprefix $(CANOPEN_DIR)/,$(CANOPEN_SRC)) $(addprefix firmware/proto/,$(CANOPEN_GEN_SRC)) \
                   tests/fuzz/fuzz_canopen.c tests/fuzz/replay_main.c
.PHONY: fuzz-canopen-coverage
fuzz-canopen-coverage:
	@rm -rf $(CO_FUZZ_COV_OUT) && mkdir -p $(CO_FUZZ_COV_OUT)/o
	$(Q)cd $(CO_FUZZ_COV_OUT)/o && $(FUZZ_CC) $(FUZZ_COV_CFLAGS) $(addprefix -I$(CURDIR)/,$(subst -I,,$(FW_INC))) \
	    -c $(addprefix $(CURDIR)/,$(CO_FUZZ_COV_SRC))
	$(Q)$(FUZZ_CC) -fprofile-instr-generate -o $(CO_FUZZ_COV_OUT)/replay $(CO_FUZZ_COV_OUT)/o/*.o
	$(Q)LLVM_PROFILE_FILE=$(CO_FUZZ_COV_OUT)/replay.profraw $(CO_FUZZ_COV_OUT)/replay $(CO_FUZZ_CORPUS_SEED) \
	    $(wildcard $(CO_FUZZ_OUT)/corpus-canopen) >/dev/null 2>$(CO_FUZZ_COV_OUT)/replay.log || \
	    { tail -20 $(CO_FUZZ_COV_OUT)/replay.log; exit 1; }
	$(Q)$(LLVM_PROFDATA) merge -sparse $(CO_FUZZ_COV_OUT)/replay.profraw -o $(CO_FUZZ_COV_OUT)/replay.profdata
	$(Q)$(LLVM_COV) report $(CO_FUZZ_COV_OUT)/replay -instr-profile=$(CO_FUZZ_COV_OUT)/replay.profdata \
	    -ignore-filename-regex='tests/fuzz/|co402' > $(CO_FUZZ_COV_OUT)/report.txt
	$(Q)$(LLVM_COV) report $(CO_FUZZ_COV_OUT)/replay -instr-profile=$(CO_FUZZ_COV_OUT)/replay.profdata \
	    -show-functions $(addprefix $(CURDIR)/$(CANOPEN_DIR)/,$(CANOPEN_SRC)) > $(CO_FUZZ_COV_OUT)/functions.txt
	@sed -e 's|$(CURDIR)/||' $(CO_FUZZ_COV_OUT)/report.txt | cut -c1-200
	@echo "fuzz-canopen-coverage: $(words $(wildcard $(CO_FUZZ_CORPUS_SEED)/* $(CO_FUZZ_OUT)/corpus-canopen/*)) inputs, $(CO_FUZZ_COV_OUT)/report.txt, functions.txt"

# ---- what the stack adds to a Cortex-M4F image (docs/canopen.md, "Sizes") ----
#   make canopen-size   the stack, its dictionary and the store compiled with the
#                       stm32f4 image's flags: flash per object file, RAM of the
#                       caller-owned structs
CO_SIZE_OUT := $(BUILD)/canopen-size
CO_SIZE_SRC := $(addprefix $(CANOPEN_DIR)/,$(CANOPEN_SRC)) firmware/proto/gen/haac_od.c firmware/app/store.c
CO_SIZE_FLAGS := $(FW_CFLAGS) -ffunction-sections -fdata-sections -fno-common -mcpu=cortex-m4 -mthumb \
                 -mfpu=fpv4-sp-d16 -mfloat-abi=hard

.PHONY: canopen-size
canopen-size:
	@mkdir -p $(CO_SIZE_OUT)
	$(Q)for f in $(CO_SIZE_SRC); do \
	    $(TCROSS)gcc $(CO_SIZE_FLAGS) $(FW_INC) -c $$f -o $(CO_SIZE_OUT)/$$(basename $$f .c).o || exit 1; done
	$(Q)printf '%s\n' '#include "co_node.h"' '#include "co402.h"' '#include "store.h"' \
	    'co_node_t size_co_node_t; co402_t size_co402_t; store_t size_store_t;' > $(CO_SIZE_OUT)/ram.c
	$(Q)$(TCROSS)gcc $(CO_SIZE_FLAGS) $(FW_INC) -c $(CO_SIZE_OUT)/ram.c -o $(CO_SIZE_OUT)/ram.o
	@echo "| object | flash B (text + data) |"; echo "|---|---:|"
	@$(TCROSS)size $(patsubst %.c,$(CO_SIZE_OUT)/%.o,$(notdir $(CO_SIZE_SRC))) | \
	    awk 'NR > 1 { n = split($$6, p, "/"); s += $$1 + $$2; printf "| %s | %d |\n", p[n], $$1 + $$2 } \
	         END { printf "| **total** | **%d** |\n", s }'
	@echo; echo "| struct (caller-owned RAM) | B |"; echo "|---|---:|"
	@$(TCROSS)nm -S -t d $(CO_SIZE_OUT)/ram.o | awk '{ sub("size_", "", $$4); printf "| %s | %d |\n", $$4, $$2 }'
