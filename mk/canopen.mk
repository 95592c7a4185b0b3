# CANopen (CiA 301 + CiA 402): the stack in firmware/canopen, the object
# dictionary generated from firmware/proto/haac_od.toml. Included by the
# top-level Makefile after mk/sources.mk.
#
#   make od        regenerate the dictionary's tables (firmware/proto/gen/
#                  haac_od.{h,c}), the EDS (firmware/proto/haac_drive.eds) and
#                  docs/canopen-od.md; tests/host/test_canopen_od.py checks
#                  that the committed files are fresh
CANOPEN_DIR := firmware/canopen
CANOPEN_SRC := co_od.c co_node.c co_nmt.c co_sdo.c co_pdo.c co_emcy.c co402.c
CANOPEN_GEN_SRC := gen/haac_od.c
FW_INC += -I$(CANOPEN_DIR)

.PHONY: od
od:
	$(Q)$(VENV_PY) -m haac.proto.od

# ---- host build: the stack as a static library, its unit tests ----
CANOPEN_OBJ := $(patsubst %.c,$(OUT)/canopen/%.o,$(CANOPEN_SRC)) \
               $(patsubst %.c,$(OUT)/proto/%.o,$(CANOPEN_GEN_SRC))
CANOPEN_LIB := $(OUT)/libhaac_canopen.a

$(OUT)/canopen/%.o: $(CANOPEN_DIR)/%.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC      $@")
	$(Q)$(CC) $(HOST_CFLAGS) $(FW_INC) -c $< -o $@

$(CANOPEN_LIB): $(CANOPEN_OBJ)
	@$(if $(Q),echo "  AR      $@")
	$(Q)rm -f $@ && ar rcs $@ $^

# the persistent-parameter store (firmware/app/store.c) is tested with them:
# it stores the dictionary's objects
CANOPEN_UNIT := test_canopen test_canopen402 test_canopen_store
CANOPEN_UNIT_BINS := $(patsubst %,$(OUT)/tests/%,$(CANOPEN_UNIT))
STORE_OBJ := $(OUT)/app/store.o

$(CANOPEN_UNIT_BINS): $(OUT)/tests/%: $(UNIT_DIR)/%.c $(UNIT_DIR)/test_support.h $(CANOPEN_LIB) $(STORE_OBJ) \
		$(CORE_LIB)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  TEST    $@")
	$(Q)$(CC) $(UNIT_CFLAGS) $(FW_INC) $< $(if $(filter test_canopen_store,$*),$(STORE_OBJ)) $(CANOPEN_LIB) \
		$(CORE_LIB) -lcmocka $(HOST_LDLIBS) -o $@

UNIT_BINS += $(CANOPEN_UNIT_BINS)
unit host-all: $(CANOPEN_UNIT_BINS)
