"""The README's Python example runs as written."""

import os
import re
import subprocess
import sys

from conftest import SOURCE


def test_readme_example_runs(tmp_path):
    readme = (SOURCE / "README.md").read_text()
    section = readme.split("## Python", 1)[1]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    (tmp_path / "example.py").write_text(code)
    done = subprocess.run([sys.executable, "example.py"], cwd=tmp_path, capture_output=True,
                          text=True, timeout=600, env=os.environ.copy())
    assert done.returncode == 0, done.stderr
    out = done.stdout
    assert "<incline.Map" in out and "hit, median range" in out
    error = float(re.search(r"mean error ([0-9.]+) m", out).group(1))
    assert error < 0.3, out
    assert (tmp_path / "builtin.yaml").exists()
