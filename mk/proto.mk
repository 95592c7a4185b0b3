# The generated sources. `make gen` runs every generator, in the order their
# inputs need (host/haac/proto/gen.py says which and why): from
#   firmware/proto/haac.dbc            the message set (the source of truth)
#   firmware/proto/haac_params.toml    the controller parameters
#   firmware/proto/haac_registry.toml  the control laws, their presets, the plant models
#   firmware/proto/haac_telemetry.toml the telemetry frames
#   firmware/proto/haac_od.toml        the CANopen dictionary
# it writes firmware/proto/gen/ (the C, the build's law and model sources,
# the stack hints), the DBC's ParamId and Controller lines, the EDS,
# host/haac/proto/telemetry_table.py, docs/protocol.md and docs/canopen-od.md.
# `make gen-check` writes nothing and fails naming every stale file;
# tests/host/test_gen.py does the same. The older names (proto, params,
# telemetry, od, protocol-doc) run all of it too, so that no step is left out.
PROTO_DBC := firmware/proto/haac.dbc
PROTO_GEN_DIR := firmware/proto/gen
VENV_PY := .venv/bin/python

.PHONY: gen gen-check proto params telemetry od trace protocol-doc
gen:
	$(Q)$(VENV_PY) -m haac.proto.gen

gen-check:
	$(Q)$(VENV_PY) -m haac.proto.gen --check

proto params telemetry od trace protocol-doc: gen
