/*
 * registry_law_cases.inc - ctrl_step's cases, one per law (inside its switch).
 * Generated from firmware/proto/haac_registry.toml by `make gen` (host/haac/proto/registry.py);
 * do not edit: tests/host/test_registry.py fails when it is stale.
 */
case CTRL_HAAC: return haac_step(cfg, st, in, out);
case CTRL_PDAC: return pdac_step(cfg, st, in, out);
case CTRL_SMAC: return smac_step(cfg, st, in, out);
