// [loops] the real-time stretching path: counters against drift, priming, start delay, latency.
#include "LoopTestUtil.h"
#include "TestSupport.h"

#include "segue/music/loops/RealtimeLoopStretcher.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace segue;
using namespace segue::music;

namespace {

// Two seconds at 22.05 kHz with a sharp click on each of 4 beats over a quiet 441 Hz tone.
std::shared_ptr<const std::vector<float>> clickLoop(int rate) {
    std::vector<float> x(static_cast<size_t>(rate) * 2);
    for (size_t n = 0; n < x.size(); ++n)
        x[n] = float(0.05 * std::sin(2.0 * M_PI * 441.0 * double(n) / rate));
    for (int b = 0; b < 4; ++b)
        for (int i = 0; i < 40; ++i)
            x[size_t(b * rate / 2 + i)] += float(0.9 * std::exp(-i / 8.0) * (i % 2 ? -1 : 1));
    return std::make_shared<const std::vector<float>>(std::move(x));
}

// First frame from `from` on above `fraction` of the output's peak.
int64_t firstOnset(const std::vector<float>& out, int64_t from, float fraction) {
    float peak = 0.0f;
    for (float v : out)
        peak = std::max(peak, std::abs(v));
    const float threshold = fraction * peak;
    for (int64_t i = std::max<int64_t>(0, from); i < int64_t(out.size()); ++i)
        if (std::abs(out[size_t(i)]) > threshold) return i;
    return -1;
}

} // namespace

TEST_CASE("real-time stretcher: input counter follows the integral of the ratio, no drift over minutes",
          "[loops]") {
    const int rate = 22050;
    auto audio = clickLoop(rate);
    auto created = RealtimeLoopStretcher::create(
        audio, int64_t(audio->size()), {.channels = 1, .sampleRate = rate, .quality = StretchQuality::Short});
    REQUIRE(created.ok());
    RealtimeLoopStretcher& st = **created;
    // Three minutes of tempo ramps: the ratio swings 0.75 .. 1.25 three times, in blocks of 512, 1 and 479.
    const int64_t total = int64_t(rate) * 180;
    std::vector<float> out(512);
    double worst = 0.0, worstLastMinute = 0.0, sumFirst = 0.0, sumLast = 0.0;
    int64_t countFirst = 0, countLast = 0;
    const int blocks[] = {512, 1, 479};
    int64_t n = 0;
    for (int b = 0; n < total; ++b) {
        const int frames = int(std::min<int64_t>(blocks[b % 3], total - n));
        const double ratio = 1.0 + 0.25 * std::sin(2.0 * M_PI * 3.0 * double(n) / double(total));
        st.render(out.data(), frames, ratio);
        n += frames;
        if (n < rate * 2) continue; // the baseline is measured over the first second
        const double drift = st.driftFrames();
        worst = std::max(worst, std::abs(drift));
        if (n < rate * 60) {
            sumFirst += drift;
            ++countFirst;
        } else if (n >= total - rate * 60) {
            worstLastMinute = std::max(worstLastMinute, std::abs(drift));
            sumLast += drift;
            ++countLast;
        }
    }
    CHECK(st.outputFrames() == total);
    INFO("worst drift " << worst << " frames, last minute " << worstLastMinute << ", mean first minute "
                        << sumFirst / countFirst << ", mean last minute " << sumLast / countLast);
    // Bound: 1024 frames (46 ms) at any time, and the last minute's mean within 128 frames of the first's.
    CHECK(worst < 1024.0);
    CHECK(std::abs(sumLast / countLast - sumFirst / countFirst) < 128.0);
    // The position follows the ideal integral exactly (it is computed from it).
    const double expected = std::fmod(st.idealInputFrames(), double(audio->size()));
    CHECK(st.sourcePositionFrames() == Approx(expected).margin(1e-6));
}

TEST_CASE("real-time stretcher: primed with real audio, the first transient lands on frame 0", "[loops]") {
    const int rate = 22050;
    auto audio = clickLoop(rate);
    for (StretchQuality quality : {StretchQuality::Finer, StretchQuality::Short}) {
        for (double pitch : {1.0, 1.189}) {
            for (double ratio : {1.0, 1.25}) {
                auto st = RealtimeLoopStretcher::create(audio, int64_t(audio->size()),
                                                        {.channels = 1,
                                                         .sampleRate = rate,
                                                         .quality = quality,
                                                         .initialTimeRatio = ratio,
                                                         .pitchScale = pitch});
                REQUIRE(st.ok());
                CHECK((*st)->startPadFrames() > 0);
                CHECK((*st)->latencyFrames() > 0);
                std::vector<float> out(static_cast<size_t>(rate));
                (*st)->render(out.data(), rate, ratio);
                INFO(toString(quality) << " pitch " << pitch << " ratio " << ratio);
                const int64_t first = firstOnset(out, 0, 0.3f);
                CHECK(first >= 0);
                CHECK(first <= 8);
                const int64_t beat = std::llround(rate / 2 * ratio);
                const int64_t second = firstOnset(out, beat - 200, 0.3f);
                CHECK(std::abs(second - beat) <= 32);
            }
        }
    }
}

TEST_CASE("Rubber Band 3.1.2 bug pinned: without OptionPitchHighConsistency the start delay is wrong",
          "[loops]") {
    const int rate = 22050;
    auto audio = clickLoop(rate);
    auto render = [&](bool consistent) {
        auto st = RealtimeLoopStretcher::create(audio, int64_t(audio->size()),
                                                {.channels = 1,
                                                 .sampleRate = rate,
                                                 .quality = StretchQuality::Finer,
                                                 .pitchScale = 1.189,
                                                 .pitchHighConsistency = consistent});
        REQUIRE(st.ok());
        std::vector<float> out(static_cast<size_t>(rate));
        (*st)->render(out.data(), rate, 1.0);
        return firstOnset(out, 0, 0.3f);
    };
    CHECK(render(true) <= 8);
    CHECK(render(false) > 100); // the first click is lost or late by the misreported delay
}
