#!/usr/bin/env python3
"""libsegue.so exports exactly the functions segue.h declares: every SEGUE_API function, nothing else.

    check_exports.py <libsegue.so> <segue.h>
"""
import re
import subprocess
import sys

library, header = sys.argv[1], sys.argv[2]
declared = set(re.findall(r"SEGUE_API\s+[^;(]*?\b(segue_\w+)\s*\(", open(header).read()))
out = subprocess.run(["nm", "-D", "--defined-only", library], capture_output=True, text=True, check=True).stdout
exported = {line.split()[-1].split("@")[0] for line in out.splitlines()
            if len(line.split()) >= 3 and line.split()[1] in "TtWi"}
missing = sorted(declared - exported)
extra = sorted(exported - declared)
print(f"declared {len(declared)}, exported {len(exported)}")
if missing:
    print("declared but not exported:", " ".join(missing))
if extra:
    print("exported but not declared:", " ".join(extra[:20]), "..." if len(extra) > 20 else "")
if len(declared) < 35:
    print("expected at least 35 declarations in", header)
    sys.exit(1)
sys.exit(1 if missing or extra else 0)
