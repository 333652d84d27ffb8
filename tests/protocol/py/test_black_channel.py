#!/usr/bin/python3
"""The second implementation (hcframe.py, written from docs/protocol.md alone) against a real
safety_mcu commanding a real kuka_sim: every IEC 61784-3 error type and the defects of issue 18.

usage: test_black_channel.py --safety-mcu BIN --kuka-sim BIN --source-dir DIR [--case NAME]
                             [--monitor-tests BIN] [--report FILE]

Each case gets a fresh cell (kuka_sim, then safety_mcu with the shipped configuration, test
ports and a 0600 key file) and a host stand-in in this process that sends from the configured
host port, echoes safety_mcu's connection id and decodes its SafetyStatus frames. A person
"inside" is a body of spheres at the robot's base (robot_base.position_m = 0 0 0); "clear" is
the same body 8 m away. Each case prints what it saw; no check is retried and no sample is
dropped. Exit status 0 when every case passed, 1 otherwise, 2 on bad usage.

The run ends with the fault table of issue 18, one line per row (IEC 61784-3 error types and
defects 1-7), e.g.
  row item="defect 5" case=reset reaction=STOP latency_ms=2.1 bound_ms=20.0 pass=1 ...
and, with --report FILE, the same rows as JSON. Defect 6 (timers on the monotonic clock) needs
the machine's clock stepped: its row runs safety_monitor_test's unit tests (--monitor-tests).
"""
import argparse
import json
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
# A decision on a frame that has arrived: the next cycle + allowance.
FAULT_BOUND_MS = CYCLE_MS + ALLOWANCE_MS
TEST_NAME = "protocol_second_implementation_drives_safety_mcu"
START_REQUIRED_BIT = 1 << 12  # SafetyStatus reasons (docs/protocol.md)
IMPLAUSIBLE_BIT = 1 << 13
SEPARATION_Z_M = 0.06        # C + Z_d + Z_r, read from the shipped configuration in main()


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
        self.scene = "clear"       # clear | inside | silent | custom (the spheres in self.custom)
        self.custom = None
        self.uncertainty_mm = 0    # the tracker's own uncertainty in every genuine HumanSpheres
        self.captures = {}         # sequence -> capture time of every genuine HumanSpheres sent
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
        return hc.encode(h, hc.HumanSpheres(cap, [hc.Human(1, state, spheres)],
                                            self.uncertainty_mm), key)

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
                    d = self.spheres({"inside": INSIDE, "custom": self.custom}.get(self.scene,
                                                                                   CLEAR))
                    capture = hc.decode(d, KEY).payload.capture_time_us
                    self.last_genuine = (d, capture, self.seq)
                    self.captures[self.seq] = capture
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
                f.payload.ts_us = f.header.timestamp_us  # safety_mcu's cycle time (same clock)
                self.statuses.append((t, f.header.connection_id, f.payload))

    def set_scene(self, scene, spheres=None):
        with self.lock:
            self.scene, self.scene_first_us = scene, None
            if spheres is not None:
                self.custom = spheres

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
                    ("max_consecutive_link_errors", 25), ("max_consecutive_overruns", 1000),
                    # Nor a kuka_sim descheduled for more than 4 cycles (its command echo lags).
                    ("max_echo_lag_cycles", 50),
                    # The local reset/start input, next to the configuration file; this
                    # process's user is the operator.
                    ("control_socket", "safety_mcu.ctl"), ("control_uid", os.getuid())]
        for k, v in settings + self.overrides:
            conf = set_key(conf, k, str(v))
        self.conf = tag + "_safety_mcu.conf"
        self.control_path = self.work + "/safety_mcu.ctl"
        self.kuka_log = tag + "_kuka_sim.out"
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

    def kuka_stop_states(self):
        """kuka_sim's own stop-state lines: (mono_us, stop, drives)."""
        with open(self.kuka_log, errors="replace") as f:
            text = f.read()
        return [(int(m.group(3)), m.group(1), m.group(2)) for m in re.finditer(
            r"event=stop_state stop=(\S+) drives=(\S+) .*?mono_us=(\d+)", text)]

    def control(self, word):
        """The operator's `word` on safety_mcu's control socket, from this process's user."""
        s = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
        try:
            s.sendto(word.encode(), self.control_path)
        finally:
            s.close()

    def control_as(self, uid, word):
        """`word` on the control socket from a child process running as `uid`; True when the
        child could send it (the kernel then attaches that uid as the credentials)."""
        pid = os.fork()
        if pid == 0:  # the child: never returns into the test
            code = 1
            try:
                os.setgroups([])
                os.setgid(uid)
                os.setuid(uid)
                s = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
                s.sendto(word.encode(), self.control_path)
                code = 0
            except BaseException:
                code = 1
            os._exit(code)
        _, status = os.waitpid(pid, 0)
        return os.WIFEXITED(status) and os.WEXITSTATUS(status) == 0

    def report_value(self, key):
        """The last report line's integer `key` (e.g. control_refused), or None."""
        found = re.findall(r"event=report .*?\b%s=(\d+)" % re.escape(key), self.log_text())
        return int(found[-1]) if found else None

    def wait_report(self, key, at_least, timeout_s=3.0):
        give_up = time.monotonic() + timeout_s
        while time.monotonic() < give_up:
            v = self.report_value(key)
            if v is not None and v >= at_least:
                return True
            time.sleep(0.05)
        return False

    def horizons(self):
        """The roll-out horizons (s) of safety_mcu's mode lines."""
        return [float(h) for h in re.findall(r"event=mode .*?horizon_s=([\d.]+)", self.log_text())]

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
        self.name, self.failures, self.notes, self.rows = name, [], [], []

    def row(self, item, case, input, expected, reaction, latency_ms=None, bound_ms=None,
            detail="", test=None):
        """One row of the fault table: what was sent, what was expected, what safety_mcu did
        (STOP, FAULT, refused, ...), how fast (ms from the named instant) against which bound.
        Its pass is the whole case's."""
        self.rows.append({"item": item, "case": case, "input": input, "expected": expected,
                          "reaction": reaction, "latency_ms": latency_ms, "bound_ms": bound_ms,
                          "detail": detail, "test": test or TEST_NAME})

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


def first_mode_after(cell, since_us, mode, timeout_s):
    """The time of safety_mcu's own first `mode` line at or after since_us, or None (its log
    writer may write the line after the status frame of the same cycle has arrived)."""
    give_up = time.monotonic() + timeout_s
    while time.monotonic() < give_up:
        for t, m, _, _ in cell.modes():
            if t >= since_us and m == mode:
                return t
        time.sleep(0.01)
    return None


def first_not_run_after(cell, since_us, timeout_s):
    """safety_mcu's own first mode line other than RUN at or after since_us."""
    give_up = time.monotonic() + timeout_s
    while time.monotonic() < give_up:
        for t, mode, reasons, faults in cell.modes():
            if t >= since_us and mode != "RUN":
                return t, mode, reasons, faults
        time.sleep(0.01)
    return None


def verdict_text(cell):
    return ",".join("%s:%d" % kv for kv in sorted(cell.rejected_by().items())) or "none"


def replace_stream(case, cell, host, make_bad, verdict, expect_mode, min_count=2, running=False,
                   item=None, input=None):
    """The genuine clear stream is replaced by bad frames carrying clear data: the robot must
    leave RUN within the watchdog + a cycle of the last genuine capture, in `expect_mode`, and
    safety_mcu must name the verdict. A FAULT (the reject rule: a second rejected frame within
    reject_window_s) must come within a cycle + allowance of the second bad frame's sending."""
    if not running and not reach_run(case, host):
        return
    bad_sent = []

    def recorded(h):
        out = make_bad(h)
        bad_sent.extend([now_us()] * len(out))  # just before host.send: the earliest it can be
        return out
    with host.lock:
        last_capture = host.last_genuine[1]
        host.bad = recorded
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
    latency, bound, since = late_ms, STOP_BOUND_MS, "after the last genuine capture"
    if mode == "FAULT" and len(bad_sent) >= 2:
        latency, bound = (t - bad_sent[1]) / 1000, FAULT_BOUND_MS
        since = "after the second bad frame was sent (%.1f ms after the last genuine capture)" % (
            late_ms)
        case.see("FAULT %.1f ms after the second bad frame was sent" % latency)
        case.check(latency <= FAULT_BOUND_MS, "FAULT within a cycle + allowance (%.0f ms) of the "
                   "second bad frame" % FAULT_BOUND_MS)
    time.sleep(0.6)  # the bad frames go on; safety_mcu must hold its mode
    st = host.latest()[2]
    case.see("after 0.6 s more: " + describe(st))
    case.check(st.mode_name == expect_mode, "mode %s" % expect_mode)
    if verdict:
        ok = cell.wait_rejected(verdict, min_count)
        case.check(ok, "safety_mcu counts the frames as '%s'" % verdict)
    case.see("verdicts: %s" % cell.rejected_by())
    if item:
        case.row(item, case.slug, input, expect_mode, mode, latency, bound,
                 "%s; reasons=%s; %s 0.6 s later; verdicts %s" % (
                     since, hc.reason_names(reasons | faults), st.mode_name, verdict_text(cell)))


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
    stop_ms = (ev[0] - t_in) / 1000
    case.see("STOP %.1f ms after the first inside frame" % stop_ms)
    inside_bound = PERIOD_S * 1000 + CYCLE_MS + ALLOWANCE_MS
    case.check(stop_ms <= inside_bound, "within one frame period + cycle + allowance")
    time.sleep(0.3)
    host.set_scene("clear")
    t_clear = host.first_frame_of_scene()
    r = host.wait(lambda s: s.mode == 0, 5, since_us=t_clear)
    if not case.check(r is not None, "clear again -> RUN"):
        return
    run_t = first_mode_after(cell, t_clear, "RUN", 1)
    held = ((run_t if run_t is not None else r[0]) - t_clear) / 1000
    case.see("RUN %.0f ms after the first clear frame (hold time %.0f ms)" % (held, HOLD_MS))
    case.check(held >= HOLD_MS - CYCLE_MS * 2, "not before the hold time")
    case.row("genuine data (reference)", case.slug, "a person at the robot's base, then 8 m "
             "away", "STOP at once; RUN again after the hold time", "STOP", stop_ms,
             inside_bound, "STOP after the first inside frame (reasons %s); RUN %.0f ms after "
             "the first clear frame (hold %.0f ms)" % (hc.reason_names(ev[2]), held, HOLD_MS))


def case_corruption(case, cell, host):
    def bad(h):
        d = bytearray(h.spheres(CLEAR))
        d[60] ^= 0x10  # a bit of sphere 0's x: the CRC no longer matches
        return [bytes(d)]
    replace_stream(case, cell, host, bad, "corrupt", "FAULT", item="IEC corruption",
                   input="every frame with one payload bit flipped (CRC-32C no longer matches)")


def case_repetition(case, cell, host):
    def bad(h):
        return [h.last_genuine[0]]  # the last genuine frame, again and again
    replace_stream(case, cell, host, bad, "repeated", "STOP", item="IEC unintended repetition",
                   input="the last genuine frame sent again every 33 ms")


def case_incorrect_sequence(case, cell, host):
    state = {}

    def bad(h):
        state.setdefault("base", h.seq)
        state["k"] = state.get("k", 0) + 1
        seq = 1 + state["k"] % (state["base"] - 1)  # below the last accepted, fresh otherwise
        return [h.spheres(CLEAR, sequence=seq)]
    replace_stream(case, cell, host, bad, "old sequence", "STOP", item="IEC incorrect sequence",
                   input="fresh frames with sequence numbers below the last accepted")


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
    replace_stream(case, cell, host, bad, None, "STOP", running=True, item="IEC loss",
                   input="a gap of 200 sequence numbers (kept RUN: %s), then no frames at all" %
                   ("yes" if not changes else "NO"))
    st = host.latest()[2]
    case.check(st.reasons & 4 != 0, "reason: human data stale")


def case_delay(case, cell, host):
    def bad(h):
        t = now_us() - 200_000  # delivered 200 ms late (max_frame_age_s 50 ms)
        return [h.spheres(CLEAR, capture_us=t, timestamp_us=t)]
    replace_stream(case, cell, host, bad, "too old", "FAULT", item="IEC unacceptable delay",
                   input="frames stamped 200 ms before sending (max_frame_age_s 50 ms)")


def case_insertion(case, cell, host):
    def bad(h):
        return [h.spheres(CLEAR, sequence=h.seq + 5000)]  # far ahead of any plausible loss
    replace_stream(case, cell, host, bad, "sequence jump", "FAULT", item="IEC insertion",
                   input="frames 5000 sequence numbers ahead")


def case_masquerade(case, cell, host):
    other = bytes([0xA5] * 32)
    flip = {}

    def bad(h):
        flip["n"] = flip.get("n", 0) + 1
        if flip["n"] % 2:
            return [h.spheres(CLEAR, key=other)]   # signed with another key
        return [h.spheres(CLEAR, key=None)]        # no tag at all
    replace_stream(case, cell, host, bad, "forged", "STOP", item="IEC masquerade",
                   input="frames signed with another key, alternating with untagged frames")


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
    replace_stream(case, cell, host, bad, "forged", "STOP", item="IEC addressing",
                   input="frames for destination id 3, alternating with genuine frames from a "
                   "foreign UDP port")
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
    case.row("session binding (reference)", case.slug, "1.5 s of genuine frames that do not echo "
             "safety_mcu's connection id", "refused, STOP", "refused",
             detail="modes %s; verdicts %s; RUN once the host echoes it" % (
                 "/".join(modes), verdict_text(cell)))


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
    case.row("defect 1", case.slug, "one frame captured 60 s in the future, then genuine frames "
             "with a person at the robot", "STOP within watchdog + cycle", ev[1], late,
             STOP_BOUND_MS, "after the first genuine inside frame; reasons=%s; verdicts %s" % (
                 hc.reason_names(ev[2] | ev[3]), verdict_text(cell)))


def case_tracked_without_spheres(case, cell, host):
    """Defect 2: a tracked human with zero spheres is not 'nobody'."""
    sent = []

    def bad(h):
        sent.append(now_us())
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
    first_ms = (ev[0] - sent[0]) / 1000 if sent else (ev[0] - t_bad) / 1000
    case.see("%s %.1f ms after the first such frame, reasons=%s faults=%s; verdicts %s" %
             (ev[1], first_ms, hc.reason_names(ev[2]), hc.reason_names(ev[3]),
              cell.rejected_by()))
    case.check(first_ms <= STOP_BOUND_MS,
               "within watchdog + cycle + allowance (%.0f ms)" % STOP_BOUND_MS)
    latency, bound, since = first_ms, STOP_BOUND_MS, "after the first such frame"
    if ev[1] == "FAULT" and len(sent) >= 2:
        latency, bound = (ev[0] - sent[1]) / 1000, FAULT_BOUND_MS
        since = "after the second such frame (%.1f ms after the first)" % first_ms
        case.check(latency <= FAULT_BOUND_MS, "FAULT within a cycle + allowance (%.0f ms) of the "
                   "second frame" % FAULT_BOUND_MS)
    time.sleep(0.3)
    case.check(host.latest()[2].mode != 0, "never RUN again while it lasts")
    case.row("defect 2", case.slug, "a tracked person with 0 spheres, every frame",
             "refused (out of range), FAULT on the second", ev[1], latency, bound,
             "%s; reasons=%s; verdicts %s" % (since, hc.reason_names(ev[2] | ev[3]),
                                             verdict_text(cell)))


def body_stop(case, cell, host, spheres, what):
    """The host's genuine frames change to `spheres` (accepted frames): STOP with 'human
    implausible' within a cycle + allowance of the first such frame, never FAULT."""
    host.set_scene("custom", spheres)
    t_first = host.first_frame_of_scene()
    ev = first_not_run_after(cell, t_first, 2)
    if not case.check(ev is not None, "%s -> leaves RUN" % what):
        case.see("still: " + describe(host.latest()[2]))
        return None
    ms = (ev[0] - t_first) / 1000
    case.see("%s %.1f ms after the first frame (%s), reasons=%s" %
             (ev[1], ms, what, hc.reason_names(ev[2] | ev[3])))
    case.check(ev[1] == "STOP" and ev[2] & IMPLAUSIBLE_BIT != 0,
               "STOP with reason 'human implausible' (bit 13)")
    case.check(ms <= FAULT_BOUND_MS, "within a cycle + allowance (%.0f ms)" % FAULT_BOUND_MS)
    return ev, ms


def case_too_few_spheres(case, cell, host):
    """Defect 2: a tracked person carried by 3 spheres (min_body_spheres = 8) stops the robot
    for as long as it lasts; a whole body again runs after the hold time."""
    if not reach_run(case, host):
        return
    r = body_stop(case, cell, host, body(8.0, 0.0)[:3], "3 spheres")
    if r is None:
        return
    ev, ms = r
    time.sleep(0.5)
    later = [(m, rs) for t, m, rs, _ in cell.modes() if t > ev[0]]
    st = host.latest()[2]
    case.see("0.5 s later: %s; mode lines since %s" % (describe(st), later or "none"))
    case.check(st.mode_name == "STOP" and st.reasons & IMPLAUSIBLE_BIT and
               all(m == "STOP" for m, _ in later), "STOP (human implausible) while it lasts")
    host.set_scene("clear")
    t_clear = host.first_frame_of_scene()
    run_t = first_mode_after(cell, t_clear, "RUN", 3)
    case.check(run_t is not None, "a whole body again -> RUN")
    back = (run_t - t_clear) / 1000 if run_t is not None else None
    if back is not None:
        case.see("RUN %.0f ms after the first whole-body frame (hold %.0f ms)" % (back, HOLD_MS))
        case.check(back >= HOLD_MS - 2 * CYCLE_MS, "not before the hold time")
    case.row("defect 2", case.slug, "a tracked person with 3 spheres (min_body_spheres 8), 8 m "
             "away", "STOP (human implausible, bit 13), no FAULT", ev[1], ms, FAULT_BOUND_MS,
             "after the first such frame; reasons=%s; %s 0.5 s later; whole body again: RUN "
             "%s ms later" % (hc.reason_names(ev[2] | ev[3]), st.mode_name,
                              "%.0f" % back if back is not None else "never"))


def case_body_jump(case, cell, host):
    """Defect 2: a body jumping 2 m between two frames 33 ms apart (5 m/s x 0.033 s + 0.15 m
    allowed) stops the robot; the same body standing there afterwards is plausible again."""
    if not reach_run(case, host):
        return
    r = body_stop(case, cell, host, body(10.0, 0.0), "the body 2 m further in one frame")
    if r is None:
        return
    ev, ms = r
    run_t = first_mode_after(cell, ev[0], "RUN", 3)
    back = (run_t - ev[0]) / 1000 if run_t is not None else None
    case.check(back is not None, "standing at the new place -> RUN again")
    if back is not None:
        case.see("RUN %.0f ms after the STOP (the next frame is plausible, then the hold time "
                 "%.0f ms)" % (back, HOLD_MS))
        case.check(back >= HOLD_MS - 2 * CYCLE_MS, "not before the hold time")
    case.row("defect 2", case.slug, "a whole body (10 spheres) 8 m away jumps 2 m between two "
             "frames 33 ms apart", "STOP (human implausible, bit 13), no FAULT", ev[1], ms,
             FAULT_BOUND_MS, "after the jump frame; reasons=%s; RUN %s ms after the STOP" % (
                 hc.reason_names(ev[2] | ev[3]), "%.0f" % back if back is not None else "never"))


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
    mode = host.latest()[2].mode_name
    case.see("rejected count %d -> %d (valid Heartbeat) -> %d (reserved byte set); verdicts %s; "
             "mode %s" % (c0, c1, c2, cell.rejected_by(), mode))
    case.check(c1 == c0, "a valid Heartbeat is taken")
    case.check(ok and c2 == c1 + 1, "the one with reserved byte 9 = 1 is rejected as corrupt")
    case.row("defect 3", case.slug, "one authenticated Heartbeat with payload byte 9 = 1 "
             "(reserved)", "refused (corrupt); one refusal alone keeps RUN", "refused",
             detail="rejected_count %d -> %d; verdicts %s; mode %s" % (c1, c2, verdict_text(cell),
                                                                      mode))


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
    case.row("defect 4", case.slug, "%d frames recorded in boot 1, replayed after a restart as "
             "they were and re-stamped to the new clock" % len(recorded),
             "refused (wrong session), mode never changes", "refused",
             detail="boot 2 modes %s (log: %s); verdicts %s" % (
                 "/".join(modes), "/".join(logged), verdict_text(cell)))


def case_reset_needs_a_separate_start(case, cell, host):
    """Defect 5: after a latched FAULT, SIGUSR1 and a reset from another user change nothing; a
    reset from control_uid leaves the robot in STOP (start required) for at least 2 s; only the
    separate start leads to RUN, after the hold time."""
    if not reach_run(case, host):
        return
    with host.lock:
        t_bad = now_us()
        for _ in range(2):  # two corrupted frames within reject_window_s: the reject rule
            d = bytearray(host.spheres(CLEAR))
            d[60] ^= 0x10
            host.send(bytes(d))
    ev = first_not_run_after(cell, t_bad, 3)
    if not case.check(ev is not None and ev[1] == "FAULT", "two corrupted frames -> FAULT"):
        case.see("saw %s" % (ev,))
        return
    t_fault = ev[0]
    case.see("FAULT %.1f ms after the two corrupted frames, faults=%s" %
             ((t_fault - t_bad) / 1000, hc.reason_names(ev[3])))

    def fault_held(since_us, what):
        lines = [m for t, m, _, _ in cell.modes() if t > t_fault]
        sts = [st.mode_name for t, _, st in host.statuses if t >= since_us]
        ok = bool(sts) and set(sts) == {"FAULT"} and set(lines) <= {"FAULT"}
        case.check(ok, "%s: FAULT stays (%d statuses, mode lines since the FAULT: %s)" %
                   (what, len(sts), "/".join(lines) or "none"))
        return ok, len(sts)

    # SIGUSR1 used to be the reset.
    t_sig = now_us()
    cell.mcu.send_signal(signal.SIGUSR1)
    time.sleep(0.5)
    case.check(cell.mcu.poll() is None, "safety_mcu still runs after SIGUSR1")
    sig_ok, sig_n = fault_held(t_sig, "SIGUSR1")
    # A reset from another user (the kernel's credentials name it).
    other = None
    if os.getuid() == 0:
        os.chmod(cell.control_path, 0o666)  # reachable by anybody: the credentials decide
        for d in (os.path.dirname(cell.work), cell.work):
            os.chmod(d, os.stat(d).st_mode | 0o011)
        refused0 = cell.report_value("control_refused") or 0
        t_other = now_us()
        sent = cell.control_as(65534, "reset")
        case.check(sent, "uid 65534 could send its reset to the socket")
        refused = cell.wait_report("control_refused", refused0 + 1)
        case.check(refused, "safety_mcu counts it as refused (control_refused %s)" %
                   cell.report_value("control_refused"))
        time.sleep(0.5)
        other = fault_held(t_other, "reset from uid 65534") + (cell.report_value(
            "control_refused"),)
    else:
        case.see("not root: the other-user reset is not tried")
    # A start while the FAULT is latched does not count as the start after the reset.
    t_early = now_us()
    cell.control("start")
    time.sleep(0.3)
    fault_held(t_early, "a start before the reset")
    # The operator's reset.
    t_reset = now_us()
    cell.control("reset")
    ev = None
    give_up = time.monotonic() + 3
    while ev is None and time.monotonic() < give_up:
        ev = next(((t, m, rs, f) for t, m, rs, f in cell.modes() if t >= t_reset and m != "FAULT"),
                  None)
        time.sleep(0.01)
    if not case.check(ev is not None, "the reset leaves FAULT"):
        case.see("last status: " + describe(host.latest()[2]))
        return
    reset_ms = (ev[0] - t_reset) / 1000
    case.see("%s %.1f ms after the reset, reasons=%s" % (ev[1], reset_ms,
                                                        hc.reason_names(ev[2])))
    case.check(ev[1] == "STOP" and ev[2] & START_REQUIRED_BIT,
               "STOP with reason 'start required' (bit 12)")
    case.check(reset_ms <= FAULT_BOUND_MS, "within a cycle + allowance (%.0f ms)" % FAULT_BOUND_MS)
    time.sleep(max(0.0, (ev[0] + 2_050_000 - now_us()) / 1e6))  # 2 s (+50 ms) after that STOP
    t_start = now_us()
    lines = [(m, rs) for t, m, rs, _ in cell.modes() if ev[0] <= t < t_start]
    sts = [st for t, _, st in host.statuses if ev[0] + 10_000 <= t < t_start]
    held_ms = (t_start - ev[0]) / 1000
    held = bool(sts) and all(m == "STOP" and rs & START_REQUIRED_BIT for m, rs in lines) and \
        all(st.mode_name == "STOP" and st.reasons & START_REQUIRED_BIT for st in sts)
    kuka = [s for t, s, _ in cell.kuka_stop_states() if ev[0] <= t < t_start]
    case.see("%.0f ms after the reset-STOP: %d statuses, mode lines %s, kuka_sim stop states %s"
             % (held_ms, len(sts), lines, kuka or "unchanged"))
    case.check(held, "STOP (start required) all the %.1f s without a start" % (held_ms / 1000))
    case.check("none" not in kuka, "kuka_sim never released before the start")
    # The separate start.
    cell.control("start")
    run = None
    give_up = time.monotonic() + 3
    while run is None and time.monotonic() < give_up:
        run = next((t for t, m, _, _ in cell.modes() if t >= t_start and m == "RUN"), None)
        time.sleep(0.01)
    if not case.check(run is not None, "start -> RUN"):
        case.see("last status: " + describe(host.latest()[2]))
        return
    run_ms = (run - t_start) / 1000
    between = [(m, hc.reason_names(rs)) for t, m, rs, _ in cell.modes() if t_start <= t < run]
    time.sleep(0.1)
    released = [t for t, s, _ in cell.kuka_stop_states() if t >= run and s == "none"]
    case.see("RUN %.1f ms after the start (hold %.0f ms); between: %s; kuka_sim released %s" % (
        run_ms, HOLD_MS, between, "%.1f ms after the RUN" % ((released[0] - run) / 1000)
        if released else "not yet"))
    case.check(HOLD_MS - 2 * CYCLE_MS <= run_ms <= HOLD_MS + FAULT_BOUND_MS,
               "RUN after the hold time, within a cycle + allowance of it")
    item = "defect 5"
    case.row(item, "sigusr1", "SIGUSR1 to safety_mcu while FAULT is latched (the old reset)",
             "ignored: FAULT stays", "ignored",
             detail="FAULT in all %d statuses of the next 0.5 s; safety_mcu still running" % sig_n)
    if other is not None:
        case.row(item, "other_uid", "`reset` on the control socket from uid 65534 (socket mode "
                 "0666, so only the credentials decide)", "refused: FAULT stays", "refused",
                 detail="control_refused %s; FAULT in all %d statuses of the next 0.5 s" % (
                     other[2], other[1]))
    case.row(item, "reset", "`reset` from control_uid after the FAULT (two corrupted frames; a "
             "`start` sent while FAULT did not count)",
             "STOP with 'start required' (bit 12) until a start, >= 2 s", ev[1], reset_ms,
             FAULT_BOUND_MS, "after the reset; STOP (start required) held %.2f s, %d statuses, "
             "kuka_sim not released" % (held_ms / 1000, len(sts)))
    case.row(item, "start", "`start` from control_uid %.1f s after the reset" % (held_ms / 1000),
             "RUN after the hold time (500 ms)", "RUN", run_ms, HOLD_MS + FAULT_BOUND_MS,
             "after the start, not before %.0f ms; kuka_sim released %s" % (
                 HOLD_MS - 2 * CYCLE_MS, "%.1f ms after the RUN" % ((released[0] - run) / 1000)
                 if released else "not within 0.1 s"))


def case_approach_speed(case, cell, host):
    """Defect 7: the required separation safety_mcu reports with the robot at rest and fresh
    data is ISO 13855's S = K (age + H) + C + Z_d + Z_r with K = 2.0 m/s where K T + C <= 0.5 m.
    Run with the shipped max_consecutive_link_errors (1): the harness's tolerance of 25 would
    lengthen the horizon by 24 cycles. A fieldbus FAULT of the loaded machine does not matter
    here: the required separation is computed whenever a robot state is in hand."""
    t0 = now_us()
    time.sleep(1.5)  # statuses with the robot at rest (no motion is ever commanded) and fresh data
    samples = []
    for t, _, st in host.statuses:
        cap = host.captures.get(st.last_spheres_seq)
        if t >= t0 and cap is not None and st.required_separation_m > 0:
            samples.append(((st.ts_us - cap) / 1e6, st.required_separation_m, st.mode_name))
    horizons = sorted({h for h in cell.horizons() if h > 0})
    case.see("%d statuses with a required separation; logged horizons %s s; modes %s" % (
        len(samples), horizons, sorted({m for _, _, m in samples})))
    # At rest the horizon is H; a mode line logged in a cycle whose robot state came late (a
    # loaded or sanitised run: CI's TSan variant logged 0.171 and 0.176 s) shows a longer one,
    # never a shorter one, so H is the shortest logged. The median and lowest-sample checks below
    # still fail if the samples do not sit on it.
    if not case.check(len(samples) >= 100 and len(horizons) >= 1,
                      "at least 100 samples and a logged horizon (robot at rest)"):
        return
    h = horizons[0]
    n = len(samples)
    # K is the slope of the separation over the data age. Theil-Sen (the median of the slopes of
    # all sample pairs more than 1 ms of age apart), not least squares: a cycle whose robot
    # state came late sits above the line by its longer horizon (up to 0.1 m measured on a
    # loaded CI run), and two such samples of 367 pulled a least-squares slope to 1.93; every
    # sample still counts, and the checks below still fail if most do not sit on K = 2.0.
    slopes = sorted((r2 - r1) / (a2 - a1) for i, (a1, r1, _) in enumerate(samples)
                    for (a2, r2, _) in samples[i + 1:] if abs(a2 - a1) > 0.001)
    k = slopes[len(slopes) // 2] if slopes else float("nan")
    margin = SEPARATION_Z_M
    # The horizon each sample implies under K = 2.0. A robot state older than usual (kuka_sim
    # descheduled) lengthens that cycle's horizon, never shortens it: deviations are upward.
    implied = sorted((r - margin) / 2.0 - a for a, r, _ in samples)
    h_median = implied[n // 2]
    s0 = 2.0 * h_median + margin  # at rest, data age 0
    expected = 2.0 * h + margin
    old_rule = 1.6 * h + margin
    close = sum(1 for x in implied if abs(x - h) <= 0.0006)
    youngest = min(samples)
    oldest_age = max(a for a, _, _ in samples)
    case.see("slope of required_separation_m over the data age: %.4f m/s (K); horizon implied "
             "under K = 2.0: median %.4f s, lowest %.4f s, highest %.4f s (%d of %d within "
             "0.6 ms of the logged %.3f s); at age 0: %.4f m; 2.0 x %.3f + %.2f = %.4f; 1.6 x "
             "%.3f + %.2f = %.4f; youngest sample %.4f m at %.2f ms" % (
                 k, h_median, implied[0], implied[-1], close, n, h, s0, h, margin, expected, h,
                 margin, old_rule, youngest[1], youngest[0] * 1000))
    # The test's premise: at the at-rest horizon every sample's T = age + H keeps 2.0 x T within
    # 0.5 m (the K = 2.0 branch). A late robot state's longer horizon may leave that branch in
    # its own cycle, as the rule says it should; the median and lowest-sample checks judge those.
    case.check(2.0 * (oldest_age + h) <= 0.5,
               "2.0 x (age + H) stays within 0.5 m for every sample (the K = 2.0 branch)")
    case.check(abs(k - 2.0) <= 0.05, "K = 2.0 m/s (measured %.4f; 1.6 would be the old rule)" % k)
    # Half a unit of the logged horizon's 3 decimals, plus float32.
    case.check(abs(h_median - h) <= 0.0006, "the median sample is 2.0 x (age + %.3f) + %.2f" % (
        h, margin))
    case.check(implied[0] >= h - 0.0006, "no sample below 2.0 x (age + %.3f) + %.2f" % (h, margin))
    case.check(abs(s0 - expected) <= 0.0012 and abs(s0 - old_rule) > 0.02,
               "at rest, fresh: %.4f m = 2.0 x H + Z_d + Z_r, not 1.6 x H + Z_d + Z_r" % s0)
    case.row("defect 7", case.slug, "genuine frames 8 m away, robot at rest, shipped "
             "link-error tolerance; SafetyStatus.required_separation_m against the data age",
             "2.0 x H + 0.06 at age 0, not 1.6 x H + 0.06 (docs/safety.md: 0.382 m with "
             "H = 0.161 s)", "S = %.4f m" % s0, None, None,
             "H = %.3f s (log): 2.0 x H + 0.06 = %.4f m, 1.6 x H + 0.06 = %.4f m; K measured "
             "%.4f m/s over %d statuses (data ages %.1f-%.1f ms), %d within 1.2 mm of "
             "2.0 x (age + H) + 0.06, the rest above it by up to %.1f mm (older robot state)" % (
                 h, expected, old_rule, k, n, youngest[0] * 1000, oldest_age * 1000, close,
                 (implied[-1] - h) * 2000))


def case_reported_uncertainty(case, cell, host):
    """Issue 27: a HumanSpheres frame that carries the tracker's own uncertainty (bytes 9-10 of
    the payload, mm, docs/protocol.md) makes safety_mcu keep that much more separation where it
    exceeds the configured Z_d, the floor; none (0) or less keeps the floor. Judged from
    SafetyStatus.required_separation_m against the same statuses' data age, so the horizon and
    the age drop out: the difference between two phases at the same data age is Z_d's."""
    floor = float(shipped_value(cell.args.source_dir, "tracking_uncertainty_m"))

    def phase(mm, seconds=1.0):
        host.uncertainty_mm = mm
        time.sleep(0.3)  # frames of the new kind in the pipe
        t0 = now_us()
        time.sleep(seconds)
        out = []
        for t, _, st in host.statuses:
            cap = host.captures.get(st.last_spheres_seq)
            if t >= t0 and cap is not None and st.required_separation_m > 0:
                out.append(st.required_separation_m - 2.0 * (st.ts_us - cap) / 1e6)
        out.sort()
        return out[len(out) // 2] if out else None  # median of S - K x age: 2 H + C + Z_d + Z_r

    base = phase(0)
    high = phase(300)
    low = phase(20)
    case.see("median of S - 2.0 x age: %s m without a report, %s m at 300 mm, %s m at 20 mm; "
             "floor %.3f m" % (base, high, low, floor))
    if not case.check(None not in (base, high, low), "statuses with a required separation"):
        return
    case.check(abs((high - base) - (0.300 - floor)) <= 0.002,
               "300 mm reported: the separation grows by 0.300 - %.3f m" % floor)
    case.check(abs(low - base) <= 0.002, "20 mm reported (below the floor): the separation "
               "stays at the floor's")
    case.row("issue 27", case.slug, "genuine frames 8 m away carrying tracking uncertainty "
             "0, 300 and 20 mm; SafetyStatus.required_separation_m less K x data age",
             "+ (0.300 - Z_d floor) at 300 mm, unchanged at 20 mm",
             "+%.4f m / %+.4f m" % (high - base, low - base), None, None,
             "floor %.3f m (config/safety_mcu.conf tracking_uncertainty_m)" % floor)


MONITOR_CLOCK_TESTS = [
    ("ABackwardStepOfTheProtocolClockDoesNotSkipTheHoldTime",
     "realtime protocol clock steps back 10 s 4 ms after an intrusion: still STOP 0.3 s after "
     "it (hold 0.5 s not skipped), RUN after 0.7 s"),
    ("AForwardStepOfTheProtocolClockMakesHeldDataStaleNotFresh",
     "protocol clock steps 10 s forward: held data stale in the next cycle"),
    ("NoFrameForTheWatchdogStopsEvenIfTheProtocolClockStandsStill",
     "protocol clock frozen, no frames: stale after 31 cycles (124 ms > watchdog 100 ms) on the "
     "monotonic clock"),
]


def defect_6(case, monitor_tests):
    """Defect 6 needs the machine's clock stepped, so its row is safety_monitor_test's unit
    tests (injected time), run here when the binary is given."""
    names = [n for n, _ in MONITOR_CLOCK_TESTS]
    tests = ", ".join("HumanDataIntegrity." + n for n in names)
    figure = "; ".join(f for _, f in MONITOR_CLOCK_TESTS)
    if not monitor_tests:
        case.see("no --monitor-tests: the unit tests are not run here")
        case.row("defect 6", "clock_steps", "protocol clock (time_base=realtime) stepped back, "
                 "forward, frozen (unit tests, injected time)", "hold, watchdog and windows on "
                 "the monotonic clock", "not run", detail=figure, test=tests)
        return
    out = subprocess.run([monitor_tests, "-v", "-g", "HumanDataIntegrity", "-n", "ProtocolClock"],
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=60)
    text = out.stdout.decode(errors="replace")
    ran = re.findall(r"TEST\(HumanDataIntegrity, (\w+)\) - (\d+) ms", text)
    case.see("safety_monitor_test: " + " / ".join("%s %s ms" % r for r in ran) +
             " -> exit %d" % out.returncode)
    case.check(out.returncode == 0 and sorted(n for n, _ in ran) == sorted(names),
               "the three protocol-clock unit tests ran and passed")
    case.row("defect 6", "clock_steps", "protocol clock (time_base=realtime) stepped back 10 s, "
             "forward 10 s, frozen (unit tests, injected time)", "STOP and hold time on the "
             "monotonic clock whatever the protocol clock does",
             "STOP" if out.returncode == 0 else "FAILED", detail=figure, test=tests)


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
    ("defect 2: a tracked human with 3 spheres stops the robot", case_too_few_spheres),
    ("defect 2: a body jumping 2 m between two frames stops the robot", case_body_jump),
    ("defect 3: a Heartbeat with a non-zero reserved byte is rejected", case_heartbeat_reserved),
    ("defect 4: a stream recorded before a restart never changes safety_mcu's mode",
     case_replay_after_restart),
    ("defect 5: a reset leaves the robot in STOP until a separate start; SIGUSR1 and other "
     "users cannot reset", case_reset_needs_a_separate_start),
    ("defect 6: timers run on the monotonic clock whatever the protocol clock does (unit tests)",
     None),
    ("defect 7: the required separation at rest with fresh data uses K = 2.0 m/s",
     case_approach_speed, [("max_consecutive_link_errors", "shipped")]),
    ("issue 27: a reported tracking uncertainty above the floor widens the separation",
     case_reported_uncertainty, [("max_consecutive_link_errors", "shipped")]),
]


def shipped_value(source_dir, key):
    with open(source_dir + "/config/safety_mcu.conf") as f:
        m = re.search(r"^%s\s*=\s*(\S+)" % re.escape(key), f.read(), re.M)
    if not m:
        raise RuntimeError("config/safety_mcu.conf has no " + key)
    return m.group(1)


def quoted(v):
    if v is None:
        return "-"
    if isinstance(v, float):
        return "%.1f" % v
    v = str(v)
    return '"%s"' % v.replace('"', "'") if (not v or re.search(r"[\s\"=]", v)) else v


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--safety-mcu", required=True)
    ap.add_argument("--kuka-sim", required=True)
    ap.add_argument("--source-dir", required=True)
    ap.add_argument("--monitor-tests", help="safety_monitor_test, for defect 6's row")
    ap.add_argument("--report", help="write the fault table's rows to this file as JSON")
    ap.add_argument("--case", action="append", help="run only cases whose name contains this")
    args = ap.parse_args()
    for k in ("safety_mcu", "kuka_sim", "source_dir", "monitor_tests"):
        if getattr(args, k):
            setattr(args, k, os.path.abspath(getattr(args, k)))
    args.robot = args.source_dir + "/config/robots/kr6r900sixx.robot"
    global SEPARATION_Z_M
    SEPARATION_Z_M = sum(float(shipped_value(args.source_dir, k)) for k in (
        "intrusion_m", "tracking_uncertainty_m", "robot_uncertainty_m"))
    work = tempfile.mkdtemp(prefix="hc_py.")
    started = time.monotonic()
    print("protocol version %d, stop bound %.0f ms (watchdog %.0f + cycle %.0f + allowance %.0f), "
          "decision bound %.0f ms (cycle + allowance)" % (hc.VERSION, STOP_BOUND_MS, WATCHDOG_MS,
                                                         CYCLE_MS, ALLOWANCE_MS, FAULT_BOUND_MS),
          flush=True)
    failed, rows, selected = [], [], 0
    for entry in CASES:
        name, fn = entry[0], entry[1]
        overrides = [(k, shipped_value(args.source_dir, k) if v == "shipped" else v)
                     for k, v in (entry[2] if len(entry) > 2 else [])]
        if args.case and not any(c in name for c in args.case):
            continue
        selected += 1
        case = Case(name)
        case.slug = fn.__name__.replace("case_", "") if fn else "clock_steps"
        t0 = time.monotonic()
        cell = host = None
        try:
            if fn is None:
                defect_6(case, args.monitor_tests)
            else:
                cell = Cell(args, work + "/" + case.slug, overrides=overrides)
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
        if not case.rows:  # a case that failed before its measurement still has its row
            case.row(name.split(":")[0], case.slug, "", "", "none: " + (
                case.failures[0] if case.failures else "no row"))
        for r in case.rows:
            r["pass"] = not case.failures
            rows.append(r)
        if case.failures:
            failed.append(name)
    elapsed = time.monotonic() - started
    print("fault table of issue 18 (%d rows, %.1f s):" % (len(rows), elapsed))
    for r in rows:
        print("row " + " ".join("%s=%s" % (k, quoted(r[k])) for k in (
            "item", "case", "reaction", "latency_ms", "bound_ms", "pass", "input", "expected",
            "detail", "test")))
    if args.report:
        with open(args.report, "w") as f:
            json.dump({"rows": rows, "seconds": round(elapsed, 1), "passed": not failed,
                       "allowance_ms": ALLOWANCE_MS}, f, indent=1)
            f.write("\n")
    print("%d of %d cases passed" % (selected - len(failed), selected))
    if failed:
        print("logs kept in " + work)
        return 1
    shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
