"""haac ident apply: P-hat written to a drive as PHat0 with PMin/PMax around it, stored, and
there after a power cycle (the in-process drive on python-can's virtual bus with a store file)."""

import itertools
import json

import can
import numpy as np
import pytest

from haac.cli import main
from haac.drive import Drive
from haac.drive.silbus import SilNode

P = [11.71, 3.912, 5.2013]
HALF = [0.0017, 0.30, 0.001]  # p2's interval wide: its box is 3 x the half-width, not the 20 %
_channels = itertools.count()


def _ident(tmp_path, **over):
    res = {"model": "arm2", "p_hat": P, "ci95_halfwidth": HALF, **over}
    f = tmp_path / "ident.json"
    f.write_text(json.dumps(res))
    return f


@pytest.fixture
def node(tmp_path, monkeypatch):
    channel = f"ident-apply-{next(_channels)}"
    n = SilNode(can.Bus(interface="virtual", channel=channel), protocol="dbc", node_id=2,
                store=tmp_path / "drive.store").start()
    monkeypatch.setattr(can, "Bus", lambda **kw: can.interface.Bus(interface="virtual", channel=channel))
    monkeypatch.setattr("haac.link.can.check_can_interface", lambda iface: None)
    yield n, channel
    n.close()


def _read(channel):
    bus = can.interface.Bus(interface="virtual", channel=channel)
    try:
        d = Drive(bus, node=2)
        return {name: [d.get(name, i) for i in range(3)] for name in ("PHat0", "PMin", "PMax")}
    finally:
        bus.shutdown()


def test_apply_writes_the_seed_and_it_survives_a_power_cycle(node, tmp_path, capsys):
    n, channel = node
    before = _read(channel)
    assert before["PHat0"] == [0.0, 0.0, 0.0]  # the paper's P-hat(0) = 0
    rc = main(["ident", "apply", str(_ident(tmp_path)), "--node", "2", "--can", "vcan9"])
    assert rc == 0
    assert "stored (record" in capsys.readouterr().out
    n.power_cycle(off_s=0.05)
    back = _read(channel)
    w = np.maximum(0.2 * np.abs(P), 3 * np.array(HALF))
    np.testing.assert_allclose(back["PHat0"], P, rtol=1e-6)
    np.testing.assert_allclose(back["PMin"], np.array(P) - w, rtol=1e-6)
    np.testing.assert_allclose(back["PMax"], np.array(P) + w, rtol=1e-6)


def test_no_store_is_lost_at_the_power_cycle(node, tmp_path):
    n, channel = node
    assert main(["ident", "apply", str(_ident(tmp_path)), "--node", "2", "--can", "vcan9", "--no-store"]) == 0
    assert _read(channel)["PHat0"] == pytest.approx(P, rel=1e-6)
    n.power_cycle(off_s=0.05)
    assert _read(channel)["PHat0"] == [0.0, 0.0, 0.0]


@pytest.mark.parametrize("make,reason", [
    (lambda d: d / "missing.json", "No such file or directory"),
    (lambda d: _ident(d, model="rig1"), "model 'rig1': apply seeds the arm's P-hat (arm2, arm2-printed)"),
    (lambda d: _ident(d, model="arm3"), "model 'arm3': apply seeds the arm's P-hat"),
    (lambda d: _ident(d, p_hat=P[:2]), "p_hat must be 3 finite numbers"),
    (lambda d: (d / "x.json").write_text("{") and d / "x.json", "not JSON"),
    (lambda d: _ident(d, p_hat=[1e9, 1.0, 1.0]), "p_hat0"),
])
def test_bad_input_is_one_line_exit_2_before_the_bus(cli, tmp_path, make, reason):
    rc, so, se = cli("ident", "apply", make(tmp_path), "--can", "nosuchcan0")
    assert rc == 2 and se.count("\n") == 1 and se.startswith("haac ident: error: "), se
    assert reason in se, se
