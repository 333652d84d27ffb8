#!/usr/bin/python3
"""Checks that every test docs/safety-case.md names still exists in this build's ctest.

usage: check_safety_case.py DOC --build-dir DIR [--ctest CTEST] [--self-test] [--list]

Reads every Markdown table of DOC whose header has a column named "test" (or "tests"). In that
column each name in backticks must be one of:
  - a ctest test name of the build (`ctest --show-only=json-v1` in DIR), or
  - a CppUTest name `Group.Name` listed by `-ln` of a CppUTest executable that one of those ctest
    tests runs (the executables are found from ctest's own commands, not from a fixed list).
A row whose test cell says "(pending)" is an open claim and is skipped. Any other row that names
no test at all is an error: a claim either names the test that fails when it breaks or says that
it has none yet.

--self-test runs the check on DOC, then on a temporary copy with one name of each kind altered
and on a copy with one test cell emptied, and requires that the copies fail naming exactly those
rows (the checker's own test). --list prints each row's verdict.

Exit status: 0 all named tests exist, 1 at least one does not (each printed with the doc's line,
the row and the name), 2 bad usage or a build that cannot be queried. Python 3 standard library
only; the whole check takes well under a second on a built tree.
"""
import argparse
import concurrent.futures
import difflib
import json
import mmap
import os
import re
import subprocess
import sys
import tempfile

CPPUTEST_NAME = re.compile(r"[A-Za-z_]\w*\.[A-Za-z_]\w*")
CTEST_NAME = re.compile(r"[A-Za-z0-9_+-]+")
PENDING = "(pending)"
# CppUTest's usage text for -ln: present in every executable linked with its test runner.
CPPUTEST_MARKER = b"print a list of test names"
LIST_TIMEOUT_S = 30


class BuildError(Exception):
    """The build could not be queried: the check cannot say anything."""


def split_cells(line):
    """Cells of one Markdown table line; `\\|` is a literal bar inside a cell."""
    body = line.strip()
    if body.startswith("|"):
        body = body[1:]
    if body.endswith("|") and not body.endswith("\\|"):
        body = body[:-1]
    return [c.replace("\\|", "|").strip() for c in re.split(r"(?<!\\)\|", body)]


def is_separator(cells):
    return all(re.fullmatch(r":?-{3,}:?", c) for c in cells if c) and any(cells)


def parse_rows(text):
    """Rows of every table with a test column: dicts of line, row label, test cell."""
    rows = []
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        if not lines[i].lstrip().startswith("|"):
            i += 1
            continue
        header = split_cells(lines[i])
        if i + 1 >= len(lines) or not is_separator(split_cells(lines[i + 1])):
            i += 1
            continue
        names = [h.strip("* ").lower() for h in header]
        col = next((k for k, h in enumerate(names) if h in ("test", "tests")), None)
        i += 2
        while i < len(lines) and lines[i].lstrip().startswith("|"):
            if col is not None:
                cells = split_cells(lines[i])
                cell = cells[col] if col < len(cells) else ""
                label = re.sub(r"[`*]", "", cells[0]) if cells else "?"
                rows.append({"line": i + 1, "row": label[:60], "cell": cell})
            i += 1
    return rows


def ctest_tests(ctest, build_dir):
    """ctest's tests of `build_dir`. ctest is run in a scratch folder whose CTestTestfile.cmake
    only includes the build's: even --show-only rewrites Testing/Temporary/LastTest.log of the
    folder it runs in, which would take the log away from a test run in progress there."""
    build_dir = os.path.abspath(build_dir)
    if not os.path.isfile(os.path.join(build_dir, "CTestTestfile.cmake")):
        raise BuildError("%s has no CTestTestfile.cmake: configure and build first" % build_dir)
    try:
        with tempfile.TemporaryDirectory(prefix="check_safety_case.") as scratch:
            with open(os.path.join(scratch, "CTestTestfile.cmake"), "w") as f:
                f.write('subdirs("%s")\n' % build_dir.replace("\\", "\\\\").replace('"', '\\"'))
            out = subprocess.run([ctest, "--show-only=json-v1"], cwd=scratch,
                                 capture_output=True, text=True, timeout=60, check=False)
    except (OSError, subprocess.TimeoutExpired) as e:
        raise BuildError("cannot run '%s --show-only=json-v1' in %s: %s" % (ctest, build_dir, e))
    if out.returncode != 0:
        raise BuildError("'%s --show-only=json-v1' in %s failed: %s" %
                         (ctest, build_dir, out.stderr.strip()[:400]))
    try:
        return json.loads(out.stdout)["tests"]
    except (ValueError, KeyError) as e:
        raise BuildError("ctest's JSON from %s does not parse: %s" % (build_dir, e))


def is_cpputest_executable(path):
    try:
        with open(path, "rb") as f:
            if f.read(4) != b"\x7fELF":
                return False
            with mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ) as m:
                return m.find(CPPUTEST_MARKER) >= 0
    except (OSError, ValueError):
        return False


def cpputest_commands(tests, build_dir):
    """(ctest name, executable, working dir) of every ctest test that runs a CppUTest suite
    directly: its command is an ELF executable with only options after it."""
    found, seen, unbuilt = [], set(), []
    for t in tests:
        cmd = t.get("command") or []
        if not cmd:  # ctest leaves the command out when it cannot find the executable
            unbuilt.append(t["name"])
            continue
        if not all(a.startswith("-") for a in cmd[1:]):
            continue
        exe = cmd[0]
        if exe in seen:
            continue
        if not os.path.isfile(exe):
            if exe.startswith(build_dir + os.sep):
                unbuilt.append(t["name"])
            continue
        if not is_cpputest_executable(exe):
            continue
        seen.add(exe)
        wd = next((p["value"] for p in t.get("properties", [])
                   if p.get("name") == "WORKING_DIRECTORY"), None)
        found.append((t["name"], exe, wd))
    return found, unbuilt


def list_cpputest(entry):
    name, exe, wd = entry
    try:
        out = subprocess.run([exe, "-ln"], cwd=wd or os.path.dirname(exe), capture_output=True,
                             text=True, timeout=LIST_TIMEOUT_S, stdin=subprocess.DEVNULL,
                             check=False)
    except (OSError, subprocess.TimeoutExpired) as e:
        raise BuildError("ctest test '%s': '%s -ln' did not list its tests: %s" % (name, exe, e))
    # The list is the last line: a suite may print a note of its own first (test_can_vcan says
    # whether vcan0 is there).
    lines = [l for l in out.stdout.splitlines() if l.strip()]
    names = lines[-1].split() if lines else []
    if out.returncode != 0 or not names or not all(CPPUTEST_NAME.fullmatch(n) for n in names):
        raise BuildError("ctest test '%s': '%s -ln' exited %d and printed no test list: %s" %
                         (name, exe, out.returncode, (out.stderr or out.stdout).strip()[:300]))
    return names


def known_names(ctest, build_dir):
    tests = ctest_tests(ctest, build_dir)
    if not tests:
        raise BuildError("ctest in %s lists no tests: configure and build first" % build_dir)
    ctest_names = {t["name"] for t in tests}
    entries, unbuilt = cpputest_commands(tests, os.path.abspath(build_dir))
    cpputest = set()
    with concurrent.futures.ThreadPoolExecutor(max_workers=4) as pool:
        for names in pool.map(list_cpputest, entries):
            cpputest.update(names)
    return ctest_names, cpputest, len(entries), unbuilt


def check(rows, ctest_names, cpputest):
    """Problems (line, row, message) and counts."""
    problems, checked, pending = [], 0, 0
    for r in rows:
        if PENDING in r["cell"]:
            pending += 1
            r["verdict"] = "pending"
            continue
        names = re.findall(r"`([^`]+)`", r["cell"])
        if not names:
            problems.append((r["line"], r["row"], "names no test: name the test in backticks, "
                             "or write %s if it has none yet" % PENDING))
            r["verdict"] = "no test"
            continue
        bad = []
        for n in names:
            checked += 1
            if n in ctest_names or n in cpputest:
                continue
            if CPPUTEST_NAME.fullmatch(n):
                hint = difflib.get_close_matches(n, sorted(cpputest), 1, 0.8)
                why = "no CppUTest executable that ctest runs lists it"
            elif CTEST_NAME.fullmatch(n):
                hint = difflib.get_close_matches(n, sorted(ctest_names), 1, 0.8)
                why = "ctest has no test of that name"
            else:
                hint, why = [], "not a test name (Group.Name or a ctest name)"
            msg = "`%s`: %s" % (n, why)
            if hint:
                msg += " (did you mean `%s`?)" % hint[0]
            problems.append((r["line"], r["row"], msg))
            bad.append(n)
        r["verdict"] = "missing: " + ", ".join(bad) if bad else "ok (%d)" % len(names)
    return problems, checked, pending


def run_check(doc, ctest_names, cpputest, show, quiet=False):
    with open(doc, encoding="utf-8") as f:
        rows = parse_rows(f.read())
    if not rows:
        return [(0, "-", "no table with a 'test' column found")], rows
    problems, checked, pending = check(rows, ctest_names, cpputest)
    if show:
        for r in rows:
            print("%s:%d: %s: %s" % (doc, r["line"], r["row"], r["verdict"]))
    if not quiet:
        for line, row, msg in problems:
            print("%s:%d: row '%s': %s" % (doc, line, row, msg))
        print("%s: %d rows, %d test names checked, %d pending rows skipped, %d problems" %
              (doc, len(rows), checked, pending, len(problems)))
    return problems, rows


def self_test(doc, ctest_names, cpputest):
    """The check must pass on DOC and fail, naming the row, on broken copies of it."""
    failures = []
    problems, rows = run_check(doc, ctest_names, cpputest, False)
    if problems:
        failures.append("the real doc does not pass (see above)")
    with open(doc, encoding="utf-8") as f:
        lines = f.read().split("\n")

    def first(kind):
        for r in rows:
            if r.get("verdict", "").startswith("ok"):
                for n in re.findall(r"`([^`]+)`", r["cell"]):
                    if (kind == "cpputest") == bool(CPPUTEST_NAME.fullmatch(n)):
                        return r, n
        return None, None

    cases = []
    for kind in ("cpputest", "ctest"):
        r, n = first(kind)
        if r is None:
            failures.append("the doc names no %s test to alter" % kind)
            continue
        copy = list(lines)
        idx = r["line"] - 1
        copy[idx] = copy[idx].replace("`%s`" % n, "`%sRenamed`" % n, 1)
        cases.append(("a renamed %s name `%s`" % (kind, n), copy, r["line"]))
    r = next((r for r in rows if r.get("verdict", "").startswith("ok")), None)
    if r is not None:
        copy = list(lines)
        idx = r["line"] - 1
        copy[idx] = copy[idx].replace(r["cell"], "none yet", 1)
        cases.append(("a row that names no test", copy, r["line"]))
    pend = next((r for r in rows if r.get("verdict") == "pending"), None)
    if pend is not None:
        copy = list(lines)
        idx = pend["line"] - 1
        copy[idx] = copy[idx].replace(PENDING, "%s `NotYet.Written`" % PENDING, 1)
        cases.append(("a pending row naming a test not yet written", copy, None))
    with tempfile.TemporaryDirectory() as tmp:
        for what, copy, line in cases:
            path = os.path.join(tmp, "safety-case.md")
            with open(path, "w", encoding="utf-8") as f:
                f.write("\n".join(copy))
            got, _ = run_check(path, ctest_names, cpputest, False, quiet=True)
            got_lines = sorted({g[0] for g in got})
            want = [line] if line is not None else []
            verdict = "ok  " if got_lines == want else "FAIL"
            print("%s self-test, %s: problems on lines %s, expected %s%s" %
                  (verdict, what, got_lines, want,
                   "".join("\n       " + g[2] for g in got)))
            if got_lines != want:
                failures.append(what)
    for f in failures:
        print("self-test failed: %s" % f)
    return not failures


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("doc")
    ap.add_argument("--build-dir", required=True)
    ap.add_argument("--ctest", default="ctest")
    ap.add_argument("--self-test", action="store_true")
    ap.add_argument("--list", action="store_true")
    a = ap.parse_args()
    if not os.path.isfile(a.doc):
        print("check_safety_case: no such file: %s" % a.doc, file=sys.stderr)
        return 2
    try:
        ctest_names, cpputest, executables, unbuilt = known_names(a.ctest, a.build_dir)
    except BuildError as e:
        print("check_safety_case: %s" % e, file=sys.stderr)
        return 2
    print("build %s: %d ctest tests, %d CppUTest executables, %d CppUTest names" %
          (a.build_dir, len(ctest_names), executables, len(cpputest)))
    if unbuilt:
        print("note: %d ctest tests have no built executable, so their CppUTest names are not "
              "known here (build first): %s" % (len(unbuilt), ", ".join(unbuilt[:12]) +
                                                (", ..." if len(unbuilt) > 12 else "")))
    if a.self_test:
        return 0 if self_test(a.doc, ctest_names, cpputest) else 1
    problems, _ = run_check(a.doc, ctest_names, cpputest, a.list)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
