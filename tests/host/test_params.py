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
    """Every file made by `make gen` is what the table makes now (the DBC: its ParamId lines)."""
    want = params.outputs(TABLE, (REPO / "firmware/proto/haac.dbc").read_text())[rel]
    assert (REPO / rel).read_text() == want, f"{rel} is stale: run `make gen`"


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


# ---- ctrl_cfg_t and its conversion, the store's layout id (gen/ctrl_cfg_*.h, CTRL_PARAMS_LAYOUT_ID)

CONVERT = (REPO / "firmware/proto/gen/ctrl_cfg_convert.h").read_text()
FIELDS = (REPO / "firmware/proto/gen/ctrl_cfg_fields.h").read_text()


def _cfg_init_body():
    src = (REPO / "firmware/core/ctrl_common.c").read_text()
    start = src.index("haac_err_t ctrl_cfg_init(")
    return src[start:src.index("\n}\n", start)]


def test_each_row_is_converted_as_its_to_says():
    """The generated conversion of every row, statement by statement, is what `to` promises
    (num: num_from_float, copy: the integer, per_step: num_gain_make of period x value), and a
    row marked none has no generated field or conversion."""
    for p in TABLE.params:
        ix = "[i]" if p.dim != "scalar" else ""
        want = {"num": f"cfg->{p.cfg}{ix} = num_from_float(p->{p.name}{ix});",
                "copy": f"cfg->{p.cfg}{ix} = p->{p.name}{ix};",
                "per_step": f"if (num_gain_make(h * p->{p.name}{ix}, &cfg->{p.cfg}{ix}) != HAAC_OK) {{",
                "none": None}[p.to]
        if want is None:
            assert f"p->{p.name}" not in CONVERT and f"/* {p.name} */" not in FIELDS, p.name
            continue
        assert CONVERT.count(want) == 1, f"{p.name}: {want!r} not in ctrl_cfg_convert.h"
        ctype = params.CONVERSIONS[p.to]
        assert re.search(rf"^    {ctype} {p.cfg}{re.escape(params._c_dim(p))};", FIELDS, re.M), p.name


def test_rows_not_converted_are_derived_by_hand():
    """A row with to = "none" has no generated conversion: the hand-written part of ctrl_cfg_init
    must read it, or setting it would change nothing. The generated fields are not set again by hand."""
    body = _cfg_init_body()
    for p in TABLE.params:
        if p.to == "none":
            assert f"p->{p.name}" in body, f"{p.name} (to = none) is not read by ctrl_cfg_init"
        else:
            assert not re.search(rf"cfg->{p.cfg}(\[i\])? =", body), f"cfg->{p.cfg} is generated and set by hand"
    for call in ("ctrl_cfg_convert_scalars(cfg, p, h)", "ctrl_cfg_convert_joint(cfg, p, h, i)",
                 "ctrl_cfg_convert_param(cfg, p, h, i)"):
        assert call in body, call


def test_conversion_rows_are_checked(tmp_path):
    src = (REPO / "firmware/proto/haac_params.toml").read_text()
    for edit, message in [
        (lambda s: s.replace('name = "kf"', 'name = "kf"\nto = "copy"'), "does not fit type"),
        (lambda s: s.replace('name = "features"', 'name = "features"\nto = "num"'), "does not fit type"),
        (lambda s: s.replace('name = "kf"', 'name = "kf"\nto = "int"'), "to must be one of"),
        (lambda s: s.replace('name = "kf"', 'name = "kf"\ncfg = "lambda"'), "field 'kf'|field 'lambda'"),
        (lambda s: s.replace('to = "none"', 'to = "none"\ncfg = "x"', 1), "no ctrl_cfg_t field"),
    ]:
        bad = edit(src)
        assert bad != src
        (tmp_path / "p.toml").write_text(bad)
        with pytest.raises(params.ParamsError, match=message):
            params.load(tmp_path / "p.toml")


def _with(tmp_path, edit):
    src = (REPO / "firmware/proto/haac_params.toml").read_text()
    out = edit(src)
    assert out != src
    (tmp_path / "p.toml").write_text(out)
    return params.load(tmp_path / "p.toml")


NEW_ID = len(TABLE.params) + 1
NEW_ROW = (f'\n[[param]]\nid = {NEW_ID}\nname = "new_gain"\ndim = "joints"\nmin = 0\nmax = 10\n'
           'unit = "rad/s"\ndesc = "a row added after the last"\n')


def test_a_new_row_is_all_the_c_side_needs(tmp_path):
    """A row added to the table alone gives its enum, ctrl_params_t field, range row, ctrl_cfg_t
    field and conversion, and a new layout id."""
    t = _with(tmp_path, lambda s: s + NEW_ROW)
    out = params.outputs(t, (REPO / "firmware/proto/haac.dbc").read_text())
    gen = "firmware/proto/gen/"
    assert f"PARAM_NEW_GAIN = {NEW_ID}," in out[gen + "ctrl_params_gen.h"]
    assert "float new_gain[HAAC_MAX_JOINTS];" in out[gen + "ctrl_params_gen.h"]
    assert "offsetof(ctrl_params_t, new_gain), 0.0f, 10.0f, 0.0f}" in out[gen + "ctrl_params_table.inc"]
    assert "num_t new_gain[HAAC_MAX_JOINTS];" in out[gen + "ctrl_cfg_fields.h"]
    assert "cfg->new_gain[i] = num_from_float(p->new_gain[i]);" in out[gen + "ctrl_cfg_convert.h"]
    assert f'{NEW_ID} "NewGain"' in out["firmware/proto/haac.dbc"]
    assert t.layout_id != TABLE.layout_id


@pytest.mark.parametrize("edit, changes", [
    (lambda s: s + NEW_ROW, True),                                                  # a row added
    (lambda s: s.replace('name = "kappa1"', 'name = "kappa_one"'), True),           # renamed
    (lambda s: s.replace('name = "kappa1"', 'name = "kappa1"\ndim = "joints"'), True),  # dimension
    (lambda s: s.replace('name = "smac_pbar"\ndim = "params"', 'name = "smac_pbar"\ndim = "joints"'), True),
    (lambda s: s.replace("joints = 2", "joints = 3"), True),                        # sizes
    (lambda s: s.replace('name = "kappa2_max"\nmin = 0\nmax = 30000', 'name = "kappa2_max"\nmin = 0\nmax = 20000'),
     False),                                                                        # a range
    (lambda s: s.replace("default = 200", "default = 210"), False),                 # a default
    (lambda s: s.replace('cfg = "torque_max"', 'cfg = "torque_lim"'), False),       # a ctrl_cfg_t name
    (lambda s: s.replace('desc = "super-twisting', 'desc = "the super-twisting'), False),
])
def test_layout_id_follows_what_a_stored_record_depends_on(tmp_path, edit, changes):
    """The layout id (word 1 of a stored record) changes with ids, names, dimensions, types and
    sizes, and not with ranges, defaults, conversions or documentation."""
    t = _with(tmp_path, edit)
    assert (t.layout_id != TABLE.layout_id) == changes
    assert 1 <= t.layout_id <= 255


def test_type_change_changes_the_layout_id(tmp_path):
    t = _with(tmp_path, lambda s: s.replace('name = "kappa2_source"\ntype = "u32"', 'name = "kappa2_source"'))
    assert t.layout_id != TABLE.layout_id


def test_the_store_writes_and_checks_the_layout_id():
    """store.c puts CTRL_PARAMS_LAYOUT_ID into word 1 of the record it writes and compares it when
    loading (tests/unit/test_canopen_store.c shows that of a record of another layout only the
    communication set is loaded)."""
    hdr = (REPO / "firmware/proto/gen/ctrl_params_gen.h").read_text()
    assert f"#define CTRL_PARAMS_LAYOUT_ID 0x{TABLE.layout_id:02X}u" in hdr
    store = (REPO / "firmware/app/store.c").read_text()
    assert re.search(r"#define FORMAT_WORD .*CTRL_PARAMS_LAYOUT_ID << 24", store)
    assert "(head[1] >> 24) == (FORMAT_WORD >> 24) ? (uint8_t)STORE_SET_ALL : (uint8_t)STORE_SET_COMM" in store
    assert "put_word(&w, FORMAT_WORD | ((uint32_t)flags << 16));" in store
