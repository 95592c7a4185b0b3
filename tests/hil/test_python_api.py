"""docs/python-api.md's example script, run as written against the Linux drive on vcan."""

import contextlib
import io
import re
import runpy
import sys

from conftest import REPO
from haac.link.can import CanLink
from haac.hil.firmware import FirmwareProcess


def test_the_documented_example_runs_against_the_linux_drive(iface, tmp_path, monkeypatch):
    text = (REPO / "docs" / "python-api.md").read_text()
    script = re.search(r"## Example.*?```python\n(.*?)```", text, re.S).group(1)
    assert 'channel="vcan0"' in script
    (tmp_path / "example.py").write_text(script.replace('channel="vcan0"', f'channel="{iface}"'))
    # as the page says: lockstep, the wall-clock watchdog relaxed for a slow host (the TCG guest)
    fw = FirmwareProcess(iface, sync="sensor", comm_timeout=10, comm_timeout_wall=4000,
                         log_path=tmp_path / "firmware.log")
    try:
        link = CanLink(iface)
        try:
            fw.wait_idle(link)
        finally:
            link.close()
        # run as `python example.py` would, in this process: a new interpreter costs minutes in the TCG guest
        monkeypatch.chdir(tmp_path)
        monkeypatch.setattr(sys, "argv", ["example.py"])
        with contextlib.redirect_stdout(io.StringIO()) as printed:
            runpy.run_path("example.py", run_name="__main__")
        stdout = printed.getvalue()
    finally:
        status = fw.stop()
    print(stdout)
    assert status == 0, (tmp_path / "firmware.log").read_text()
    assert "status: Status(state='Idle'" in stdout
    assert "Kf[1] = 150.0 read back 150.0" in stdout and "refused: ERange in Idle" in stdout
    assert "telemetry: 100 records" in stdout
    assert "accelerometer: 800 samples, last index 799" in stdout
    assert "fault: None state: Idle" in stdout
    rms = float(re.search(r"rms error joint 1 over the last 0.5 s: (\S+) rad", stdout).group(1))
    assert rms < 0.2
