"""`haac flash`: bad input is refused in one line, exit status 2, before anything is sent (the
transfers themselves run over vcan: tests/hil/test_update.py)."""

import subprocess
import sys
from pathlib import Path

import pytest
from cryptography.hazmat.primitives.asymmetric.ed25519 import Ed25519PrivateKey

from haac import image as im

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def himg(tmp_path_factory):
    key = Ed25519PrivateKey.generate()
    path = tmp_path_factory.mktemp("img") / "v1.himg"
    path.write_bytes(b"".join(im.sign(bytes(64), key, board_id=0x04050001, version=im.parse_version("1.0.0"),
                                      param_layout=0x11, load_address=im.SLOT_LOAD_ADDRESS[slot]).to_bytes()
                              for slot in (0, 1)))
    return path


def haac(*args):
    p = subprocess.run([sys.executable, "-m", "haac", "flash", *map(str, args)], capture_output=True, text=True,
                       cwd=REPO)
    return p.returncode, p.stderr.strip()


@pytest.mark.parametrize("args, says", [
    (["--node", "200", "--protocol", "canopen"], "node 200: a CANopen node-ID is 1..127"),
    (["--node", "0", "--protocol", "canopen"], "node 0: a CANopen node-ID is 1..127"),
    (["--node", "9"], "node 9:"),
    (["--node", "3", "--protocol", "canopen", "--allow-downgrade"], "sign the image with `haac image sign "
                                                                     "--allow-downgrade`"),
    (["--node", "3", "--protocol", "canopen", "--can", "nosuch0"], "--can nosuch0: no such interface"),
    (["--protocol", "canopen"], "give --node N or --nodes LIST"),
    (["--node", "3", "--protocol", "canopen", "--timeout", "0"], "--timeout 0.0: expected a time > 0 s"),
])
def test_bad_input_is_one_line_exit_2(himg, args, says):
    rc, err = haac(himg, *args)
    assert rc == 2, err
    assert says in err and len(err.splitlines()) == 1, err


def test_a_file_that_is_no_image_is_named(tmp_path):
    bad = tmp_path / "x.himg"
    bad.write_bytes(b"not an image")
    rc, err = haac(bad, "--node", "3", "--protocol", "canopen")
    assert rc == 2 and str(bad) in err and len(err.splitlines()) == 1, err
