# libFuzzer harness of the drive's receive path (tests/fuzz, docs/fuzzing.md).
#
#   make fuzz          fuzz for FUZZ_SECONDS (600), corpus in $(BUILD)/fuzz/corpus
#   make fuzz-smoke    replay tests/fuzz/corpus, then a fixed-seed pass of
#                      FUZZ_SMOKE_RUNS inputs (part of `make test`)
#   make fuzz-corpus   regenerate the committed seed corpus (tests/fuzz/gen_corpus.py)
#   make fuzz-coverage line/branch coverage of the firmware by the corpora
#                      (committed + $(BUILD)/fuzz/corpus), clang source-based
#                      coverage, no sanitizers: $(BUILD)/fuzz-cov/report.txt
#
# Everything the harness links (control core with both backends, drive
# application, protocol code, SIL port) is compiled here with clang's
# coverage instrumentation and ASan + UBSan, into $(BUILD)/fuzz/.

FUZZ_CC ?= clang
FUZZ_SECONDS ?= 600
FUZZ_SMOKE_RUNS ?= 20000
FUZZ_MAX_LEN ?= 2048
FUZZ_FLAGS ?=
FUZZ_OUT := $(BUILD)/fuzz
FUZZ_BIN := $(FUZZ_OUT)/fuzz_drive
FUZZ_CORPUS_SEED := tests/fuzz/corpus
FUZZ_CORPUS := $(FUZZ_OUT)/corpus

FUZZ_SAN := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
FUZZ_CFLAGS := -std=c99 $(WARNINGS) $(FPFLAGS) -O1 -g -MMD -MP $(FUZZ_SAN) -fsanitize=fuzzer-no-link
FUZZ_INC := $(FW_INC) -Ifirmware/port/sil -Ifirmware/port/linux

FUZZ_CORE_OBJ := $(patsubst %.c,$(FUZZ_OUT)/core/%.o,$(CORE_NEUTRAL)) \
                 $(patsubst %.c,$(FUZZ_OUT)/core/%_f32.o,$(CORE_BACKEND) $(CORE_NUM_f32)) \
                 $(patsubst %.c,$(FUZZ_OUT)/core/%_q16.o,$(CORE_BACKEND) $(CORE_NUM_q16))
# the drive as the SIL library has it: with the CANopen stack and the store
# (the DBC protocol runs; mk/canopen.mk compiles the stack's objects here)
FUZZ_OBJ := $(FUZZ_CORE_OBJ) $(patsubst %.c,$(FUZZ_OUT)/app/%.o,$(APP_SRC) $(APP_CANOPEN_SRC)) \
            $(patsubst %.c,$(FUZZ_OUT)/proto/%.o,$(PROTO_SRC) $(CANOPEN_GEN_SRC)) \
            $(patsubst %.c,$(FUZZ_OUT)/canopen/%.o,$(CANOPEN_SRC)) $(FUZZ_OUT)/port/linux/nvm_file.o \
            $(FUZZ_OUT)/port/sil/sil.o $(FUZZ_OUT)/port/sil/hal_mem.o $(FUZZ_OUT)/fuzz_drive.o

$(FUZZ_OUT)/core/%_f32.o: $(CORE_DIR)/%.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  FUZZCC  $@")
	$(Q)$(FUZZ_CC) $(FUZZ_CFLAGS) $(FW_INC) -DHAAC_NUM_FIXED=0 -c $< -o $@

$(FUZZ_OUT)/core/%_q16.o: $(CORE_DIR)/%.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  FUZZCC  $@")
	$(Q)$(FUZZ_CC) $(FUZZ_CFLAGS) $(FW_INC) -DHAAC_NUM_FIXED=1 -c $< -o $@

$(FUZZ_OUT)/core/%.o: $(CORE_DIR)/%.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  FUZZCC  $@")
	$(Q)$(FUZZ_CC) $(FUZZ_CFLAGS) $(FW_INC) -c $< -o $@

$(FUZZ_OUT)/app/%.o: firmware/app/%.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  FUZZCC  $@")
	$(Q)$(FUZZ_CC) $(FUZZ_CFLAGS) $(FW_INC) -c $< -o $@

$(FUZZ_OUT)/proto/%.o: firmware/proto/%.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  FUZZCC  $@")
	$(Q)$(FUZZ_CC) $(FUZZ_CFLAGS) $(FW_INC) -c $< -o $@

$(FUZZ_OUT)/port/sil/%.o: firmware/port/sil/%.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  FUZZCC  $@")
	$(Q)$(FUZZ_CC) $(FUZZ_CFLAGS) $(FUZZ_INC) -c $< -o $@

$(FUZZ_OUT)/port/linux/nvm_file.o: firmware/port/linux/nvm_file.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  FUZZCC  $@")
	$(Q)$(FUZZ_CC) $(FUZZ_CFLAGS) $(FW_INC) -D_DEFAULT_SOURCE -c $< -o $@

# The harness itself: sanitizers, but no coverage instrumentation, so that
# libFuzzer's cov/ft count the firmware's edges, not the invariant checks.
$(FUZZ_OUT)/fuzz_drive.o: tests/fuzz/fuzz_drive.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  FUZZCC  $@")
	$(Q)$(FUZZ_CC) $(filter-out -fsanitize=fuzzer-no-link,$(FUZZ_CFLAGS)) $(FUZZ_INC) -c $< -o $@

# --wrap=drive_init: sil_init()'s call reaches the harness first, which
# substitutes its checking backend; --wrap=hal_can_send: the drive's sends
# pass the harness, which can fail them on purpose (tests/fuzz/fuzz_drive.c,
# header comment).
$(FUZZ_BIN): $(FUZZ_OBJ)
	@$(if $(Q),echo "  FUZZLD  $@")
	$(Q)$(FUZZ_CC) $(FUZZ_SAN) -fsanitize=fuzzer -Wl,--wrap=drive_init -Wl,--wrap=hal_can_send -o $@ $(FUZZ_OBJ) -lm

.PHONY: fuzz fuzz-smoke fuzz-corpus fuzz-bin
fuzz-bin: $(FUZZ_BIN)

fuzz: $(FUZZ_BIN)
	@mkdir -p $(FUZZ_CORPUS) $(FUZZ_OUT)/artifacts
	$(Q)$(FUZZ_BIN) -max_total_time=$(FUZZ_SECONDS) -max_len=$(FUZZ_MAX_LEN) -print_final_stats=1 \
	    -artifact_prefix=$(FUZZ_OUT)/artifacts/ $(FUZZ_FLAGS) $(FUZZ_CORPUS) $(FUZZ_CORPUS_SEED)

# Replay every committed input on its own (a crash names the file), then a
# deterministic pass: seed 1, FUZZ_SMOKE_RUNS inputs mutated from the committed
# corpus; new inputs go to a scratch dir, never into tests/fuzz/corpus.
fuzz-smoke: $(FUZZ_BIN)
	@rm -rf $(FUZZ_OUT)/smoke && mkdir -p $(FUZZ_OUT)/smoke $(FUZZ_OUT)/artifacts
	$(Q)$(FUZZ_BIN) -artifact_prefix=$(FUZZ_OUT)/artifacts/ $(wildcard $(FUZZ_CORPUS_SEED)/*) 2>$(FUZZ_OUT)/replay.log \
	    || { tail -40 $(FUZZ_OUT)/replay.log; exit 1; }
	@echo "fuzz-smoke: replayed $(words $(wildcard $(FUZZ_CORPUS_SEED)/*)) committed inputs"
	$(Q)$(FUZZ_BIN) -seed=1 -runs=$(FUZZ_SMOKE_RUNS) -max_len=$(FUZZ_MAX_LEN) -print_final_stats=1 \
	    -artifact_prefix=$(FUZZ_OUT)/artifacts/ $(FUZZ_OUT)/smoke $(FUZZ_CORPUS_SEED) 2>$(FUZZ_OUT)/smoke.log \
	    || { tail -40 $(FUZZ_OUT)/smoke.log; exit 1; }
	@grep -E '^(#[0-9]+ +DONE|Done [0-9]+ runs|stat::number_of_executed_units|stat::average_exec_per_sec)' \
	    $(FUZZ_OUT)/smoke.log | sed 's/^/fuzz-smoke: /'

fuzz-corpus:
	$(Q)python3 tests/fuzz/gen_corpus.py $(FUZZ_CORPUS_SEED)

# ---- coverage of a corpus (the same sources, the replay main instead of libFuzzer's)
FUZZ_COV_OUT := $(BUILD)/fuzz-cov
FUZZ_COV_CFLAGS := -std=c99 $(FPFLAGS) -O0 -g -fprofile-instr-generate -fcoverage-mapping -D_DEFAULT_SOURCE
FUZZ_COV_SRC := $(addprefix $(CORE_DIR)/,$(CORE_NEUTRAL)) $(addprefix firmware/app/,$(APP_SRC) $(APP_CANOPEN_SRC)) \
                $(addprefix firmware/proto/,$(PROTO_SRC) $(CANOPEN_GEN_SRC)) $(addprefix $(CANOPEN_DIR)/,$(CANOPEN_SRC)) \
                firmware/port/linux/nvm_file.c firmware/port/sil/sil.c \
                firmware/port/sil/hal_mem.c tests/fuzz/fuzz_drive.c \
                tests/fuzz/replay_main.c
FUZZ_COV_BACKEND_SRC := $(addprefix $(CORE_DIR)/,$(CORE_BACKEND))
LLVM_PROFDATA ?= llvm-profdata
LLVM_COV ?= llvm-cov

.PHONY: fuzz-coverage
fuzz-coverage:
	@rm -rf $(FUZZ_COV_OUT) && mkdir -p $(FUZZ_COV_OUT)/o/f32 $(FUZZ_COV_OUT)/o/q16 $(FUZZ_COV_OUT)/o/n
	$(Q)cd $(FUZZ_COV_OUT)/o/f32 && $(FUZZ_CC) $(FUZZ_COV_CFLAGS) $(addprefix -I$(CURDIR)/,$(subst -I,,$(FUZZ_INC))) \
	    -DHAAC_NUM_FIXED=0 -c $(addprefix $(CURDIR)/,$(FUZZ_COV_BACKEND_SRC) $(CORE_DIR)/$(CORE_NUM_f32))
	$(Q)cd $(FUZZ_COV_OUT)/o/q16 && $(FUZZ_CC) $(FUZZ_COV_CFLAGS) $(addprefix -I$(CURDIR)/,$(subst -I,,$(FUZZ_INC))) \
	    -DHAAC_NUM_FIXED=1 -c $(addprefix $(CURDIR)/,$(FUZZ_COV_BACKEND_SRC) $(CORE_DIR)/$(CORE_NUM_q16))
	$(Q)cd $(FUZZ_COV_OUT)/o/n && $(FUZZ_CC) $(FUZZ_COV_CFLAGS) $(addprefix -I$(CURDIR)/,$(subst -I,,$(FUZZ_INC))) \
	    -c $(addprefix $(CURDIR)/,$(FUZZ_COV_SRC))
	$(Q)$(FUZZ_CC) -fprofile-instr-generate -Wl,--wrap=drive_init -Wl,--wrap=hal_can_send -o $(FUZZ_COV_OUT)/replay \
	    $(FUZZ_COV_OUT)/o/f32/*.o $(FUZZ_COV_OUT)/o/q16/*.o $(FUZZ_COV_OUT)/o/n/*.o -lm
	$(Q)LLVM_PROFILE_FILE=$(FUZZ_COV_OUT)/replay.profraw $(FUZZ_COV_OUT)/replay $(FUZZ_CORPUS_SEED) \
	    $(wildcard $(FUZZ_CORPUS)) >/dev/null 2>$(FUZZ_COV_OUT)/replay.log || { tail -20 $(FUZZ_COV_OUT)/replay.log; exit 1; }
	$(Q)$(LLVM_PROFDATA) merge -sparse $(FUZZ_COV_OUT)/replay.profraw -o $(FUZZ_COV_OUT)/replay.profdata
	$(Q)$(LLVM_COV) report $(FUZZ_COV_OUT)/replay -instr-profile=$(FUZZ_COV_OUT)/replay.profdata \
	    -ignore-filename-regex='tests/fuzz/' > $(FUZZ_COV_OUT)/report.txt
	@sed -e 's|$(CURDIR)/||' $(FUZZ_COV_OUT)/report.txt | cut -c1-200
	@echo "fuzz-coverage: $(words $(wildcard $(FUZZ_CORPUS_SEED)/* $(FUZZ_CORPUS)/*)) inputs, $(FUZZ_COV_OUT)/report.txt"

-include $(shell find $(FUZZ_OUT) -name '*.d' 2>/dev/null)
