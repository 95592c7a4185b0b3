"""`haac hil --protocol canopen --node N`: its arguments are checked before
the CAN interface is opened, each with a one-line error."""

import pytest

from haac.cli import main


@pytest.mark.parametrize("argv, message", [
    (["--node", "0", "--protocol", "canopen"], "--node: expected 1..127"),
    (["--node", "128", "--protocol", "canopen"], "--node: expected 1..127"),
    (["--node", "6"], "the DBC protocol addresses nodes 1..5"),
    (["--protocol", "canopen", "--mode", "realtime"], "--protocol canopen runs in lockstep"),
])
def test_bad_arguments_are_one_line(argv, message, tmp_path, capsys):
    code = main(["hil", *argv, "--can", "no-such-can0", "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip()
    assert code != 0
    assert message in err and "\n" not in err
    assert not (tmp_path / "out").exists()
