#!/usr/bin/env python3
"""Writes the protocol fuzz target's seed corpus (fuzz/corpus/protocol/) as version 2 frames,
with the second implementation of the frame format (tests/protocol/py/hcframe.py), so the seeds
follow docs/protocol.md rather than the C++ encoder. Usage: fuzz/make_protocol_seeds.py"""
import os
import struct
import sys

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "tests", "protocol", "py"))
import hcframe as hc  # noqa: E402

KEY = bytes(range(32))  # the key protocol_fuzz.cpp configures for its keyed pass
out = os.path.join(here, "corpus", "protocol")


def header(seq):
    return hc.Header(source_id=1, destination_id=2, connection_id=0x1122334455667788,
                     sequence=seq, timestamp_us=900, echo_connection_id=0)


def body(n, x):
    return [hc.Sphere(x, 0.1 * i, 0.2 + 0.15 * i, 0.1, 200) for i in range(n)]


spheres = hc.HumanSpheres(800, [hc.Human(7, hc.TRACKED, body(10, 1.5)),
                                hc.Human(8, hc.OCCLUDED, body(3, -2.0))])
plan = hc.RobotPlan(5, 1000, 6, [(0, [0.0] * 6), (12000, [0.1] * 6), (24000, [0.2] * 6)])
# hcframe decodes SafetyStatus only (the host never sends it): its 48 bytes, packed from the doc.
status = struct.pack(hc.SafetyStatus.FORMAT, 2, 0, 0x101, 0.5, 0.4, 10, 3, 0, 12345, 0, 0, 0)
seeds = {
    "empty_spheres_crc": (hc.HumanSpheres(800, []), None),
    "heartbeat_crc": (hc.Heartbeat(3, 9, 1), None),
    "plan_crc": (plan, None),
    "plan_hmac": (plan, KEY),
    "spheres_crc": (spheres, None),
    "spheres_hmac": (spheres, KEY),
    "status_crc": (status, None),
}
STATUS_TYPE = 4
os.makedirs(out, exist_ok=True)
for name, (payload, key) in seeds.items():
    with open(os.path.join(out, name), "wb") as f:
        h = header(1)
        if isinstance(payload, bytes):
            h.type = STATUS_TYPE
        f.write(hc.encode(h, payload, key))
print("wrote %d seeds to %s" % (len(seeds), out))
