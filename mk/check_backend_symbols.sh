#!/bin/sh
# check_backend_symbols.sh NM OBJECT... - every external symbol an object of
# one numeric backend defines (a file named *_f32.o or *_q16.o) carries that
# backend's suffix (firmware/core/names.h, gen/registry_names.h).
#
# Both backends link into one program (the Linux drive, the SIL library) from
# one archive. A symbol left out of names.h is defined without a suffix by
# both; the archive then supplies whichever member the linker meets first,
# and the other backend silently calls it (the fixed-point drive running the
# float law). This check makes that a build error. Exit 1 naming each symbol.
nm=$1
shift
status=0
for obj in "$@"; do
    case $obj in
    *_f32.o) suffix=_f32 ;;
    *_q16.o) suffix=_q16 ;;
    *) continue ;;
    esac
    bad=$($nm -g --defined-only "$obj" | awk -v s="$suffix" 'NF >= 3 && substr($3, length($3) - 3) != s { print $3 }')
    for sym in $bad; do
        echo "error: $obj defines '$sym' without the suffix $suffix: add it to firmware/core/names.h" >&2
        status=1
    done
done
exit $status
