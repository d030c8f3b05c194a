#!/usr/bin/env python3
"""Writes content/slots.json, the slot-machine demo of short-cue banks (docs/banks.md), and its 2-second
golden excerpt tests/golden/scenes/banks-slots.json. Standard library only; deterministic (fixed seed).

The game: a spin every 5 to 6.5 seconds. The reels spin up (spin start part), loop while spinning, and
stop one after another (five reel stops, 0.22 to 0.3 s apart) as the spin sound winds down (its stop
part). Then, by chance, nothing (55 %), a small win (a jingle on the next beat, 4 to 10 coins) or a big
win (a fanfare on the next bar and a rush of 30 coins that the coin bank's rate limit queues). Arcade
blips are scattered in the background. The music is the pad loop of the main demo (A minor, 120 bpm);
the win jingles are written in C minor and transposed to the bank clock's key (A minor).
"""

import json
import os
import random

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def sounds(prefix):
    ids = (["reel-stop-%d" % i for i in range(1, 5)] + ["coin-%d" % i for i in range(1, 4)]
           + ["win-small-1-c5", "win-small-2-c5", "win-big-c4"] + ["blip-%d" % i for i in range(1, 4)]
           + ["spin-start", "spin-loop", "spin-stop"])
    out = [{"id": "pad", "file": prefix + "sounds/pad-loop.wav", "stream": "memory"}]
    out += [{"id": i, "file": prefix + "slots/%s.wav" % i, "stream": "memory"} for i in ids]
    return out


BUSES = [
    {"id": "music", "gain_db": -9},
    {"id": "sfx", "gain_db": -2},
    {"id": "reels", "parent": "sfx"},
    {"id": "coins", "parent": "sfx", "gain_db": -4},
    {"id": "wins", "parent": "sfx", "gain_db": -1,
     "sends": [{"to": "room", "gain_db": -14}]},
    {"id": "room", "gain_db": -6,
     "inserts": [{"type": "delay", "params": {"time_s": 0.09, "feedback": 0.35, "mix": 1.0}},
                 {"type": "filter", "params": {"mode": 0, "cutoff_hz": 3500, "q": 0.7}}]},
    {"id": "ambience", "gain_db": -8},
]

BANKS = {
    "seed": 2024,
    "clock": {"tempo_bpm": 120, "meter": [4, 4], "grid_beats": 0.5, "key": "A minor"},
    "groups": [{"id": "sfx", "max_voices": 24, "steal": "quietest"}],
    "banks": [
        {"id": "spin", "parts": {"start": "spin-start", "loop": "spin-loop", "stop": "spin-stop"},
         "bus": "reels", "group": "sfx", "max_voices": 1, "steal": "oldest", "priority": 4, "gain_db": [-1.5, 0]},
        {"id": "reel_stop", "variations": ["reel-stop-1", "reel-stop-2", "reel-stop-3", "reel-stop-4"],
         "selection": "shuffle", "avoid_last": 2, "memory": "global",
         "pitch_semitones": [-0.4, 0.4], "gain_db": [-2, 0], "pan": [-0.6, 0.6], "offset_s": [0, 0.002],
         "bus": "reels", "group": "sfx", "max_voices": 5, "steal": "oldest", "priority": 3,
         "emitter_cooldown_s": 0.1},
        {"id": "coin", "variations": [{"sound": "coin-1", "weight": 2}, {"sound": "coin-2", "weight": 2},
                                      {"sound": "coin-3", "weight": 1}],
         "selection": "random", "avoid_last": 1, "memory": "global",
         "pitch_semitones": [-1, 1], "gain_db": [-5, 0], "pan": [-0.4, 0.4],
         "bus": "coins", "group": "sfx", "max_voices": 6, "steal": "quietest", "priority": 1,
         "cooldown_s": 0.03, "rate_limit": {"max": 14, "window_s": 1.0, "overflow": "queue", "queue": 24}},
        {"id": "win_small", "variations": [{"sound": "win-small-1-c5", "root_note": 72},
                                           {"sound": "win-small-2-c5", "root_note": 72}],
         "selection": "shuffle", "avoid_last": 1, "transpose": "key", "quantize": "beat",
         "bus": "wins", "group": "sfx", "max_voices": 1, "steal": "oldest", "priority": 6, "cooldown_s": 1.0},
        {"id": "win_big", "variations": [{"sound": "win-big-c4", "root_note": 60}],
         "transpose": "key", "quantize": "bar", "bus": "wins", "group": "sfx", "max_voices": 1,
         "steal": "oldest", "priority": 8},
        {"id": "arcade", "variations": ["blip-1", "blip-2", "blip-3"], "selection": "shuffle", "avoid_last": 1,
         "scatter": {"interval_s": [0.7, 2.8], "density": 0.75},
         "pitch_semitones": [-2, 2], "gain_db": [-14, -6], "pan": [-1, 1],
         "bus": "ambience", "group": "sfx", "max_voices": 3, "steal": "oldest", "priority": -1},
    ],
}


def r3(x):
    return round(x, 3)


def slots_events(rng, seconds):
    """The trigger list of the game for `seconds`."""
    events = [{"time_s": 0.0, "trigger": "arcade", "emitter": "cabinet"}]
    t = 1.0
    spin = 0
    while t < seconds - 6.0:
        spin += 1
        events.append({"time_s": r3(t), "trigger": "spin", "emitter": "reels"})
        stop_t = t + rng.uniform(1.6, 2.2)
        events.append({"time_s": r3(stop_t), "release": "spin", "emitter": "reels"})
        reel_t = stop_t + 0.15
        for reel in range(1, 6):
            events.append({"time_s": r3(reel_t), "trigger": "reel_stop", "emitter": "reel%d" % reel})
            reel_t += rng.uniform(0.22, 0.3)
        outcome = rng.random()
        win_t = reel_t + 0.1
        if spin == 5 or (spin > 2 and outcome > 0.9):  # a big win
            events.append({"time_s": r3(win_t), "trigger": "win_big", "emitter": "display"})
            coin_t = win_t + 0.3
            for _ in range(30):
                events.append({"time_s": r3(coin_t), "trigger": "coin", "emitter": "hopper"})
                coin_t += rng.uniform(0.04, 0.07)
        elif outcome > 0.45:  # a small win
            events.append({"time_s": r3(win_t), "trigger": "win_small", "emitter": "display"})
            coin_t = win_t + 0.25
            for _ in range(rng.randint(4, 10)):
                events.append({"time_s": r3(coin_t), "trigger": "coin", "emitter": "hopper"})
                coin_t += rng.uniform(0.08, 0.14)
        t += rng.uniform(5.0, 6.5)
    events.append({"time_s": r3(seconds - 2.0), "release": "arcade", "emitter": "cabinet"})
    return events


def scene(prefix, duration, events, core_events):
    banks = dict(BANKS)
    banks["events"] = events
    banks["duration_s"] = duration
    return {
        "segue_scene": 1,
        "sample_rate": 44100,
        "channels": 2,
        "duration_s": duration,
        "seed": 2024,
        "interpolation": "cubic",
        "sounds": sounds(prefix),
        "buses": BUSES,
        "master": {"gain_db": -1},
        "events": core_events,
        "banks": banks,
    }


def write(path, data):
    with open(path, "w") as f:
        json.dump(data, f, indent=1)
        f.write("\n")
    print("wrote %s" % os.path.relpath(path, ROOT))


def main():
    rng = random.Random(5)
    events = slots_events(rng, 60.0)
    bed = [{"time_s": 0.0, "play": "pad", "bus": "music", "voice": "bed", "loop": True,
            "fade_in": {"seconds": 2.0, "curve": "equal_power"}},
           {"time_s": 58.0, "stop": "bed", "fade_out": {"seconds": 3.0, "curve": "s_curve"}}]
    write(os.path.join(HERE, "slots.json"), scene("", 62.0, events, bed))

    # The golden excerpt: one spin (start, loop, stop), the five reel stops, a small win on the beat and
    # its coins, over the bed, in 2 seconds.
    golden_events = [
        {"time_s": 0.0, "trigger": "arcade", "emitter": "cabinet"},
        {"time_s": 0.05, "trigger": "spin", "emitter": "reels"},
        {"time_s": 0.9, "release": "spin", "emitter": "reels"},
        {"time_s": 1.0, "trigger": "reel_stop", "emitter": "reel1"},
        {"time_s": 1.12, "trigger": "reel_stop", "emitter": "reel2"},
        {"time_s": 1.24, "trigger": "reel_stop", "emitter": "reel3"},
        {"time_s": 1.3, "trigger": "win_small", "emitter": "display"},
        {"time_s": 1.55, "trigger": "coin", "emitter": "hopper"},
        {"time_s": 1.62, "trigger": "coin", "emitter": "hopper"},
        {"time_s": 1.7, "trigger": "coin", "emitter": "hopper"},
        {"time_s": 1.75, "release": "arcade", "emitter": "cabinet"},
    ]
    golden_bed = [{"time_s": 0.0, "play": "pad", "bus": "music", "voice": "bed", "loop": True}]
    write(os.path.join(ROOT, "tests", "golden", "scenes", "banks-slots.json"),
          scene("../../../content/", 2.0, golden_events, golden_bed))


if __name__ == "__main__":
    main()
