#!/usr/bin/env python3
"""compare_results.py NATIVE_DIR CROSS_DIR EXE...

Compares GoogleTest JSON results (<dir>/<exe>.json) of the native and the emulated aarch64
run of the same test executables: the same test cases must have run, and every one must
pass in both (the tests' own tolerances define "agree"; aarch64 fuses multiply-adds, so
results differ from x86-64 in the last bits). Exit 1 on any difference.
"""
import json
import sys
from pathlib import Path


def cases(path: Path) -> dict:
    data = json.loads(path.read_text())
    out = {}
    for suite in data.get("testsuites", []):
        for case in suite.get("testsuite", []):
            if case.get("status") != "RUN":
                continue
            name = f"{suite['name']}.{case['name']}"
            out[name] = not case.get("failures") and case.get("result") == "COMPLETED"
    return out


def main() -> int:
    if len(sys.argv) < 4:
        print(__doc__, file=sys.stderr)
        return 2
    native_dir, cross_dir = Path(sys.argv[1]), Path(sys.argv[2])
    bad = 0
    total = 0
    for exe in sys.argv[3:]:
        try:
            native = cases(native_dir / f"{exe}.json")
            cross = cases(cross_dir / f"{exe}.json")
        except (OSError, ValueError) as err:
            print(f"DIFF {exe}: missing or unreadable result ({err})")
            bad += 1
            continue
        for name in sorted(set(native) | set(cross)):
            total += 1
            n, c = native.get(name), cross.get(name)
            if n is None or c is None:
                print(f"DIFF {exe} {name}: ran only {'natively' if c is None else 'under qemu'}")
                bad += 1
            elif not (n and c):
                print(f"DIFF {exe} {name}: native {'pass' if n else 'FAIL'}, "
                      f"aarch64 {'pass' if c else 'FAIL'}")
                bad += 1
        print(f"  {exe}: {len(cross)} cases under qemu, {len(native)} natively")
    print(f"native vs aarch64: {total - bad} of {total} test cases pass in both"
          + ("" if bad == 0 else f", {bad} differ"))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
