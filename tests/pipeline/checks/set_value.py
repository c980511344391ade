# Called by lib.sh set_value: FILE SECTION KEY VALUE. Sets KEY under [SECTION] of FILE (the
# line must exist).
import re, sys
path, section, key, value = sys.argv[1:]
lines, current, done = open(path).read().split("\n"), None, False
for i, line in enumerate(lines):
    m = re.match(r"^\[(.*)\]", line)
    if m:
        current = m.group(1)
    elif current == section and re.match(re.escape(key) + r"\s*=", line):
        lines[i], done = f"{key} = {value}", True
if not done:
    sys.exit(f"set_value: no key {key} under [{section}] in {path}")
open(path, "w").write("\n".join(lines))
