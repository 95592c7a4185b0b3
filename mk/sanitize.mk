# Sanitizer build (docs/static-analysis.md, "Sanitizers").
#
#   make sanitize      clang with ASan + UBSan (-fno-sanitize-recover=all):
#                      every C unit test (both backends, as mk/host.mk builds
#                      them), the SIL library and the Linux drive, into
#                      $(BUILD)/host-asan/; runs the unit tests, then a short
#                      SIL session of each controller and backend through the
#                      sanitized library (tests/fuzz/sil_sanitized.py)
#   make sanitize-build  the same without running anything
#
# No rules of its own for the objects: the recursive make reuses mk/host.mk
# with CC, OUT and the flags overridden on its command line, so the sanitized
# build is the same build with other flags. $(BUILD)/host-asan/haac-drive is
# what a HIL scenario runs with HAAC_DRIVE_BIN (tests/hil/test_hil_sanitized.py).

SAN_CC ?= clang
SAN_OUT := $(BUILD)/host-asan
SAN_FLAGS := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
# halt on the first report, with a stack; leaks are errors in the tests
SAN_ENV := ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1 \
           UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
SAN_MAKE = $(SAN_ENV) $(MAKE) --no-print-directory CC=$(SAN_CC) CCNAME=$(SAN_CC)-asan-ubsan OUT=$(SAN_OUT) \
           HOST_CFLAGS="$(FW_CFLAGS) -fPIC $(SAN_FLAGS)" HOST_LDLIBS="-lm $(SAN_FLAGS)" \
           SIL_LDFLAGS=-shared-libsan
# the sanitized shared library is loaded into an uninstrumented python: the
# ASan runtime has to be preloaded; python's own allocations are not ours.
# The library links the shared runtime (-shared-libsan), so that -z defs
# finds the sanitizers' symbols at link time
SAN_RT = $(shell $(SAN_CC) -print-file-name=libclang_rt.asan-x86_64.so)

.PHONY: sanitize sanitize-build
sanitize-build:
	+$(Q)$(SAN_MAKE) $(SAN_OUT)/libhaac_sil.so $(SAN_OUT)/haac-drive \
	    $(foreach t,$(UNIT_BACKEND),$(SAN_OUT)/tests/$(t)_f32 $(SAN_OUT)/tests/$(t)_q16) \
	    $(foreach t,$(UNIT_NEUTRAL),$(SAN_OUT)/tests/$(t))

# the sanitized Linux drive alone, made on the host before make hil boots its guest
.PHONY: sanitize-drive
sanitize-drive:
	+$(Q)$(SAN_MAKE) $(SAN_OUT)/haac-drive

sanitize: sanitize-build
	+$(Q)$(SAN_MAKE) unit
	$(Q)LD_PRELOAD=$(SAN_RT) ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	    $(VENV_PY) tests/fuzz/sil_sanitized.py $(SAN_OUT)/libhaac_sil.so
	$(Q)$(SAN_OUT)/haac-drive --help >/dev/null
	@echo "sanitize: unit tests, SIL sessions and haac-drive clean under ASan+UBSan ($(SAN_OUT))"
