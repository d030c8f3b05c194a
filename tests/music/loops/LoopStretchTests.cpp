// [loops] offline stretching: exact lengths, pitch accuracy, passthrough, cache, one-shots, seams, and the
// Rubber Band 3.1.2 bugs the wrapper works around.
#include "LoopTestUtil.h"
#include "TestSupport.h"

#include "dsp/SignalAnalysis.h"
#include "loops/RubberBandOffline.h" // music/src (private)

#include "segue/core/Engine.h"
#include "segue/music/loops/LoopStretch.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <random>

using namespace segue;
using namespace segue::music;
using namespace segue::test::loops;

TEST_CASE("repetition lengths never drift: their sum is round(N x L)", "[loops]") {
    std::mt19937_64 rng(6);
    std::uniform_real_distribution<double> bpm(kMinLoopBpm, kMaxLoopBpm);
    std::uniform_int_distribution<int> beats(1, 64);
    for (int i = 0; i < 1000; ++i) {
        const double exact = exactLoopFrames(beats(rng), bpm(rng), 48000);
        int64_t sum = 0;
        for (int64_t k = 0; k < 200; ++k) {
            const int64_t frames = repetitionFrames(exact, k);
            REQUIRE(std::abs(double(frames) - exact) < 1.0); // floor or ceil of L
            sum += frames;
        }
        REQUIRE(sum == std::llround(200.0 * exact));
        REQUIRE(repetitionStartFrame(exact, 200) == sum);
    }
}

TEST_CASE("Rubber Band output length is round(frames x ratio) for 1000 random (beats, tempo) pairs",
          "[loops]") {
    // Short inputs at 8 kHz: a loop of 1..4 beats at a random source tempo, stretched to a random target
    // tempo. The seamless render cuts at exactly these lengths, so every frame must be produced.
    std::mt19937_64 rng(1000);
    std::uniform_real_distribution<double> bpm(60.0, 240.0);
    std::uniform_int_distribution<int> beats(1, 4);
    const int rate = 8000;
    int checked = 0;
    for (int i = 0; i < 1000; ++i) {
        const int b = beats(rng);
        const double sourceBpm = bpm(rng), targetBpm = bpm(rng);
        const int64_t inputFrames = std::llround(exactLoopFrames(b, sourceBpm, rate)); // 1..4 beats
        const int64_t outputFrames = std::llround(exactLoopFrames(b, targetBpm, rate));
        std::vector<float> x(static_cast<size_t>(inputFrames));
        for (int64_t n = 0; n < inputFrames; ++n)
            x[size_t(n)] = float(0.3 * std::sin(0.05 * double(n)));
        const double ratio = double(outputFrames) / double(inputFrames);
        const auto y = detail::stretchOffline(x.data(), inputFrames, 1, rate,
                                              {.timeRatio = ratio, .quality = StretchQuality::Fast});
        INFO("beats " << b << " source " << sourceBpm << " target " << targetBpm);
        REQUIRE(int64_t(y.size()) == outputFrames);
        ++checked;
    }
    CHECK(checked == 1000);
}

TEST_CASE("prepareLoop renders exactly round(L) frames, for every quality", "[loops]") {
    const int rate = 22050;
    LoopSource source = makeLoopSource(tonalLoop(rate, 44100), loopMetadata(rate, 44100, 4, 57));
    LoopCache cache;
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> bpm(70.0, 180.0);
    for (StretchQuality quality : {StretchQuality::Fast, StretchQuality::Finer, StretchQuality::Short}) {
        for (int i = 0; i < 3; ++i) {
            const double target = bpm(rng);
            auto loop = prepareLoop(source, target, Transpose::bySemitones(i - 1.0), quality, cache);
            REQUIRE(loop.ok());
            const double exact = 4.0 * 60.0 * rate / target;
            CHECK((*loop)->frames == std::llround(exact));
            CHECK(int64_t((*loop)->audio->size()) == (*loop)->frames);
            CHECK((*loop)->exactFrames == Approx(exact).epsilon(1e-12));
            // No silent frames at the end: the stretcher produced everything the cut needs.
            const auto& a = *(*loop)->audio;
            double tail = 0.0;
            for (size_t n = a.size() - 256; n < a.size(); ++n)
                tail = std::max(tail, double(std::abs(a[n])));
            CHECK(tail > 0.1);
        }
    }
}

namespace {

// Pitch of a prepared sine loop, in cents against `expectedHz`.
double centsError(const std::vector<float>& x, int rate, double expectedHz) {
    const int64_t skip = int64_t(x.size()) / 8;
    const int64_t frames = int64_t(x.size()) - 2 * skip;
    const double cyclesPerFrame = dsp::estimateFrequency(x.data() + skip, frames, expectedHz / rate, 2048);
    return 1200.0 * std::log2(cyclesPerFrame * rate / expectedHz);
}

} // namespace

TEST_CASE("a shifted sine lands within 1 cent of its target with R3", "[loops]") {
    const int rate = 22050, frames = 44100;
    LoopMetadata m = loopMetadata(rate, frames, 4, 57);
    LoopSource source = makeLoopSource(segue::test::sine(441.0, rate, frames, 1, 0.5), m);
    LoopCache cache;
    for (StretchQuality quality : {StretchQuality::Finer, StretchQuality::Short}) {
        for (double semitones : {3.0, -5.0, 7.0}) {
            auto loop = prepareLoop(source, 104.0, Transpose::bySemitones(semitones), quality, cache);
            REQUIRE(loop.ok());
            const double expected = 441.0 * std::exp2(semitones / 12.0);
            const double cents = centsError(*(*loop)->audio, rate, expected);
            INFO(toString(quality) << " " << semitones << " st: " << cents << " cents");
            CHECK(std::abs(cents) < 1.0);
        }
    }
    // To a key: A (57) -> C (60) is +3 semitones.
    auto toC = prepareLoop(source, 120.0, Transpose::toKey(60), StretchQuality::Finer, cache);
    REQUIRE(toC.ok());
    CHECK((*toC)->semitones == 3.0);
    CHECK(*(*toC)->rootNote == 60);
    CHECK(std::abs(centsError(*(*toC)->audio, rate, 441.0 * std::exp2(0.25))) < 1.0);
}

TEST_CASE("a loop at its native tempo and key passes through bit-exact, unprocessed", "[loops]") {
    const int rate = 22050, frames = 44100;
    LoopSource source = makeLoopSource(tonalLoop(rate, frames), loopMetadata(rate, frames, 4, 57));
    LoopCache cache;
    const int64_t before = loopStretchCount();
    for (const Transpose& t : {Transpose::none(), Transpose::toKey(57 + 12), Transpose::bySemitones(0.0)}) {
        auto loop = prepareLoop(source, 120.0, t, StretchQuality::Finer, cache);
        REQUIRE(loop.ok());
        CHECK((*loop)->passthrough);
        REQUIRE((*loop)->audio->size() == source.audio->size());
        CHECK(std::memcmp((*loop)->audio->data(), source.audio->data(),
                          source.audio->size() * sizeof(float)) == 0);
    }
    CHECK(loopStretchCount() == before);
    CHECK(cache.stats().misses == 0);
}

TEST_CASE("one-shots are neither stretched nor transposed, unpitched loops are not transposed", "[loops]") {
    const int rate = 22050, frames = 30000;
    LoopMetadata m = loopMetadata(rate, frames, 4, 57);
    m.kind = LoopKind::OneShot;
    LoopSource shot = makeLoopSource(tonalLoop(rate, frames), m);
    LoopCache cache;
    const int64_t before = loopStretchCount();
    auto prepared = prepareLoop(shot, 90.0, Transpose::bySemitones(5.0), StretchQuality::Fast, cache);
    REQUIRE(prepared.ok());
    CHECK((*prepared)->passthrough);
    CHECK((*prepared)->kind == LoopKind::OneShot);
    CHECK((*prepared)->frames == frames);
    CHECK((*prepared)->semitones == 0.0);
    CHECK(loopStretchCount() == before);

    LoopSource drums = makeLoopSource(tonalLoop(rate, 44100), loopMetadata(rate, 44100, 4, std::nullopt));
    CHECK(transposeSemitones(drums.metadata, Transpose::toKey(62)) == 0.0);
    CHECK(transposeSemitones(drums.metadata, Transpose::bySemitones(3.0)) == 0.0);
    auto same = prepareLoop(drums, 120.0, Transpose::toKey(62), StretchQuality::Fast, cache);
    REQUIRE(same.ok());
    CHECK((*same)->passthrough);
    CHECK(loopStretchCount() == before);
}

TEST_CASE("a cache hit does no stretching, in memory and on disk", "[loops]") {
    const int rate = 22050, frames = 44100;
    LoopSource source = makeLoopSource(tonalLoop(rate, frames), loopMetadata(rate, frames, 4, 57));
    const std::string dir = segue::test::makeTempDir("loops-cache");
    LoopCache cache(dir);
    const int64_t start = loopStretchCount();
    auto first = prepareLoop(source, 100.0, Transpose::bySemitones(2.0), StretchQuality::Short, cache);
    REQUIRE(first.ok());
    CHECK(loopStretchCount() == start + 1);
    CHECK_FALSE((*first)->fromCache);
    // The same request, and a tempo that gives the same integer length, hit.
    auto second = prepareLoop(source, 100.0, Transpose::bySemitones(2.0), StretchQuality::Short, cache);
    auto third = prepareLoop(source, 100.0 + 1e-9, Transpose::bySemitones(2.0), StretchQuality::Short, cache);
    REQUIRE(second.ok());
    REQUIRE(third.ok());
    CHECK((*second)->fromCache);
    CHECK((*second)->audio == (*first)->audio);
    CHECK((*third)->audio == (*first)->audio);
    CHECK(loopStretchCount() == start + 1);
    CHECK(cache.stats().memoryHits == 2);
    CHECK(cache.stats().diskWrites == 1);
    // Another quality or key is another entry.
    auto other = prepareLoop(source, 100.0, Transpose::bySemitones(2.0), StretchQuality::Fast, cache);
    REQUIRE(other.ok());
    CHECK(loopStretchCount() == start + 2);

    // A new process (new cache object, same folder) reads the disk entry: identical audio, no stretch.
    LoopCache reopened(dir);
    auto fromDisk = prepareLoop(source, 100.0, Transpose::bySemitones(2.0), StretchQuality::Short, reopened);
    REQUIRE(fromDisk.ok());
    CHECK(loopStretchCount() == start + 2);
    CHECK(reopened.stats().diskHits == 1);
    REQUIRE((*fromDisk)->audio->size() == (*first)->audio->size());
    CHECK(std::memcmp((*fromDisk)->audio->data(), (*first)->audio->data(), (*first)->audio->size() * 4) == 0);
}

TEST_CASE("the seam of a stretched tonal loop clicks no more than the original's", "[loops]") {
    const int rate = 22050, frames = 44100;
    const std::vector<float> original = tonalLoop(rate, frames);
    const double originalScore = seamClickScore(original);
    LoopSource source = makeLoopSource(original, loopMetadata(rate, frames, 4, 57));
    LoopCache cache;
    double worstNaive = 0.0;
    for (StretchQuality quality : {StretchQuality::Fast, StretchQuality::Finer, StretchQuality::Short}) {
        for (double target : {97.0, 151.0}) {
            auto loop = prepareLoop(source, target, Transpose::bySemitones(2.0), quality, cache);
            REQUIRE(loop.ok());
            const double score = seamClickScore(*(*loop)->audio);
            // The naive render (one pass over the loop alone) for comparison: the test can fail.
            const auto naive =
                detail::renderSeamlessLoop(source.audio->data(), frames, 1, rate, (*loop)->frames,
                                           std::exp2(2.0 / 12.0), quality, detail::SeamMode::Naive);
            const double naiveScore = seamClickScore(naive);
            WARN(toString(quality) << " @" << target << ": seam " << score << " original " << originalScore
                                   << " naive " << naiveScore);
            CHECK(score <= std::max(1.0, originalScore));
            worstNaive = std::max(worstNaive, naiveScore);
        }
    }
    // The naive render clicks in at least one of these settings: the score can fail.
    CHECK(worstNaive > 2.0 * std::max(1.0, originalScore));
}

TEST_CASE("Rubber Band 3.1.2 bugs are pinned: R3 empty final call, oversize blocks", "[loops]") {
    const int rate = 22050;
    const std::vector<float> x = segue::test::sine(441.0, rate, 44100, 1, 0.5);
    for (StretchQuality quality : {StretchQuality::Finer, StretchQuality::Short}) {
        detail::OfflineStretchSettings s{.timeRatio = 0.8, .quality = quality};
        const auto good = detail::stretchOffline(x.data(), 44100, 1, rate, s);
        s.finalBlock = detail::FinalBlock::EmptyCall;
        const auto lost = detail::stretchOffline(x.data(), 44100, 1, rate, s);
        INFO(toString(quality));
        CHECK(good.size() == 35280);
        CHECK(lost.size() < 35280 - 500); // R3 drops its tail when the final call carries no audio
    }
    // R2 is independent of the block size within setMaxProcessSize, and corrupted beyond it.
    detail::OfflineStretchSettings s{.timeRatio = 1.0 / 0.9,
                                     .quality = StretchQuality::Fast,
                                     .blockFrames = 512,
                                     .maxProcessFrames = 1024};
    const auto small = detail::stretchOffline(x.data(), 44100, 1, rate, s);
    s.blockFrames = 16384; // clamped to 1024
    const auto clamped = detail::stretchOffline(x.data(), 44100, 1, rate, s);
    s.blockPolicy = detail::BlockPolicy::Oversize;
    const auto oversize = detail::stretchOffline(x.data(), 44100, 1, rate, s);
    REQUIRE(small.size() == clamped.size());
    REQUIRE(small.size() == oversize.size());
    double clampedDiff = 0.0, oversizeDiff = 0.0;
    for (size_t i = 0; i < small.size(); ++i) {
        clampedDiff = std::max(clampedDiff, double(std::abs(small[i] - clamped[i])));
        oversizeDiff = std::max(oversizeDiff, double(std::abs(small[i] - oversize[i])));
    }
    CHECK(clampedDiff == 0.0);
    CHECK(oversizeDiff > 0.1);
}

TEST_CASE("a prepared loop registers with the Engine and plays seamlessly", "[loops]") {
    const int rate = 22050, frames = 44100;
    LoopSource source = makeLoopSource(tonalLoop(rate, frames), loopMetadata(rate, frames, 4, 57));
    LoopCache cache;
    auto loop = prepareLoop(source, 132.0, Transpose::none(), StretchQuality::Short, cache);
    REQUIRE(loop.ok());
    auto engine = Engine::create(EngineConfig{.sampleRate = rate, .outputChannels = 1});
    REQUIRE(engine.ok());
    auto sound = registerPreparedLoop(**engine, **loop);
    REQUIRE(sound.ok());
    auto info = (*engine)->soundInfo(*sound);
    REQUIRE(info.ok());
    CHECK(info->frames == (*loop)->frames);
    CHECK(info->sampleRate == rate);
    (*engine)->play(*sound, PlayParams{.loop = LoopMode::Loop, .startFrame = 0});
    std::vector<float> out(size_t((*loop)->frames) * 2 + 100);
    (*engine)->render(out.data(), int(out.size()));
    // At step 1.0 the engine copies frames exactly: the second repetition equals the first, and both follow
    // the buffer (up to the constant pan gain).
    const auto& a = *(*loop)->audio;
    const double gain = double(out[1000]) / double(a[1000]);
    int64_t mismatches = 0, off = 0;
    for (int64_t n = 0; n < (*loop)->frames; ++n) {
        mismatches += out[size_t((*loop)->frames + n)] != out[size_t(n)];
        off += std::abs(double(out[size_t(n)]) - gain * a[size_t(n)]) > 1e-6;
    }
    CHECK(gain > 0.5);
    CHECK(mismatches == 0);
    CHECK(off == 0);

    auto bad = (*engine)->loadSoundFromMemory({0.0f, 1.0f, 2.0f}, 2, rate, "odd");
    REQUIRE_FALSE(bad.ok());
    CHECK_THAT(bad.error().message, Catch::Contains("odd"));
}
