"""The controller parameters' one table (firmware/proto/haac_params.toml) and what is made from it:
the committed C header and table, the DBC's ParamId part, the host's --param checks."""

import re
from pathlib import Path

import pytest

from haac.commands.common import parse_param
from haac.errors import UsageError
from haac.proto import params
from haac.proto.codec import load_db

REPO = Path(__file__).resolve().parents[2]
TABLE = params.load()


@pytest.mark.parametrize("rel", sorted(params.outputs(TABLE, (REPO / "firmware/proto/haac.dbc").read_text())))
def test_generated_files_are_fresh(rel):
    """Every file made by `make params` is what the table makes now (the DBC: its ParamId lines)."""
    want = params.outputs(TABLE, (REPO / "firmware/proto/haac.dbc").read_text())[rel]
    assert (REPO / rel).read_text() == want, f"{rel} is stale: run `make proto`"


def test_dbc_param_id_follows_the_table():
    """ParamSet and ParamGet (as cantools reads the DBC) take exactly the table's ids, by its names,
    and their Index and Value signals reach every element and every value of the table."""
    db = load_db(REPO / "firmware/proto/haac.dbc")
    names = {p.id: p.dbc_name for p in TABLE.params}
    carriers = [m for m in db.messages if any(s.name == "ParamId" for s in m.signals)]
    assert sorted(m.name for m in carriers) == ["ParamGet", "ParamSet"]
    for m in carriers:
        sig = m.get_signal_by_name("ParamId")
        assert (sig.minimum, sig.maximum) == (min(names), max(names)), m.name
        assert {int(k): str(v) for k, v in sig.choices.items()} == names, m.name
        index = m.get_signal_by_name("Index")
        assert index.maximum >= max(p.count for p in TABLE.params) - 1, m.name
    value = db.get_message_by_name("ParamSet").get_signal_by_name("Value")
    assert all(value.minimum <= p.min and p.max <= value.maximum for p in TABLE.params)


def test_stale_dbc_range_is_found(tmp_path):
    """A DBC whose ParamId range lags the table (as after adding a row by hand) is rewritten."""
    dbc = (REPO / "firmware/proto/haac.dbc").read_text()
    n = len(TABLE.params)
    stale = dbc.replace(f"[1|{n}]", f"[1|{n - 1}]")
    assert stale != dbc
    assert params.render_dbc(TABLE, stale) == dbc


def test_sizes_and_flag_ranges_match_the_c_headers():
    config = (REPO / "firmware/include/haac_config.h").read_text()
    assert int(re.search(r"#define HAAC_MAX_JOINTS (\d+)", config).group(1)) == TABLE.joints
    assert int(re.search(r"#define HAAC_MAX_PARAMS (\d+)", config).group(1)) == TABLE.n_params
    hdr = (REPO / "firmware/core/ctrl_params.h").read_text()
    assert TABLE.by_name("features").max == int(re.search(r"#define CTRL_F_ALL (0x[0-9A-F]+)u", hdr).group(1), 16)
    assert TABLE.by_name("kappa2_source").max == int(re.search(r"KAPPA2_SRC_DESIRED = (\d+)", hdr).group(1))


@pytest.mark.parametrize("item, message", [
    ("kappa2_source=2", r"--param kappa2_source\[0\] = 2: outside 0\.\.1$"),
    ("kf[2]=1", r"--param kf\[2\] = 1: index outside 0\.\.1 \(kf has 2 elements\)"),
    ("kappa1[1]=1", r"--param kappa1\[1\] = 1: index outside 0\.\.0"),
    ("period_us=99", r"--param period_us\[0\] = 99: outside 100\.\.1250 us"),
    ("period_us=1000.5", r"period_us is an integer"),
    ("kf=-5", r"--param kf\[0\] = -5: outside 0\.\.10000 N m s/rad"),
    ("st_inertia_kgm2[1]=0", r"outside 0\.001\.\.10000 kg m\^2"),
])
def test_param_errors_name_the_parameter_and_its_range(item, message):
    with pytest.raises(UsageError, match=message):
        parse_param(item)


def test_params_in_range_pass():
    assert parse_param("kf[1]=150") == ("kf", 1, 150.0)
    for p in TABLE.params:
        for v in (p.min, p.max):
            assert parse_param(f"{p.name}[{p.count - 1}]={v!r}") == (p.name, p.count - 1, v)


def test_refusals_name_the_parameter():
    assert params.label(12, 1) == "kf[1]"
    assert params.label(200, 0) == "200[0]"


@pytest.mark.parametrize("edit, message", [
    (lambda s: s.replace('id = 2\nname = "features"', 'id = 3\nname = "features"'), "expected 2, got 3"),
    (lambda s: s.replace('name = "lambda"', 'name = "kf"'), "defined twice"),
    (lambda s: s.replace("default = 1250", "default = 2000"), "outside 100..1250"),
    (lambda s: s.replace("max = 30000\ndefault = 500", "max = 40000\ndefault = 500"), "Q16.16"),
    (lambda s: s.replace('name = "kappa1"', 'name = "kappa1"\nlen = 2'), "unknown keys"),
    (lambda s: s.replace("min = 100\nmax = 1250", "min = 100.5\nmax = 1250"), "u32"),
])
def test_bad_tables_are_refused(tmp_path, edit, message):
    src = (REPO / "firmware/proto/haac_params.toml").read_text()
    bad = edit(src)
    assert bad != src
    p = tmp_path / "params.toml"
    p.write_text(bad)
    with pytest.raises(params.ParamsError, match=message):
        params.load(p)


def test_package_table_is_the_firmware_one():
    """The host reads the same file the firmware is generated from (a link in a checkout)."""
    assert params.PARAMS_PATH.resolve() == (REPO / "firmware/proto/haac_params.toml").resolve()
