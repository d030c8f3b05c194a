// [loops] the varispeed stretcher of builds without Rubber Band (music/src/loops/VarispeedStretch.cpp),
// tested in every build: exact lengths, the pitch that follows the tempo, bit-exact passthrough.
#include "TestSupport.h"

#include "loops/RubberBandOffline.h" // music/src (private)

#include "segue/music/loops/LoopStretch.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace segue;
using namespace segue::music;

namespace {

// Positive-going zero crossings per second of channel `c`, away from the edges.
double crossingsPerSecond(const std::vector<float>& interleaved, int channels, int c, int sampleRate) {
    const int64_t frames = int64_t(interleaved.size()) / channels;
    const int64_t begin = frames / 10, end = frames - frames / 10;
    int64_t first = -1, last = -1, count = 0;
    for (int64_t i = begin + 1; i < end; ++i) {
        if (interleaved[size_t((i - 1) * channels + c)] < 0.0f &&
            interleaved[size_t(i * channels + c)] >= 0.0f) {
            if (first < 0) first = i;
            last = i;
            ++count;
        }
    }
    return count > 1 ? double(count - 1) * sampleRate / double(last - first) : 0.0;
}

} // namespace

TEST_CASE("varispeed: the output is round(frames x ratio) long and the pitch follows the tempo", "[loops]") {
    const int rate = 48000;
    const std::vector<float> input = test::sine(1000.0, rate, 48000, 2, 0.5);
    for (const double ratio : {0.5, 0.8, 1.25, 2.0, 1.0 / 3.0}) {
        INFO("time ratio " << ratio);
        const int64_t before = loopStretchCount();
        const std::vector<float> out = detail::varispeedOffline(
            input.data(), 48000, 2, detail::OfflineStretchSettings{.timeRatio = ratio});
        CHECK(loopStretchCount() == before + 1);
        REQUIRE(int64_t(out.size()) == 2 * std::llround(48000 * ratio));
        // Twice as long is an octave down: 1000 Hz / ratio, within 0.2 %.
        for (int c = 0; c < 2; ++c)
            CHECK(crossingsPerSecond(out, 2, c, rate) == Approx(1000.0 / ratio).epsilon(0.002));
        // The level stays: the sine's peak within 0.2 dB in the middle (the kernel passes 1..3 kHz flat).
        float peak = 0.0f;
        for (size_t i = out.size() / 4; i < 3 * out.size() / 4; ++i)
            peak = std::max(peak, std::fabs(out[i]));
        CHECK(20.0 * std::log10(peak / 0.5) == Approx(0.0).margin(0.2));
    }
}

TEST_CASE("varispeed: ratio 1 passes the samples through bit-exact", "[loops]") {
    const std::vector<float> input = test::sine(441.0, 44100, 4410, 1, 0.7);
    const std::vector<float> out =
        detail::varispeedOffline(input.data(), 4410, 1, detail::OfflineStretchSettings{.timeRatio = 1.0});
    REQUIRE(out.size() == input.size());
    CHECK(out == input);
}
