// Transitions after hours of looping, with the engine advanced in blocks of random size from 1 to 4096
// frames the whole way: every transition lands on the bar line the tempo map predicts (0 frames of
// error), at 44.1, 48 and 96 kHz, for requests at random frames and exactly on bar lines.
#include "MusicTestScene.h"

#include <random>

using namespace segue;
using namespace segue::music;
using namespace segue::music::test;

namespace {

// Constant tempo: the frame of beat k of an instance anchored at `anchor`, by the rounding rule.
int64_t beatAt(int64_t anchor, int64_t k, int rate, int bpm) {
    return anchor + (k * 60 * int64_t(rate) + bpm - 1) / bpm;
}

// The next bar line (4/4) at or after `frame`, clamped to the exit marker (2 bars).
int64_t nextBar(int64_t anchor, int64_t frame, int rate, int bpm) {
    for (int64_t k = 0; k <= 8; k += 4)
        if (beatAt(anchor, k, rate, bpm) >= frame) return beatAt(anchor, k, rate, bpm);
    return beatAt(anchor, 8, rate, bpm);
}

} // namespace

TEST_CASE("transitions after an hour of looping land on the predicted bar line at any block size",
          "[music][timing]") {
    const char* sounds = R"({"id": "sa", "file": "a.wav"}, {"id": "sb", "file": "b.wav"})";
    const char* music = R"({
      "cues": [
        {"id": "a", "sound": "sa", "tempo_bpm": 123, "length_bars": 2, "loops": 0, "categories": ["x"], "tail_beats": 0},
        {"id": "b", "sound": "sb", "tempo_bpm": 97, "length_bars": 2, "loops": 0, "categories": ["y"], "tail_beats": 0}
      ],
      "transitions": [{"from": "*", "to": "*", "exit": "next_bar"}],
      "initial": {"category": "x"}
    })";
    for (int rate : {44100, 48000, 96000}) {
        INFO("rate " << rate);
        const auto score = scoreFrom(sounds, music, rate);
        auto sim = simulate(score, {"sa", "sb"}, int64_t(rate) * 60, 1, false, false);
        std::mt19937_64 gen{uint64_t(rate)};
        auto block = [&] { return int64_t(gen() % 4096) + 1; };
        std::map<std::string, int64_t> anchors;
        int64_t frame = 0;
        auto advanceTo = [&](int64_t until, std::vector<MusicEvent>* keep) {
            while (frame < until) {
                frame = std::min(until, frame + block());
                sim->engine->advance(frame);
                for (auto& e : sim->engine->takeEvents()) {
                    if (e.type == MusicEventType::CueStart) anchors[e.cue] = e.frame;
                    if (keep) keep->push_back(e);
                }
            }
        };
        // An hour of cue a looping, in random blocks.
        advanceTo(int64_t(rate) * 3600, nullptr);
        REQUIRE(sim->engine->currentCue() == "a");
        const int64_t loopA = beatAt(0, 8, rate, 123);
        CHECK(anchors.at("a") % loopA == 0); // loop k starts on k x (the first loop's length): no drift
        int checked = 0, onBoundary = 0;
        for (int i = 0; i < 40; ++i) {
            const std::string from = sim->engine->currentCue();
            const int bpm = from == "a" ? 123 : 97;
            int64_t request = frame + 1 + int64_t(gen() % uint64_t(rate * 3));
            if (i % 2 == 0) { // exactly on a bar line of the instance playing then
                const int64_t anchor = anchors.at(from);
                request = nextBar(anchor, request, rate, bpm);
                ++onBoundary;
            }
            sim->engine->setCategory(from == "a" ? "y" : "x", request);
            std::vector<MusicEvent> events;
            advanceTo(request + int64_t(rate) * 6, &events);
            bool seen = false;
            for (const auto& e : events) {
                if (e.type != MusicEventType::TransitionScheduled) continue;
                // The instance of `from` that was playing at the request: the last start at or before it.
                int64_t anchor = -1;
                for (const auto& s : events)
                    if (s.type == MusicEventType::CueStart && s.cue == e.from && s.frame <= e.requestFrame)
                        anchor = s.frame;
                if (anchor < 0) anchor = anchors.count(e.from) ? anchors.at(e.from) : 0;
                // Loops are whole instances: walk to the one that holds the request.
                const int64_t loop = beatAt(0, 8, rate, e.from == "a" ? 123 : 97);
                while (anchor + loop <= e.requestFrame)
                    anchor += loop;
                INFO("transition " << e.from << " -> " << e.cue << " requested at " << e.requestFrame);
                CHECK(e.requestFrame == request);
                CHECK(e.frame == nextBar(anchor, e.requestFrame, rate, e.from == "a" ? 123 : 97));
                if (i % 2 == 0) CHECK(e.frame == request); // on a bar line: that bar line
                seen = true;
                ++checked;
            }
            CHECK(seen);
        }
        CHECK(checked == 40);
        CHECK(onBoundary == 20);
    }
}
