"""Checks that a JSON report holds the given (dotted) keys with non-null values."""
import json
import sys

with open(sys.argv[1], encoding="utf-8") as f:
    report = json.load(f)
missing = []
for key in sys.argv[2:]:
    node = report
    for part in key.split("."):
        if not isinstance(node, dict) or part not in node or node[part] is None:
            missing.append(key)
            break
        node = node[part]
if missing:
    sys.exit(f"{sys.argv[1]}: missing keys: {', '.join(missing)}")
print(f"{sys.argv[1]}: all {len(sys.argv) - 2} keys present")
