"""The registry of laws, presets and models (firmware/proto/haac_registry.toml) and what is made
from it: the committed C, the build's source list, the stack hints, the DBC's Controller tables,
the host's lists and the CLI's choices; and the checks that make an omission an error."""

import argparse
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from haac.proto import frames, params, registry
from haac.proto.codec import load_db

REPO = Path(__file__).resolve().parents[2]
CORE = REPO / "firmware" / "core"
REG = registry.load()
DBC = (REPO / "firmware/proto/haac.dbc").read_text()


@pytest.mark.parametrize("rel", sorted(registry.outputs(REG, DBC)))
def test_generated_files_are_fresh(rel):
    """Every file the registry makes is what it makes now (the DBC: its Controller lines)."""
    assert (REPO / rel).read_text() == registry.outputs(REG, DBC)[rel], f"{rel} is stale: run `make gen`"


def test_sources_exist():
    registry.check_sources(REG)


def test_dbc_controller_tables_follow_the_laws():
    """Every Controller signal (as cantools reads the DBC) takes exactly the laws' ids, by their DBC names."""
    db = load_db(REPO / "firmware/proto/haac.dbc")
    names = {law.id: law.dbc for law in REG.laws}
    carriers = [(m, s) for m in db.messages for s in m.signals if s.name == "Controller"]
    assert sorted(m.name for m, _ in carriers) == ["Heartbeat", "SegmentInfo", "TelemStatus"]
    for m, s in carriers:
        assert (s.minimum, s.maximum) == (0, max(names)), m.name
        assert {int(k): str(v) for k, v in s.choices.items()} == names, m.name


def test_a_stale_dbc_range_is_rewritten():
    """A Controller range left at [0|1] (as after adding a law by hand) is what the generator rewrites."""
    hi = REG.laws[-1].id
    stale = re.sub(rf"^( SG_ Controller : .*)\[0\|{hi}\]", rf"\g<1>[0|{hi - 1}]", DBC, flags=re.M)
    assert stale != DBC
    assert registry.render_dbc(REG, stale) == DBC


def test_host_lists_are_the_registry():
    assert frames.CONTROLLERS == {law.name: law.id for law in REG.laws}
    assert frames.PRESETS == {p.name: p.id for p in REG.presets}
    assert frames.MODELS == {m.name: m.id for m in REG.models}
    from haac.run import scenario
    assert scenario.MODELS is frames.MODELS and scenario.CONTROLLERS is frames.CONTROLLERS


def _choices(parser, option, path=()):
    """The choices of ``option`` in ``parser`` and its subparsers, by subcommand path."""
    out = {}
    for a in parser._actions:
        if option in a.option_strings:
            out[path] = list(a.choices)
        if isinstance(a, argparse._SubParsersAction):
            for name, sub in a.choices.items():
                out.update(_choices(sub, option, (*path, name)))
    return out


@pytest.mark.parametrize("command", ["sim", "hil"])
def test_cli_controller_choices_are_the_laws(command):
    """haac sim, haac hil and haac hil rig offer every law of the registry, in id order."""
    import importlib
    mod = importlib.import_module(f"haac.commands.{command}")
    p = argparse.ArgumentParser()
    mod.add_arguments(p)
    found = _choices(p, "--controller")
    assert found and all(c == list(frames.CONTROLLERS) for c in found.values()), found


def test_linux_drive_names_every_law_and_model():
    """haac-drive's --help lists the registry's laws, presets and models; a bad name is refused
    with the registry's list."""
    from haac.drive import native
    exe = native.ensure(native.DRIVE_BIN)
    out = subprocess.run([exe, "--help"], capture_output=True, text=True, check=True).stdout
    assert f"--controller NAME    {' | '.join(frames.CONTROLLERS)}" in out
    assert f"--model NAME         {' | '.join(frames.MODELS)}" in out
    assert f"--preset NAME        {' | '.join(frames.PRESETS)}" in out
    r = subprocess.run([exe, "--can", "none0", "--controller", "pid"], capture_output=True, text=True)
    assert r.returncode != 0 and ", ".join(list(frames.CONTROLLERS)[:-1]) in r.stderr, r.stderr


# ---- each law reads the parameters its row lists ----

# ctrl_cfg_t fields that ctrl_cfg_init derives by hand (ctrl.h), and the parameters they come from
DERIVED = {"h": {"period_us"},
           "st_h_over_inertia": {"st_inertia_kgm2"}, "st_h2_over_inertia": {"st_inertia_kgm2"},
           "st_h_kappa1_over_inertia": {"st_inertia_kgm2", "kappa1"},
           "st_h_kappa1_over_inertia_sq": {"st_inertia_kgm2", "kappa1"},
           "q_key": {"q_limit_rad"}, "qdot_key": {"qdot_limit_rad_s"}, "qddot_key": {"qddot_limit_rad_s2"},
           "kappa2_block_steps": {"kappa2_window_s"},
           "qddot_filter_keep": {"qddot_filter_hz"}, "qddot_filter_gain": {"qddot_filter_hz"},
           "smac_zeta": {"smac_pbar", "smac_zeta_offset"}}
NOT_PARAMS = {"model", "kind", "n", "m"}


def test_derived_fields_are_known():
    """Every field ctrl.h derives by hand is in DERIVED (so that the next test sees what it reads)."""
    text = (CORE / "ctrl.h").read_text()
    block = text[text.index("/* derived by hand in ctrl_cfg_init */"):text.index("} ctrl_cfg_t;")]
    block = re.sub(r"/\*.*?\*/", "", block, flags=re.S)
    fields = set(re.findall(r"\b(\w+)(?:\[\w+\])?;", block))
    assert fields == set(DERIVED)


def _template_functions():
    """The pieces of ctrl_law_tmpl.h: name -> (cfg fields read, pieces called)."""
    text = (CORE / "ctrl_law_tmpl.h").read_text()
    parts = re.split(r"CTRL_INLINE [^\n]*?LAW\((\w+)\)\(", text)
    return {parts[i]: (set(re.findall(r"cfg->(\w+)", parts[i + 1])), set(re.findall(r"LAW\((\w+)\)", parts[i + 1])))
            for i in range(1, len(parts), 2)}


def _fields_read(law):
    text = (CORE / law.source).read_text() + (CORE / law.template).read_text()
    fields = set(re.findall(r"cfg->(\w+)", text))
    pieces = _template_functions()
    todo = set(re.findall(r"LAW\((ctrl_law_\w+)\)", text))
    seen = set()
    while todo:
        f = todo.pop()
        seen.add(f)
        read, calls = pieces[f]
        fields |= read
        todo |= calls - seen
    return fields


def _params_of(fields):
    pt = params.table()
    by_cfg = {p.cfg: {p.name} for p in pt.params if p.cfg}
    out = set()
    for f in fields - NOT_PARAMS:
        assert f in by_cfg or f in DERIVED, f"cfg->{f}: neither a parameter's field nor a derived one"
        out |= by_cfg.get(f, set()) | DERIVED.get(f, set())
    return out


@pytest.mark.parametrize("law", REG.laws, ids=lambda law: law.name)
def test_law_reads_the_parameters_it_lists(law):
    """The parameters a law's sources read (cfg->..., and the shared pieces of ctrl_law_tmpl.h it
    calls), beyond those every law reads, are the ones its row lists: no more, no fewer."""
    used = _params_of(_fields_read(law)) - set(registry.COMMON_PARAMS)
    assert used == set(law.params), f"{law.name}: reads {sorted(used)}, lists {sorted(law.params)}"


# ---- the registry's own checks ----

def _load(tmp_path, text):
    p = tmp_path / "r.toml"
    p.write_text(text)
    return registry.load(p)


BASE = (REPO / "firmware/proto/haac_registry.toml").read_text()


@pytest.mark.parametrize("edit, message", [
    (("id = 2\nname = \"smac\"", "id = 3\nname = \"smac\""), "ids are 0, 1, ... in order"),
    (('params = ["smac_pbar"', 'params = ["smac_pbar", "ctc_kp"'), "'ctc_kp' is not a parameter"),
    (('params = ["smac_pbar"', 'params = ["lambda", "smac_pbar"'), "every law reads 'lambda'"),
    (('presets.paper = { p_hat0 = "0.95 x nominal" }', "presets.paper = { kf = 1.0 }"), "'kf' is not among the law's"),
    (("presets.paper = { adapt_gain = 0.2 }", "presets.paper = { adapt_gain = 1000 }"), "outside"),
    (('p_hat0 = "0.95 x nominal" }', 'p_hat0 = "0.95 nominal" }'), "'nominal' or 'K x nominal'"),
    (("presets.production = { p_hat0", "presets.sport = { p_hat0"), "presets.sport: no such preset"),
    (("joints = 1\n", "joints = 3\n"), "joints must be 1..2"),
    (("p_nominal = [58.85, 20.0, 18.5]", "p_nominal = [58.85, 20.0]"), "a list of 3 numbers"),
    (("overrides = { q_limit_rad = 30000,", "overrides = { q_limit = 30000,"), "'q_limit' is not a parameter"),
    (('plant = "haac.plant.rig:RIG1"', 'plant = "RIG1"'), "plant must be \"haac.plant.<module>:<ROW>\""),
    (('plant = "haac.plant.rig:RIG1"\n', ""), "plant must be a string"),
])
def test_bad_registry_is_refused(tmp_path, edit, message):
    old, new = edit
    assert old in BASE
    with pytest.raises(registry.RegistryError, match=re.escape(message)):
        _load(tmp_path, BASE.replace(old, new, 1))


def test_a_law_without_presets_is_refused(tmp_path):
    """A law row without presets (the drive would refuse it at every configuration) is a `make gen`
    error naming the law and the table to edit."""
    with pytest.raises(registry.RegistryError) as e:
        _load(tmp_path, BASE.replace("presets.paper = { p_hat0 = \"0.95 x nominal\" }\n", "")
              .replace('presets.production = { p_hat0 = "0.95 x nominal", features = 0x05 }\n', ""))
    msg = str(e.value)
    assert "\n" not in msg
    assert msg.startswith("law 'smac' has no presets") and "firmware/proto/haac_registry.toml" in msg, msg


def test_a_preset_the_law_lacks_is_refused_at_configuration(tmp_path, monkeypatch, capsys):
    """A run asking a law for a preset its row does not give stops before the drive boots, with one
    line naming the law, the preset and the table, in Scenario and in `haac sim`."""
    from haac import cli
    from haac.run.scenario import Scenario

    r = _load(tmp_path, BASE.replace('presets.production = { p_hat0 = "0.95 x nominal", features = 0x05 }\n', ""))
    monkeypatch.setattr(registry, "table", lambda: r)
    with pytest.raises(ValueError, match=r"law 'smac' has no preset 'production' \(it has: paper\)"
                                         r".*firmware/proto/haac_registry.toml presets\.production"):
        Scenario(controller="smac", preset="production")
    Scenario(controller="smac", preset="paper")
    rc = cli.main(["sim", "--controller", "smac", "--preset", "production", "--duration", "0.01",
                   "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip()
    assert rc != 0
    assert err.count("\n") == 0 and "law 'smac' has no preset 'production'" in err, err


def test_a_missing_source_is_named(tmp_path):
    core = tmp_path / "core"
    shutil.copytree(CORE, core)
    (core / "ctrl_pdac_law.h").unlink()
    with pytest.raises(registry.RegistryError, match=r"law 'pdac': firmware/core/ctrl_pdac_law.h is missing"):
        registry.check_sources(REG, core)


def test_a_narrow_controller_signal_is_refused():
    """A law id that the DBC's 4-bit Controller signals cannot carry is an error, not a wrapped value."""
    wide = DBC.replace(" SG_ Controller : 24|8@1+", " SG_ Controller : 24|2@1+")
    r = registry.Registry(presets=REG.presets, laws=REG.laws + tuple(
        registry.Law(id=i, name=f"x{i}", dbc=f"X{i}", label="", desc="", params=(), presets=())
        for i in range(len(REG.laws), 5)), models=REG.models)
    with pytest.raises(registry.RegistryError, match="of 2 bits cannot carry law id 4"):
        registry.render_dbc(r, wide)


# ---- the build's check of the backend names ----

def _object(tmp_path, name, source):
    c = tmp_path / "x.c"
    c.write_text(source)
    obj = tmp_path / name
    subprocess.run(["gcc", "-c", c, "-o", obj], check=True)
    return obj


def test_backend_symbol_check(tmp_path):
    """mk/check_backend_symbols.sh passes a backend object whose names carry its suffix and refuses
    one with a symbol names.h does not map (which one backend would take from the other)."""
    script = REPO / "mk" / "check_backend_symbols.sh"
    good = _object(tmp_path, "ctrl_ctc_q16.o", "int ctc_step_q16(void) { return 1; }\nstatic int x(void) { return 0; }\n"
                   "int (*keep)(void) = x;\n".replace("keep", "keep_q16"))
    assert subprocess.run(["sh", script, "nm", good], capture_output=True).returncode == 0
    bad = _object(tmp_path, "ctrl_ctc_f32.o", "int ctc_step(void) { return 1; }\n")
    r = subprocess.run(["sh", script, "nm", bad], capture_output=True, text=True)
    assert r.returncode == 1
    assert "defines 'ctc_step' without the suffix _f32" in r.stderr


def test_an_unlisted_template_or_model_file_is_named(tmp_path):
    """A law template or a model file that no row names (never compiled) is refused by make gen."""
    core = tmp_path / "core"
    shutil.copytree(CORE, core)
    (core / "ctrl_unlisted_law.h").write_text("")
    with pytest.raises(registry.RegistryError, match=r"firmware/core/ctrl_unlisted_law.h has no \[\[law\]\] row"):
        registry.check_sources(REG, core)
    (core / "ctrl_unlisted_law.h").unlink()
    (core / "model_pendulum.c").write_text("")
    with pytest.raises(registry.RegistryError, match=r"firmware/core/model_pendulum.c has no \[\[model\]\] row"):
        registry.check_sources(REG, core)


# ---- the build's check of the registry (mk/check_registry.sh, run by mk/sources.mk) ----

def _mk_vars():
    text = (REPO / "firmware/proto/gen/registry.mk").read_text()
    return dict(re.findall(r"^(REGISTRY_\w+) := (.*)$", text, re.M))


def _check_registry(core, toml):
    v = _mk_vars()
    return subprocess.run(["sh", REPO / "mk/check_registry.sh", core, toml, v["REGISTRY_SHA256"],
                           v["REGISTRY_LAWS"], v["REGISTRY_MODELS"]], capture_output=True, text=True)


def test_build_check_passes_on_the_tree():
    r = _check_registry(CORE, REPO / "firmware/proto/haac_registry.toml")
    assert r.returncode == 0, r.stderr
    assert _mk_vars()["REGISTRY_SHA256"] == REG.sha256


def _edit(path, old, new):
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))


@pytest.mark.parametrize("mutant, message", [
    ("toml edited", "{toml} changed since firmware/proto/gen was made from it: run `make gen`"),
    ("template missing", "law 'pdac' ({toml}): {core}/ctrl_pdac_law.h is missing"),
    ("source missing", "law 'haac' ({toml}): {core}/ctrl_haac.c is missing"),
    ("step renamed", "law 'smac' ({toml}): {core}/ctrl_smac.c does not define haac_err_t smac_step("),
    ("model file missing", "model object 'model_rig1' ({toml}): {core}/model_rig1.c is missing"),
    ("model object renamed", "model object 'model_arm2_printed' ({toml}): {core}/model_arm2.c does not define"),
    ("template unlisted", "{core}/ctrl_unlisted_law.h has no [[law]] row in {toml} (name = \"unlisted\")"),
    ("model file unlisted", "{core}/model_pendulum.c has no [[model]] row in {toml} (source = \"model_pendulum.c\")"),
])
def test_build_check_names_the_missing_piece(tmp_path, mutant, message):
    """Each piece of a row missing, or a piece without its row, stops the build with a message naming it."""
    core = tmp_path / "core"
    shutil.copytree(CORE, core)
    toml = tmp_path / "r.toml"
    shutil.copy(REPO / "firmware/proto/haac_registry.toml", toml)
    if mutant == "toml edited":
        toml.write_text(toml.read_text() + "# a comment\n")
    elif mutant == "template missing":
        (core / "ctrl_pdac_law.h").unlink()
    elif mutant == "source missing":
        (core / "ctrl_haac.c").unlink()
    elif mutant == "step renamed":
        _edit(core / "ctrl_smac.c", "haac_err_t smac_step(", "haac_err_t smac_step_x(")
    elif mutant == "model file missing":
        (core / "model_rig1.c").unlink()
    elif mutant == "model object renamed":
        _edit(core / "model_arm2.c", "const haac_model_t model_arm2_printed = ", "const haac_model_t model_arm2p = ")
    elif mutant == "template unlisted":
        (core / "ctrl_unlisted_law.h").write_text("")
    elif mutant == "model file unlisted":
        (core / "model_pendulum.c").write_text("")
    r = _check_registry(core, toml)
    assert r.returncode == 1
    assert message.format(core=core, toml=toml) in r.stderr, r.stderr
