"""Lists the translation units static-analysis.sh checks, from a compile_commands.json.

One line per unit of protocol/, safety_mcu/ and hw_adapters/ (or of the top-level folders named
after ROOT): file, working folder, and the unit's own compiler call with -MM (no output file) so
the caller can hash the headers it reads.
Usage: list_units.py COMPILE_COMMANDS ROOT [FOLDER ...]
"""
import json
import shlex
import sys

COMPONENTS = ("protocol", "safety_mcu", "hw_adapters")


def main(db_path, root, components=COMPONENTS):
    units = {}
    for entry in json.load(open(db_path)):
        path = entry["file"]
        if not path.startswith(root + "/") or path[len(root) + 1:].split("/")[0] not in components:
            continue
        args = entry.get("arguments") or shlex.split(entry["command"])
        if "ccache" in args[0]:
            args = args[1:]
        deps, skip = [], False
        for a in args:
            if skip:
                skip = False
            elif a == "-o":
                skip = True
            elif a != "-c":
                deps.append(a)
        units.setdefault(path, (entry["directory"], shlex.join(deps + ["-MM", "-MT", "x"])))
    for path, (folder, deps) in sorted(units.items()):
        print(f"{path}\t{folder}\t{deps}")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], tuple(sys.argv[3:]) or COMPONENTS)
