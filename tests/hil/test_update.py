"""Firmware update over vcan: `haac flash` against Linux drive processes with slots in files
(--slots DIR, docs/update.md). The drive verifies the signed image (orlp's Ed25519, the build's
development key), writes the inactive slot, restarts into it on trial and confirms; the refusals
(another key, another board, a changed byte, a truncated transfer, an older version) leave the
running image as it was; a drive killed during the transfer (a power cut) still starts its image;
an image that never confirms is reverted. Times are printed, not asserted."""

import contextlib
import hashlib
import io
import json
import os
import subprocess
import threading
import time
from pathlib import Path

import can
import pytest
from cryptography.hazmat.primitives.asymmetric.ed25519 import Ed25519PrivateKey

from haac import cli
from haac import image as im
from haac.hil.firmware import FirmwareProcess
from haac.proto import layout
from haac.proto.codec import load_db

REPO = Path(__file__).resolve().parents[2]
DEV_KEY = REPO / "build" / "keys" / "dev-key.pem"
F405 = 0x04050001
LAYOUT = 0x11


@pytest.fixture(scope="module")
def key():
    if not DEV_KEY.exists():
        subprocess.run(["make", "-s", "-C", str(REPO), "update-key"], check=True)
    return im.load_private(DEV_KEY)


def himg(path, key, version, code_bytes=4096, board=F405, seed=0):
    """A .himg with an image for each slot: code of pseudo-random bytes (the Linux drive does not run it)."""
    out = b""
    for slot in (0, 1):
        code = hashlib.shake_256(f"{seed}-{slot}-{version}".encode()).digest(code_bytes)
        out += im.sign(code, key, board_id=board, version=im.parse_version(version), param_layout=LAYOUT,
                       load_address=im.SLOT_LOAD_ADDRESS[slot]).to_bytes()
    path.write_bytes(out)
    return path


def flash(iface, path, *nodes, extra=()):
    """`haac flash` as a user runs it (its CLI, in this process: a Python start is slow in the guest):
    its exit status, its output and its JSON."""
    js = path.with_suffix(".json")
    js.unlink(missing_ok=True)
    spec = ["--node", str(nodes[0])] if len(nodes) == 1 else ["--nodes", ",".join(map(str, nodes))]
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(buf):
        rc = cli.main(["flash", str(path), *spec, "--can", iface, "--quiet", "--json", str(js), *extra])
    print(buf.getvalue())
    return rc, buf.getvalue(), json.loads(js.read_text()) if js.exists() else None


def firmware_info(iface, node, timeout_s=5.0):
    """(Slot, Trial, Reason, Version) of the drive's FirmwareInfo, asked for with UpdateEnd(Info)."""
    db = load_db()
    end, info = db.get_message_by_name("UpdateEnd"), db.get_message_by_name("FirmwareInfo")
    want = layout.frame_id("FirmwareInfo", node, db)
    with can.Bus(interface="socketcan", channel=iface) as bus:
        t_end = time.monotonic() + timeout_s
        while time.monotonic() < t_end:
            bus.send(can.Message(arbitration_id=layout.frame_id("UpdateEnd", node, db),
                                 data=end.encode({"Op": 3, "Flags": 0}), is_extended_id=False))
            t_ask = time.monotonic() + 0.5
            while time.monotonic() < t_ask:
                m = bus.recv(0.1)
                if m is not None and m.arbitration_id == want:
                    d = info.decode(bytes(m.data), decode_choices=False)
                    return int(d["Slot"]), int(d["Trial"]), int(d["Reason"]), int(d["Version"])
    return None


def start(iface, slots, node=1, log=None, extra=()):
    fw = FirmwareProcess(iface, sync="tick", protocol="dbc", node_id=node, log_path=log,
                         extra=["--slots", str(slots), "--watchdog-ms", "5000", *extra])
    assert firmware_info(iface, node, 20.0) is not None, "the drive does not answer"
    return fw


def v(text):
    return im.parse_version(text)


def test_flash_installs_confirms_and_updates_again(iface, tmp_path, key):
    """Empty slots; 1.0.0 (64 KiB of code) goes to slot B, the drive restarts into it on trial and confirms;
    1.1.0 then goes to slot A; the slot files hold exactly the images sent."""
    fw = start(iface, tmp_path / "slots", log=tmp_path / "fw.log")
    try:
        assert firmware_info(iface, 1) == (255, 0, 7, 0)  # nothing installed: NoImage
        rc, out, res = flash(iface, himg(tmp_path / "v1.himg", key, "1.0.0", 65536), 1)
        assert rc == 0, out
        print(f"64 KiB image: {res['nodes'][0]['total_s']} s in all, erase {res['nodes'][0]['erase_s']} s")
        assert "-> slot B, version 1.0.0, Confirmed" in out
        assert firmware_info(iface, 1) == (1, 0, 0, v("1.0.0"))
        rc, out, _ = flash(iface, himg(tmp_path / "v11.himg", key, "1.1.0"), 1)
        assert rc == 0, out
        assert firmware_info(iface, 1) == (0, 0, 0, v("1.1.0"))
        assert fw.alive()
    finally:
        fw.stop()
    for slot, name, path in ((0, "slot-a.bin", "v11.himg"), (1, "slot-b.bin", "v1.himg")):
        img = [i for i in im.parse((tmp_path / path).read_bytes()) if i.slot == slot][0]
        raw = (tmp_path / "slots" / name).read_bytes()
        n = len(img.code) + im.TRAILER_BYTES
        assert raw[:im.HEADER_BYTES] == img.header()
        assert raw[im.CODE_OFFSET:im.CODE_OFFSET + n] == img.code + img.digest + img.signature
    # the drive started again finds the confirmed 1.1.0
    fw = start(iface, tmp_path / "slots")
    try:
        assert firmware_info(iface, 1) == (0, 0, 0, v("1.1.0"))
    finally:
        fw.stop()


def test_refusals_leave_the_running_image(iface, tmp_path, key):
    """Another key, another board, one changed byte, an older version: each refused with the drive's
    reason, exit status 1; a transfer cut short is refused as truncated; the drive still runs 1.0.0."""
    fw = start(iface, tmp_path / "slots", log=tmp_path / "fw.log")
    try:
        rc, out, _ = flash(iface, himg(tmp_path / "v1.himg", key, "1.0.0"), 1)
        assert rc == 0, out
        cases = {
            "BadSignature": himg(tmp_path / "other-key.himg", Ed25519PrivateKey.generate(), "2.0.0"),
            "OtherBoard": himg(tmp_path / "other-board.himg", key, "2.0.0", board=0x02050001),
            "Downgrade": himg(tmp_path / "old.himg", key, "0.9.0"),
        }
        changed = bytearray(himg(tmp_path / "changed.himg", key, "2.0.0").read_bytes())
        changed[im.HEADER_BYTES + 100] ^= 0x01  # slot A's code; its SHA-256 no longer matches
        changed[len(changed) // 2 + im.HEADER_BYTES + 100] ^= 0x01  # and slot B's
        (tmp_path / "changed.himg").write_bytes(bytes(changed))
        cases["BadHash"] = tmp_path / "changed.himg"
        for reason, path in cases.items():
            rc, out, res = flash(iface, path, 1)
            assert rc == 1 and reason in out, (reason, out)
            assert firmware_info(iface, 1) == (1, 0, 0, v("1.0.0")), reason
        rc, out, _ = flash(iface, tmp_path / "old.himg", 1, extra=["--allow-downgrade"])
        assert rc == 0, out
        assert firmware_info(iface, 1) == (0, 0, 0, v("0.9.0"))
        # truncated: UpdateBegin of the whole size, half the data, then Verify
        db = load_db()
        img = [i for i in im.parse(himg(tmp_path / "v2.himg", key, "2.0.0").read_bytes()) if i.slot == 1][0]
        payload = img.to_bytes()
        acks = []
        with can.Bus(interface="socketcan", channel=iface) as bus:
            def send(name, data):
                bus.send(can.Message(arbitration_id=layout.frame_id(name, 1, db), data=data, is_extended_id=False))

            def ack(op, timeout_s=10.0):
                t_end = time.monotonic() + timeout_s
                while time.monotonic() < t_end:
                    m = bus.recv(0.1)
                    if m is not None and m.arbitration_id == layout.frame_id("UpdateAck", 1, db):
                        d = db.get_message_by_name("UpdateAck").decode(bytes(m.data), decode_choices=False)
                        acks.append(d)
                        if d["Op"] == op:
                            return d
                return None

            send("UpdateBegin", db.get_message_by_name("UpdateBegin").encode(
                {"Size": len(payload), "ImageId": int.from_bytes(img.digest[:4], "little"), "Flags": 0}))
            assert ack(0)["Result"] == 0
            for k in range(len(payload) // 2 // 7):
                send("UpdateData", bytes([k & 0xFF]) + payload[7 * k:7 * k + 7])
                if k % 16 == 15:
                    assert ack(1) is not None
            send("UpdateEnd", db.get_message_by_name("UpdateEnd").encode({"Op": 0, "Flags": 0}))
            d = ack(2)
        assert d is not None and d["Result"] != 0 and d["Reason"] == 4, d  # Truncated
        assert firmware_info(iface, 1) == (0, 0, 0, v("0.9.0"))
        assert fw.alive()
    finally:
        fw.stop()


def test_power_cut_during_transfer_and_unconfirmed_image_reverts(iface, tmp_path, key):
    """The drive killed (SIGKILL: a power cut) during the transfer starts its confirmed image again and
    takes the next update; an image that never confirms itself (--no-confirm) runs on trial, and after
    its trials the drive goes back to the confirmed image and says why (RevertedUnconfirmed)."""
    slots = tmp_path / "slots"
    fw = start(iface, slots)
    try:
        rc, out, _ = flash(iface, himg(tmp_path / "v1.himg", key, "1.0.0"), 1)
        assert rc == 0, out
    finally:
        fw.stop()
    cuts = 0
    for after_s in (0.0,):  # a second cut would need slot A erased first: its header stays from this one
        fw = start(iface, slots)
        started = threading.Event()

        def cut_when_the_data_arrives():
            t_end = time.monotonic() + 120.0  # until the data reaches slot A (the target): then the cut
            while time.monotonic() < t_end and (slots / "slot-a.bin").read_bytes()[:4] != b"HIMG":
                time.sleep(0.02)
            if (slots / "slot-a.bin").read_bytes()[:4] == b"HIMG":
                started.set()
            time.sleep(after_s)
            fw.proc.kill()

        cutter = threading.Thread(target=cut_when_the_data_arrives, daemon=True)
        cutter.start()
        rc, out, _ = flash(iface, himg(tmp_path / "v2.himg", key, "2.0.0", 16384), 1)
        cutter.join()
        try:
            fw.proc.wait(timeout=30)  # the cut: a drive still running means it never came
        finally:
            fw.stop()
        print(f"cut after {after_s} s:", out)
        assert started.is_set(), "the transfer never started"
        assert rc == 1 and "FAILED" in out, out
        cuts += 1
        fw = start(iface, slots)
        try:
            assert firmware_info(iface, 1) == (1, 0, 0, v("1.0.0"))
        finally:
            fw.stop()
    print(f"power cuts during the transfer: {cuts}, all survived")
    fw = start(iface, slots, extra=["--no-confirm"])
    try:
        rc, out, _ = flash(iface, tmp_path / "v2.himg", 1)
        assert rc == 1 and "did not report its version, confirmed" in out, out
        assert firmware_info(iface, 1) == (0, 1, 1, v("2.0.0"))  # on trial
    finally:
        fw.stop()
    seen = []
    for _ in range(4):
        fw = start(iface, slots, extra=["--no-confirm"])
        try:
            seen.append(firmware_info(iface, 1))
        finally:
            fw.stop()
        if seen[-1][2] != 1:
            break
    print("boots after the update:", seen)
    assert seen[-1] == (1, 0, 2, v("1.0.0")), seen  # back on 1.0.0: RevertedUnconfirmed
    assert all(s == (0, 1, 1, v("2.0.0")) for s in seen[:-1])
    fw = start(iface, slots)
    try:
        assert firmware_info(iface, 1)[:2] == (1, 0)
        rc, out, _ = flash(iface, himg(tmp_path / "v3.himg", key, "3.0.0"), 1)
        assert rc == 0, out
    finally:
        fw.stop()


def _five_drives(iface, tmp_path, key, extra):
    """`haac flash --nodes 1-5` (with `extra`) to five drives on one vcan, 2 KiB each (the guest is
    slow: five drives at 800 Hz in it miss frames and resume); returns the JSON result."""
    nodes = (1, 2, 3, 4, 5)
    fws = [start(iface, tmp_path / f"slots{n}", node=n) for n in nodes]
    results = []
    try:
        for ver in ("1.0.0",):
            rc, out, res = flash(iface, himg(tmp_path / f"v{ver}.himg", key, ver, 2048), *nodes, extra=extra)
            assert rc == 0, out
            for n in nodes:
                assert firmware_info(iface, n)[1:] == (0, 0, v(ver))
            results.append(res)
    finally:
        for fw in fws:
            fw.stop()
    return results


def _frames_line(what, res):
    per = ", ".join(f"{r['node']}: {r['data_frames']}" for r in res["nodes"])
    return (f"{what}: {res['wall_s']} s wall, {res['data_frames_on_wire']} data frames on the wire "
            f"(per node's stream {per})")


def test_five_drives_in_parallel(iface, tmp_path, key):
    """`haac flash --nodes 1-5 --no-broadcast` updates five drives (the DBC protocol's node-IDs) on one
    vcan at once, each on its own stream: five times the frames of one image."""
    for res in _five_drives(iface, tmp_path, key, ["--no-broadcast"]):
        frames = -(-res["nodes"][0]["bytes"] // 7)
        print(_frames_line("five drives, a stream each, 2 KiB each", res))
        assert all(r["stream"] == "node" and r["data_frames"] >= frames for r in res["nodes"])
        assert res["data_frames_on_wire"] >= 5 * frames


def test_five_drives_in_parallel_one_stream(iface, tmp_path, key):
    """`haac flash --nodes 1-5` (the group transfer, the default for several nodes): the five drives take
    one UpdateGroupData stream; about the frames of one image on the wire (a rewind for a lost frame
    adds at most a window), about a fifth of the per-node streams'."""
    for res in _five_drives(iface, tmp_path, key, []):
        frames = -(-res["nodes"][0]["bytes"] // 7)
        print(_frames_line("five drives, one stream, 2 KiB each", res))
        assert all(r["stream"] == "group" and r["group_size"] == 5 for r in res["nodes"]), res["nodes"]
        assert frames <= res["data_frames_on_wire"] < 2 * frames


# ---- CANopen: CiA 302-3 with the `canopen` package as the master ----

def _canopen_node(iface, node):
    import canopen

    from haac.hil.canopen_master import EDS_PATH

    net = canopen.Network()
    net.connect(interface="socketcan", channel=iface)
    return net, net.add_node(node, str(EDS_PATH))


@contextlib.contextmanager
def _canopen_nodes(iface, nodes):
    """One network with the nodes, on one parse of the EDS (a parse takes seconds in the guest)."""
    import canopen

    from haac.flash_canopen import load_eds

    od = load_eds()
    net = canopen.Network()
    net.connect(interface="socketcan", channel=iface)
    try:
        yield [net.add_node(canopen.RemoteNode(n, od)) for n in nodes]
    finally:
        net.disconnect()


def _firmware_object(rn, timeout_s=20.0):
    """0x2008 (version, slot, trial, reason), read until the drive answers."""
    from canopen.sdo.exceptions import SdoCommunicationError

    end = time.monotonic() + timeout_s
    while True:
        try:
            return tuple(int(rn.sdo[0x2008][k].raw) for k in (1, 2, 3, 4))
        except SdoCommunicationError:
            if time.monotonic() > end:
                raise
            time.sleep(0.1)


def _wait_not_busy(rn, timeout_s=10.0):
    end = time.monotonic() + timeout_s
    while True:
        st = int(rn.sdo[0x1F57][1].raw)
        if not st & 1 or time.monotonic() > end:
            return st
        time.sleep(0.05)


def test_canopen_master_does_the_302_3_download(iface, tmp_path, key):
    """The `canopen` package's own API as the master (NmtMaster, SdoClient block download): 0x1F51 = 3
    clears the other slot, 0x1F50:1 takes the image, 0x1F57 says checked, 0x1F56 is its SHA-256 prefix,
    0x1F51 = 1 restarts the drive on trial, 0x1F51 = 0x80 confirms it (--no-confirm: the drive does not
    confirm itself, so the trial is seen and the master's confirm is what ends it). An image of another key is
    refused with 0x1F57's reason and the drive keeps its image; a download without a clear and one in
    NMT operational are aborted; `haac flash --protocol canopen` then updates the drive again."""
    from canopen.sdo.exceptions import SdoAbortedError

    node = 3
    fw = FirmwareProcess(iface, sync="tick", protocol="canopen", node_id=node, log_path=tmp_path / "fw.log",
                         extra=["--slots", str(tmp_path / "slots"), "--watchdog-ms", "5000", "--no-confirm"])
    net, rn = _canopen_node(iface, node)
    try:
        assert _firmware_object(rn) == (0, 255, 0, 7)  # empty slots: no image
        rn.nmt.state = "PRE-OPERATIONAL"
        with pytest.raises(SdoAbortedError) as e:  # not cleared
            with rn.sdo[0x1F50][1].open("wb", size=1024, block_transfer=True) as f:
                f.write(b"\0" * 1024)
        assert e.value.code == 0x08000022
        assert (int(rn.sdo[0x1F57][1].raw) >> 1) & 0x7F == 4  # flash not cleared before write
        bad_key = Ed25519PrivateKey.generate()
        for k, why, size in ((bad_key, "BadSignature", 1024), (key, None, 4096)):
            img = [i for i in im.parse(himg(tmp_path / "v1.himg", k, "1.0.0", size).read_bytes()) if i.slot == 1][0]
            rn.sdo[0x1F51][1].raw = 3
            st = _wait_not_busy(rn)
            assert (st >> 16) & 0xFF == 6, hex(st)  # cleared
            t0 = time.monotonic()
            data = img.to_bytes()
            with rn.sdo[0x1F50][1].open("wb", size=len(data), block_transfer=True) as f:
                f.write(data)
            t_data = time.monotonic() - t0
            st = _wait_not_busy(rn)
            if why is not None:
                assert (st >> 1) & 0x7F == 3 and (st >> 8) & 0xFF == 6, hex(st)  # format error: BadSignature
                with pytest.raises(SdoAbortedError):
                    rn.sdo[0x1F51][1].raw = 1  # nothing to start
                continue
            print(f"302-3 block download of {len(data)} B: {t_data:.2f} s")
            assert (st >> 16) & 0xFF == 4 and (st >> 1) & 0x7F == 0, hex(st)  # installed, no error
            assert int(rn.sdo[0x1F56][1].raw) == int.from_bytes(img.digest[:4], "little")
            rn.sdo[0x1F51][1].raw = 1
        time.sleep(0.5)
        version, slot, trial, reason = _firmware_object(rn)
        assert (version, slot, trial, reason) == (v("1.0.0"), 1, 1, 1)  # on trial
        assert int(rn.sdo[0x1F56][1].raw) == int.from_bytes(img.digest[:4], "little")
        rn.sdo[0x1F51][1].raw = 0x80
        assert _firmware_object(rn)[2] == 0
        rn.nmt.state = "OPERATIONAL"
        time.sleep(0.2)
        with pytest.raises(SdoAbortedError) as e:
            rn.sdo[0x1F51][1].raw = 3
        assert e.value.code == 0x08000022
        rn.nmt.state = "PRE-OPERATIONAL"
        time.sleep(0.2)
    finally:
        net.disconnect()
    try:
        rc, out, res = flash(iface, himg(tmp_path / "v2.himg", key, "1.1.0", 2048), node,
                             extra=["--protocol", "canopen"])
        assert rc == 0, out
        assert "-> slot A, version 1.1.0, Confirmed" in out
        print(f"haac flash --protocol canopen, 2 KiB of code: {res['nodes'][0]['total_s']} s")
        net, rn = _canopen_node(iface, node)
        try:
            assert _firmware_object(rn)[:3] == (v("1.1.0"), 0, 0)
        finally:
            net.disconnect()
        assert fw.alive()
    finally:
        fw.stop()


def test_six_canopen_drives_in_parallel(iface, tmp_path, key):
    """`haac flash --protocol canopen --nodes 1-6`: six drives on one vcan, a CiA 302-3 download each
    by the canopen package's SDO block client, a thread a node (1 KiB of code each: the guest is slow)."""
    nodes = (1, 2, 3, 4, 5, 6)
    fws = [FirmwareProcess(iface, sync="tick", protocol="canopen", node_id=n, log_path=tmp_path / f"fw{n}.log",
                           extra=["--slots", str(tmp_path / f"slots{n}"), "--watchdog-ms", "5000"],
                           sdo_timeout_ms=5000) for n in nodes]
    try:
        with _canopen_nodes(iface, nodes) as rns:  # six processes boot slowly in the guest
            assert [_firmware_object(rn, timeout_s=120.0)[0] for rn in rns] == [0] * len(nodes)  # no image yet
        rc, out, res = flash(iface, himg(tmp_path / "v1.himg", key, "1.0.0", 1024), *nodes,
                             extra=["--protocol", "canopen", "--timeout", "5"])
        assert rc == 0, out
        print(f"six CANopen drives, 1 KiB each: {res['wall_s']} s")
        assert out.count("version 1.0.0, Confirmed") == len(nodes), out
        with _canopen_nodes(iface, nodes) as rns:
            assert [_firmware_object(rn)[:3] for rn in rns] == [(v("1.0.0"), 1, 0)] * len(nodes)
        assert all(fw.alive() for fw in fws)
    finally:
        for fw in fws:
            fw.stop()
        for n in nodes:  # the drive's exit line counts what its receive queue lost
            print(f"node {n}:", *[ln for ln in (tmp_path / f"fw{n}.log").read_text().splitlines() if "dropped" in ln])
