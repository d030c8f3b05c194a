#!/usr/bin/env python3
"""`segue render --log FILE.jsonl` (docs/cli.md#the-event-log): one JSON object a line with frame and
time; as many voice_started lines as the summary counts voices, as many bank_play lines as bank plays;
every transition performed where it was scheduled, bars counted one by one; and the same events at
block sizes 512 and 37.

    render_log_test.py <segue> <scratch dir> <source dir>
"""
import json
import os
import re
import shutil
import subprocess
import sys

segue, scratch, src = sys.argv[1], sys.argv[2], sys.argv[3]
shutil.rmtree(scratch, ignore_errors=True)
os.makedirs(scratch)
checks, failures = 0, []


def check(name, condition, detail=""):
    global checks
    checks += 1
    if not condition:
        failures.append(f"FAIL: {name}\n  {detail}")


def render(name, scene, *args):
    log, summary = os.path.join(scratch, name + ".jsonl"), os.path.join(scratch, name + ".json")
    p = subprocess.run([segue, "render", scene, "-o", os.path.join(scratch, name + ".wav"), "--log", log,
                        "--json", summary, "-q", *args], capture_output=True, text=True)
    check(f"{name}: exit 0", p.returncode == 0, p.stderr[-800:])
    if p.returncode != 0:
        return [], {}
    check(f"{name}: the report names the log", re.search(r"log +\S+\.jsonl \([0-9]+ events\)", p.stdout), p.stdout)
    with open(summary) as f:
        s = json.load(f)
    events = []
    with open(log) as f:
        for n, line in enumerate(f, 1):
            try:
                events.append(json.loads(line))
            except ValueError as e:
                check(f"{name}: line {n} is JSON", False, f"{e}: {line[:200]}")
    return events, s


def common_checks(name, events, summary):
    rate = summary["sample_rate"]
    bad = [e for e in events if not isinstance(e.get("frame"), int) or abs(e["time_s"] - e["frame"] / rate) > 1e-6
           or e.get("source") not in ("engine", "music", "banks") or not re.fullmatch(r"[a-z_]+", e.get("type", ""))]
    check(f"{name}: every line has frame, time_s = frame / {rate}, source and type", not bad, str(bad[:3]))
    keys = {k for e in events for k in e}
    check(f"{name}: snake_case keys", all(re.fullmatch(r"[a-z][a-z0-9_]*", k) for k in keys), str(keys))
    started = sum(1 for e in events if e["type"] == "voice_started")
    check(f"{name}: voice_started lines = the summary's voices_started ({summary['voices_started']})",
          started == summary["voices_started"], f"got {started}")
    ended = sum(1 for e in events if e["type"] in ("voice_ended", "voice_stolen"))
    check(f"{name}: voices ended or stolen <= started", 0 < ended <= started, f"{ended} of {started}")


# The interactive score through a session: music events.
score = os.path.join(src, "content", "score.json")
session = os.path.join(src, "content", "score-session.json")
events, summary = render("score", score, "--events", session, "--seconds", "100")
if events:
    common_checks("score", events, summary)
    music = [e for e in events if e["source"] == "music"]
    starts = [e for e in music if e["type"] == "cue_start"]
    check("score: cue_start lines = the summary's cues_started", len(starts) == summary["modules"]["music"]["cues_started"],
          f"{len(starts)} vs {summary['modules']['music']}")
    scheduled = [e for e in music if e["type"] == "transition_scheduled"]
    performed = [e for e in music if e["type"] == "transition_performed"]
    check("score: transitions scheduled = the summary's transitions", len(scheduled) == summary["modules"]["music"]["transitions"],
          f"{len(scheduled)} vs {summary['modules']['music']}")
    check("score: some transitions", len(scheduled) >= 2, str(len(scheduled)))
    # Each scheduled transition is performed at the frame it was scheduled for, leaving the cue it named
    # (through a bridge, a second transition_performed follows from the bridge to the destination).
    for t in scheduled:
        match = [p for p in performed if p["frame"] == t["frame"] and p["from"] == t["from"]]
        check(f"score: transition from {t['from']} scheduled for {t['frame']} is performed there", match, str(t))
    check("score: every performed transition was scheduled, or leaves a bridge",
          all(any(s["frame"] == p["frame"] for s in scheduled) or p["from"].startswith("bridge") for p in performed),
          str(performed[:4]))
    check("score: every transition has its sync and rule, and lands at or after its request",
          all(t.get("sync") and t.get("rule", "").startswith("/music/transitions/") and t["frame"] >= t["request_frame"]
              for t in scheduled), str(scheduled[:2]))
    rejected = [e for e in music if e["type"] == "stinger_rejected"]
    check("score: stinger_rejected lines = the summary's stingers_rejected, each with its reason",
          len(rejected) == summary["modules"]["music"]["stingers_rejected"] and
          all(e["reason"] == "pending" or (e["reason"] == "cooldown" and e["cooldown_s"] > 0) for e in rejected),
          str(rejected[:2]))
    played = [e for e in music if e["type"] == "stinger_played"]
    check("score: stinger_played lines = the summary's stingers_played",
          len(played) == summary["modules"]["music"]["stingers_played"], f"{len(played)} vs {summary['modules']['music']}")
    bars = [e["bar"] for e in music if e["type"] == "bar"]
    check("score: bars counted 1, 2, 3 ...", bars and bars == list(range(bars[0], bars[0] + len(bars))), str(bars[:10]))
    # Deterministic at any block size: the same events (bank drops aside, stamped with block ends).
    events37, _ = render("score-37", score, "--events", session, "--seconds", "100", "--block-size", "37")
    key = lambda e: json.dumps(e, sort_keys=True)
    check("score: the same events at block sizes 512 and 37", sorted(map(key, events)) == sorted(map(key, events37)),
          f"{len(events)} vs {len(events37)} lines")

# The slot machine: banks.
events, summary = render("slots", os.path.join(src, "content", "slots.json"), "--seconds", "20")
if events:
    common_checks("slots", events, summary)
    plays = [e for e in events if e["type"] == "bank_play"]
    # The summary counts one-shots and spins started; a multi-part spin logs its start, loop and stop parts.
    started = [p for p in plays if p["part"] in ("one_shot", "start")]
    check(f"slots: one-shot and start lines = the summary's bank plays ({summary['modules']['banks']['plays']})",
          len(started) == summary["modules"]["banks"]["plays"], f"got {len(started)}")
    check("slots: every spin logs its start, loop and stop parts",
          sum(p["part"] == "start" for p in plays) == sum(p["part"] == "stop" for p in plays) > 0, "")
    check("slots: bank plays name their bank, part and request frame, and start at or after it",
          plays and all(p["bank"] and p["part"] and p["frame"] >= p["request_frame"] for p in plays), str(plays[:2]))
    drops = sum(e["count"] for e in events if e["type"] == "bank_drop")
    check(f"slots: bank_drop counts = the summary's dropped ({summary['modules']['banks']['dropped']})",
          drops == summary["modules"]["banks"]["dropped"], f"got {drops}")

# A log that cannot be written: a runtime error, and no render.
p = subprocess.run([segue, "render", score, "-o", os.path.join(scratch, "x.wav"), "--log",
                    os.path.join(scratch, "no-such-dir", "x.jsonl")], capture_output=True, text=True)
check("--log into a missing folder: exit 3, segue render: --log", p.returncode == 3 and "segue render: --log" in p.stderr,
      f"exit {p.returncode}: {p.stderr[-400:]}")

for f in failures:
    print(f)
print(f"{checks - len(failures)} of {checks} checks passed")
sys.exit(1 if failures else 0)
