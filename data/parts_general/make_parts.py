#!/usr/bin/env python3
"""Regenerates data/parts_general (meshes/*.stl and set.json) with OpenSCAD (Debian `openscad`).

The general part set of bench_registration (docs/parts.md, "Parts nobody tuned for"): parts
exported headless from OpenSCAD's shipped examples (CC0-1.0, /usr/share/openscad/examples) and
three written for this project (scad/), each scaled so its largest side is the stated size,
centred on its bounding box, plus look-alikes made by scaling 0.9x, mirroring, or cutting off the
last 12 % of the longest side. The split into a tuning half and a report half is fixed here.
Usage: data/parts_general/make_parts.py   (writes next to itself; needs openscad on PATH)
"""
import json
import os
import struct
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
EXAMPLES = "/usr/share/openscad/examples"

# name, source (.scad), largest side (mm), half, look-alikes [(suffix, operation)]
PARTS = [
    ("fan", EXAMPLES + "/Old/example009.scad", 120, "tune", [("mirror", "mirror")]),
    ("lever", HERE + "/scad/gen_lever.scad", 200, "tune", [("s090", "scale 0.9")]),
    ("candle_stand", EXAMPLES + "/Parametric/candleStand.scad", 170, "tune", [("cut", "cut 0.12")]),
    ("cap", EXAMPLES + "/Old/example002.scad", 100, "tune", []),
    ("bracket", HERE + "/scad/gen_bracket.scad", 140, "report", [("mirror", "mirror")]),
    ("block", EXAMPLES + "/Old/example022.scad", 150, "report", [("s090", "scale 0.9")]),
    ("rotor", EXAMPLES + "/Old/example017.scad", 200, "report", [("cut", "cut 0.12")]),
    ("flange", HERE + "/scad/gen_flange.scad", 130, "report", []),
]


def bbox(stl_path):
    """Bounding box of an ASCII or binary STL: (min xyz, max xyz)."""
    data = open(stl_path, "rb").read()
    pts = []
    if data[:5] == b"solid" and b"facet" in data[:400]:
        for line in data.decode().splitlines():
            w = line.split()
            if w and w[0] == "vertex":
                pts.append(tuple(float(v) for v in w[1:4]))
    else:
        n = struct.unpack_from("<I", data, 80)[0]
        for i in range(n):
            v = struct.unpack_from("<12f", data, 84 + 50 * i)
            pts += [v[3:6], v[6:9], v[9:12]]
    lo = [min(p[i] for p in pts) for i in range(3)]
    hi = [max(p[i] for p in pts) for i in range(3)]
    return lo, hi


def openscad(scad_text_or_path, out, cwd):
    cmd = ["openscad", "--export-format", "binstl", "-o", out, scad_text_or_path]
    r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"make_parts.py: openscad failed on {scad_text_or_path}:\n{r.stderr}")


def main():
    os.makedirs(os.path.join(HERE, "meshes"), exist_ok=True)
    entries = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, source, size_mm, half, lookalikes in PARTS:
            raw = os.path.join(tmp, name + "_raw.stl")
            openscad(source, raw, os.path.dirname(source))
            lo, hi = bbox(raw)
            ext = [h - l for l, h in zip(lo, hi)]
            k = size_mm / max(ext)
            centre = [(l + h) / 2 for l, h in zip(lo, hi)]
            axis = ext.index(max(ext))
            base = f'scale({k}) translate([{-centre[0]}, {-centre[1]}, {-centre[2]}]) import("{raw}");'
            variants = [(name, None, base, None)]
            for suffix, op in lookalikes:
                if op == "mirror":
                    body = f"mirror([1, 0, 0]) {base}"
                elif op.startswith("scale"):
                    body = f"scale({float(op.split()[1])}) {base}"
                else:
                    keep = 1.0 - float(op.split()[1])
                    v = [-1000, -1000, -1000]
                    v[axis] = size_mm * (keep - 0.5)
                    body = f"difference() {{ {base} translate([{v[0]}, {v[1]}, {v[2]}]) cube(2000); }}"
                variants.append((f"{name}_{suffix}", name, body, op))
            for vname, parent, body, op in variants:
                wrapper = os.path.join(tmp, vname + ".scad")
                with open(wrapper, "w") as f:
                    f.write(body + "\n")
                mesh = os.path.join("meshes", vname + ".stl")
                openscad(wrapper, os.path.join(HERE, mesh), tmp)
                e = {"name": vname, "mesh": mesh, "half": half, "family": name,
                     "source": os.path.relpath(source, HERE) if source.startswith(HERE) else source}
                if parent:
                    e["lookalike_of"] = parent
                    e["change"] = op
                entries.append(e)
                print(f"{vname:20s} {half:6s} {mesh}")
    out = {"format": "hybridcell-part-set/1", "units_to_m": 0.001,
           "licence": "OpenSCAD examples: CC0-1.0 (Clifford Wolf, Andrew Plumb, Nathan Hellweg, Emmett Lalish, "
                      "Marius Kintel; Debian openscad copyright file); scad/*.scad: this project's",
           "regenerate": "data/parts_general/make_parts.py", "parts": entries}
    with open(os.path.join(HERE, "set.json"), "w") as f:
        json.dump(out, f, indent=2)
        f.write("\n")


if __name__ == "__main__":
    main()
