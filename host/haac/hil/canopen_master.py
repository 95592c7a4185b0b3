"""The drive as a CANopen slave on SocketCAN, with the canopen package as master.

The master loads the drive's EDS (package data haac/proto/haac_drive.eds, read
through importlib.resources; in a checkout a link to firmware/proto/haac_drive.eds,
which `make od` writes), reads the
identity by SDO, configures the controller, the trajectory and the PDOs by
SDO, starts the node by NMT, produces its own heartbeat (the drive's
communication watchdog, 0x1016) and drives the CiA 402 state machine with
canopen's ``BaseNode402``. The plant plays the encoder: a node of its own
whose TPDO1/TPDO2 carry the joint states, mapped into the drive's RPDO3/4.

One control period in lockstep (``CanopenMaster.step``):

    encoder TPDO1, TPDO2   q_k, qdot_k of both joints (quantised as the DBC's
                           SensorJx: 2^-16 rad, 2^-14 rad/s)
    master RPDO2           target positions 0x607A/0x687A (the drive keeps
                           them; its own trajectory generator gives q_d, so
                           that the run equals the DBC protocol's to the bit:
                           docs/canopen.md)
    master SYNC            the drive applies the synchronous RPDOs and runs
                           the control step
    drive TPDO2            torque demand 0x2310 of both joints (2^-8 N m, the
                           DBC's Torque.TauX) and the statusword

``run_canopen`` runs a scenario that way and returns the same data array as
haac.run.runner.run (the telemetry columns stay 0: s, P-hat and kappa2 are
dictionary objects 0x2320-0x2322 that a master may map, this run does not).
"""

from __future__ import annotations

import queue
import struct
import time
from importlib import resources
from pathlib import Path

import can
import canopen
import numpy as np

from haac.proto import frames
from haac.errors import HaacError
from haac.link import socket_queue
from haac.progress import Progress
from haac.run.base import TELEMETRY_COLUMNS, Measurement, columns, joints
from haac.run.runner import make_plant, make_reference
from haac.proto.frames import CONTROLLERS, PRESETS

EDS_RESOURCE = resources.files("haac.proto") / "haac_drive.eds"
EDS_PATH = Path(str(EDS_RESOURCE))  # a file in the installed package (canopen's importer takes a path)
MASTER_NODE = 0x7F
ENCODER_NODE = 0x40
SW_STATE_MASK = 0x6F
SW_OPERATION_ENABLED = 0x27
SW_FAULT_MASK, SW_FAULT = 0x4F, 0x08
EMCY_HEARTBEAT = 0x8130

_i32x2 = struct.Struct("<ii")


def _round(x):
    return int(x + 0.5) if x >= 0 else -int(-x + 0.5)


def encode_joint(q_rad, qdot_rad_s):
    """Encoder PDO of one joint: position (2^-16 rad), velocity (2^-16 rad/s)
    with the DBC's 2^-14 rad/s resolution, so both protocols carry the same
    numbers. ValueError outside the DBC's ranges.

    Parameters
    ----------
    q_rad : float
        The joint's position, rad.
    qdot_rad_s : float
        Its velocity, rad/s.
    """
    q = _round(q_rad * frames.Q_SCALE)
    v = _round(qdot_rad_s * frames.QDOT_SCALE)
    if not -frames.Q_RAW_MAX <= q <= frames.Q_RAW_MAX or not -frames.QDOT_RAW_MAX <= v <= frames.QDOT_RAW_MAX:
        raise ValueError(f"sensor value out of range: q={q_rad} rad, qdot={qdot_rad_s} rad/s")
    return _i32x2.pack(q, v * 4)


def decode_torque_pdo(data):
    """TPDO2 -> (raw1, raw2, statusword): torques in 2^-8 N m (int24)."""
    t1 = int.from_bytes(data[0:3], "little", signed=True)
    t2 = int.from_bytes(data[3:6], "little", signed=True)
    return t1, t2, data[6] | (data[7] << 8)


class _LoggedNetwork(canopen.Network):
    """A canopen Network that also writes every frame it sends and receives
    to a candump log (python-can's CanutilsLogWriter)."""

    def __init__(self, log_path=None):
        super().__init__()
        self.log = can.CanutilsLogWriter(str(log_path)) if log_path else None
        if self.log is not None:
            self.listeners.append(self.log)

    def send_message(self, can_id, data, remote=False):
        super().send_message(can_id, data, remote)
        if self.log is not None:
            self.log.on_message_received(can.Message(arbitration_id=can_id, data=bytes(data), is_extended_id=False,
                                                     timestamp=time.time()))

    def close(self):
        self.disconnect()
        if self.log is not None:
            self.log.stop()
            self.log = None


class CanopenMaster:
    """Master of one drive node on ``iface``: call ``listen`` before the drive
    process starts (its boot-up message is the first thing it sends).

    Parameters
    ----------
    iface : str
        The CAN interface (e.g. vcan0).
    node_id : int
        The drive's node-ID, 1..127.
    encoder_id : int
        The node-ID the plant's encoder PDOs come from, 1..127.
    master_id : int
        The master's own node-ID (its heartbeat); the three must differ.
    log_path : str or Path, optional
        A candump log of every frame sent and received.
    interface : str
        The python-can interface of the bus.
    """

    def __init__(self, iface, node_id=1, encoder_id=ENCODER_NODE, master_id=MASTER_NODE, log_path=None,
                 interface="socketcan"):
        if not 1 <= node_id <= 127 or not 1 <= encoder_id <= 127 or len({node_id, encoder_id, master_id}) != 3:
            raise HaacError("node, encoder and master need distinct node-IDs 1..127")
        self.node_id = node_id
        self.encoder_id = encoder_id
        self.master_id = master_id
        self.net = _LoggedNetwork(log_path)
        try:
            self.net.connect(interface=interface, channel=iface, receive_own_messages=False)
        except (OSError, can.CanError) as e:
            raise HaacError(f"cannot open CAN interface {iface}: {e}") from None
        self.receive_queue_bytes = socket_queue.enlarge_receive_queue(self.net.bus)  # answers wait behind a burst
        self.node = canopen.BaseNode402(node_id, str(EDS_PATH))
        self.net.add_node(self.node)
        self.od = self.node.object_dictionary
        self._boot = queue.Queue()
        self._tpdo2 = queue.Queue()
        self._emcy = queue.Queue()
        self.net.subscribe(0x700 + node_id, lambda cid, data, ts: self._boot.put(bytes(data)))
        self.net.subscribe(0x80 + node_id, lambda cid, data, ts: self._emcy.put(bytes(data)))
        self._hb_task = None
        self.k = 0
        self.sent = 0

    # ---- set-up ----

    def wait_bootup(self, alive=lambda: True, timeout_s=15.0):
        """Wait for the drive's boot-up message (heartbeat state 0).

        Parameters
        ----------
        alive : callable
            ``alive()`` is False once the drive process has exited (HaacError then).
        timeout_s : float
            How long to wait, s.
        """
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            if not alive():
                raise HaacError("the drive process exited before its boot-up message")
            try:
                data = self._boot.get(timeout=0.1)
            except queue.Empty:
                continue
            if data[:1] == b"\x00":
                return
        raise HaacError(f"no boot-up message from node {self.node_id} within {timeout_s} s")

    def identity(self):
        """Identity object and names, by SDO (the name by segmented upload)."""
        sdo = self.node.sdo
        return {"vendor_id": sdo[0x1018][1].raw, "product_code": sdo[0x1018][2].raw,
                "revision": sdo[0x1018][3].raw, "serial": sdo[0x1018][4].raw,
                "device_type": sdo[0x1000].raw, "name": sdo[0x1008].raw, "hardware": sdo[0x1009].raw,
                "software": sdo[0x100A].raw}

    def set_param(self, param_id, index, value):
        """A controller parameter by SDO: object 0x2100 + ParamId (sub 0, or
        index + 1 of an array), as the DBC's ParamSet.

        Parameters
        ----------
        param_id : int
            ParamSet.ParamId (the DBC's value table).
        index : int
            Element of a vector parameter (0 for a scalar).
        value : float
            The value in SI units.
        """
        obj = self.od[0x2100 + param_id]
        var = self.node.sdo[0x2100 + param_id]
        if isinstance(obj, canopen.objectdictionary.ODArray):
            var = var[index + 1]
        elif index != 0:
            raise HaacError(f"parameter {param_id} has no index {index}")
        var.raw = float(value)

    def configure(self, sc, comm_timeout=10, comm_timeout_wall=4000, traj=None):
        """Controller preset, parameters, trajectory (default the model's reference's),
        supervision by SDO (every setting explicit, as haac.run.runner.configure does over the
        DBC).

        Parameters
        ----------
        sc : Scenario
            The run: controller, preset, parameters, model.
        comm_timeout : int
            Periods without sensor data before the drive faults (0x2020 sub 1).
        comm_timeout_wall : int
            Timer ticks allowed without data in lockstep (0x2020 sub 2), when more than
            comm_timeout (0: comm_timeout applies).
        traj : sequence of (int, int, float), optional
            (joint, field, value) of the trajectory; None for the model's reference's.
        """
        sdo = self.node.sdo
        sdo[0x2010][1].raw = CONTROLLERS[sc.controller]
        sdo[0x2010][3].raw = PRESETS[sc.preset]
        for pid, index, value in sc.param_frames():
            self.set_param(pid, index, value)
        for joint, field_id, value in (make_reference(sc).traj if traj is None else traj):
            sdo[0x2200 + field_id][joint + 1].raw = float(value)
        sdo[0x2020][1].raw = int(comm_timeout)
        sdo[0x2020][2].raw = int(comm_timeout_wall or 0)

    def configure_pdos(self, target_position=True):
        """The cyclic set by SDO, with canopen's PDO maps (read, change, save):
        RPDO3/4 take the encoder's TPDO1/2 (joint position and velocity),
        RPDO2 the target positions (or off), TPDO2 the torques and the
        statusword on every SYNC; RPDO1 (controlword, mode) and TPDO1
        (statusword, mode display, error code, on change) stay as they are
        for BaseNode402."""
        self.node.rpdo.read()
        self.node.tpdo.read()
        for n, sub, cob in ((3, 1, 0x180 + self.encoder_id), (4, 2, 0x280 + self.encoder_id)):
            m = self.node.rpdo[n]
            m.clear()
            m.add_variable(0x2300, sub)
            m.add_variable(0x2301, sub)
            m.cob_id = cob
            m.trans_type = 1
            m.enabled = True
        m = self.node.rpdo[2]
        m.clear()
        m.add_variable(0x607A)
        m.add_variable(0x687A)
        m.trans_type = 1
        m.enabled = bool(target_position)
        m = self.node.tpdo[1]
        # on change and every 20 ms: BaseNode402 takes a TPDO it has seen
        # twice for a periodic one and waits for its next frame
        m.event_timer = 20
        m.enabled = True
        m = self.node.tpdo[2]
        m.clear()
        m.add_variable(0x2310, 1)
        m.add_variable(0x2310, 2)
        m.add_variable(0x6041)
        m.trans_type = 1
        m.enabled = True
        self.node.rpdo.save()
        self.node.tpdo.save()
        self._enc_cobs = (0x180 + self.encoder_id, 0x280 + self.encoder_id)
        self._target_cob = self.node.rpdo[2].cob_id if target_position else None
        self.net.subscribe(self.node.tpdo[2].cob_id, lambda cid, data, ts: self._tpdo2.put(bytes(data)))

    def start_heartbeat(self, period_s=0.1, consumer_ms=500):
        """The master's heartbeat (kernel-cyclic, python-can's send_periodic)
        and the drive's consumer of it (0x1016 sub 1).

        Parameters
        ----------
        period_s : float
            The heartbeat's period, s.
        consumer_ms : int
            The drive's consumer time, ms: no heartbeat for that long is a fault.
        """
        self.node.sdo[0x1016][1].raw = (self.master_id << 16) | int(consumer_ms)
        self._hb_task = self.net.bus.send_periodic(
            can.Message(arbitration_id=0x700 + self.master_id, data=[0x05], is_extended_id=False), period_s)

    def stop_heartbeat(self):
        """Stop the master's heartbeat (the drive's consumer then times out)."""
        if self._hb_task is not None:
            self._hb_task.stop()
            self._hb_task = None

    def operational(self, timeout_s=5.0):
        """NMT start, then the 402 state machine to OPERATION ENABLED in CSP
        (BaseNode402 follows the statusword in TPDO1, so it listens before
        the start, when the drive sends its event-driven TPDOs)."""
        self.node.setup_402_state_machine(read_pdos=False)
        self.node.nmt.state = "OPERATIONAL"
        end = time.monotonic() + timeout_s
        while not self.node.tpdo_values.get(0x6041):
            if time.monotonic() > end:
                raise HaacError(f"node {self.node_id}: no statusword (TPDO1) after NMT start")
            time.sleep(0.01)
        self.node.op_mode = "CYCLIC SYNCHRONOUS POSITION"  # BaseNode402 logs, does not raise, on failure
        if self.node.op_mode != "CYCLIC SYNCHRONOUS POSITION":
            raise HaacError(f"node {self.node_id} did not take the CSP mode")
        self.node.state = "OPERATION ENABLED"
        self.k = 0

    # ---- the cyclic exchange ----

    def step(self, q, qdot, qd=None, timeout_s=2.0):
        """One period: encoder PDOs, target positions, SYNC; the drive's TPDO2
        as (raw1, raw2, statusword). HaacError if none comes.

        Parameters
        ----------
        q : sequence of float
            The two joints' positions, rad.
        qdot : sequence of float
            Their velocities, rad/s.
        qd : sequence of float, optional
            The target positions, rad (sent only when RPDO2 is on).
        timeout_s : float
            How long to wait for TPDO2, s.
        """
        while not self._tpdo2.empty():
            self._tpdo2.get_nowait()
        send = self.net.send_message
        send(self._enc_cobs[0], encode_joint(q[0], qdot[0]))
        send(self._enc_cobs[1], encode_joint(q[1], qdot[1]))
        self.sent += 3
        if self._target_cob is not None and qd is not None:
            send(self._target_cob, _i32x2.pack(_round(qd[0] * frames.Q_SCALE), _round(qd[1] * frames.Q_SCALE)))
            self.sent += 1
        self.net.sync.transmit()
        try:
            data = self._tpdo2.get(timeout=timeout_s)
        except queue.Empty:
            raise HaacError(f"step {self.k}: no TPDO2 from node {self.node_id} within {timeout_s} s") from None
        self.k += 1
        return decode_torque_pdo(data)

    def wait_torque(self, timeout_s=5.0):
        """The drive's next TPDO2 without sending a SYNC (an exit's zero
        torque goes out at once) as (raw1, raw2, statusword), or None."""
        try:
            return decode_torque_pdo(self._tpdo2.get(timeout=timeout_s))
        except queue.Empty:
            return None

    def emergencies(self):
        """EMCY frames received so far, as (code, register, manufacturer bytes)."""
        out = []
        while not self._emcy.empty():
            d = self._emcy.get_nowait()
            out.append((d[0] | (d[1] << 8), d[2], d[3:8]))
        return out

    def controlword(self, value):
        """Write the controlword (RPDO1 as BaseNode402 does)."""
        self.node.controlword = value

    def statusword(self):
        """The drive's statusword 0x6041, read by SDO."""
        return self.node.sdo[0x6041].raw

    def close(self):
        """Stop the heartbeat, leave the bus (the log is closed)."""
        self.stop_heartbeat()
        self.net.close()


def run_canopen(sc, master, progress=True, step_timeout_s=2.0):
    """Scenario sc in lockstep over an operational master (``operational``
    done); returns (data array [steps x columns(2)], info) as runner.run.

    Parameters
    ----------
    sc : Scenario
        The run (an arm model: two joints).
    master : CanopenMaster
        Configured and operational.
    progress : bool
        Show a progress bar.
    step_timeout_s : float
        How long each step waits for the drive's TPDO2, s.
    """
    plant = make_plant(sc)
    if plant.n != 2:
        raise HaacError(f"CANopen runs drive the two joints of an arm model, not {sc.model} ({plant.n} joint)")
    at = make_reference(sc).at
    h, n = sc.h, sc.steps
    rows = []
    no_telemetry = (0.0,) * len(TELEMETRY_COLUMNS)
    bar = Progress(n, f"{sc.label()} canopen", enabled=progress)
    measure = Measurement(plant, sc.delay).read
    t0 = time.perf_counter()
    for k in range(n):
        (q1, q2, v1, v2), m = measure()
        t = k * h
        d1, d2 = at(k, h)
        t1, t2, sw = master.step((m[0], m[1]), (m[2], m[3]), (d1, d2), timeout_s=step_timeout_s)
        if sw & SW_STATE_MASK != SW_OPERATION_ENABLED:
            raise HaacError(f"step {k}: the drive left OPERATION ENABLED (statusword 0x{sw:04X})")
        tau = (t1 / frames.TORQUE_SCALE, t2 / frames.TORQUE_SCALE)
        rows.append((t, q1, q2, d1, d2, q1 - d1, q2 - d2, v1, v2, tau[0], tau[1], *no_telemetry))
        plant.step(tau, h)
        if (k & 63) == 0:
            bar.update(k)
    wall = time.perf_counter() - t0
    # disable operation (0x07): zero torque, SWITCHED ON; through BaseNode402, which waits
    # for the statusword to say so (its cached statusword must not stay OPERATION ENABLED)
    master.node.state = "SWITCHED ON"
    bar.update(n)
    bar.close()
    data = np.array(rows, dtype=float).reshape(n, len(columns(2)))
    return data, {"wall_time_s": wall, "steps": n, "late_torques": 0, "foreign_frames": 0,
                  "protocol": "canopen"}


def run_canopen_hil(sc, iface, out, node_id=1, comm_timeout=10, progress=True, target_position=True,
                    heartbeat=True):
    """One CANopen HIL run of sc (lockstep): the drive process with
    ``--protocol canopen``, the master, the encoder; writes bus.log and
    firmware.log into out; returns (data, metrics, identity).

    Parameters
    ----------
    sc : Scenario
        The run.
    iface : str
        The CAN interface.
    out : OutputDir
        Where bus.log and firmware.log go.
    node_id : int
        The drive's node-ID.
    comm_timeout : int
        Periods without sensor data before the drive faults.
    progress : bool
        Show a progress bar.
    target_position : bool
        Send the target positions (RPDO2) each step.
    heartbeat : bool
        Produce the master's heartbeat (and make the drive consume it).
    """
    from haac.hil.firmware import FirmwareProcess
    from haac.sim import metrics as metricsmod

    master = CanopenMaster(iface, node_id=node_id, log_path=out.file("bus.log"))
    fw = None
    try:
        fw = FirmwareProcess(iface, controller=sc.controller, numeric=sc.numeric, preset=sc.preset,
                             rate_hz=sc.rate_hz, sync="sensor", comm_timeout=comm_timeout, model=sc.model,
                             log_path=out.file("firmware.log"), protocol="canopen", node_id=node_id)
        master.wait_bootup(fw.alive)
        ident = master.identity()
        master.configure(sc, comm_timeout=comm_timeout, comm_timeout_wall=4000)
        master.configure_pdos(target_position=target_position)
        if heartbeat:
            master.start_heartbeat()
        master.operational()
        data, info = run_canopen(sc, master, progress=progress)
        p_hat = [master.node.sdo[0x2321][i + 1].raw for i in range(3)]
        emcy = master.emergencies()
    finally:
        master.close()
        status = fw.stop() if fw is not None else 0
    if status != 0:
        raise HaacError(f"the drive process exited with status {status}")
    m = metricsmod.compute(data, info, sc)
    m.update(link="can", protocol="canopen", interface=iface, mode="lockstep", node_id=node_id,
             frames_sent=master.sent, identity=ident, p_hat_final=p_hat,
             emergencies=[f"0x{c:04X}" for c, _, _ in emcy],
             telemetry="s, P-hat and kappa2 are not recorded per step (columns 0); p_hat_final read by SDO")
    return data, m, ident


def torque_raw(data):
    """The torques of a run array as the raw 2^-8 N m integers both protocols carry."""
    tau = [i for i, name in enumerate(columns(joints(data.shape[1]))) if name.startswith("tau")]
    return np.rint(data[:, tau] * frames.TORQUE_SCALE).astype(np.int64)


__all__ = ["CanopenMaster", "run_canopen", "run_canopen_hil", "encode_joint", "decode_torque_pdo", "torque_raw",
           "EDS_PATH"]
