# The CAN message set: firmware/proto/haac.dbc is the source of truth.
# `make proto` regenerates the C pack/unpack code from it with cantools
# (integer raw values only: no floating point in the generated code);
# tests/host/test_protocol.py fails when the committed files differ from a
# fresh generation, and `make protocol-doc` rewrites docs/protocol.md.
# The controller parameters are one table, firmware/proto/haac_params.toml:
# `make params` writes firmware/proto/gen/ctrl_params_{gen.h,table.inc},
# gen/ctrl_cfg_{fields,convert}.h and the DBC's ParamId lines; `make proto` runs it first, then everything the
# DBC and the table feed (the C code, the CANopen dictionary, protocol.md);
# tests/host/test_params.py fails when any of them is stale.
PROTO_DBC := firmware/proto/haac.dbc
PROTO_GEN_DIR := firmware/proto/gen
VENV_PY := .venv/bin/python

.PHONY: proto params protocol-doc
proto: params
	$(Q)$(VENV_PY) -m haac.proto.gen_c $(PROTO_DBC) $(PROTO_GEN_DIR)
	$(Q)$(VENV_PY) -m haac.proto.layout
	$(Q)$(VENV_PY) -m haac.proto.od
	$(Q)$(VENV_PY) -m haac.proto.trace
	$(Q)$(VENV_PY) -m haac.proto.doc $(PROTO_DBC) docs/protocol.md

params:
	$(Q)$(VENV_PY) -m haac.proto.params

protocol-doc:
	$(Q)$(VENV_PY) -m haac.proto.doc $(PROTO_DBC) docs/protocol.md

# The telemetry table: firmware/proto/haac_telemetry.toml (frames, signal
# sources, run.csv columns; layouts from the DBC). `make telemetry` writes the
# drive's send list (firmware/proto/gen/haac_telem.{h,c}) and the host's
# table (host/haac/proto/telemetry_table.py); tests/host/test_telemetry.py
# fails when they are stale.
.PHONY: telemetry
telemetry:
	$(Q)$(VENV_PY) -m haac.proto.telemetry

# What the trace samples (docs/trace.md): the telemetry table's signals and
# the dictionary's scales. `make trace` writes firmware/proto/gen/haac_trace.{h,c}
# (host/haac/proto/trace.py; also run by make proto); tests/host/test_trace_gen.py
# fails when they are stale.
.PHONY: trace
trace:
	$(Q)$(VENV_PY) -m haac.proto.trace
