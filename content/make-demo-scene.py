#!/usr/bin/env python3
"""Writes content/demo.json, Segue's 24-second demo scene (scene format version 1).

Run from anywhere:  python3 content/make-demo-scene.py   (stdlib only; the output is committed).

The music: 12 bars of 4/4 at 120 bpm (one beat = 0.5 s, one bar = 2 s) in A minor.

  bar  0- 1  (0-4 s)    ambience (streamed, looped) and the pad fade in; the pad's lowpass starts closed;
                         a chime stinger; hats enter at bar 1
  bar  2- 9  (4-20 s)   drum groove and bass line (Am | Am | F | G), the pad filter opens until 12 s
  bar  7     (14-16 s)  break: drums muted for beats 3-4, a chime an octave up (sinc)
  bar  8- 9  (16-20 s)  pad filter closes halfway again, the pads widen
  bar 10-11  (20-24 s)  drums ramp down and stop after the downbeat of bar 11, pads and ambience fade
                         out, last chimes ring out through the delay

Times are exact multiples of a sixteenth note (0.125 s), so every event lands on an exact frame.
Gains assume every asset peaks at -1 dBFS (segue-make-assets normalises them).
"""

import json
import math
import os

BPM = 120.0
BEAT_S = 60.0 / BPM  # 0.5 s
BAR_S = 4 * BEAT_S  # 2 s
SIXTEENTH_S = BEAT_S / 4

DURATION_S = 24.0

# Bass notes in semitones from the pluck's root, A1 (55 Hz).
A1, C2, D2, E2, G2, A2 = 0, 3, 5, 7, 10, 12
F1, G1 = -4, -2
F2 = 8


def at(bar, beat=0.0):
    """Seconds of a position given in bars and beats (0-based)."""
    return bar * BAR_S + beat * BEAT_S


events = []


def add(event):
    events.append(event)


def play(time_s, sound, bus, **extra):
    event = {"time_s": time_s, "play": sound, "bus": bus}
    event.update(extra)
    add(event)


# --- Ambience: streamed, looped, fades in over 4 s and out over the last 3.5 s ------------------------
play(0.0, "ambience", "ambience", voice="amb", gain_db=0.0, loop=True,
     fade_in={"seconds": 4.0, "curve": "equal_power"})
add({"time_s": at(6), "set": "gain_db", "voice": "amb", "value": -5.0, "ramp_s": 4.0})  # duck under the groove
add({"time_s": at(10), "set": "gain_db", "voice": "amb", "value": 0.0, "ramp_s": 2.0})
add({"time_s": 20.5, "stop": "amb", "fade_out": {"seconds": 3.5, "curve": "exponential"}})

# --- Pad: two voices of the mono loop, half a loop apart and panned apart, for width ----------------------
PAD_HALF_LOOP_FRAMES = 44100  # pad-loop.wav is 88200 frames at 22050 Hz
play(0.0, "pad", "pads", voice="padL", gain_db=-4.0, pan=-0.35, loop=True,
     fade_in={"seconds": 4.0, "curve": "equal_power"})
play(0.0, "pad", "pads", voice="padR", gain_db=-4.0, pan=0.35, loop=True, offset=PAD_HALF_LOOP_FRAMES,
     fade_in={"seconds": 4.0, "curve": "equal_power"})
add({"time_s": at(8), "set": "pan", "voice": "padL", "value": -0.8, "ramp_s": 4.0})
add({"time_s": at(8), "set": "pan", "voice": "padR", "value": 0.8, "ramp_s": 4.0})
for voice in ("padL", "padR"):
    add({"time_s": at(10), "stop": voice, "fade_out": {"seconds": 4.0, "curve": "s_curve"}})

# Filter sweep on the pad bus (insert 0, a lowpass): opens exponentially 300 Hz -> 4800 Hz over 0-12 s in
# steps of a beat, then closes to 1500 Hz over 16-20 s. The filter ramps each change over 10 ms, so
# the steps do not click.
SWEEP_STEP_S = BEAT_S


def sweep(start_s, end_s, from_hz, to_hz):
    steps = int(round((end_s - start_s) / SWEEP_STEP_S))
    for i in range(1, steps + 1):
        x = i / steps
        hz = from_hz * (to_hz / from_hz) ** x
        add({"time_s": start_s + i * SWEEP_STEP_S, "set": "param", "bus": "pads", "insert": 0,
             "param": "cutoff_hz", "value": round(hz, 1)})


sweep(0.0, 12.0, 300.0, 4800.0)
sweep(16.0, 20.0, 4800.0, 1500.0)

# --- Drums ------------------------------------------------------------------------------------------------
# One bar of sixteenth steps (16 per bar): x = hit, "." = rest.
KICK_A = "x.....x.x......."
KICK_B = "x.....x.x.....x."
SNARE = "....x.......x..."
SNARE_FILL = "....x.......x.xx"
HATS = "x.x.x.x.x.x.x.x."
HAT_GAIN_DB = {0: -11.0, 2: -16.0}  # on the beat louder than the off-beat eighths


def drum_bar(bar, kick, snare, hats, hat_pitch=0.0):
    for step in range(16):
        time_s = at(bar) + step * SIXTEENTH_S
        if kick[step] == "x":
            play(time_s, "kick", "drums", gain_db=-4.0)
        if snare[step] == "x":
            ghost = step % 4 != 0
            play(time_s, "snare", "drums", gain_db=-12.0 if ghost else -6.0, pan=-0.1)
        if hats[step] == "x":
            hat = {"gain_db": HAT_GAIN_DB[step % 4], "pan": 0.3}
            if hat_pitch:
                hat.update(pitch_semitones=hat_pitch, interpolation="sinc")
            play(time_s, "hat", "drums", **hat)


drum_bar(1, "." * 16, "." * 16, HATS)  # hats alone
for bar in range(2, 10):
    last_of_phrase = bar % 4 == 1
    drum_bar(bar, KICK_B if bar % 2 else KICK_A, SNARE_FILL if last_of_phrase else SNARE, HATS)
drum_bar(10, KICK_A, SNARE, HATS, hat_pitch=3.0)  # brighter hats for the last bar, resampled with sinc
play(at(11), "kick", "drums", gain_db=-4.0)  # final downbeat

# Break: mute the drum bus for beats 3-4 of bar 7.
add({"time_s": at(7, 2), "set": "bus_mute", "bus": "drums", "value": True})
add({"time_s": at(8), "set": "bus_mute", "bus": "drums", "value": False})
# Outro: ramp the drum bus down 9 dB over the last bar of the groove.
add({"time_s": at(10), "set": "bus_gain_db", "bus": "drums", "value": -12.0, "ramp_s": BAR_S})

# --- Bass: one voice per note, each note cut by the next one with a short fade (a monophonic line) ------
# (eighth-note step, semitones from A1); the chord roots go Am | Am | F | G.
BASS_PATTERNS = {
    "Am": [(0, A1), (3, A1), (4, A2), (6, G2), (7, E2)],
    "Am2": [(0, A1), (2, A1), (3, C2), (4, A2), (6, E2), (7, G2)],
    "F": [(0, F1), (3, F1), (4, F2), (6, E2), (7, C2)],
    "G": [(0, G1), (3, G1), (4, G2), (6, D2), (7, E2)],
}
PROGRESSION = ["Am", "Am2", "F", "G"]

bass_count = 0
previous_voice = None
for bar in range(2, 10):
    for eighth, semitones in BASS_PATTERNS[PROGRESSION[(bar - 2) % 4]]:
        time_s = at(bar) + eighth * (BEAT_S / 2)
        if previous_voice:
            add({"time_s": time_s, "stop": previous_voice, "fade_out": {"seconds": 0.02, "curve": "linear"}})
        bass_count += 1
        previous_voice = "b%d" % bass_count
        accent = eighth % 2 == 0
        play(time_s, "bass", "bass", voice=previous_voice, gain_db=-5.0 if accent else -8.0,
             pitch_semitones=semitones)
# The last note, on the downbeat of bar 10, rings out.
add({"time_s": at(10), "stop": previous_voice, "fade_out": {"seconds": 0.02, "curve": "linear"}})
play(at(10), "bass", "bass", voice="bEnd", gain_db=-5.0, pitch_semitones=A1)

# --- Chime stingers: pitched up and resampled with the sinc tier -----------------------------------------
play(0.0, "chime", "stingers", gain_db=-8.0, pan=-0.2, interpolation="sinc")
play(at(0, 1.5), "chime", "stingers", gain_db=-11.0, pan=0.3, pitch_semitones=7, interpolation="sinc")
play(at(7, 2), "chime", "stingers", voice="breakChime", gain_db=-8.0, pitch_semitones=12,
     interpolation="sinc")
add({"time_s": at(7, 2.5), "set": "pan", "voice": "breakChime", "value": 0.6, "ramp_s": 1.0})
play(at(11), "chime", "stingers", gain_db=-8.0, pan=-0.3, interpolation="sinc")
play(at(11, 0.5), "chime", "stingers", gain_db=-11.0, pan=0.1, pitch_semitones=7, interpolation="sinc")
play(at(11, 1.0), "chime", "stingers", gain_db=-13.0, pan=0.4, pitch_semitones=12, interpolation="sinc")

# --- The scene --------------------------------------------------------------------------------------------
scene = {
    "segue_scene": 1,
    "sample_rate": 48000,
    "channels": 2,
    "duration_s": DURATION_S,
    "seed": 7,
    "interpolation": "cubic",
    "sounds": [
        {"id": "kick", "file": "sounds/kick.wav", "stream": "memory"},
        {"id": "snare", "file": "sounds/snare.wav", "stream": "memory"},
        {"id": "hat", "file": "sounds/hat.wav", "stream": "memory"},
        {"id": "bass", "file": "sounds/bass-pluck-a1.wav", "stream": "memory"},
        {"id": "chime", "file": "sounds/chime-a5.wav", "stream": "memory"},
        {"id": "pad", "file": "sounds/pad-loop.wav", "stream": "memory"},
        {"id": "ambience", "file": "sounds/ambience.flac", "stream": "stream"},
    ],
    "buses": [
        {"id": "drums", "parent": "master", "gain_db": -3.0,
         "sends": [{"to": "fx", "gain_db": -16.0, "tap": "post"}]},
        {"id": "bass", "parent": "master", "gain_db": -4.0},
        {"id": "pads", "parent": "master", "gain_db": -6.0,
         "inserts": [{"type": "filter", "params": {"mode": 0, "cutoff_hz": 300.0, "q": 0.9}}],
         "sends": [{"to": "fx", "gain_db": -8.0, "tap": "post"}]},
        {"id": "stingers", "parent": "master", "gain_db": -3.0,
         "sends": [{"to": "fx", "gain_db": -6.0, "tap": "pre"}]},
        # A reverb-ish return: a dotted-eighth echo, a short diffusing echo, then a darkening lowpass.
        {"id": "fx", "parent": "master", "gain_db": -6.0,
         "inserts": [
             {"type": "delay", "params": {"time_s": 0.375, "feedback": 0.45, "mix": 1.0}},
             {"type": "delay", "params": {"time_s": 0.061, "feedback": 0.5, "mix": 0.5}},
             {"type": "filter", "params": {"mode": 0, "cutoff_hz": 3500.0, "q": 0.7}},
         ]},
        {"id": "ambience", "parent": "master", "gain_db": -4.0,
         "inserts": [{"type": "filter", "params": {"mode": 1, "cutoff_hz": 40.0, "q": 0.7}}]},
    ],
    "master": {"gain_db": -1.0, "inserts": []},
    "events": sorted(events, key=lambda e: e["time_s"]),  # stable: same-time events keep their order
}


def dump(value, indent=""):
    """JSON with one event per line, so the timeline reads like a score."""
    lines = ["{"]
    keys = list(value.keys())
    for i, key in enumerate(keys):
        comma = "," if i + 1 < len(keys) else ""
        item = value[key]
        if key in ("sounds", "events"):
            lines.append('  "%s": [' % key)
            for j, entry in enumerate(item):
                lines.append("    " + json.dumps(entry) + ("," if j + 1 < len(item) else ""))
            lines.append("  ]" + comma)
        elif key == "buses":
            nested = json.dumps(item, indent=2).replace("\n", "\n  ")
            lines.append('  "%s": %s%s' % (key, nested, comma))
        else:
            lines.append('  "%s": %s%s' % (key, json.dumps(item), comma))
    lines.append("}")
    return "\n".join(lines) + "\n"


def main():
    for event in scene["events"]:
        assert 0.0 <= event["time_s"] < DURATION_S, event
    out_path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "demo.json")
    text = dump(scene)
    json.loads(text)  # must round-trip
    with open(out_path, "w", encoding="utf-8") as out:
        out.write(text)
    print("wrote %s: %d events, %d sounds, %d buses" % (out_path, len(scene["events"]), len(scene["sounds"]),
                                                        len(scene["buses"])))


if __name__ == "__main__":
    main()
