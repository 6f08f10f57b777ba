"""Loads a report page (incline evaluate|localize --report) in headless
Chromium and checks that it renders: the page marks <body
data-rendered="true"> when every part is drawn, the trajectory canvas and
the uPlot charts are in the DOM, and the browser logged no console message
(no error, no uncaught exception). Writes a screenshot beside the page.
Exits 77 (ctest: skipped) when Chromium is not installed."""
import pathlib
import shutil
import subprocess
import sys

page = pathlib.Path(sys.argv[1]).resolve()
screenshot = pathlib.Path(sys.argv[2]).resolve()
charts = int(sys.argv[3]) if len(sys.argv) > 3 else 3
browser = shutil.which("chromium") or shutil.which("chromium-browser")
if browser is None:
    print("skipped: chromium is not installed (apt-get install chromium)")
    sys.exit(77)
if not page.exists():
    sys.exit(f"{page}: no such report")
# As root in a container: no sandbox, and /tmp instead of a small /dev/shm.
common = [browser, "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
          "--enable-logging=stderr", "--v=0", "--virtual-time-budget=10000",
          "--window-size=1200,2400"]
dom = subprocess.run(common + ["--dump-dom", page.as_uri()], capture_output=True, text=True,
                     timeout=120)
shot = subprocess.run(common + [f"--screenshot={screenshot}", page.as_uri()],
                      capture_output=True, text=True, timeout=120)
problems = []
console = [line for line in (dom.stderr + shot.stderr).splitlines() if ":CONSOLE" in line]
if console:
    problems.append("console messages:\n  " + "\n  ".join(console))
if 'data-rendered="true"' not in dom.stdout:
    problems.append("the page never marked itself rendered (its script stopped)")
if 'id="trajectory"' not in dom.stdout:
    problems.append("no trajectory canvas")
drawn = dom.stdout.count('class="uplot')
if drawn < charts:
    problems.append(f"{drawn} uPlot charts, expected >= {charts}")
if not screenshot.exists() or screenshot.stat().st_size < 10000:
    problems.append("no screenshot (or an empty one)")
print(f"{page}: {drawn} charts, {len(console)} console messages, screenshot {screenshot}")
if problems:
    sys.exit(f"{page}: " + "; ".join(problems))
