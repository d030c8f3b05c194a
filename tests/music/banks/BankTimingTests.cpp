// Banks: musical timing and multi-part banks. Quantised triggers start exactly on the beat (bar, grid)
// frame of the music clock, a fixed clock or the music engine's; transposition to the current key gives
// the pitch ratio of the interval; a spin's start, loop and stop join on their frames; a scatterer keeps
// its count, density and interval bounds.
#include "../MusicTestScene.h"
#include "BankTestUtil.h"

#include "segue/music/banks/BankClock.h"

#include <cmath>

using namespace segue;
using namespace segue::music;
using namespace segue::music::test;

namespace {

// Constant tempo: the frame of beat position k / den (an exact fraction) after `anchor`, by the rounding
// rule (the first frame at or after the exact time), in integers.
int64_t gridFrame(int64_t anchor, int64_t k, int64_t den, int rate, int bpm) {
    const int64_t num = k * 60 * int64_t(rate);
    const int64_t d = int64_t(bpm) * den;
    return anchor + (num + d - 1) / d;
}

// The first grid frame >= frame.
int64_t nextGrid(int64_t frame, int64_t anchor, int64_t stepNum, int64_t den, int rate, int bpm) {
    int64_t k =
        std::max<int64_t>(0, (frame - anchor) * bpm * den / (60 * int64_t(rate) * stepNum) - 1) * stepNum;
    while (gridFrame(anchor, k, den, rate, bpm) < frame)
        k += stepNum;
    return gridFrame(anchor, k, den, rate, bpm);
}

} // namespace

TEST_CASE("banks: quantised triggers start exactly on the beat, bar or grid frame",
          "[music][banks][timing]") {
    for (int rate : {44100, 48000, 96000}) {
        INFO("rate " << rate);
        const int bpm = 123;
        const int64_t anchor = 1000;
        BankClockDesc clock{.tempoBpm = double(bpm),
                            .beatsPerBar = 3,
                            .beatUnit = 4,
                            .gridBeats = 0.5,
                            .anchorFrame = anchor};
        BankDesc beat = oneShotBank("beat", 3, 100), bar = oneShotBank("bar", 3, 100, 10),
                 grid = oneShotBank("grid", 3, 100, 20);
        beat.quantize = BankQuantize::Beat;
        bar.quantize = BankQuantize::Bar;
        grid.quantize = BankQuantize::Grid;
        NullBankOutput output;
        auto player = makePlayer(makeSet({beat, bar, grid}, 1, {}, clock, rate), output);
        std::vector<std::pair<int, int64_t>> requests;
        SeededRandom script{uint64_t(rate)};
        int64_t frame = anchor;
        for (int i = 0; i < 3000; ++i) {
            frame += int64_t(script.below(uint32_t(rate / 2)));
            const int bank = int(script.below(3));
            // Every fifth request lands exactly on a beat frame.
            const int64_t at = (i % 5 == 0) ? nextGrid(frame, anchor, 1, 1, rate, bpm) : frame;
            requests.push_back({bank, at});
        }
        std::sort(requests.begin(), requests.end(), [](auto& x, auto& y) { return x.second < y.second; });
        for (auto& [bank, at] : requests)
            player->trigger(bank, 0, at);
        player->dispatch(frame + int64_t(rate) * 10);
        REQUIRE(player->plays().size() == requests.size());
        int onBoundary = 0;
        for (const BankPlay& p : player->plays()) {
            int64_t expected = 0;
            if (p.bank == 0) expected = nextGrid(p.requestFrame, anchor, 1, 1, rate, bpm);
            if (p.bank == 1) expected = nextGrid(p.requestFrame, anchor, 3, 1, rate, bpm);
            if (p.bank == 2) expected = nextGrid(p.requestFrame, anchor, 1, 2, rate, bpm);
            INFO("bank " << p.bank << " requested at " << p.requestFrame);
            REQUIRE(p.startFrame == expected);
            onBoundary += p.startFrame == p.requestFrame ? 1 : 0;
        }
        CHECK(onBoundary >= 300); // requests on a boundary start on it, not a beat later
    }
}

TEST_CASE("banks: quantised to the music engine's clock and transposed to its key",
          "[music][banks][timing]") {
    const int rate = 48000;
    const auto score = scoreFrom(R"({"id": "sa", "file": "a.wav"})", R"({
      "cues": [{"id": "a", "sound": "sa", "tempo_bpm": 97, "length_bars": 2, "loops": 0, "key": "D major",
                "categories": ["x"], "tail_beats": 0}],
      "initial": {"category": "x"}
    })",
                                 rate);
    auto sim = simulate(score, {"sa"}, int64_t(rate) * 60, 1, false, false);
    BankDesc jingle = oneShotBank("win", 2, 4800);
    jingle.quantize = BankQuantize::Beat;
    jingle.transpose = BankTranspose::ToKey;
    jingle.selection = SelectionMode::Sequence;
    jingle.variations[0].rootNote = 60; // C: up 2 semitones to D
    jingle.variations[1].rootNote = -1; // unpitched: never transposed
    RecordingBankOutput output;
    auto player = makePlayer(makeSet({jingle}, 1, {}, {}, rate), output);
    player->setClock(std::make_shared<MusicEngineBankClock>(*sim->engine));
    SeededRandom script(3);
    std::vector<int64_t> requests;
    for (int64_t f = 0; f < int64_t(rate) * 600; f += 1 + int64_t(script.below(uint32_t(rate))))
        requests.push_back(f);
    size_t next = 0;
    for (int64_t block = 0; block < int64_t(rate) * 601; block += 4096) {
        sim->engine->advance(block + 4096);
        while (next < requests.size() && requests[next] < block + 4096)
            player->trigger(0, 0, requests[next++]);
        player->dispatch(block + 4096);
    }
    REQUIRE(player->plays().size() == requests.size());
    const double up2 = std::exp2(2.0 / 12.0);
    const int64_t loopFrames = gridFrame(0, 8, 1, rate, 97);
    for (const BankPlay& p : player->plays()) {
        // The cue's beats, loop after loop: each loop starts on the previous one's 8th beat frame.
        const int64_t loop = p.requestFrame / loopFrames;
        const int64_t expected =
            loop * loopFrames + nextGrid(p.requestFrame - loop * loopFrames, 0, 1, 1, rate, 97);
        REQUIRE(p.startFrame == expected);
        if (p.variation == 0) {
            REQUIRE(p.pitchSemitones == 2.0);
            REQUIRE(semitonesToRatio(p.pitchSemitones) == Approx(up2).epsilon(1e-12));
            REQUIRE(p.endFrame - p.startFrame == int64_t(std::ceil(4800.0 / up2)));
        } else {
            REQUIRE(p.pitchSemitones == 0.0);
            REQUIRE(p.endFrame - p.startFrame == 4800);
        }
    }
    // The command the engine receives carries the same pitch.
    REQUIRE(output.playsMade.size() == requests.size());
    CHECK(output.playsMade[0].params.pitchSemitones == 2.0);
    CHECK(output.playsMade[1].params.pitchSemitones == 0.0);
}

TEST_CASE("banks: transposition to a key moves a root note to the nearest tonic", "[music][banks][timing]") {
    CHECK(keyTonicPitchClass("A minor") == 9);
    CHECK(keyTonicPitchClass("F# major") == 6);
    CHECK(keyTonicPitchClass("Bb") == 10);
    CHECK(keyTonicPitchClass("") == -1);
    CHECK(keyTonicPitchClass("H major") == -1);
    CHECK(keyTonicPitchClass("c min") == 0);
    CHECK(keyTonicPitchClass("  Eb   MAJOR ") == 3);
    CHECK(keyTonicPitchClass("G#m") == -1); // the mode is a word of its own
    CHECK(keyTonicPitchClass("Cx major") == -1);
    CHECK(keyTonicPitchClass("C majr") == -1);
    CHECK(keyTonicPitchClass("C major minor") == -1);
    CHECK(transposeToKeySemitones(60, "A minor") == -3); // C -> A below
    CHECK(transposeToKeySemitones(64, "F# major") == 2); // E -> F#
    CHECK(transposeToKeySemitones(69, "A minor") == 0);
    CHECK(transposeToKeySemitones(60, "F# major") == -6); // a tritone: down, as acid loops move
    CHECK(transposeToKeySemitones(60, "F major") == 5);
    CHECK(transposeToKeySemitones(60, "") == 0);
    CHECK(transposeToKeySemitones(-1, "A minor") == 0);
    // Through a fixed clock's key, on top of the bank's own pitch range.
    BankDesc bank = oneShotBank("b", 1, 48000);
    bank.transpose = BankTranspose::ToKey;
    bank.pitchSemitones = {0.5, 0.5};
    bank.variations[0].rootNote = 62; // D -> A: -5
    NullBankOutput output;
    auto player = makePlayer(makeSet({bank}, 1, {}, BankClockDesc{.key = "A minor"}), output);
    player->trigger(0, 0, 0);
    player->dispatch(1);
    REQUIRE(player->plays().size() == 1);
    CHECK(player->plays()[0].pitchSemitones == -4.5);
    CHECK(semitonesToRatio(player->plays()[0].pitchSemitones) == Approx(0.7711054127039704).epsilon(1e-12));
    CHECK(player->plays()[0].endFrame == int64_t(std::ceil(48000.0 / 0.7711054127039704 - 1e-9)));
}

TEST_CASE("banks: a spin's start, loop and stop parts join on their frames", "[music][banks][multipart]") {
    BankDesc spin;
    spin.id = "spin";
    spin.kind = BankKind::MultiPart;
    spin.parts = BankParts{.start = fakeSound(1, 1000), .loop = fakeSound(2, 480), .stop = fakeSound(3, 700)};
    spin.maxVoices = 2;
    RecordingBankOutput output;
    auto player = makePlayer(makeSet({spin}), output);
    const uint32_t reel = player->emitter("reel");
    player->trigger(0, reel, 100);
    player->trigger(0, reel, 200); // already spinning on this emitter: ignored
    player->release(0, reel, 5000);
    player->dispatch(4000);
    REQUIRE(output.playsMade.size() == 2);
    CHECK(output.playsMade[0].sound == SoundHandle{1});
    CHECK(output.playsMade[0].params.startFrame == 100);
    CHECK(output.playsMade[1].sound == SoundHandle{2});
    CHECK(output.playsMade[1].params.startFrame == 1100); // the start part's end
    CHECK(output.playsMade[1].params.loop == LoopMode::Loop);
    CHECK(player->activeVoices(0, 3999) == 1);
    CHECK_FALSE(player->idle());
    player->dispatch(6000);
    // The release at 5000 waits for the loop's next wrap: 1100 + 9 x 480 = 5420.
    REQUIRE(output.playsMade.size() == 3);
    CHECK(output.playsMade[2].sound == SoundHandle{3});
    CHECK(output.playsMade[2].params.startFrame == 5420);
    CHECK(output.playsMade[2].params.loop == LoopMode::Once);
    REQUIRE(output.stops.size() == 1);
    CHECK(output.stops[0].voice == output.playsMade[1].voice);
    CHECK(output.stops[0].frame == 5420);
    CHECK(output.stops[0].fade.frames == 0); // cut on the wrap: seamless, no fade
    // The spin holds its voice until the stop part ends: 5420 + 700.
    CHECK(player->activeVoices(0, 6119) == 1);
    CHECK(player->activeVoices(0, 6120) == 0);
    player->dispatch(10000);
    std::vector<std::pair<int64_t, int64_t>> parts;
    for (const auto& p : player->plays())
        parts.push_back({p.startFrame, p.endFrame});
    CHECK(parts == std::vector<std::pair<int64_t, int64_t>>{{100, 1100}, {1100, 5420}, {5420, 6120}});
    CHECK(player->stats(0).ignored == 1);
    CHECK(player->stats(0).plays == 1);
    CHECK(player->idle());
    // A release exactly on a wrap stops on that wrap.
    player->trigger(0, reel, 20000); // start 20000..21000, loop from 21000
    player->release(0, reel, 21000 + 3 * 480);
    player->dispatch(30000);
    REQUIRE(output.playsMade.size() == 6);
    CHECK(output.playsMade[5].params.startFrame == 21000 + 3 * 480);
    // Two reels spin at once; a third is over the bank's limit and takes the oldest.
    const uint32_t r2 = player->emitter("r2"), r3 = player->emitter("r3");
    player->trigger(0, reel, 40000);
    player->trigger(0, r2, 40010);
    player->trigger(0, r3, 40020);
    player->dispatch(40030);
    CHECK(player->activeVoices(0, 40025) == 2);
    CHECK(player->stats(0).stolen == 1);
}

TEST_CASE("banks: a scatterer keeps its count, density and interval bounds", "[music][banks][scatter]") {
    const int64_t minInterval = 1000, maxInterval = 3000;
    for (double density : {1.0, 0.5, 0.2}) {
        INFO("density " << density);
        BankDesc birds = oneShotBank("birds", 4, 500);
        birds.kind = BankKind::Scatter;
        birds.scatter = ScatterDesc{.minIntervalFrames = minInterval,
                                    .maxIntervalFrames = maxInterval,
                                    .density = density,
                                    .count = 2000};
        NullBankOutput output;
        auto player = makePlayer(makeSet({birds}, 21), output);
        player->trigger(0, 0, 5000);
        player->dispatch(int64_t(1) << 40);
        const auto& plays = player->plays();
        REQUIRE(plays.size() == 2000); // the count, exactly
        CHECK(player->idle());
        if (density == 1.0) CHECK(plays.front().startFrame == 5000); // the first spawn on the trigger
        CHECK(plays.front().startFrame >= 5000);
        int64_t shortest = INT64_MAX, longest = 0, sum = 0;
        for (size_t i = 1; i < plays.size(); ++i) {
            const int64_t gap = plays[i].startFrame - plays[i - 1].startFrame;
            shortest = std::min(shortest, gap), longest = std::max(longest, gap);
            sum += gap;
        }
        const double mean = double(sum) / double(plays.size() - 1);
        CHECK(shortest >= minInterval);
        if (density == 1.0) {
            CHECK(longest <= maxInterval);
            CHECK(longest >= maxInterval - 20); // the whole range is used
            CHECK(shortest <= minInterval + 20);
        }
        // Each interval spawns with probability `density`: the mean gap is the mean interval / density.
        CHECK(mean == Approx(2000.0 / density).epsilon(0.08));
        CHECK(immediateRepeats(pickedVariations(*player, 0)) == 0);
    }
    // Until released (count 0): no spawn after the release.
    BankDesc rain = oneShotBank("rain", 3, 100);
    rain.kind = BankKind::Scatter;
    rain.scatter =
        ScatterDesc{.minIntervalFrames = 100, .maxIntervalFrames = 200, .density = 1.0, .count = 0};
    NullBankOutput output;
    auto player = makePlayer(makeSet({rain}), output);
    player->trigger(0, 0, 0);
    player->release(0, 0, 100000);
    player->dispatch(200000);
    REQUIRE(player->plays().size() > 100000 / 200);
    CHECK(player->plays().size() <= 100000 / 100 + 1);
    CHECK(player->plays().back().startFrame < 100000);
    CHECK(player->idle());
}
