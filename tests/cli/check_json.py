"""Checks that a JSON report holds the given (dotted) keys with non-null
values (a number picks an element of a list: kidnaps.0.t); KEY=VALUE also
checks that the value, as text, is VALUE."""
import json
import sys

with open(sys.argv[1], encoding="utf-8") as f:
    report = json.load(f)
missing = []
wrong = []
for arg in sys.argv[2:]:
    key, _, want = arg.partition("=")
    node = report
    for part in key.split("."):
        if isinstance(node, list) and part.isdigit() and int(part) < len(node):
            part = int(part)
        elif not isinstance(node, dict) or part not in node:
            missing.append(key)
            node = None
            break
        if node[part] is None:
            missing.append(key)
            node = None
            break
        node = node[part]
    if node is not None and want and str(node) != want:
        wrong.append(f"{key} is {node!r}, not {want!r}")
if missing or wrong:
    sys.exit(f"{sys.argv[1]}: " + "; ".join(
        ([f"missing keys: {', '.join(missing)}"] if missing else []) + wrong))
print(f"{sys.argv[1]}: all {len(sys.argv) - 2} keys present")
