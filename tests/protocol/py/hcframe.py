"""A second implementation of the host <-> safety_mcu frame format, written from
docs/protocol.md alone (no project code), with Python's standard library only.

encode(header, payload, key) -> bytes and decode(datagram, key) -> Frame; the payloads are
plain classes below. Version 2 layout: 40-byte header, payload, CRC-32C (u32 little-endian),
optional 32-byte HMAC-SHA256 tag. decode() raises DecodeError naming the first problem.
"""
import hashlib
import hmac
import struct

MAGIC = 0x4348
VERSION = 2
HEADER_SIZE = 40
CRC_SIZE = 4
TAG_SIZE = 32
FLAG_TAG = 0x01

HEARTBEAT, HUMAN_SPHERES, ROBOT_PLAN, SAFETY_STATUS = 1, 2, 3, 4
TYPE_NAMES = {1: "Heartbeat", 2: "HumanSpheres", 3: "RobotPlan", 4: "SafetyStatus"}
MODES = {0: "RUN", 1: "SLOW", 2: "STOP", 3: "FAULT"}
TRACKED, OCCLUDED, LOST, IMPLAUSIBLE = 0, 1, 2, 3

# SafetyStatus reasons / fault flags (docs/protocol.md "SafetyStatus reasons").
REASONS = {
    1 << 0: "separation", 1 << 1: "no human data", 1 << 2: "human data stale",
    1 << 3: "tracking lost", 1 << 4: "rejected frames", 1 << 5: "fieldbus",
    1 << 6: "overrun", 1 << 7: "robot state", 1 << 8: "hold time",
    1 << 9: "reset required", 1 << 10: "startup", 1 << 11: "controller stopped",
    1 << 12: "start required", 1 << 13: "human implausible", 1 << 14: "stop not effective",
    1 << 15: "speed mismatch", 1 << 16: "speed not reduced",
}


def reason_names(bits):
    """The names of the set bits; a bit the doc does not name as "bitN" (a receiver treats
    it as "below RUN")."""
    names = [n for b, n in REASONS.items() if bits & b]
    names += ["bit%d" % i for i in range(32) if bits & (1 << i) and (1 << i) not in REASONS]
    return ",".join(names) or "none"


# CRC-32C: Castagnoli polynomial 0x1EDC6F41, reflected (0x82F63B78), init and xorout 0xFFFFFFFF.
def _crc_table():
    table = []
    for i in range(256):
        c = i
        for _ in range(8):
            c = (c >> 1) ^ 0x82F63B78 if c & 1 else c >> 1
        table.append(c)
    return table


_TABLE = _crc_table()


def crc32c(data):
    c = 0xFFFFFFFF
    for b in data:
        c = _TABLE[(c ^ b) & 0xFF] ^ (c >> 8)
    return c ^ 0xFFFFFFFF


class DecodeError(Exception):
    pass


class Header:
    def __init__(self, type=HEARTBEAT, source_id=1, destination_id=2, connection_id=0,
                 sequence=0, timestamp_us=0, echo_connection_id=0, version=VERSION,
                 flags=None, reserved=0):
        self.version = version
        self.type = type
        self.source_id = source_id
        self.destination_id = destination_id
        self.connection_id = connection_id
        self.sequence = sequence
        self.timestamp_us = timestamp_us
        self.echo_connection_id = echo_connection_id
        self.flags = flags          # None: derived from the key (bit 0 = tag present)
        self.reserved = reserved    # header byte 31; must be 0 on the wire


class Heartbeat:
    type = HEARTBEAT

    def __init__(self, counter=0, echo_seq=0, sender_state=0, reserved=b"\0\0\0"):
        self.counter, self.echo_seq, self.sender_state = counter, echo_seq, sender_state
        self.reserved = reserved

    def pack(self):
        return struct.pack("<IIB", self.counter, self.echo_seq, self.sender_state) + self.reserved


class Sphere:
    def __init__(self, x, y, z, radius, quality=255):
        self.x, self.y, self.z, self.radius, self.quality = x, y, z, radius, quality


class Human:
    def __init__(self, id, state=TRACKED, spheres=()):
        self.id, self.state, self.spheres = id, state, list(spheres)


class HumanSpheres:
    type = HUMAN_SPHERES

    def __init__(self, capture_time_us, humans=(), tracking_uncertainty_mm=0):
        self.capture_time_us, self.humans = capture_time_us, list(humans)
        self.tracking_uncertainty_mm = tracking_uncertainty_mm  # 0: no estimate (docs/protocol.md)

    def pack(self):
        out = struct.pack("<QBHx", self.capture_time_us, len(self.humans), self.tracking_uncertainty_mm)
        for h in self.humans:
            out += struct.pack("<HBB", h.id, h.state, len(h.spheres))
            for s in h.spheres:
                out += struct.pack("<ffffB", s.x, s.y, s.z, s.radius, s.quality)
        return out


class RobotPlan:
    type = ROBOT_PLAN

    def __init__(self, plan_id, start_time_us, joint_count, waypoints=()):
        # waypoints: (t_offset_us, [q0 .. q_{j-1}])
        self.plan_id, self.start_time_us = plan_id, start_time_us
        self.joint_count, self.waypoints = joint_count, list(waypoints)

    def pack(self):
        out = struct.pack("<IQBB2x", self.plan_id, self.start_time_us, self.joint_count,
                          len(self.waypoints))
        for t, q in self.waypoints:
            out += struct.pack("<I%df" % self.joint_count, t, *q)
        return out


class SafetyStatus:
    type = SAFETY_STATUS
    FORMAT = "<BB2xIffIIIQIII"  # 48 bytes

    def __init__(self, fields):
        (self.mode, self.speed_override_pct, self.reasons, self.min_separation_m,
         self.required_separation_m, self.last_spheres_seq, self.last_plan_seq, self.fault_flags,
         self.cycle_count, self.overrun_count, self.rejected_count,
         self.fieldbus_error_count) = fields

    @property
    def mode_name(self):
        return MODES.get(self.mode, "?")


class Frame:
    def __init__(self, header, payload):
        self.header, self.payload = header, payload


def encode(header, payload, key=None):
    """The datagram for `header` (its type taken from `payload`) and `payload`; `key`: 32 bytes
    or None (no tag). Raw bytes as the payload send them unchanged (for malformed frames)."""
    body = payload if isinstance(payload, (bytes, bytearray)) else payload.pack()
    ptype = header.type if isinstance(payload, (bytes, bytearray)) else payload.type
    flags = header.flags if header.flags is not None else (FLAG_TAG if key else 0)
    head = struct.pack("<HBBHHQIQHBBQ", MAGIC, header.version, ptype, header.source_id,
                       header.destination_id, header.connection_id, header.sequence,
                       header.timestamp_us, len(body), flags, header.reserved,
                       header.echo_connection_id)
    frame = head + body
    frame += struct.pack("<I", crc32c(frame))
    if key:
        frame += hmac.new(key, frame, hashlib.sha256).digest()
    return frame


def decode(data, key=None):
    """Parses a datagram into a Frame, checking length, CRC, magic, version, type, flags,
    reserved bytes and (with a key) the tag, in that order. Raises DecodeError."""
    if len(data) < HEADER_SIZE + CRC_SIZE:
        raise DecodeError("too short")
    plen = data[28] | data[29] << 8
    has_tag = bool(data[30] & FLAG_TAG)
    if len(data) != HEADER_SIZE + plen + CRC_SIZE + (TAG_SIZE if has_tag else 0):
        raise DecodeError("length mismatch")
    crc_at = HEADER_SIZE + plen
    if struct.unpack_from("<I", data, crc_at)[0] != crc32c(data[:crc_at]):
        raise DecodeError("bad CRC-32C")
    (magic, version, ptype, src, dst, conn, seq, ts, _plen, flags, reserved,
     echo) = struct.unpack_from("<HBBHHQIQHBBQ", data, 0)
    if magic != MAGIC:
        raise DecodeError("bad magic")
    if version != VERSION:
        raise DecodeError("bad version %d" % version)
    if ptype not in TYPE_NAMES:
        raise DecodeError("unknown message type")
    if flags & ~FLAG_TAG or reserved:
        raise DecodeError("malformed payload (reserved header bits)")
    if key and not has_tag:
        raise DecodeError("missing HMAC tag")
    if not key and has_tag:
        raise DecodeError("unexpected HMAC tag")
    if key:
        tag = hmac.new(key, data[:crc_at + CRC_SIZE], hashlib.sha256).digest()
        if not hmac.compare_digest(tag, data[crc_at + CRC_SIZE:]):
            raise DecodeError("bad HMAC tag")
    header = Header(ptype, src, dst, conn, seq, ts, echo, version, flags)
    return Frame(header, _decode_payload(ptype, bytes(data[HEADER_SIZE:crc_at])))


def _decode_payload(ptype, p):
    bad = DecodeError("malformed payload")
    if ptype == HEARTBEAT:
        if len(p) != 12 or any(p[9:12]):
            raise bad
        counter, echo_seq, state = struct.unpack_from("<IIB", p)
        return Heartbeat(counter, echo_seq, state)
    if ptype == SAFETY_STATUS:
        if len(p) != 48 or any(p[2:4]):
            raise bad
        return SafetyStatus(struct.unpack(SafetyStatus.FORMAT, p))
    if ptype == HUMAN_SPHERES:
        if len(p) < 12 or p[11] or p[8] > 4:
            raise bad
        capture, count, uncertainty = struct.unpack_from("<QBH", p)
        at, humans = 12, []
        for _ in range(count):
            if len(p) < at + 4:
                raise bad
            hid, state, n = struct.unpack_from("<HBB", p, at)
            at += 4
            if n > 32 or len(p) < at + 17 * n:
                raise bad
            spheres = [Sphere(*struct.unpack_from("<ffffB", p, at + 17 * i)) for i in range(n)]
            at += 17 * n
            humans.append(Human(hid, state, spheres))
        if at != len(p):
            raise bad
        return HumanSpheres(capture, humans, uncertainty)
    if len(p) < 16 or any(p[14:16]):
        raise bad
    plan_id, start, joints, count = struct.unpack_from("<IQBB", p)
    if joints > 7 or count > 64 or len(p) != 16 + count * (4 + 4 * joints):
        raise bad
    wps = []
    for i in range(count):
        vals = struct.unpack_from("<I%df" % joints, p, 16 + i * (4 + 4 * joints))
        wps.append((vals[0], list(vals[1:])))
    return RobotPlan(plan_id, start, joints, wps)


def parse_key_hex(text):
    """The key file's text: 64 hex digits, optionally followed by newline/CR/space characters."""
    t = text.rstrip("\r\n ")
    if len(t) != 64:
        raise ValueError("key must be 64 hex digits, got %d characters" % len(t))
    for i, c in enumerate(t):
        if c not in "0123456789abcdefABCDEF":
            raise ValueError("key has a non-hex digit at position %d" % i)
    return bytes.fromhex(t)
