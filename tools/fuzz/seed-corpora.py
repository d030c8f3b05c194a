#!/usr/bin/env python3
"""Seeds every fuzz target's corpus (tests/fuzz/corpus/<target>/seed-*) from the bundled content, the docs'
examples, the golden scenes, the fixture scene in any script, and hand-made edge cases: each scene section,
each bank and music feature, every script action, each acid/smpl/basc chunk variant, every MIDI event type
with and without running status, plug-in states of every built-in, sequences of C API calls.

Seeds are the starting points; the committed corpus is what a libFuzzer -merge=1 keeps of them and of what
the sessions found (docs/reliability.md, "libFuzzer sessions"). Run from anywhere:

    tools/fuzz/seed-corpora.py [--clean]      # --clean removes seed-* files first
"""
import glob
import json
import os
import random
import re
import struct
import sys

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
CORPUS = os.path.join(ROOT, "tests", "fuzz", "corpus")
written = {}


def put(target, name, data):
    folder = os.path.join(CORPUS, target)
    os.makedirs(folder, exist_ok=True)
    if isinstance(data, str):
        data = data.encode("utf-8")
    with open(os.path.join(folder, "seed-" + name), "wb") as f:
        f.write(data)
    written[target] = written.get(target, 0) + 1


def compact(value):
    return json.dumps(value, ensure_ascii=False, separators=(",", ":"))


def slug(path):
    return re.sub(r"[^A-Za-z0-9]+", "-", os.path.relpath(path, ROOT)).strip("-")


def doc_examples():
    """Every ```json block of docs/*.md, as a value (fragments such as '"banks": {...}' are wrapped)."""
    out = []
    for doc in sorted(glob.glob(os.path.join(ROOT, "docs", "*.md"))):
        text = open(doc, encoding="utf-8").read()
        for n, block in enumerate(re.findall(r"```json\n(.*?)```", text, re.S)):
            for candidate in (block, "{" + block + "}", "[" + block + "]"):
                try:
                    out.append((f"{os.path.basename(doc)}-{n}", json.loads(candidate)))
                    break
                except ValueError:
                    continue
    return out


def scenes():
    """Every scene file bundled (content, golden scenes, fixtures), by name."""
    paths = sorted(glob.glob(os.path.join(ROOT, "content", "*.json")) +
                   glob.glob(os.path.join(ROOT, "tests", "golden", "scenes", "*.json")) +
                   glob.glob(os.path.join(ROOT, "tests", "fixtures", "*", "*.json")))
    out = []
    for p in paths:
        with open(p, encoding="utf-8") as f:
            value = json.load(f)
        out.append((p, value))
    return out


# ---- scene -------------------------------------------------------------------------------------------

def seed_scene():
    for path, value in scenes():
        if "segue_scene" in value:
            put("scene", slug(path) + ".json", compact(value))
    for name, value in doc_examples():
        if isinstance(value, dict) and "segue_scene" in value:
            put("scene", "doc-" + name + ".json", compact(value))
    base = {"segue_scene": 1, "sample_rate": 48000, "sounds": [{"id": "k", "file": "k.wav"}]}
    sections = {
        "sounds-each-stream": {"sounds": [{"id": "a", "file": "a.wav", "stream": "memory"},
                                          {"id": "b", "file": "b.flac", "stream": "stream"},
                                          {"id": "c", "file": "c.ogg", "stream": "auto", "loop_start_s": 0.1,
                                           "loop_end_s": 0.5}]},
        "buses-all-keys": {"buses": [{"id": "a", "gain_db": -3, "muted": True, "solo": False,
                                      "sends": [{"to": "b", "gain_db": -6}]},
                                     {"id": "b", "parent": "master", "inserts": [
                                         {"type": "filter", "params": {"mode": 1, "cutoff_hz": 800, "q": 2}},
                                         {"type": "delay", "params": {"time_s": 0.2, "feedback": 0.5, "mix": 0.3}},
                                         {"type": "gain", "params": {"gain_db": -2}}]}]},
        "master": {"master": {"gain_db": -1, "inserts": [{"type": "limiter"}]}},
        "events-each-kind": {"buses": [{"id": "fx", "inserts": [{"type": "filter"}]}], "events": [
            {"time_s": 0, "play": "k", "voice": "v", "bus": "fx", "gain_db": -3, "pan": 0.5, "pitch_semitones": 2,
             "loop": True, "fade_in": {"seconds": 0.1, "curve": "equal_power"}, "priority": 5,
             "interpolation": "sinc"},
            {"frame": 100, "set": "gain_db", "voice": "v", "value": -12, "ramp_s": 0.5},
            {"frame": 120, "set": "pan", "voice": "v", "value": -0.5, "ramp_frames": 64},
            {"time_s": 0.2, "set": "pitch_semitones", "voice": "v", "value": -7},
            {"time_s": 0.3, "set": "bus_gain_db", "bus": "fx", "value": -6, "ramp_s": 1},
            {"time_s": 0.3, "set": "bus_mute", "bus": "fx", "value": True},
            {"time_s": 0.4, "set": "param", "bus": "fx", "insert": 0, "param": "cutoff_hz", "value": 2000},
            {"time_s": 0.5, "stop": "v", "fade_out": {"frames": 480, "curve": "s_curve"}}]},
        "names-any-script": {"sounds": [{"id": "鼓 🎵", "file": "sons/кик ударный.wav"}],
                             "buses": [{"id": "שלום"}], "events": [{"time_s": 0, "play": "鼓 🎵", "bus": "שלום"}]},
        "interpolation-duration-seed": {"interpolation": "linear", "duration_s": 2.5, "seed": 42, "channels": 1},
    }
    for name, extra in sections.items():
        put("scene", "section-" + name + ".json", compact({**base, **extra}))


# ---- banks and music sections --------------------------------------------------------------------------

def seed_sections():
    for path, value in scenes():
        for section, target in (("banks", "scene-banks"), ("music", "scene-music")):
            if section in value:
                put(target, slug(path) + ".json", compact(value[section]))
    for name, value in doc_examples():
        if isinstance(value, dict) and "banks" in value and isinstance(value["banks"], dict):
            put("scene-banks", "doc-" + name + ".json", compact(value["banks"]))
        elif isinstance(value, dict) and "variations" in value or isinstance(value, dict) and "parts" in value:
            put("scene-banks", "doc-bank-" + name + ".json", compact({"banks": [value]}))
        if isinstance(value, dict) and "music" in value and isinstance(value["music"], dict):
            put("scene-music", "doc-" + name + ".json", compact(value["music"]))
    # Hand-made banks over content/slots.json's sounds and buses.
    banks = {
        "selection-each": {"banks": [
            {"id": m, "variations": ["coin-1", "coin-2", "coin-3"], "selection": m, "avoid_last": 1}
            for m in ("sequence", "random", "shuffle")]},
        "weights-roots": {"banks": [{"id": "w", "variations": [{"sound": "coin-1", "weight": 3, "root_note": 60},
                                                                {"sound": "coin-2", "weight": 0.5}],
                                     "transpose": "key", "quantize": "beat"}],
                          "clock": {"tempo_bpm": 90, "meter": [3, 4], "grid_beats": 0.25, "key": "F# major"}},
        "parts-release": {"banks": [{"id": "spin", "parts": {"start": "spin-start", "loop": "spin-loop",
                                                             "stop": "spin-stop"}, "max_voices": 1}],
                          "events": [{"time_s": 0, "trigger": "spin", "emitter": "r"},
                                     {"time_s": 0.5, "release": "spin", "emitter": "r"}]},
        "scatter": {"banks": [{"id": "s", "variations": ["blip-1", "blip-2"], "scatter": {"interval_s": [0.1, 0.4],
                                                                                        "density": 1.0},
                               "pan": [-1, 1], "gain_db": [-12, 0], "pitch_semitones": [-3, 3]}]},
        "groups-steal-rate-limit": {"groups": [{"id": "g", "max_voices": 2, "steal": "oldest"}],
                                    "banks": [{"id": "c", "variations": ["coin-1"], "group": "g", "priority": 3,
                                               "steal": "quietest", "cooldown_s": 0.01, "emitter_cooldown_s": 0.1,
                                               "rate_limit": {"max": 3, "window_s": 0.5, "overflow": o,
                                                              "queue": 4},
                                               "memory": "per_emitter", "offset_s": [0, 0.01]}
                                              for o in ("drop",)],
                                    "events": [{"time_s": t / 20, "trigger": "c", "emitter": "e%d" % (t % 3)}
                                               for t in range(12)]},
        "queue-overflow": {"banks": [{"id": "q", "variations": ["coin-2"], "rate_limit": {
            "max": 1, "window_s": 1, "overflow": "queue", "queue": 2}}]},
        "names-any-script": {"banks": [{"id": "硬貨 🎰", "variations": ["coin-1"], "bus": "sfx"}],
                             "events": [{"time_s": 0, "trigger": "硬貨 🎰", "emitter": "machine à sous"}]},
    }
    for name, value in banks.items():
        put("scene-banks", "hand-" + name + ".json", compact(value))
    # Hand-made music over content/score.json's sounds and buses.
    cue = {"id": "a", "sound": "explore-pad-1", "tempo_bpm": 120, "length_bars": 2, "categories": ["explore"]}
    music = {
        "one-cue": {"cues": [cue], "initial": {"category": "explore"}},
        "stems-curves": {"cues": [{"id": "s", "categories": ["x"], "length_bars": 1, "tail_beats": 1,
                                   "markers": [{"name": "m", "beat": 2}],
                                   "stems": [{"id": "p", "sound": "explore-pad-1", "gain_db": -3},
                                             {"id": "q", "sound": "explore-arp-1", "change_at": "beat",
                                              "ramp": {"beats": 1}, "intensity_curve": [[0, -144], [1, 0]]}]}],
                         "initial": {"category": "x", "intensity": 0.5}},
        "containers-transitions-stingers": {
            "tempo_bpm": 100, "meter": "6/8", "key": "D minor", "grid_beats": 1,
            "cues": [dict(cue, id="a"), dict(cue, id="b", categories=["battle"]),
                     {"id": "hit", "sound": "sting-hit", "length_bars": 1}],
            "containers": [{"id": "c", "mode": m, "avoid_last": 1, "loop_count": 2, "items": ["a", "b"]}
                           for m in ("random",)],
            "transitions": [{"from": "*", "to": "*", "exit": e, "fade_out": {"beats": 1, "curve": "linear"}}
                            for e in ("immediate", "next_beat", "next_bar", "next_grid", "exit_cue")],
            "stingers": [{"id": "hit", "cue": "hit", "sync": "next_beat", "cooldown_s": 1}]},
        "names-any-script": {"cues": [dict(cue, id="森のテーマ", categories=["探索"])],
                             "initial": {"category": "探索"}},
        "script": {"cues": [cue], "initial": {"category": "explore"},
                   "script": [{"time_s": 1, "intensity": 0.5, "ramp_s": 1}, {"at": "2:1", "category": "explore"},
                              {"time_s": 3, "stop": True}]},
    }
    for name, value in music.items():
        put("scene-music", "hand-" + name + ".json", compact(value))


# ---- event scripts -------------------------------------------------------------------------------------

def seed_script():
    put("script", "content-score-session.json", open(os.path.join(ROOT, "content", "score-session.json"),
                                                     encoding="utf-8").read())
    for name, value in doc_examples():
        if isinstance(value, dict) and "segue_music_script" in value:
            put("script", "doc-" + name + ".json", compact(value))
    actions = [{"time_s": 1, "intensity": 0.7, "ramp_s": 8}, {"time_s": 2, "stinger": "hit"},
               {"at": "3:2", "category": "battle"}, {"time_s": 4, "pick": "explore-a"},
               {"time_s": 5, "stop": True}, {"time_s": 6, "stop": {"exit": "next_bar", "fade": {"beats": 2}}},
               {"at": "1:1", "stinger": "discover"}, {"time_s": 0, "category": "explore"}]
    for i, a in enumerate(actions):
        put("script", f"action-{i}.json", compact({"segue_music_script": 1, "duration_s": 10, "events": [a]}))
    put("script", "all-actions.json", compact({"segue_music_script": 1, "duration_s": 60, "events": actions}))


# ---- bank state ----------------------------------------------------------------------------------------

def seed_bank_state():
    for name, value in doc_examples():
        if isinstance(value, dict) and "segue_bank_state" in value:
            put("bank-state", "doc-" + name + ".json", compact(value))
    reel = ["reel-stop-1", "reel-stop-2", "reel-stop-3", "reel-stop-4"]
    put("bank-state", "global-bag.json", compact({"segue_bank_state": 1, "banks": [
        {"id": "reel_stop", "variations": reel, "global": [0, 2, 1], "global_bag": [1, 0, 1, 1]},
        {"id": "coin", "variations": ["coin-1", "coin-2", "coin-3"], "global": [2, 0]}]}))
    put("bank-state", "emitters.json", compact({"segue_bank_state": 1, "banks": [
        {"id": "arcade", "variations": ["blip-1", "blip-2", "blip-3"],
         "emitters": {"cabinet": [1, 2], "machine à sous": [0]}, "emitter_bags": {"cabinet": [1, 0, 0]}}]}))
    put("bank-state", "changed-content.json", compact({"segue_bank_state": 1, "banks": [
        {"id": "coin", "variations": ["coin-9"], "global": [0]}, {"id": "gone", "variations": [], "global": []}]}))


# ---- MIDI ----------------------------------------------------------------------------------------------

def vlq(n):
    out = [n & 0x7F]
    n >>= 7
    while n:
        out.insert(0, 0x80 | (n & 0x7F))
        n >>= 7
    return bytes(out)


def track(events):
    body = b"".join(vlq(delta) + data for delta, data in events)
    return b"MTrk" + struct.pack(">I", len(body)) + body


def smf(fmt, division, tracks, header_length=6):
    return b"MThd" + struct.pack(">IHHH", header_length, fmt, len(tracks), division) + \
        b"\0" * (header_length - 6) + b"".join(tracks)


def seed_midi():
    for p in sorted(glob.glob(os.path.join(ROOT, "content", "**", "*.mid"), recursive=True)):
        put("midi", slug(p), open(p, "rb").read())
    eot = (0, b"\xFF\x2F\x00")
    meta = [(0, b"\xFF\x51\x03\x07\xA1\x20"), (0, b"\xFF\x58\x04\x04\x02\x18\x08"), (0, b"\xFF\x59\x02\xFD\x00"),
            (0, b"\xFF\x03\x05piano"), (0, b"\xFF\x01\x09caf\xC3\xA9 \xE9\x9F\xB3"), (0, b"\xFF\x06\x02A1"),
            (0, b"\xFF\x20\x01\x00"), (0, b"\xFF\x7F\x03\x00\x00\x41")]
    channel = [(0, b"\x90\x3C\x64"), (96, b"\x80\x3C\x40"), (0, b"\xA0\x3C\x20"), (0, b"\xB0\x4A\x7F"),
               (0, b"\xC0\x05"), (0, b"\xD0\x30"), (0, b"\xE0\x00\x40"), (0, b"\x9F\x7F\x7F"), (10, b"\x8F\x7F\x00")]
    running = [(0, b"\x90\x3C\x64"), (24, b"\x3E\x64"), (24, b"\x3C\x00"), (24, b"\x3E\x00"),
               (0, b"\xB1\x07\x64"), (1, b"\x0A\x20"), (0, b"\xF0\x03\x7E\x7F\xF7"), (0, b"\x40\x7F")]
    sysex = [(0, b"\xF0\x05\x7E\x7F\x09\x01\xF7"), (0, b"\xF7\x02\x01\x02"), (0, b"\x90\x40\x50"), (48, b"\x80\x40\x00")]
    put("midi", "format0-every-channel-message.mid", smf(0, 96, [track(meta + channel + [eot])]))
    put("midi", "format0-running-status.mid", smf(0, 480, [track(running + [eot])]))
    put("midi", "format1-two-tracks.mid", smf(1, 96, [track(meta[:2] + [eot]), track(channel + [eot])]))
    put("midi", "format1-sysex-escapes.mid", smf(1, 96, [track(meta[:1] + [eot]), track(sysex + [eot])]))
    put("midi", "format2.mid", smf(2, 96, [track(channel[:2] + [eot]), track(channel[2:4] + [eot])]))
    put("midi", "smpte-division.mid", smf(0, 0xE728, [track(channel[:2] + [eot])]))
    put("midi", "long-header-unknown-chunk.mid",
        smf(0, 96, [b"XTRA\x00\x00\x00\x02\x01\x02", track(channel[:2] + [eot])], header_length=8))
    put("midi", "no-end-of-track.mid", smf(0, 96, [track(channel[:2])]))
    put("midi", "big-delta-tempo-change.mid",
        smf(0, 96, [track([(0, b"\x90\x3C\x64"), (0x0FFFFFFF, b"\x80\x3C\x00"), (0, b"\xFF\x51\x03\x00\x00\x01"),
                           eot])]))


# ---- loop metadata (acid, smpl, basc) --------------------------------------------------------------

def wav(chunks, frames=64, rate=44100, channels=1):
    fmt = struct.pack("<HHIIHH", 1, channels, rate, rate * channels * 2, channels * 2, 16)
    data = b"\0\1" * frames * channels
    body = b"WAVE" + b"fmt " + struct.pack("<I", len(fmt)) + fmt
    for cid, payload in chunks:
        body += cid + struct.pack("<I", len(payload)) + payload + (b"\0" if len(payload) % 2 else b"")
    body += b"data" + struct.pack("<I", len(data)) + data
    return b"RIFF" + struct.pack("<I", len(body)) + body


def acid(flags, root=0x3C, beats=4, den=4, num=4, bpm=120.0):
    return struct.pack("<IHHfIHHf", flags, root, 0x8000, 0.0, beats, den, num, bpm)


def smpl(loops, note=60):
    head = struct.pack("<IIIIIIIII", 0, 0, 22675, note, 0, 0, 0, len(loops), 0)
    return head + b"".join(struct.pack("<IIIIII", i, kind, start, end, 0, 0) for i, (kind, start, end) in
                           enumerate(loops))


def aiff(chunks, frames=64, rate=44100):
    # 80-bit extended sample rate
    exponent, mantissa = 16383 + 15, rate << 48
    while mantissa & (1 << 63) == 0:
        mantissa <<= 1
        exponent -= 1
    comm = struct.pack(">hIh", 1, frames, 16) + struct.pack(">HQ", exponent, mantissa)
    ssnd = struct.pack(">II", 0, 0) + b"\0\1" * frames
    body = b"AIFF" + b"COMM" + struct.pack(">I", len(comm)) + comm
    for cid, payload in chunks:
        body += cid + struct.pack(">I", len(payload)) + payload + (b"\0" if len(payload) % 2 else b"")
    body += b"SSND" + struct.pack(">I", len(ssnd)) + ssnd
    return b"FORM" + struct.pack(">I", len(body)) + body


def basc(beats=4, root=60, num=4, den=4, loop=1):
    return struct.pack(">IIHHHHHH", 1, beats, root, 0, num, den, loop, 0) + b"\0" * 66


def seed_acid():
    for p in sorted(glob.glob(os.path.join(ROOT, "content", "loops", "*.wav"))):
        data = open(p, "rb").read()
        if len(data) < 64 * 1024:
            put("acid", slug(p), data)
    for flags in (0x00, 0x01, 0x02, 0x03, 0x04, 0x08, 0x10, 0x12, 0x1F):
        put("acid", f"acid-flags-{flags:02x}.wav", wav([(b"acid", acid(flags))]))
    put("acid", "acid-six-eight.wav", wav([(b"acid", acid(0x02, beats=6, den=8, num=6, bpm=90))]))
    put("acid", "acid-zero-beats.wav", wav([(b"acid", acid(0x02, beats=0))]))
    put("acid", "acid-nan-tempo.wav", wav([(b"acid", acid(0x02, bpm=float("nan")))]))
    put("acid", "acid-short-chunk.wav", wav([(b"acid", acid(0x02)[:10])]))
    for kind in (0, 1, 2):
        put("acid", f"smpl-loop-kind-{kind}.wav", wav([(b"smpl", smpl([(kind, 8, 40)]))]))
    put("acid", "smpl-two-loops.wav", wav([(b"smpl", smpl([(0, 0, 31), (0, 32, 63)]))]))
    put("acid", "smpl-no-loops.wav", wav([(b"smpl", smpl([]))]))
    put("acid", "smpl-loop-past-end.wav", wav([(b"smpl", smpl([(0, 8, 4000)]))]))
    put("acid", "acid-and-smpl.wav", wav([(b"acid", acid(0x02, beats=2)), (b"smpl", smpl([(0, 16, 48)]))]))
    put("acid", "aiff-basc-loop.aiff", aiff([(b"basc", basc())]))
    put("acid", "aiff-basc-one-shot.aiff", aiff([(b"basc", basc(loop=2))]))
    put("acid", "aiff-basc-short.aiff", aiff([(b"basc", basc()[:12])]))
    put("acid", "aiff-no-basc.aiff", aiff([]))


def seed_audio():
    def wav_format(tag, bits, channels, rate, frames, extra=b""):
        block = channels * bits // 8
        fmt = struct.pack("<HHIIHH", tag, channels, rate, rate * block, block, bits) + extra
        data = bytes((i * 37) & 0xFF for i in range(frames * block))
        body = b"WAVE" + b"fmt " + struct.pack("<I", len(fmt)) + fmt + b"data" + struct.pack("<I", len(data)) + data
        return b"RIFF" + struct.pack("<I", len(body)) + body
    put("audio", "pcm8-mono.wav", wav_format(1, 8, 1, 8000, 64))
    put("audio", "pcm24-stereo.wav", wav_format(1, 24, 2, 96000, 32))
    put("audio", "pcm32-6ch.wav", wav_format(1, 32, 6, 48000, 16))
    put("audio", "float64.wav", wav_format(3, 64, 1, 44100, 16))
    put("audio", "ulaw.wav", wav_format(7, 8, 1, 8000, 64))
    put("audio", "extensible.wav", wav_format(0xFFFE, 16, 2, 48000, 32,
                                              struct.pack("<HHI", 22, 16, 3) + b"\x01\x00\x00\x00\x00\x00\x10\x00"
                                              b"\x80\x00\x00\xaa\x00\x38\x9b\x71"))
    put("audio", "rate-zero.wav", wav_format(1, 16, 1, 0, 8))
    put("audio", "aiff-mono.aiff", aiff([]))


# ---- plug-in state ---------------------------------------------------------------------------------

BUILTINS = ["org.segue.synth", "org.segue.sampler", "org.segue.filter", "org.segue.eq", "org.segue.delay",
            "org.segue.reverb", "org.segue.compressor", "org.segue.chorus", "org.segue.drive"]


def state(plugin_id, params=(), extra=b""):
    out = b"SGST" + struct.pack("<II", 1, len(plugin_id)) + plugin_id.encode() + struct.pack("<I", len(params))
    for pid, value in params:
        out += struct.pack("<Id", pid, value)
    return out + struct.pack("<I", len(extra)) + extra


def seed_plugin_state():
    # The first byte picks the built-in (in the order the host lists them), the rest is the state.
    for i, pid in enumerate(BUILTINS):
        put("plugin-state", f"{i}-empty-params.bin", bytes([i]) + state(pid))
        put("plugin-state", f"{i}-first-params.bin", bytes([i]) + state(pid, [(0, 0.5), (1, 1.0), (2, 0.0)]))
        put("plugin-state", f"{i}-wrong-id.bin", bytes([i]) + state(BUILTINS[(i + 1) % len(BUILTINS)]))
    put("plugin-state", "1-sampler-extra.bin", bytes([1]) + state(BUILTINS[1], extra=b'{"file":"a.wav"}'))


# ---- C API call sequences ------------------------------------------------------------------------------

def seed_capi():
    rng = random.Random(18)
    for n in range(24):
        put("capi", f"random-{n:02d}.bin", bytes(rng.randrange(256) for _ in range(rng.choice((16, 64, 200)))))
    # engine byte 1 (the engine), then an op and its arguments; a play, a stop, renders, events.
    put("capi", "play-stop-render.bin", bytes([1, 0, 0, 1, 2, 0, 0, 1, 1, 1, 0, 0, 1, 1, 1, 0, 1, 0, 0,
                                               1, 6, 1, 128, 1, 7, 9, 1]))
    put("capi", "null-engine-each-op.bin", bytes(b for op in range(20) for b in (0, op, 0, 0, 0, 0)))
    put("capi", "music-and-banks.bin", bytes([1, 9, 1, 6, 0, 1, 11, 1, 8, 0, 1, 12, 0, 0, 26, 0, 1, 8, 17, 17,
                                              1, 0, 1, 6, 1, 200]))


# ---- libFuzzer dictionaries (tests/fuzz/dict/<target>.dict) -------------------------------------------

# The sources whose string literals are a target's keys and enum values.
DICT_SOURCES = {
    "scene": ["core/src/scene/*.cpp", "core/src/nodes/*.cpp", "core/src/spatial/SpeakerLayout.cpp"],
    "scene-banks": ["music/src/banks/BankScene.cpp"],
    "scene-music": ["music/src/ScoreParser.cpp", "music/src/midi/MidiSceneClip.cpp"],
    "script": ["music/src/EventScript.cpp", "music/src/ScoreParser.cpp"],
    "bank-state": ["music/src/banks/BankState.cpp"],
}
JSON_TOKENS = ['"{"', '"}"', '"["', '"]"', '":"', '","', '"\\""', '"null"', '"true"', '"false"', '"-1"', '"0"',
               '"1e308"', '"-1e308"', '"1e400"', '"4294967296"', '"9223372036854775808"', '"0.5"', '"\\\\u0000"',
               '"\\\\ud800"', '"\\xc3\\xa9"', '"\\xe9"', '"\\xe6\\xbc\\xa2"', '"\\xf0\\x9f\\x8e\\xb5"']
BINARY_TOKENS = {
    "audio": ['"RIFF"', '"WAVE"', '"fmt "', '"data"', '"FORM"', '"AIFF"', '"AIFC"', '"COMM"', '"SSND"', '"fLaC"',
              '"OggS"', '"\\x01vorbis"', '"\\xfe\\xff"', '"LIST"', '"fact"', '"PEAK"', '"cue "'],
    "acid": ['"RIFF"', '"WAVE"', '"fmt "', '"data"', '"acid"', '"smpl"', '"FORM"', '"AIFF"', '"COMM"', '"SSND"',
             '"basc"', '"\\x00\\x80"', '"\\x00\\x00\\xf0B"', '"\\x00\\x00\\xc0\\x7f"'],
    "midi": ['"MThd"', '"MTrk"', '"\\xff/\\x00"', '"\\xffQ\\x03"', '"\\xffX\\x04"', '"\\xffY\\x02"',
             '"\\xff\\x03"', '"\\xff\\x7f"', '"\\xf0"', '"\\xf7"', '"\\x90"', '"\\x80"', '"\\xb0"',
             '"\\xc0"', '"\\xe0"', '"\\xd0"', '"\\xa0"', '"\\x8f\\xff\\xff\\x7f"', '"\\x00\\x06"'],
    "plugin-state": ['"SGST"', '"\\x01\\x00\\x00\\x00"', '"\\x00\\x00\\xf8\\x7f"'] +
                    [f'"{p}"' for p in BUILTINS],
    "capi": ['"\\x01\\x00"', '"\\x01\\x06"', '"\\x01\\x07"', '"\\x01\\x0c"', '"\\x01\\x0f"',
             '"\\xff\\xff\\xff\\xff"', '"\\x00\\x00\\x00\\x00"'],
}


def write_dicts():
    folder = os.path.join(ROOT, "tests", "fuzz", "dict")
    os.makedirs(folder, exist_ok=True)
    for target in sorted(set(DICT_SOURCES) | set(BINARY_TOKENS)):
        words = set()
        for pattern in DICT_SOURCES.get(target, []):
            for path in glob.glob(os.path.join(ROOT, pattern)):
                for literal in re.findall(r'"([a-z][a-z0-9_]*(?:/[0-9]+)?)"', open(path, encoding="utf-8").read()):
                    words.add('"\\"' + literal + '\\""')
        tokens = sorted(words) + (JSON_TOKENS if target in DICT_SOURCES else []) + BINARY_TOKENS.get(target, [])
        with open(os.path.join(folder, target + ".dict"), "w", encoding="utf-8") as f:
            f.write(f"# libFuzzer dictionary of the {target} target, written by tools/fuzz/seed-corpora.py\n")
            for n, token in enumerate(tokens):
                f.write(f"t{n}={token}\n")
        print(f"{target + '.dict':18} {len(tokens)} tokens")


# ---- a hostile plug-in's answers (FuzzPluginHost) ------------------------------------------------------

def seed_plugin_host():
    rng = random.Random(6)
    for n in range(20):
        put("plugin-host", f"random-{n:02d}.bin", bytes(rng.randrange(256) for _ in range(rng.choice((24, 80, 300)))))
    # One plug-in, well formed: id a, name, kind effect, features, no failures, every extension, 2 params.
    good = [1] + [0, 5, 0, 0, 2, 2, 2] * 3 + [1, 1, 1] + [0, 0] + [0, 0, 0, 0, 2, 1, 0] + [2] + \
           [0, 4, 2, 0, 2, 3, 1, 2, 0] * 2 + [1, 0, 1, 0, 1, 1, 1, 1, 1, 1, 1, 1]
    put("plugin-host", "one-good-plugin.bin", bytes(good))
    put("plugin-host", "three-plugins-hostile.bin", bytes([3, 2, 9, 9, 9, 9, 9, 9] * 4 + [255] * 40))


def main():
    if "--clean" in sys.argv:
        for p in glob.glob(os.path.join(CORPUS, "*", "seed-*")):
            os.remove(p)
    seed_scene()
    seed_sections()
    seed_script()
    seed_bank_state()
    seed_midi()
    seed_acid()
    seed_audio()
    seed_plugin_state()
    seed_capi()
    seed_plugin_host()
    write_dicts()
    for target in sorted(written):
        print(f"{target:14} {written[target]} seeds")


if __name__ == "__main__":
    main()
