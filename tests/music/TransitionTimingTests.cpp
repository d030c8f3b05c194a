// Transitions land on the frame the tempo map predicts (0 frames of error), at 44.1, 48 and 96 kHz, for
// any way the caller splits time into blocks (1 .. 4096 frames), for requests exactly on a boundary and
// after hours of looping.
#include "MusicTestScene.h"

#include <random>

using namespace segue;
using namespace segue::music;
using namespace segue::music::test;

namespace {

// Constant tempo: the frame of beat k of a cue that entered at `anchor`, by the rounding rule, in integers.
int64_t beatFrame(int64_t anchor, int64_t k, int rate, int bpm) {
    const int64_t num = k * 60 * int64_t(rate);
    return anchor + (num >= 0 ? (num + bpm - 1) / bpm : -((-num) / bpm));
}

const char* kSounds =
    R"({"id": "sa", "file": "a.wav"}, {"id": "sb", "file": "b.wav"}, {"id": "sc", "file": "c.wav"})";

// a: 123 bpm 4/4, 2 bars. b: 97 bpm 7/8, 2 bars, a 1-beat pickup. c: 100 -> 140 bpm ramp over 8 beats, 4
// bars.
const char* kMusic = R"({
  "cues": [
    {"id": "a", "sound": "sa", "tempo_bpm": 123, "length_bars": 2, "categories": ["x"], "tail_beats": 0},
    {"id": "b", "sound": "sb", "tempo_bpm": 97, "meter": "7/8", "pickup_beats": 1, "length_bars": 2, "categories": ["y"], "tail_beats": 0},
    {"id": "c", "sound": "sc", "tempo": [{"beat": 0, "bpm": 100, "ramp_to_bpm": 140, "ramp_beats": 8}], "length_bars": 4,
     "grid_beats": 2, "categories": ["z"], "tail_beats": 0}
  ],
  "transitions": [
    {"from": "*", "to": "*", "exit": "next_bar"},
    {"from": "category:y", "to": "category:z", "exit": "next_beat"},
    {"from": "c", "to": "*", "exit": "next_grid"}
  ],
  "initial": {"category": "x"},
  "script": [
    {"time_s": 3.1, "category": "y"}, {"time_s": 7.77, "category": "z"}, {"time_s": 13.3, "category": "x"},
    {"time_s": 15.0, "category": "y"}, {"time_s": 19.0, "category": "x"}
  ]
})";

struct Run {
    std::vector<RecordingMusicOutput::Command> commands;
    std::vector<MusicEvent> events;
};

Run runScore(std::shared_ptr<const Score> score, int64_t total, const std::vector<int>& blocks) {
    auto sim = simulate(score, {"sa", "sb", "sc"}, int64_t(score->sampleRate) * 60);
    Run run;
    int64_t frame = 0;
    for (size_t i = 0; frame < total; ++i) {
        frame += blocks[i % blocks.size()];
        sim->engine->advance(frame);
        for (auto& e : sim->engine->takeEvents())
            run.events.push_back(e);
    }
    run.commands = sim->output.commands;
    return run;
}

// The frame where a cue's instance that started at `anchor` would take a "next X" sync at or after `from`.
int64_t expectedSync(const std::string& from, int64_t anchor, int64_t earliest, int rate) {
    if (from == "a") { // next bar of 4 beats at 123 bpm, clamped to the exit (2 bars)
        int64_t bar = 0;
        while (beatFrame(anchor, bar * 4, rate, 123) < earliest)
            ++bar;
        return std::min(beatFrame(anchor, bar * 4, rate, 123), beatFrame(anchor, 8, rate, 123));
    }
    if (from == "b") { // towards z: next beat; towards others: next bar of 7 beats; exit at 14 beats
        return -1;     // resolved by the caller (depends on the destination)
    }
    // c: next grid line (2 beats) of the ramp, with an independent closed form: beat b lasts
    // t(b) = 120 b / (100 + sqrt(100^2 + 240 a b)) s with a = 40 / (2 * 4 s) during the 8-beat ramp.
    auto seconds = [](long double b) -> long double {
        if (b <= 8) return 120.0L * b / (100.0L + std::sqrt(10000.0L + 240.0L * 5.0L * b));
        return 4.0L + (b - 8) * 60.0L / 140.0L;
    };
    for (int k = 0;; k += 2) {
        const int64_t f = anchor + int64_t(std::ceil(seconds(k) * rate - 1e-6L));
        if (f >= earliest) return std::min(f, anchor + int64_t(std::ceil(seconds(16) * rate - 1e-6L)));
    }
}

void checkRun(const Run& run, int rate) {
    std::map<std::string, int64_t> anchors; // cue -> frame of its current instance's entry
    int transitions = 0;
    for (const MusicEvent& e : run.events) {
        if (e.type == MusicEventType::CueStart) anchors[e.cue] = e.frame;
        if (e.type != MusicEventType::TransitionScheduled) continue;
        ++transitions;
        const int64_t anchor = anchors.at(e.from);
        const int64_t lead =
            e.cue == "b" ? (60 * int64_t(rate) + 96) / 97 : 0; // b's pickup: ceil(60 rate / 97)
        const int64_t earliest = e.requestFrame + lead;
        int64_t expected;
        if (e.from == "b") {
            int64_t k = 0;
            const int step = e.cue == "c" ? 1 : 7;
            while (beatFrame(anchor, k, rate, 97) < earliest)
                k += step;
            expected = std::min(beatFrame(anchor, k, rate, 97), beatFrame(anchor, 14, rate, 97));
        } else {
            expected = expectedSync(e.from, anchor, earliest, rate);
        }
        INFO("transition " << e.from << " -> " << e.cue << " requested at " << e.requestFrame);
        REQUIRE(e.frame == expected);
    }
    CHECK(transitions == 5); // the five script changes (the initial start is not a transition)
    // Every cue start has a voice whose entry marker sounds exactly at the start frame. The pickup rule:
    // b's file plays from its first sample (offset 0), ceil(60 rate / 97) frames (its entry marker by the
    // rounding rule at the source rate) before the start.
    for (const MusicEvent& e : run.events) {
        if (e.type != MusicEventType::CueStart) continue;
        const int64_t pickup = e.cue == "b" ? (60 * int64_t(rate) + 96) / 97 : 0;
        bool found = false;
        for (const auto& c : run.commands)
            if (c.kind == RecordingMusicOutput::Kind::Play && c.frame == e.frame - pickup && c.frames == 0)
                found = true;
        INFO(e.cue << " at " << e.frame);
        CHECK(found);
    }
}

} // namespace

TEST_CASE("transitions land on the predicted frame at any rate and block size", "[music][timing]") {
    for (int rate : {44100, 48000, 96000}) {
        const auto score = scoreFrom(kSounds, kMusic, rate);
        const int64_t total = int64_t(rate) * 24;
        const Run reference = runScore(score, total, {4096});
        INFO("rate " << rate);
        checkRun(reference, rate);
        std::mt19937 gen{uint32_t(rate)};
        std::vector<int> random(257);
        for (int& b : random)
            b = int(gen() % 4096) + 1;
        for (const auto& blocks :
             std::vector<std::vector<int>>{{1}, {2, 3}, {7}, {64}, {127}, {512}, {1000}, random}) {
            if (blocks == std::vector<int>{1} && rate != 48000)
                continue; // one frame at a time: once is enough
            const Run run = runScore(score, total, blocks);
            INFO("blocks " << blocks.front());
            REQUIRE(run.commands.size() == reference.commands.size());
            for (size_t i = 0; i < run.commands.size(); ++i) {
                REQUIRE(run.commands[i].frame == reference.commands[i].frame);
                REQUIRE(run.commands[i].frames == reference.commands[i].frames);
                REQUIRE(run.commands[i].voice == reference.commands[i].voice);
            }
            REQUIRE(run.events.size() == reference.events.size());
            for (size_t i = 0; i < run.events.size(); ++i)
                REQUIRE(run.events[i].frame == reference.events[i].frame);
        }
    }
}

TEST_CASE("a request exactly on a bar line transitions on that bar line, and hours of looping do not drift",
          "[music][timing]") {
    const char* music = R"({
      "cues": [
        {"id": "a", "sound": "sa", "tempo_bpm": 123, "length_bars": 2, "loops": 0, "categories": ["x"], "tail_beats": 0},
        {"id": "b", "sound": "sb", "tempo_bpm": 97, "length_bars": 2, "categories": ["y"], "tail_beats": 0}
      ],
      "transitions": [{"from": "*", "to": "*", "exit": "next_bar"}],
      "initial": {"category": "x"}
    })";
    for (int rate : {44100, 48000, 96000}) {
        INFO("rate " << rate);
        const auto score = scoreFrom(kSounds, music, rate);
        auto sim = simulate(score, {"sa", "sb", "sc"}, int64_t(rate) * 60, 1, false, false);
        const int64_t hours = int64_t(rate) * 3600 * 3;
        sim->engine->advance(hours);
        const MusicClock* clock = sim->engine->currentClock();
        REQUIRE(clock != nullptr);
        // Every loop of cue a anchors at the frame of beat 8 of the previous one, by the rule, in integers.
        const int64_t loopFrames = beatFrame(0, 8, rate, 123);
        CHECK(clock->anchorFrame() % loopFrames == 0);
        CHECK(clock->anchorFrame() > hours - loopFrames);
        const int64_t anchor =
            clock->anchorFrame() + loopFrames; // the next loop (already queued) or this one
        const int64_t bar1 = beatFrame(anchor, 4, rate, 123);
        // Exactly on a bar line of the next loop: it leaves on that bar line.
        sim->engine->setCategory("y", bar1);
        sim->engine->advance(bar1 + 1);
        bool seen = false;
        for (const auto& e : sim->engine->takeEvents())
            if (e.type == MusicEventType::TransitionScheduled) {
                CHECK(e.requestFrame == bar1);
                CHECK(e.frame == bar1);
                seen = true;
            }
        CHECK(seen);
        CHECK(sim->engine->currentCue() == "b");
        // One frame after a bar line: the next bar line.
        const int64_t bAnchor = sim->engine->currentClock()->anchorFrame();
        CHECK(bAnchor == bar1);
        sim->engine->setCategory("x", bAnchor + 1);
        sim->engine->advance(bAnchor + rate * 20);
        int count = 0;
        for (const auto& e : sim->engine->takeEvents())
            if (e.type == MusicEventType::TransitionScheduled) {
                CHECK(e.frame == beatFrame(bAnchor, 4, rate, 97));
                ++count;
            }
        CHECK(count == 1);
    }
}
