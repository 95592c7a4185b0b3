# Firmware update (docs/update.md): the boot decision and the image checks
# (firmware/boot), the verification code from its packages' sdists
# (mk/third-party.sh into $(BUILD)/third_party), the build's public key.
#
#   UPDATE_KEY    PEM public key the bootloader and the drives verify images
#                 with; default: a development key the build makes in
#                 $(BUILD)/keys/dev-key.pem (and says so): for tests and demos only
#   make update-key   that key (and the C file of the public one)
BOOT_DIR := firmware/boot
THIRD_PARTY := $(BUILD)/third_party
TP_STAMP := $(THIRD_PARTY)/.stamp
ED25519_SRC := verify.c ge.c fe.c sc.c sha512.c
BOOT_SRC := boot.c image.c
DEV_KEY := $(BUILD)/keys/dev-key.pem
UPDATE_KEY ?= $(DEV_KEY).pub
KEY_C := $(BUILD)/keys/image_key.c
# third-party code (and sha256_pkg.c, which includes it) with its own warnings, not -Werror
TP_CFLAGS := -std=c99 -g -MMD -MP -I$(THIRD_PARTY)/ed25519 -I$(THIRD_PARTY)/sha256 -Ifirmware/include -I$(BOOT_DIR)
BOOT_INC := -I$(BOOT_DIR) -I$(THIRD_PARTY)/ed25519
FW_INC += -I$(BOOT_DIR)
#   UPDATE_SRC    the drive's side of an update (firmware/app): the MCU images, the Linux drive, the port bench
UPDATE_SRC := update.c

$(TP_STAMP): mk/third-party.sh
	$(Q)bash mk/third-party.sh $(THIRD_PARTY) .venv/bin/pip
	@touch $@
$(THIRD_PARTY)/ed25519/%.c: $(TP_STAMP) ;
# not intermediate files: make would delete the unpacked sources after a build
.PRECIOUS: $(THIRD_PARTY)/ed25519/%.c

$(DEV_KEY).pub:
	@mkdir -p $(@D)
	@echo "update: no UPDATE_KEY given: a development key in $(DEV_KEY) (tests and demos only, docs/update.md)"
	$(Q)rm -f $(DEV_KEY) $(DEV_KEY).pub && $(VENV_PY) -m haac image keygen $(DEV_KEY) >/dev/null
$(KEY_C): $(UPDATE_KEY) host/haac/image.py
	@mkdir -p $(@D)
	$(Q)$(VENV_PY) -c "import sys; from pathlib import Path; from haac import image as im; \
Path(sys.argv[2]).write_text(im.key_c_source(im.load_public(Path(sys.argv[1])), sys.argv[1]))" $(UPDATE_KEY) $@
.PHONY: update-key
update-key: $(KEY_C)

# ---- host: the boot library (the Linux drive, the SIL library, the unit tests) ----
BOOT_LIB := $(OUT)/libhaac_boot.a
BOOT_OBJ := $(patsubst %.c,$(OUT)/boot/%.o,$(BOOT_SRC)) $(OUT)/boot/sha256_pkg.o $(OUT)/boot/image_key.o \
            $(patsubst %.c,$(OUT)/third_party/ed25519/%.o,$(ED25519_SRC))
$(OUT)/boot/%.o: $(BOOT_DIR)/%.c $(TP_STAMP)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC      $@")
	$(Q)$(CC) $(HOST_CFLAGS) $(FW_INC) $(BOOT_INC) -c $< -o $@
$(OUT)/boot/sha256_pkg.o: $(BOOT_DIR)/sha256_pkg.c $(TP_STAMP)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC      $@")
	$(Q)$(CC) $(TP_CFLAGS) -O2 -fPIC -c $< -o $@
$(OUT)/boot/image_key.o: $(KEY_C)
	@mkdir -p $(@D)
	$(Q)$(CC) $(HOST_CFLAGS) $(FW_INC) $(BOOT_INC) -c $< -o $@
$(OUT)/third_party/ed25519/%.o: $(THIRD_PARTY)/ed25519/%.c $(TP_STAMP)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC      $@")
	$(Q)$(CC) $(TP_CFLAGS) -O2 -fPIC -c $< -o $@
$(BOOT_LIB): $(BOOT_OBJ)
	@$(if $(Q),echo "  AR      $@")
	$(Q)rm -f $@ && ar rcs $@ $^
# the Linux drive links it (mk/host.mk's recipe names it; host.mk is read first)
$(DRIVE_BIN): $(BOOT_LIB)

# the test signs its own images: orlp's sign.c and keypair.c, for the test only
BOOT_TEST_SIGN := $(OUT)/third_party/ed25519/sign.o $(OUT)/third_party/ed25519/keypair.o
$(OUT)/tests/test_boot: $(UNIT_DIR)/test_boot.c $(UNIT_DIR)/test_support.h $(BOOT_LIB) $(BOOT_TEST_SIGN) $(CORE_LIB)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  TEST    $@")
	$(Q)$(CC) $(UNIT_CFLAGS) $(FW_INC) $(BOOT_INC) $< $(BOOT_TEST_SIGN) $(BOOT_LIB) $(CORE_LIB) -lcmocka \
		$(HOST_LDLIBS) -o $@
UNIT_BINS += $(OUT)/tests/test_boot
unit host-all: $(OUT)/tests/test_boot

# ---- the port bench: the image's update and boot code on the flash model ----
define PORT_UPDATE_RULES
$$($(1)_POUT)/fw/boot/%.o: $(BOOT_DIR)/%.c $(TP_STAMP)
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC bench $$@")
	$$(Q)$$(CC) $$(PORT_FW_CFLAGS) $$(FW_INC) $$(BOOT_INC) $$($(1)_PDEFS) -c $$< -o $$@
$$($(1)_POUT)/fw/boot/sha256_pkg.o: $(BOOT_DIR)/sha256_pkg.c $(TP_STAMP)
	@mkdir -p $$(@D)
	$$(Q)$$(CC) $$(TP_CFLAGS) -O2 -fno-pie -c $$< -o $$@
$$($(1)_POUT)/fw/boot/image_key.o: $(KEY_C)
	@mkdir -p $$(@D)
	$$(Q)$$(CC) $$(PORT_FW_CFLAGS) $$(FW_INC) $$(BOOT_INC) -c $$< -o $$@
$$($(1)_POUT)/fw/ed25519/%.o: $(THIRD_PARTY)/ed25519/%.c $(TP_STAMP)
	@mkdir -p $$(@D)
	$$(Q)$$(CC) $$(TP_CFLAGS) -O2 -fno-pie -c $$< -o $$@
endef

# the drive's side of an update (firmware/app/update.c) on the HAL in memory, slots in memory
$(OUT)/tests/test_update: $(UNIT_DIR)/test_update.c $(UNIT_DIR)/test_support.h $(OUT)/app/update.o $(APP_OBJ) \
		$(PROTO_OBJ) $(HAL_MEM_OBJ) $(NVM_FILE_OBJ) $(BOOT_LIB) $(BOOT_TEST_SIGN) $(CANOPEN_LIB) $(CORE_LIB)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  TEST    $@")
	$(Q)$(CC) $(UNIT_CFLAGS) $(FW_INC) $(BOOT_INC) -Ifirmware/port/sil $< $(OUT)/app/update.o $(APP_OBJ) \
		$(PROTO_OBJ) $(HAL_MEM_OBJ) $(NVM_FILE_OBJ) $(BOOT_TEST_SIGN) $(BOOT_LIB) $(CANOPEN_LIB) $(CORE_LIB) \
		-lcmocka $(HOST_LDLIBS) -o $@
UNIT_BINS += $(OUT)/tests/test_update
unit host-all: $(OUT)/tests/test_update
