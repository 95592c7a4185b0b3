#!/bin/sh
# check_registry.sh CORE_DIR TOML SHA256 "LAWS" "MODELS" - each row of the
# registry has its pieces, and each piece its row; the generated files are
# those of the registry as it is (mk/sources.mk runs it before any build).
#
#   TOML, SHA256   firmware/proto/haac_registry.toml and the digest that
#                  gen/registry.mk was generated from (REGISTRY_SHA256)
#   LAWS           the laws' names (REGISTRY_LAWS)
#   MODELS         object=source pairs (REGISTRY_MODELS)
#
# Each error goes to stderr, naming the row and the file; exit 1 if any.
core=$1
toml=$2
sha=$3
laws=$4
models=$5
status=0
err() {
    echo "error: $*" >&2
    status=1
}

now=$(sha256sum "$toml" | cut -d' ' -f1)
if [ "$now" != "$sha" ]; then
    err "$toml changed since firmware/proto/gen was made from it: run \`make gen\`"
fi
for law in $laws; do
    for f in "ctrl_$law.c" "ctrl_${law}_law.h"; do
        [ -f "$core/$f" ] || err "law '$law' ($toml): $core/$f is missing"
    done
    if [ -f "$core/ctrl_$law.c" ] && ! grep -q "^haac_err_t ${law}_step(" "$core/ctrl_$law.c"; then
        err "law '$law' ($toml): $core/ctrl_$law.c does not define haac_err_t ${law}_step("
    fi
done
for pair in $models; do
    obj=${pair%%=*}
    src=${pair#*=}
    if [ ! -f "$core/$src" ]; then
        err "model object '$obj' ($toml): $core/$src is missing"
    elif ! grep -q "^const haac_model_t $obj = " "$core/$src"; then
        err "model object '$obj' ($toml): $core/$src does not define const haac_model_t $obj"
    fi
done
# the other way: a law's template or a model's file that no row names is never compiled
for f in "$core"/ctrl_*_law.h; do
    [ -f "$f" ] || continue
    law=${f##*/ctrl_}
    law=${law%_law.h}
    case " $laws " in
    *" $law "*) ;;
    *) err "$f has no [[law]] row in $toml (name = \"$law\")" ;;
    esac
done
for f in "$core"/model_*.c; do
    [ -f "$f" ] || continue
    src=${f##*/}
    case $src in model_info.c|model_eval.c) continue ;; esac
    case " $models " in
    *"=$src "*) ;;
    *) err "$f has no [[model]] row in $toml (source = \"$src\")" ;;
    esac
done
exit $status
