// Stingers (music/src/engine/Stingers.cpp): triggers made while a play of the same stinger is pending,
// with and without a cooldown. 18 triggers 0.7 s apart over a 117 bpm 4/4 cue at 44.1 kHz; the stinger
// cue has a 1.5-beat pickup (P = 33924 frames, the pickup rule), so a trigger less than P before a
// pending play's sync point reaches the next sync point and plays as well, and every other trigger
// before that sync point lands on it and is taken by the pending play (reason "pending").
#include "../MusicTestScene.h"

#include <algorithm>
#include <cmath>

using namespace segue;
using namespace segue::music;
using namespace segue::music::test;

namespace {

constexpr int kRate = 44100;
constexpr int64_t kPickup = 33924; // ceil(1.5 * 60 * 44100 / 117 - 1e-6)

// Beat b of the bed (117 bpm, anchored at frame 0) by the rounding rule.
int64_t bedBeat(double b) {
    return int64_t(std::ceil(b * 60.0 * kRate / 117.0 - 1e-6));
}

const char* kSounds = R"({"id": "sb", "file": "bed.wav"}, {"id": "ss", "file": "sting.wav"})";

std::string music() {
    return R"({
      "cues": [
        {"id": "bed", "sound": "sb", "tempo_bpm": 117, "length_bars": 8, "loops": 0, "tail_beats": 0,
         "categories": ["x"], "markers": [{"name": "m1", "beat": 3}, {"name": "m2", "beat": 10},
         {"name": "m3", "beat": 17.5}, {"name": "m4", "beat": 22}, {"name": "m5", "beat": 29}]},
        {"id": "sting", "sound": "ss", "tempo_bpm": 117, "pickup_beats": 1.5, "length_beats": 2}
      ],
      "stingers": [{"id": "bar", "cue": "sting", "sync": "next_bar"},
                   {"id": "mark", "cue": "sting", "sync": "next_marker"},
                   {"id": "cool", "cue": "sting", "sync": "next_bar", "cooldown_s": 3}],
      "initial": {"category": "x"}
    })";
}

std::vector<int64_t> triggerFrames() {
    std::vector<int64_t> frames;
    for (int i = 0; i < 18; ++i)
        frames.push_back(std::llround((0.25 + 0.7 * i) * kRate));
    return frames;
}

struct Outcome {
    std::vector<int> accepted;       // trigger indices
    std::vector<int64_t> syncFrames; // StingerScheduled frames, in order
    std::vector<int64_t> played;     // StingerPlayed frames
    std::vector<int64_t> plays;      // the sting sound's Play commands: start frames (offset 0 checked)
    int pending = 0, cooldown = 0, otherReason = 0;
    int64_t statsPlayed = 0, statsRejected = 0;
};

Outcome run(const std::string& stinger) {
    const auto score = scoreFrom(kSounds, music(), kRate);
    auto sim = simulate(score, {"sb", "ss"}, int64_t(kRate) * 60);
    Outcome out;
    const std::vector<int64_t> triggers = triggerFrames();
    for (int64_t at : triggers) // game actions at their frames, all sent ahead
        sim->engine->triggerStinger(stinger, at);
    sim->engine->advance(bedBeat(32)); // the bed's exit marker: every sync point is before it
    for (const MusicEvent& e : sim->engine->takeEvents()) {
        const auto trigger = std::find(triggers.begin(), triggers.end(), e.requestFrame);
        if (e.type == MusicEventType::StingerScheduled) {
            REQUIRE(trigger != triggers.end());
            out.accepted.push_back(int(trigger - triggers.begin()));
            out.syncFrames.push_back(e.frame);
        }
        if (e.type == MusicEventType::StingerRejected) {
            CHECK(trigger != triggers.end());
            CHECK(e.frame == e.requestFrame); // reported at the trigger
            if (e.name == kStingerPending)
                ++out.pending;
            else if (e.name == kStingerCooldown)
                ++out.cooldown;
            else
                ++out.otherReason;
        }
        if (e.type == MusicEventType::StingerPlayed) out.played.push_back(e.frame);
    }
    for (const auto& c : sim->output.commands)
        if (c.kind == RecordingMusicOutput::Kind::Play && c.sound.id == 2) {
            CHECK(c.frames == 0); // the whole pickup, from the file's first sample
            out.plays.push_back(c.frame);
        }
    out.statsPlayed = sim->engine->stats().stingersPlayed;
    out.statsRejected = sim->engine->stats().stingersRejected;
    return out;
}

// The documented rule, computed independently: the sync point is the first bar line (or marker) at or
// after trigger + P; a trigger whose sync point is that of a pending play is taken by it; else a sync
// point closer than the cooldown to the previous accepted one is rejected.
std::vector<int64_t> expectedSyncs(bool markers, int64_t cooldownFrames) {
    const std::vector<double> markerBeats = {3, 10, 17.5, 22, 29};
    std::vector<int64_t> accepted;
    for (int64_t at : triggerFrames()) {
        int64_t sync = -1;
        if (markers) {
            for (double b : markerBeats)
                if (sync < 0 && bedBeat(b) >= at + kPickup) sync = bedBeat(b);
        } else {
            for (int k = 0; sync < 0; ++k)
                if (bedBeat(4.0 * k) >= at + kPickup) sync = bedBeat(4.0 * k);
        }
        bool taken = false;
        for (int64_t s : accepted)
            taken = taken || (s == sync && s >= at);
        if (taken) continue;
        if (!accepted.empty() && std::llabs(sync - accepted.back()) < cooldownFrames) continue;
        accepted.push_back(sync);
    }
    return accepted;
}

void checkConsistent(const Outcome& o) {
    CHECK(o.otherReason == 0);
    CHECK(o.played == o.syncFrames); // each accepted play is played at its sync point, in order
    REQUIRE(o.plays.size() == o.syncFrames.size());
    for (size_t i = 0; i < o.plays.size(); ++i)
        CHECK(o.plays[i] == o.syncFrames[i] - kPickup);
    CHECK(o.statsPlayed == int64_t(o.syncFrames.size()));
    CHECK(o.statsRejected == o.pending + o.cooldown);
}

} // namespace

TEST_CASE("stingers: with cooldown 0 on next_bar, triggers before a pending play still play on a later bar",
          "[music][stinger]") {
    const Outcome o = run("bar");
    checkConsistent(o);
    // Bar lines 90462, 180924, ... (4 beats = 90461.54 frames). The old policy (a pending play blocks
    // every trigger before its sync point) accepted triggers 0, 3, 6, 9, 12, 15: 6 of 18.
    CHECK(o.accepted == std::vector<int>{0, 2, 5, 8, 11, 14, 17});
    CHECK(o.syncFrames == std::vector<int64_t>{90462, 180924, 271385, 361847, 452308, 542770, 633231});
    CHECK(o.syncFrames == expectedSyncs(false, 0));
    CHECK(o.pending == 11);
    CHECK(o.cooldown == 0);
}

TEST_CASE("stingers: with cooldown 0 on next_marker, one play per marker and the rest taken by it",
          "[music][stinger]") {
    const Outcome o = run("mark");
    checkConsistent(o);
    // The old policy accepted triggers 0, 2, 7, 13, 16; trigger 1 (41895 + P after marker m1 at 67847)
    // was rejected although it lands on m2.
    CHECK(o.accepted == std::vector<int>{0, 1, 6, 12, 15});
    CHECK(o.syncFrames == std::vector<int64_t>{67847, 226154, 395770, 497539, 655847});
    CHECK(o.syncFrames == expectedSyncs(true, 0));
    CHECK(o.pending == 13);
    CHECK(o.cooldown == 0);
}

TEST_CASE("stingers: a cooldown separates the sync points of two plays", "[music][stinger]") {
    const Outcome o = run("cool");
    checkConsistent(o);
    // 3 s = 132300 frames: every other bar line (90462 apart) is too close to the previous play.
    CHECK(o.syncFrames == std::vector<int64_t>{90462, 271385, 452308, 633231});
    CHECK(o.syncFrames == expectedSyncs(false, 132300));
    CHECK(o.pending == 5);
    CHECK(o.cooldown == 9);
}
