#!/usr/bin/env python3
"""Writes content/spatial.json, Segue's 3D demo (docs/spatial.md#scene-files).

Run from anywhere:  python3 content/make-spatial-scene.py   (stdlib only; the output is committed).

Twelve seconds around one listener at the origin, looking down -z:
  - a fly-by: the pad loop (a chord: its doppler shift is easy to hear) passes 4 m in front, from 60 m
    on the left to 60 m on the right at 20 m/s (doppler on: it arrives late and falls in pitch as it
    passes);
  - a circling emitter: the chime, looped, goes round the listener at 6 m once every 4 s (keyframes
    every 1/8 s, the velocities between them derived by the scene parser), with a cone pointing along
    its path so it dulls when it faces away;
  - an occluded room: the ambience plays behind a wall (occlusion 0.9) and the door opens from 6 s to
    8.5 s.
Render it in stereo, 5.1 or binaural:  segue render content/spatial.json -o spatial.wav
"""

import json
import math
import os

RATE = 48000
DURATION_S = 12.0
CIRCLE_RADIUS_M = 6.0
CIRCLE_PERIOD_S = 4.0
KEYFRAME_S = 0.125


def frame(seconds):
    return int(round(seconds * RATE))


def circle_point(t):
    """Counter-clockwise seen from above, starting straight ahead."""
    angle = 2.0 * math.pi * t / CIRCLE_PERIOD_S
    return [round(-CIRCLE_RADIUS_M * math.sin(angle), 6), 0.0, round(-CIRCLE_RADIUS_M * math.cos(angle), 6)]


def circle_direction(t):
    """The tangent (where the chime faces: along its path)."""
    angle = 2.0 * math.pi * t / CIRCLE_PERIOD_S
    return [round(-math.cos(angle), 6), 0.0, round(math.sin(angle), 6)]


def main():
    events = [
        {"frame": 0, "play": "pad", "voice": "flyby", "loop": True, "gain_db": 0,
         "spatial": {"attenuation": "vehicle", "position": [-60, 0, -4], "velocity": [20, 0, 0]}},
        {"frame": frame(6.0), "move": "flyby", "position": [60, 0, -4], "velocity": [20, 0, 0]},
        {"frame": frame(0.5), "play": "chime", "voice": "circler", "loop": True, "gain_db": -3,
         "spatial": {"attenuation": "bird", "position": circle_point(0.0), "direction": circle_direction(0.0)}},
        {"frame": 0, "play": "ambience", "voice": "room", "loop": True, "gain_db": 6,
         "spatial": {"attenuation": "room", "position": [3, 0, 8], "occlusion": 0.9}},
        {"frame": frame(6.0), "occlude": "room", "occlusion": 0.0, "ramp_s": 0.5},
        {"frame": frame(8.5), "occlude": "room", "occlusion": 0.9, "ramp_s": 0.25},
        {"frame": frame(11.5), "stop": "flyby", "fade_out": {"frames": frame(0.5)}},
    ]
    t = KEYFRAME_S
    while t < DURATION_S - 0.5 + 1e-9:
        events.append({"frame": frame(0.5 + t), "move": "circler", "position": circle_point(t),
                       "direction": circle_direction(t)})
        t += KEYFRAME_S
    events.sort(key=lambda e: e["frame"])
    scene = {
        "segue_scene": 1,
        "sample_rate": RATE,
        "channels": 2,
        "duration_s": DURATION_S,
        "seed": 3,
        "interpolation": "cubic",
        "sounds": [
            {"id": "pad", "file": "sounds/pad-loop.wav"},
            {"id": "chime", "file": "sounds/chime-a5.wav"},
            {"id": "ambience", "file": "sounds/ambience.flac"},
        ],
        "listeners": [{"position": [0, 0, 0], "forward": [0, 0, -1], "up": [0, 1, 0]}],
        "attenuations": [
            {"id": "vehicle", "model": "inverse_clamped", "reference_m": 4, "max_m": 200, "rolloff": 1,
             "doppler": 1, "spread": 0.2},
            {"id": "bird", "model": "inverse_clamped", "reference_m": 2, "max_m": 50, "rolloff": 1,
             "cone": {"inner_deg": 90, "outer_deg": 240, "outer_gain_db": -9, "outer_lowpass_hz": 2500},
             "doppler": 1},
            {"id": "room", "model": "linear_clamped", "reference_m": 1, "max_m": 40, "doppler": 0,
             "spread": 0.6,
             "occlusion_response": {"occluded_gain_db": -20, "occluded_lowpass_hz": 700}},
        ],
        "events": events,
    }
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "spatial.json")
    with open(path, "w") as f:
        json.dump(scene, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
