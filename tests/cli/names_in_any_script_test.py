#!/usr/bin/env python3
"""Names and paths in any script: the bundled scene in tests/fixtures/scènes du monde 世界 🎵/ (a folder with
spaces, accents, CJK and an emoji) names its sounds, buses, voices, bank, emitters, cue and category in
Cyrillic, Japanese, Chinese, Hebrew, Arabic, French and emoji. `segue render` renders it into a scratch
folder of the same kind; the text summary, the JSON summary, the event log, `segue info` and the messages of
a broken copy must show every name exactly as written (no cut character, no escape, no U+FFFD).

A test plug-in copied into a folder and a file named in any script is listed with its path exact.

    names_in_any_script_test.py <segue> <scratch dir> <source dir> <test plug-in folder>
"""
import json
import os
import shutil
import subprocess
import sys

segue, scratch, src, test_plugins = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4]
shutil.rmtree(scratch, ignore_errors=True)
out_dir = os.path.join(scratch, "sortie 出力 é")
os.makedirs(out_dir)
folder = os.path.join(src, "tests", "fixtures", "scènes du monde 世界 🎵")
scene = os.path.join(folder, "scène du monde.json")
checks, failures = 0, []


def check(name, condition, detail=""):
    global checks
    checks += 1
    if not condition:
        failures.append(f"FAIL: {name}\n  {detail}")


def run(*args, cwd=None, env=None):
    return subprocess.run([segue, *args], capture_output=True, cwd=cwd, env=env, encoding="utf-8",
                          errors="strict")


wav = os.path.join(out_dir, "rendu 🎵.wav")
log = os.path.join(out_dir, "journal é.jsonl")
summary_path = os.path.join(out_dir, "résumé 要約.json")
p = run("render", scene, "-o", wav, "--json", summary_path, "--log", log)
check("render: exit 0", p.returncode == 0, p.stderr)
lines = p.stdout.splitlines()
for expected in (f"log        {log} (41 events)", f"rendered   {wav}", f"scene      {scene}",
                 "duration   2.500 s (55125 frames)", "voices     10 started, 4 at most at once, 0 stolen",
                 "music      3 cues started, 0 transitions, 0 stingers (0 rejected)",
                 "banks      1 banks, 3 triggers, 3 plays, 0 dropped, 0 immediate repeats"):
    check(f"summary line {expected!r}", expected in lines, p.stdout)

with open(summary_path, encoding="utf-8") as f:
    summary = json.load(f)
check("JSON: scene", summary.get("scene") == scene, summary.get("scene"))
check("JSON: output", summary.get("output") == wav, summary.get("output"))
check("JSON: frames", summary.get("frames") == 55125, summary.get("frames"))
check("JSON: voices_started", summary.get("voices_started") == 10, summary.get("voices_started"))

events = []
with open(log, encoding="utf-8") as f:
    for line in f:
        events.append(json.loads(line))
check("log: 41 events", len(events) == 41, len(events))
cues = [e["cue"] for e in events if e["type"] == "cue_start"]
check("log: the cue's name", cues == ["森のテーマ"] * 3, cues)
categories = [e["category"] for e in events if e["type"] == "category_changed"]
check("log: the category's name", categories == ["探索"], categories)
plays = [(e["bank"], e["sound"], e["frame"]) for e in events if e["type"] == "bank_play"]
check("log: the bank's plays by name", plays == [("硬貨", "pièce-1", 6615), ("硬貨", "pièce-2", 22050),
                                                 ("硬貨", "pièce-1", 39690)], plays)

# The rendered file and a sound of the scene, read back by `segue info` (text and JSON).
p = run("info", "sons/🎵 mélodie.wav", "--json", "-", cwd=folder)
check("info: exit 0", p.returncode == 0, p.stderr)
info = json.loads(p.stdout)
check("info: JSON path", info.get("path") == "sons/🎵 mélodie.wav", info.get("path"))
check("info: frames", info.get("frames") == 8820, info.get("frames"))
p = run("info", "sons/🎵 mélodie.wav", cwd=folder)
check("info: text names the file", "file         sons/🎵 mélodie.wav" in p.stdout.splitlines(), p.stdout)
p = run("info", wav, "--json", "-")
check("info of the render: frames", p.returncode == 0 and json.loads(p.stdout).get("frames") == 55125, p.stderr)

# A copy with a bus misspelt by one character (three bytes): the message quotes it whole and suggests the
# right one (edit distances count characters).
with open(scene, encoding="utf-8") as f:
    broken = json.load(f)
broken["events"][1]["bus"] = "効果"
broken_path = os.path.join(out_dir, "cassé 壊れた.json")
with open(broken_path, "w", encoding="utf-8") as f:
    json.dump(broken, f, ensure_ascii=False)
p = run("render", broken_path, "-o", os.path.join(out_dir, "x.wav"))
check("broken: exit 3", p.returncode == 3, p.stderr)
expected = (f"segue render: scene-schema: {broken_path}: /events/1/bus: expected the id of a bus in /buses or "
            "\"master\", found string \"効果\" (did you mean '効果音'?)\n")
check("broken: the exact message", p.stderr == expected, repr(p.stderr))

# A plug-in in a folder and a file named in any script: `segue plugin list` shows the path exactly.
plugin_dir = os.path.join(scratch, "greffons é 插件 🎛")
os.makedirs(plugin_dir)
plugin = os.path.join(plugin_dir, "sonde é.so")
shutil.copy(os.path.join(test_plugins, "segue-test-probe.so"), plugin)
env = dict(os.environ, SEGUE_PLUGIN_PATH=plugin_dir)
p = run("plugin", "list", "--json", "-", env=env)
check("plugin list: exit 0", p.returncode == 0, p.stderr)
probe = [x for x in json.loads(p.stdout) if x["id"] == "org.segue.test.probe"] if p.returncode == 0 else []
check("plugin list: JSON path", [x["path"] for x in probe] == [plugin], probe)
p = run("plugin", "list", "--wide", env=env)
check("plugin list: the search path names the folder", f"search path: {plugin_dir} " in p.stdout, p.stdout[-400:])
check("plugin list --wide: the table names the file",
      any(line.startswith("org.segue.test.probe ") and line.endswith(" " + plugin) for line in p.stdout.splitlines()),
      p.stdout[:600])

for f in failures:
    print(f)
print(f"{checks - len(failures)} of {checks} checks passed")
sys.exit(1 if failures else 0)
