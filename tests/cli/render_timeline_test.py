#!/usr/bin/env python3
"""`segue render --timeline` and `segue music report --timeline` (docs/cli.md#timelines), end to end on
the bundled score: every cue start, transition and stinger of the event log is in the SVG at the column
the documented mapping gives (x = 150 + frame * 1000 // frames), the PNG has the documented size and a
cue lane in its category's colour from the column of the cue's first frame; the report's gap histogram
is the JSON's; a wrong extension is a usage error.

    render_timeline_test.py <segue> <scratch dir> <source dir>
"""
import json
import os
import re
import shutil
import struct
import subprocess
import sys
import zlib

segue, scratch, src = sys.argv[1], sys.argv[2], sys.argv[3]
shutil.rmtree(scratch, ignore_errors=True)
os.makedirs(scratch)
checks, failures = 0, []


def check(name, condition, detail=""):
    global checks
    checks += 1
    if not condition:
        failures.append(f"FAIL: {name}\n  {detail}")


def run(*args):
    return subprocess.run([segue, *args], capture_output=True, text=True)


def read_png(path):
    """8-bit RGB or RGBA, non-interlaced (what libpng writes for the timelines): rows of (r, g, b)."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, width = 8, b"", 0
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and colour in (2, 6) and interlace == 0, (depth, colour, interlace)
            bpp = 3 if colour == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw, stride, rows, prev = zlib.decompress(idat), width * bpp, [], bytearray(width * bpp)
    for y in range(height):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append([tuple(line[x * bpp:x * bpp + 3]) for x in range(width)])
        prev = line
    return width, height, rows


score = os.path.join(src, "content", "score.json")
session = os.path.join(src, "content", "score-session.json")
base = os.path.join(scratch, "score")
p = run("render", score, "--events", session, "-o", base + ".wav", "--log", base + ".jsonl",
        "--timeline", base + ".svg", "--json", base + ".json", "-q")
check("render --timeline .svg: exit 0", p.returncode == 0, p.stderr[-600:])
check("the report names the timeline", f"timeline   {base}.svg" in p.stdout, p.stdout[-400:])
summary = json.load(open(base + ".json"))
frames = summary["frames"]
events = [json.loads(line) for line in open(base + ".jsonl")]
svg = open(base + ".svg").read()


def x_of(frame):
    return 150 + max(0, min(frame, frames - 1)) * 1000 // frames


rects = {}
for m in re.finditer(r'<rect x="(\d+)" y="(\d+)" width="(\d+)" height="(\d+)" fill="(#[0-9a-f]{6})" '
                     r'class="([a-z-]+)" data-name="([^"]*)" data-frame="(-?\d+)" data-end-frame="(-?\d+)"/>', svg):
    rects.setdefault(m.group(6), []).append(m.groups())

starts = [e for e in events if e["type"] == "cue_start"]
check("the session starts cues", len(starts) >= 5, str(len(starts)))
cue_rects = rects.get("cue", [])
check(f"one cue rectangle per cue_start ({len(starts)})", len(cue_rects) == len(starts), str(len(cue_rects)))
for e in starts:
    found = [r for r in cue_rects if r[6] == e["cue"] and int(r[7]) == e["frame"]]
    check(f"cue {e['cue']} at frame {e['frame']}: x = {x_of(e['frame'])}",
          len(found) == 1 and int(found[0][0]) == x_of(e["frame"]), str(found))
    check(f"the SVG names cue {e['cue']}", f">{e['cue']}</text>" in svg)
scheduled = [e for e in events if e["type"] == "transition_scheduled"]
check("the session has transitions", len(scheduled) >= 3, str(len(scheduled)))
for e in scheduled:
    found = [r for r in rects.get("transition", []) if int(r[7]) == e["request_frame"] and int(r[8]) == e["frame"]]
    check(f"transition {e['from']} -> {e['to']} landing at x = {x_of(e['frame'])}",
          len(found) == 1 and int(found[0][0]) == x_of(e["frame"]), str(found))
rejected = [e for e in events if e["type"] == "stinger_rejected"]
for e in rejected:
    found = [r for r in rects.get("stinger-rejected", []) if int(r[7]) == e["request_frame"]]
    check(f"rejected stinger {e['stinger']} ({e['reason']}) at x = {x_of(e['request_frame'])}",
          len(found) == 1 and int(found[0][0]) == x_of(e["request_frame"]) and e["reason"] in found[0][6], str(found))
accepted = [e for e in events if e["type"] == "stinger_scheduled"]
check("the session plays stingers", len(accepted) >= 1 and len(rects.get("stinger", [])) == len(accepted),
      f"{len(accepted)} scheduled, {len(rects.get('stinger', []))} drawn")
seconds = frames // summary["sample_rate"]
check(f"one loudness bar per second with sound (at most {seconds})",
      0 < svg.count('class="loudness"') <= seconds, str(svg.count('class="loudness"')))

# The PNG: the documented height for its lanes, and the first cue's lane in its colour from its column.
p = run("render", score, "--events", session, "-o", base + "2.wav", "--timeline", base + ".png",
        "-q")
check("render --timeline .png: exit 0", p.returncode == 0, p.stderr[-600:])
width, height, rows = read_png(base + ".png")
lanes = list(dict.fromkeys(e["cue"] for e in starts))
expected = 44 + 22 + 16 + 90 + 16 + 61 + 16 + (len(lanes) + 2) * 16 + 16 + 50 + 16 + 50 + 30
check(f"PNG 1200 x {expected} ({len(lanes)} cue lanes)", (width, height) == (1200, expected), f"{width} x {height}")
lanes_top = 44 + 22 + 16 + 90 + 16 + 61 + 16
for e in starts[1:3]:
    lane = lanes.index(e["cue"])
    x, y = x_of(e["frame"]), lanes_top + lane * 16 + 8
    colour = [r[4] for r in cue_rects if r[6] == e["cue"] and int(r[7]) == e["frame"]][0]
    rgb = tuple(int(colour[i:i + 2], 16) for i in (1, 3, 5))
    check(f"PNG: lane of {e['cue']} has its colour {colour} at x = {x}", rows[y][x] == rgb, str(rows[y][x]))
    check(f"PNG: and not at x = {x - 1}, before it starts", rows[y][x - 1] != rgb, str(rows[y][x - 1]))

p = run("render", score, "--seconds", "1", "-o", base + "3.wav", "--timeline", base + ".jpg", "-q")
check("--timeline x.jpg: exit 2", p.returncode == 2, str(p.returncode))
check("--timeline x.jpg: says why", "segue render: --timeline: expected a .png or .svg" in p.stderr, p.stderr)

# segue music report --timeline: the histogram of the SVG is the JSON's.
report = os.path.join(scratch, "report")
p = run("music", "report", score, "--hours", "3", "--timeline", report + ".svg", "--json", report + ".json")
check("music report --timeline: exit 0", p.returncode == 0, p.stderr[-600:])
r = json.load(open(report + ".json"))
picked = [c for c in r["containers"] if c["picks"] > 0]
gaps = re.findall(r'class="gap" data-gap="(\d+)" data-count="(\d+)"', svg_report := open(report + ".svg").read())
drawn = [(int(g), int(n)) for g, n in gaps]  # empty bins have no bar
wanted = [(g + 1, n) for c in picked for g, n in enumerate(c["gap_histogram"]) if n > 0]
check(f"16 gap bins per container that picked ({len(picked)})", all(len(c["gap_histogram"]) == 16 for c in picked))
check("the gap bars are the JSON's non-empty bins", drawn == wanted and len(drawn) >= 2, f"{drawn} vs {wanted}")
for c in picked:
    plays = sum(it["plays"] for it in c["items"])
    repeats = sum(max(0, it["plays"] - 1) for it in c["items"])
    check(f"{c['id']}: gaps counted = plays - items heard ({repeats})", sum(c["gap_histogram"]) == repeats,
          str(sum(c["gap_histogram"])))
    check(f"{c['id']}: plays per hour sum to the plays ({plays})",
          sum(sum(it["plays_per_hour"]) for it in c["items"]) == plays and
          all(len(it["plays_per_hour"]) == 3 for it in c["items"]))
    check(f"the report SVG names container {c['id']}", f"container {c['id']}: plays per hour" in svg_report)
p = run("music", "report", score, "--hours", "1", "--timeline", report + ".png")
check("music report --timeline .png: exit 0", p.returncode == 0 and read_png(report + ".png")[0] == 1200, p.stderr)

for f in failures:
    print(f)
print(f"{checks - len(failures)} of {checks} checks passed")
sys.exit(1 if failures else 0)
