"""The peak resident size of every bad-input test: runs each ctest whose name
matches REGEX (default: the CLI's error cases and the fuzz drivers' smokes)
as ctest would, one at a time, and reads its peak resident size from the
kernel (wait4). Prints the largest first and writes JSON.

  /usr/bin/python3 bench/fuzz/bad_input_memory.py BUILD_DIR [--regex R] [--json OUT]

The bar (issue 22): under 2 GB for every one.
"""

import argparse
import json
import os
import re
import shlex
import subprocess
import sys
import time


def tests(build, regex):
    """(name, argv, working directory) of each ctest matching `regex`."""
    out = subprocess.run(["ctest", "-N", "-V", "-R", regex], cwd=build, text=True,
                         stdout=subprocess.PIPE, check=True).stdout
    found, command, workdir = [], None, None
    for line in out.splitlines():
        m = re.match(r"^\d+: Test command: (.*)$", line)
        if m:
            command = shlex.split(m.group(1))
            continue
        m = re.match(r"^\d+: Working Directory: (.*)$", line)
        if m:
            workdir = m.group(1)
            continue
        m = re.match(r"^\s*Test\s+#\d+: (\S+)", line)
        if m and command:
            found.append((m.group(1), command, workdir or build))
            command, workdir = None, None
    return found


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("build")
    ap.add_argument("--regex", default=r"^(cli\.error\.|fuzz\.)")
    ap.add_argument("--json")
    a = ap.parse_args()
    rows = []
    for name, argv, cwd in tests(a.build, a.regex):
        t0 = time.monotonic()
        proc = subprocess.Popen(argv, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        _, status, usage = os.wait4(proc.pid, 0)
        rows.append({"test": name, "peak_rss_mb": round(usage.ru_maxrss / 1024.0, 1),
                     "wall_s": round(time.monotonic() - t0, 2),
                     "exit": os.waitstatus_to_exitcode(status)})
        print(f"{rows[-1]['peak_rss_mb']:8.1f} MB {rows[-1]['wall_s']:7.2f} s  exit {rows[-1]['exit']:4d}  {name}",
              flush=True)
    if not rows:
        sys.exit(f"bad_input_memory.py: no test matches {a.regex!r} in {a.build}")
    rows.sort(key=lambda r: -r["peak_rss_mb"])
    summary = {"tests": len(rows), "largest_peak_rss_mb": rows[0]["peak_rss_mb"],
               "largest": rows[0]["test"], "rows": rows}
    print(f"{len(rows)} tests; largest peak {rows[0]['peak_rss_mb']} MB ({rows[0]['test']})")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(summary, f, indent=2)


if __name__ == "__main__":
    main()
