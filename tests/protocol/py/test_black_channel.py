#!/usr/bin/python3
"""The second implementation (hcframe.py, written from docs/protocol.md alone) against a real
safety_mcu commanding a real kuka_sim: every IEC 61784-3 error type and the defects of issue 18.

usage: test_black_channel.py --safety-mcu BIN --kuka-sim BIN --source-dir DIR [--case NAME]

Each case gets a fresh cell (kuka_sim, then safety_mcu with the shipped configuration, test
ports and a 0600 key file) and a host stand-in in this process that sends from the configured
host port, echoes safety_mcu's connection id and decodes its SafetyStatus frames. A person
"inside" is a body of spheres at the robot's base (robot_base.position_m = 0 0 0); "clear" is
the same body 8 m away. Each case prints what it saw; no check is retried and no sample is
dropped. Exit status 0 when every case passed, 1 otherwise, 2 on bad usage.
"""
import argparse
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import hcframe as hc  # noqa: E402

KEY = bytes([0x5A] * 32)
HOST_ID, MCU_ID = 1, 2
PERIOD_S = 0.033          # the host's frame period (30 Hz, like planner_host)
CYCLE_MS = 4.0            # cycle_period_us of the shipped configuration
WATCHDOG_MS = 100.0       # human_watchdog_s
HOLD_MS = 500.0           # hold_time_s
SLACK = max(1.0, float(os.environ.get("HC_TIMING_SLACK", "1") or 1))
# Scheduling of three processes on a shared 2-core machine: 4 cycles, times HC_TIMING_SLACK.
ALLOWANCE_MS = 4 * CYCLE_MS * SLACK
STOP_BOUND_MS = WATCHDOG_MS + CYCLE_MS + ALLOWANCE_MS


def now_us():
    return time.monotonic_ns() // 1000  # CLOCK_MONOTONIC, safety_mcu's time base here


def free_port(kind):
    s = socket.socket(socket.AF_INET, kind)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def body(x, y):
    """A standing person: 10 spheres from ankle to head (a body, not a point)."""
    return [hc.Sphere(x, y, 0.1 + 0.18 * i, 0.15, 255) for i in range(10)]


INSIDE = body(0.3, 0.0)   # at the robot
CLEAR = body(8.0, 0.0)    # 8 m away


def set_key(text, key, value):
    pattern = re.compile(r"^%s\s*=.*$" % re.escape(key), re.M)
    if pattern.search(text):
        return pattern.sub("%s = %s" % (key, value), text, count=1)
    return text + "\n%s = %s\n" % (key, value)


class Host:
    """planner_host's part of the channel: frames every PERIOD_S, statuses received."""

    def __init__(self, host_port, mcu_port):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", host_port))
        self.sock.settimeout(0.05)
        self.peer = ("127.0.0.1", mcu_port)
        self.connection_id = int.from_bytes(os.urandom(8), "little") or 1
        self.seq = 0
        self.echo = 0
        self.adopt = True          # echo safety_mcu's connection id once heard
        self.scene = "clear"       # clear | inside | silent
        self.scene_first_us = None  # send time of the first genuine frame of the current scene
        self.bad = None            # callable(host) -> [datagrams] sent instead of the genuine one
        self.record = None         # list: every datagram sent is appended
        self.last_genuine = None   # (datagram, capture_us, sequence)
        self.statuses = []         # (receive t_us, connection id, SafetyStatus)
        self.errors = []           # exceptions of the send loop (a broken case, reported)
        self.lock = threading.Lock()
        self.stop = False
        self.rx = threading.Thread(target=self._receive, daemon=True)
        self.tx = threading.Thread(target=self._send_loop, daemon=True)
        self.rx.start()
        self.tx.start()

    def close(self):
        self.stop = True
        self.tx.join()
        self.rx.join()
        self.sock.close()

    def header(self, **over):
        self.seq += 1
        h = hc.Header(source_id=HOST_ID, destination_id=MCU_ID, connection_id=self.connection_id,
                      sequence=self.seq, timestamp_us=now_us(), echo_connection_id=self.echo)
        for k, v in over.items():
            setattr(h, k, v)
        return h

    def spheres(self, spheres, capture_us=None, state=hc.TRACKED, key=KEY, **over):
        h = self.header(**over)
        cap = h.timestamp_us if capture_us is None else capture_us
        return hc.encode(h, hc.HumanSpheres(cap, [hc.Human(1, state, spheres)]), key)

    def send(self, datagram, sock=None):
        (sock or self.sock).sendto(datagram, self.peer)
        if self.record is not None:
            self.record.append(datagram)

    def _send_loop(self):
        nxt = time.monotonic()
        n = 0
        while not self.stop:
            try:
                self._send_one(n)
                n += 1
            except Exception as e:
                self.errors.append(repr(e))
            nxt += PERIOD_S
            time.sleep(max(0.0, nxt - time.monotonic()))

    def _send_one(self, n):
        if True:
            with self.lock:
                if self.bad is not None:
                    for d in self.bad(self):
                        self.send(d)
                elif self.scene != "silent":
                    d = self.spheres(INSIDE if self.scene == "inside" else CLEAR)
                    capture = hc.decode(d, KEY).payload.capture_time_us
                    self.last_genuine = (d, capture, self.seq)
                    if self.scene_first_us is None:
                        self.scene_first_us = self.last_genuine[1]
                    self.send(d)
                    if n % 10 == 9:  # an empty plan now and then: "no plan", worst case
                        self.send(hc.encode(self.header(), hc.RobotPlan(1, now_us(), 6), KEY))

    def _receive(self):
        while not self.stop:
            try:
                data = self.sock.recv(4096)
            except socket.timeout:
                continue
            t = now_us()
            try:
                f = hc.decode(data, KEY)
            except hc.DecodeError:
                continue
            if f.header.source_id != MCU_ID:
                continue
            with self.lock:
                if self.adopt and f.header.connection_id != 0:
                    self.echo = f.header.connection_id
            if f.header.type == hc.SAFETY_STATUS:
                self.statuses.append((t, f.header.connection_id, f.payload))

    def set_scene(self, scene):
        with self.lock:
            self.scene, self.scene_first_us = scene, None

    def first_frame_of_scene(self, timeout_s=1.0):
        give_up = time.monotonic() + timeout_s
        while self.scene_first_us is None and time.monotonic() < give_up:
            time.sleep(0.002)
        return self.scene_first_us

    def latest(self):
        return self.statuses[-1] if self.statuses else None

    def wait(self, pred, timeout_s, since_us=0):
        """The first status received after `since_us` satisfying pred, or None."""
        give_up = time.monotonic() + timeout_s
        i = 0
        while True:
            while i < len(self.statuses):
                t, c, st = self.statuses[i]
                i += 1
                if t >= since_us and pred(st):
                    return t, st
            if time.monotonic() > give_up:
                return None
            time.sleep(0.005)


class Cell:
    """kuka_sim and safety_mcu as processes, ended by pid."""

    def __init__(self, args, work, udp_ports=None, overrides=()):
        self.args, self.work = args, work
        os.makedirs(work, exist_ok=True)
        self.mcu_port, self.host_port = udp_ports or (free_port(socket.SOCK_DGRAM),
                                                     free_port(socket.SOCK_DGRAM))
        self.overrides = list(overrides)
        self.procs = []
        self.start()

    def _spawn(self, argv, out):
        f = open(out, "wb")
        p = subprocess.Popen(argv, stdout=f, stderr=subprocess.STDOUT)
        f.close()
        self.procs.append(p)
        return p

    def _wait_text(self, path, text, proc, timeout_s):
        give_up = time.monotonic() + timeout_s
        while time.monotonic() < give_up:
            with open(path, "rb") as f:
                if text.encode() in f.read():
                    return True
            if proc.poll() is not None:
                return False
            time.sleep(0.01)
        return False

    def start(self):
        self.procs = []
        self.run_id = getattr(self, "run_id", 0) + 1
        tag = "%s/%d" % (self.work, self.run_id)
        modbus, motion = free_port(socket.SOCK_STREAM), free_port(socket.SOCK_STREAM)
        # A controller heartbeat timeout longer than a loaded machine's stalls: the protocol is
        # under test here, not the controller's own watchdog.
        self.sim = self._spawn([self.args.kuka_sim, "--robot", self.args.robot, "--modbus-port",
                                str(modbus), "--motion-port", str(motion),
                                "--heartbeat-timeout-ms", "2000"], tag + "_kuka_sim.out")
        if not self._wait_text(tag + "_kuka_sim.out", "ready", self.sim, 10):
            raise RuntimeError("kuka_sim did not become ready: " + tag + "_kuka_sim.out")
        key_path = self.work + "/key"
        with open(key_path, "w") as f:
            f.write(KEY.hex() + "\n")
        os.chmod(key_path, 0o600)
        with open(self.args.source_dir + "/config/safety_mcu.conf") as f:
            conf = f.read()
        settings = [("robot_file", self.args.robot), ("bind_port", self.mcu_port),
                    ("host_port", self.host_port), ("key_file", key_path),
                    ("modbus.port", modbus), ("rt_priority", 0), ("cpu", -1),
                    ("lock_memory", "false"), ("report_every_s", 0.2),
                    # A loaded machine's late Modbus answer or overrun must not latch FAULT in
                    # the middle of a protocol case (these rules have their own tests).
                    ("max_consecutive_link_errors", 25), ("max_consecutive_overruns", 1000)]
        for k, v in settings + self.overrides:
            conf = set_key(conf, k, str(v))
        self.conf = tag + "_safety_mcu.conf"
        with open(self.conf, "w") as f:
            f.write(conf)
        self.log = tag + "_safety_mcu.out"
        self.mcu = self._spawn([self.args.safety_mcu, "--config", self.conf, "--run-for", "60"],
                               self.log)
        if not self._wait_text(self.log, "event=start", self.mcu, 10):
            with open(self.log) as f:
                raise RuntimeError("safety_mcu did not start: " + f.read()[-600:])

    def stop(self):
        for p in reversed(self.procs):
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
                try:
                    p.wait(5)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()
        self.procs = []

    def log_text(self):
        with open(self.log, errors="replace") as f:
            return f.read()

    def modes(self):
        """safety_mcu's own mode lines: (t_us, mode, reasons, faults)."""
        out = []
        for m in re.finditer(r"event=mode mode=(\w+) reasons=0x([0-9a-f]+) faults=0x([0-9a-f]+)"
                             r".*? t_us=(\d+)", self.log_text()):
            out.append((int(m.group(4)), m.group(1), int(m.group(2), 16), int(m.group(3), 16)))
        return out

    def rejected_by(self):
        """The last report's verdict counts, e.g. {'corrupt': 2}."""
        found = re.findall(r'rejected_by="([^"]*)"', self.log_text())
        out = {}
        if found and found[-1] != "none":
            for item in found[-1].split(","):
                name, _, n = item.rpartition(":")
                out[name] = int(n)
        return out

    def wait_rejected(self, verdict, at_least, timeout_s=3.0):
        give_up = time.monotonic() + timeout_s
        while time.monotonic() < give_up:
            if self.rejected_by().get(verdict, 0) >= at_least:
                return True
            time.sleep(0.05)
        return False


# ---------------------------------------------------------------------------------------------
class Case:
    def __init__(self, name):
        self.name, self.failures, self.notes = name, [], []

    def check(self, ok, what):
        (self.notes if ok else self.failures).append(("ok   " if ok else "FAIL ") + what)
        return ok

    def see(self, what):
        self.notes.append("saw  " + what)


def describe(st):
    return "%s reasons=%s faults=%s rejected=%d" % (st.mode_name, hc.reason_names(st.reasons),
                                                    hc.reason_names(st.fault_flags),
                                                    st.rejected_count)


def reach_run(case, host, timeout_s=15):
    t0 = now_us()
    r = host.wait(lambda s: s.mode == 0, timeout_s)
    if not case.check(r is not None, "RUN with clear data (within %d s)" % timeout_s):
        last = host.latest()
        case.see("last status: " + (describe(last[2]) if last else "none received"))
        return False
    case.see("RUN %.0f ms after the host's first frame" % ((r[0] - t0) / 1000))
    return True


def first_not_run_after(cell, since_us, timeout_s):
    """safety_mcu's own first mode line other than RUN at or after since_us."""
    give_up = time.monotonic() + timeout_s
    while time.monotonic() < give_up:
        for t, mode, reasons, faults in cell.modes():
            if t >= since_us and mode != "RUN":
                return t, mode, reasons, faults
        time.sleep(0.01)
    return None


def replace_stream(case, cell, host, make_bad, verdict, expect_mode, min_count=2, running=False):
    """The genuine clear stream is replaced by bad frames carrying clear data: the robot must
    leave RUN within the watchdog + a cycle of the last genuine capture, in `expect_mode`, and
    safety_mcu must name the verdict."""
    if not running and not reach_run(case, host):
        return
    with host.lock:
        last_capture = host.last_genuine[1]
        host.bad = make_bad
    ev = first_not_run_after(cell, last_capture, 3)
    if not case.check(ev is not None, "leaves RUN"):
        case.see("last status: " + describe(host.latest()[2]))
        return
    t, mode, reasons, faults = ev
    late_ms = (t - last_capture) / 1000
    case.see("%s %.1f ms after the last genuine capture, reasons=%s faults=%s" %
             (mode, late_ms, hc.reason_names(reasons), hc.reason_names(faults)))
    case.check(late_ms <= STOP_BOUND_MS, "within watchdog + cycle + allowance (%.0f ms)" %
               STOP_BOUND_MS)
    time.sleep(0.6)  # the bad frames go on; safety_mcu must hold its mode
    st = host.latest()[2]
    case.see("after 0.6 s more: " + describe(st))
    case.check(st.mode_name == expect_mode, "mode %s" % expect_mode)
    if verdict:
        ok = cell.wait_rejected(verdict, min_count)
        case.check(ok, "safety_mcu counts the frames as '%s'" % verdict)
    case.see("verdicts: %s" % cell.rejected_by())


# --- the eight IEC 61784-3 error types ---------------------------------------------------------
def case_both_directions(case, cell, host):
    """Genuine data: clear -> RUN, person inside -> STOP at once, clear -> RUN only after the
    hold time."""
    if not reach_run(case, host):
        return
    host.set_scene("inside")
    t_in = host.first_frame_of_scene()
    ev = first_not_run_after(cell, t_in, 3)
    if not case.check(ev is not None and ev[1] == "STOP" and ev[2] & 1,
                      "person inside -> STOP (separation)"):
        return
    case.see("STOP %.1f ms after the first inside frame" % ((ev[0] - t_in) / 1000))
    case.check((ev[0] - t_in) / 1000 <= PERIOD_S * 1000 + CYCLE_MS + ALLOWANCE_MS,
               "within one frame period + cycle + allowance")
    time.sleep(0.3)
    host.set_scene("clear")
    t_clear = host.first_frame_of_scene()
    r = host.wait(lambda s: s.mode == 0, 5, since_us=t_clear)
    if not case.check(r is not None, "clear again -> RUN"):
        return
    run_t = [t for t, m, _, _ in cell.modes() if m == "RUN" and t >= t_clear]
    held = ((run_t[0] if run_t else r[0]) - t_clear) / 1000
    case.see("RUN %.0f ms after the first clear frame (hold time %.0f ms)" % (held, HOLD_MS))
    case.check(held >= HOLD_MS - CYCLE_MS * 2, "not before the hold time")


def case_corruption(case, cell, host):
    def bad(h):
        d = bytearray(h.spheres(CLEAR))
        d[60] ^= 0x10  # a bit of sphere 0's x: the CRC no longer matches
        return [bytes(d)]
    replace_stream(case, cell, host, bad, "corrupt", "FAULT")


def case_repetition(case, cell, host):
    def bad(h):
        return [h.last_genuine[0]]  # the last genuine frame, again and again
    replace_stream(case, cell, host, bad, "repeated", "STOP")


def case_incorrect_sequence(case, cell, host):
    state = {}

    def bad(h):
        state.setdefault("base", h.seq)
        state["k"] = state.get("k", 0) + 1
        seq = 1 + state["k"] % (state["base"] - 1)  # below the last accepted, fresh otherwise
        return [h.spheres(CLEAR, sequence=seq)]
    replace_stream(case, cell, host, bad, "old sequence", "STOP")


def case_loss(case, cell, host):
    """A sequence gap is accepted (counted as loss); no frames at all stop the robot."""
    if not reach_run(case, host):
        return
    with host.lock:
        host.seq += 200  # 200 frames lost somewhere: the next one arrives on time
        t_gap = now_us()
    time.sleep(0.5)
    changes = [m for t, m, _, _ in cell.modes() if t >= t_gap]
    case.see("after a gap of 200 sequence numbers: modes %s, %s" %
             (changes or "unchanged", describe(host.latest()[2])))
    case.check(not changes and host.latest()[2].mode == 0, "a sequence gap keeps RUN")

    def bad(h):
        return []  # every frame lost
    replace_stream(case, cell, host, bad, None, "STOP", running=True)
    st = host.latest()[2]
    case.check(st.reasons & 4 != 0, "reason: human data stale")


def case_delay(case, cell, host):
    def bad(h):
        t = now_us() - 200_000  # delivered 200 ms late (max_frame_age_s 50 ms)
        return [h.spheres(CLEAR, capture_us=t, timestamp_us=t)]
    replace_stream(case, cell, host, bad, "too old", "FAULT")


def case_insertion(case, cell, host):
    def bad(h):
        return [h.spheres(CLEAR, sequence=h.seq + 5000)]  # far ahead of any plausible loss
    replace_stream(case, cell, host, bad, "sequence jump", "FAULT")


def case_masquerade(case, cell, host):
    other = bytes([0xA5] * 32)
    flip = {}

    def bad(h):
        flip["n"] = flip.get("n", 0) + 1
        if flip["n"] % 2:
            return [h.spheres(CLEAR, key=other)]   # signed with another key
        return [h.spheres(CLEAR, key=None)]        # no tag at all
    replace_stream(case, cell, host, bad, "forged", "STOP")


def case_addressing(case, cell, host):
    """Frames for another receiver (destination id 3), and genuine frames from a port other
    than the configured host port."""
    foreign = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    foreign.bind(("127.0.0.1", 0))
    flip = {}

    def bad(h):
        flip["n"] = flip.get("n", 0) + 1
        if flip["n"] % 2:
            return [h.spheres(CLEAR, destination_id=3)]
        foreign.sendto(h.spheres(CLEAR), h.peer)  # right in every byte, wrong source port
        return []
    before = host.latest()
    replace_stream(case, cell, host, bad, "forged", "STOP")
    st = host.latest()[2]
    case.see("rejected count in SafetyStatus: %d (forged ones and foreign-port datagrams)" %
             st.rejected_count)
    case.check(st.rejected_count > cell.rejected_by().get("forged", 0),
               "foreign-port datagrams counted as rejected")
    foreign.close()
    del before


# --- session binding and the defects of issue 18 ------------------------------------------------
def case_session_needs_the_echo(case, cell, host):
    """Until the host echoes safety_mcu's connection id its frames are not taken."""
    with host.lock:
        host.adopt = False
        host.echo = 0
    time.sleep(1.5)
    modes = sorted({st.mode_name for _, _, st in host.statuses})
    case.see("1.5 s of frames with echo 0: modes %s, verdicts %s" % (modes, cell.rejected_by()))
    case.check(modes == ["STOP"], "stays STOP")
    case.check(cell.rejected_by().get("wrong session", 0) >= 10, "frames are 'wrong session'")
    with host.lock:
        host.adopt = True
    reach_run(case, host)


def case_future_capture(case, cell, host):
    """Defect 1: one frame with a capture time 60 s ahead must not freeze the human data."""
    if not reach_run(case, host):
        return
    with host.lock:
        host.send(host.spheres(CLEAR, capture_us=now_us() + 60_000_000))
    time.sleep(0.1)
    host.set_scene("inside")
    t_in = host.first_frame_of_scene()
    ev = first_not_run_after(cell, t_in, 2)
    if not case.check(ev is not None, "person inside after a +60 s capture -> leaves RUN"):
        case.see("still: " + describe(host.latest()[2]) + ", verdicts %s" % cell.rejected_by())
        return
    late = (ev[0] - t_in) / 1000
    case.see("%s %.1f ms after the first genuine inside frame, reasons=%s; verdicts %s" %
             (ev[1], late, hc.reason_names(ev[2]), cell.rejected_by()))
    case.check(ev[1] in ("STOP", "FAULT") and late <= STOP_BOUND_MS,
               "STOP within watchdog + cycle + allowance (%.0f ms)" % STOP_BOUND_MS)


def case_tracked_without_spheres(case, cell, host):
    """Defect 2: a tracked human with zero spheres is not 'nobody'."""
    def bad(h):
        return [h.spheres([], state=hc.TRACKED)]
    if not reach_run(case, host):
        return
    with host.lock:
        t_bad = now_us()
        host.bad = bad
    ev = first_not_run_after(cell, t_bad, 2)
    if not case.check(ev is not None, "leaves RUN"):
        case.see("still: " + describe(host.latest()[2]))
        return
    cell.wait_rejected("out of range", 1)
    case.see("%s %.1f ms after the first such frame, reasons=%s faults=%s; verdicts %s" %
             (ev[1], (ev[0] - t_bad) / 1000, hc.reason_names(ev[2]), hc.reason_names(ev[3]),
              cell.rejected_by()))
    case.check((ev[0] - t_bad) / 1000 <= STOP_BOUND_MS,
               "within watchdog + cycle + allowance (%.0f ms)" % STOP_BOUND_MS)
    time.sleep(0.3)
    case.check(host.latest()[2].mode != 0, "never RUN again while it lasts")


def case_heartbeat_reserved(case, cell, host):
    """Defect 3: a Heartbeat with a non-zero reserved byte is refused (corrupt)."""
    if not reach_run(case, host):
        return
    c0 = host.latest()[2].rejected_count
    with host.lock:
        host.send(hc.encode(host.header(), hc.Heartbeat(1, 0, 0), KEY))
    time.sleep(0.3)
    c1 = host.latest()[2].rejected_count
    with host.lock:
        host.send(hc.encode(host.header(), hc.Heartbeat(2, 0, 0, reserved=b"\x01\0\0"), KEY))
    ok = cell.wait_rejected("corrupt", 1)
    time.sleep(0.1)
    c2 = host.latest()[2].rejected_count
    case.see("rejected count %d -> %d (valid Heartbeat) -> %d (reserved byte set); verdicts %s; "
             "mode %s" % (c0, c1, c2, cell.rejected_by(), host.latest()[2].mode_name))
    case.check(c1 == c0, "a valid Heartbeat is taken")
    case.check(ok and c2 == c1 + 1, "the one with reserved byte 9 = 1 is rejected as corrupt")


def case_replay_after_restart(case, cell, host):
    """Defect 4: frames recorded in one boot of safety_mcu never change a later boot's mode."""
    if not reach_run(case, host):
        return
    with host.lock:
        host.record = []
        first_echo = host.echo
    time.sleep(1.5)
    with host.lock:
        recorded, host.record = host.record, None
        host.scene = "silent"
        host.adopt = False
    case.see("recorded %d frames of boot 1 (safety_mcu connection %016x)" %
             (len(recorded), first_echo))
    cell.stop()
    cell.start()  # same UDP ports and configuration: safety_mcu's next boot
    t_boot = now_us()
    time.sleep(0.3)
    second = host.latest()
    case.see("boot 2 announces connection %016x" % second[1])
    case.check(second[1] != first_echo, "boot 2 has another connection id")
    # The recording as it is, at its own pace, and then once more "with the clocks lined up":
    # the same frames with fresh timestamps and capture times (what an earlier boot's traffic
    # looks like once the time base has come round again; re-signed, every other byte kept).
    for d in recorded:
        host.send(d)
        time.sleep(PERIOD_S / 2)
    shift = None
    for d in recorded:
        f = hc.decode(d, KEY)
        if shift is None:
            shift = now_us() - f.header.timestamp_us
        due = f.header.timestamp_us + shift
        time.sleep(max(0.0, (due - now_us()) / 1e6))  # the recording's own pace
        f.header.timestamp_us += shift
        if f.header.type == hc.HUMAN_SPHERES:
            f.payload.capture_time_us += shift
        elif f.header.type == hc.ROBOT_PLAN:
            f.payload.start_time_us += shift
        f.header.flags = None
        host.send(hc.encode(f.header, f.payload, KEY))
    time.sleep(HOLD_MS / 1000 + 0.3)
    boot2 = [st for t, c, st in host.statuses if t >= t_boot and c == second[1]]
    modes = sorted({st.mode_name for st in boot2})
    logged = sorted({m for t, m, _, _ in cell.modes()})
    case.see("boot 2: %d statuses, modes %s, logged modes %s, verdicts %s" %
             (len(boot2), modes, logged, cell.rejected_by()))
    case.check(modes == ["STOP"] and logged == ["STOP"], "boot 2 never leaves STOP")
    case.check(cell.rejected_by().get("wrong session", 0) >= len(recorded),
               "the replayed frames are 'wrong session'")


CASES = [
    ("genuine data: RUN when clear, STOP when inside, RUN again after the hold time",
     case_both_directions),
    ("corruption: frames with a bad CRC latch FAULT", case_corruption),
    ("unintended repetition: the last frame repeated does not keep RUN", case_repetition),
    ("incorrect sequence: frames below the last accepted sequence do not keep RUN",
     case_incorrect_sequence),
    ("loss: a sequence gap keeps RUN, no frames at all stop the robot", case_loss),
    ("unacceptable delay: frames 200 ms late latch FAULT", case_delay),
    ("insertion: frames 5000 sequence numbers ahead latch FAULT", case_insertion),
    ("masquerade: frames with another key or no tag do not keep RUN", case_masquerade),
    ("addressing: frames for another receiver or from another port do not keep RUN",
     case_addressing),
    ("session: frames not echoing safety_mcu's connection id are not taken",
     case_session_needs_the_echo),
    ("defect 1: a capture time 60 s ahead does not keep RUN with a person inside",
     case_future_capture),
    ("defect 2: a tracked human with zero spheres stops the robot", case_tracked_without_spheres),
    ("defect 3: a Heartbeat with a non-zero reserved byte is rejected", case_heartbeat_reserved),
    ("defect 4: a stream recorded before a restart never changes safety_mcu's mode",
     case_replay_after_restart),
]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--safety-mcu", required=True)
    ap.add_argument("--kuka-sim", required=True)
    ap.add_argument("--source-dir", required=True)
    ap.add_argument("--case", action="append", help="run only cases whose name contains this")
    args = ap.parse_args()
    args.robot = args.source_dir + "/config/robots/kr6r900sixx.robot"
    work = tempfile.mkdtemp(prefix="hc_py.")
    print("protocol version %d, stop bound %.0f ms (watchdog %.0f + cycle %.0f + allowance %.0f)"
          % (hc.VERSION, STOP_BOUND_MS, WATCHDOG_MS, CYCLE_MS, ALLOWANCE_MS), flush=True)
    failed = []
    for name, fn in CASES:
        if args.case and not any(c in name for c in args.case):
            continue
        case = Case(name)
        t0 = time.monotonic()
        cell = host = None
        try:
            cell = Cell(args, work + "/" + fn.__name__.replace("case_", ""))
            host = Host(cell.host_port, cell.mcu_port)
            fn(case, cell, host)
            for e in host.errors:
                case.failures.append("FAIL host send loop: " + e)
        except Exception as e:  # a broken case is a failed case, with the reason
            case.failures.append("FAIL exception: %r" % (e,))
        finally:
            if host:
                host.close()
            if cell:
                cell.stop()
        verdict = "PASS" if not case.failures else "FAIL"
        print("%s  %s  (%.1f s)" % (verdict, name, time.monotonic() - t0))
        for line in case.notes + case.failures:
            print("      " + line)
        sys.stdout.flush()
        if case.failures:
            failed.append(name)
    print("%d of %d cases passed" % (len([1 for n, _ in CASES if not args.case or
                                          any(c in n for c in args.case)]) - len(failed),
                                     len([1 for n, _ in CASES if not args.case or
                                          any(c in n for c in args.case)])))
    if failed:
        print("logs kept in " + work)
        return 1
    shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
