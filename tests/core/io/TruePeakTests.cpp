// The true-peak meter (io/TruePeak.h) against libebur128's own true-peak mode, on signals with
// inter-sample peaks, noise, clicks and renders' worth of length: the difference is stated (the bound
// asserted here: 1e-4 dB), at 44.1, 48, 96 and 192 kHz.

#include "io/TruePeak.h"

#include "segue/core/AudioFile.h"

#include <catch2/catch.hpp>

#include <ebur128.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

using namespace segue;

namespace {

double libebur128TruePeak(const std::vector<float>& x, int channels, int rate, int64_t blockFrames) {
    ebur128_state* state = ebur128_init(unsigned(channels), unsigned(rate), EBUR128_MODE_TRUE_PEAK);
    const int64_t frames = int64_t(x.size()) / channels;
    for (int64_t f = 0; f < frames; f += blockFrames)
        ebur128_add_frames_float(state, x.data() + f * channels, size_t(std::min(blockFrames, frames - f)));
    double peak = 0.0;
    for (int c = 0; c < channels; ++c) {
        double p = 0.0;
        ebur128_true_peak(state, unsigned(c), &p);
        peak = std::max(peak, p);
    }
    ebur128_destroy(&state);
    return peak;
}

double meterTruePeak(const std::vector<float>& x, int channels, int rate, int64_t blockFrames) {
    io::TruePeakMeter meter(channels, rate);
    const int64_t frames = int64_t(x.size()) / channels;
    for (int64_t f = 0; f < frames; f += blockFrames)
        meter.add(x.data() + f * channels, std::min(blockFrames, frames - f));
    double peak = 0.0;
    for (int c = 0; c < channels; ++c)
        peak = std::max(peak, meter.peak(c));
    return peak;
}

std::vector<float> signal(int kind, int channels, int rate, int64_t frames, uint64_t seed) {
    std::mt19937_64 random(seed);
    std::normal_distribution<double> noise(0.0, 0.2);
    std::uniform_real_distribution<double> phase(0.0, 2.0 * std::numbers::pi);
    std::vector<float> x(size_t(frames * channels));
    const double p0 = phase(random);
    for (int64_t n = 0; n < frames; ++n) {
        for (int c = 0; c < channels; ++c) {
            double v = 0.0;
            if (kind == 0) v = noise(random);
            // A sine at a quarter of the rate, 45 degrees off the samples: its peak is between them (+3 dB).
            if (kind == 1)
                v = 0.5 * std::sin(2.0 * std::numbers::pi * 0.25 * double(n) + std::numbers::pi / 4 + c);
            if (kind == 2) v = 0.7 * std::sin(2.0 * std::numbers::pi * 11025.0 / rate * double(n) + p0 + c);
            if (kind == 3) v = (random() % 997 == 0) ? ((random() & 1) ? 0.9 : -0.9) : 0.01 * noise(random);
            x[size_t(n * channels + c)] = float(v);
        }
    }
    return x;
}

double db(double linear) {
    return 20.0 * std::log10(linear);
}

} // namespace

TEST_CASE("true peak: within 1e-4 dB of libebur128's at 44.1 to 192 kHz", "[io][loudness]") {
    double worstDb = 0.0;
    int cases = 0;
    for (int rate : {44100, 48000, 96000, 192000}) {
        for (int kind = 0; kind < 4; ++kind) {
            for (int channels : {1, 2}) {
                const std::vector<float> x = signal(kind, channels, rate, 20011, uint64_t(rate + kind));
                const double reference = libebur128TruePeak(x, channels, rate, 512);
                for (int64_t block : {int64_t(1), int64_t(37), int64_t(4096)}) {
                    const double measured = meterTruePeak(x, channels, rate, block);
                    INFO(rate << " Hz, signal " << kind << ", " << channels << " channels, blocks of "
                              << block);
                    REQUIRE(reference > 0.0);
                    CHECK(std::fabs(db(measured) - db(reference)) < 1e-4);
                    worstDb = std::max(worstDb, std::fabs(db(measured) - db(reference)));
                    ++cases;
                }
            }
        }
    }
    CHECK(cases == 96);
    WARN("largest difference from libebur128: " << worstDb << " dB");
}

TEST_CASE("true peak finds the inter-sample peak of a quarter-rate sine", "[io][loudness]") {
    const std::vector<float> x = signal(1, 1, 48000, 4800, 1);
    double samplePeak = 0.0;
    for (float v : x)
        samplePeak = std::max(samplePeak, double(std::fabs(v)));
    const double truePeak = meterTruePeak(x, 1, 48000, 512);
    CHECK(db(samplePeak) == Approx(db(0.5 * std::sqrt(0.5))).margin(1e-3)); // samples at 45 degrees
    CHECK(db(truePeak) - db(samplePeak) > 2.5);                             // the +3 dB between them
    CHECK(db(truePeak) < db(0.5) + 0.2); // the 49-tap interpolator overshoots by about 0.1 dB here
}

TEST_CASE("LoudnessMeter reports libebur128's true peak and integrated loudness", "[io][loudness]") {
    const std::vector<float> x = signal(2, 2, 48000, 48000 * 5, 9);
    LoudnessMeter meter(2, 48000);
    meter.add(x.data(), 48000 * 5);
    CHECK(std::fabs(meter.truePeakDbtp() - db(libebur128TruePeak(x, 2, 48000, 4096))) < 1e-4);
    // 0.7 amplitude sine at 11.025 kHz, stereo: 20 log10(0.7) = -3.1 plus the K-weighting's high-shelf
    // gain there (about +3.4 dB): +0.25 LUFS.
    CHECK(meter.integratedLufs() > -0.5);
    CHECK(meter.integratedLufs() < 1.0);
}
