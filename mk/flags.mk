# Compiler flags shared by every firmware build (host and targets).
# Warnings are errors everywhere; -std=c99 -Wpedantic keeps the code portable.
WARNINGS := -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Werror \
            -Wstrict-prototypes -Wmissing-prototypes -Wundef -Wdouble-promotion \
            -Wcast-align -Wvla
# Reproducible float: no contraction into FMA, no errno from sqrtf.
FPFLAGS := -ffp-contract=off -fno-math-errno
FW_CFLAGS := -std=c99 $(WARNINGS) $(FPFLAGS) -O2 -g -MMD -MP
FW_INC := -Ifirmware/include -Ifirmware/core -Ifirmware/hal -Ifirmware/proto -Ifirmware/app
