// Loudness and signal statistics against analytic values.
//
// BS.1770 convention (EBU Tech 3341 test case 1): a 1 kHz sine of peak amplitude A in both channels of a
// stereo signal reads 20 log10(A) LUFS; -23 dBFS reads -23.0 LUFS +- 0.1. The same sine in mono has half
// the summed power: 3.01 LU less.

#include "TestSupport.h"

#include "segue/core/AudioFile.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

using namespace segue;

namespace {

double amplitudeFromDb(double db) {
    return std::pow(10.0, db / 20.0);
}

double integrated(const std::vector<float>& samples, int channels, int sampleRate, int64_t blockFrames = 0) {
    LoudnessMeter meter(channels, sampleRate);
    const int64_t frames = int64_t(samples.size()) / channels;
    if (blockFrames <= 0) blockFrames = frames;
    for (int64_t done = 0; done < frames; done += blockFrames)
        meter.add(samples.data() + done * channels, std::min(blockFrames, frames - done));
    return meter.integratedLufs();
}

} // namespace

TEST_CASE("1 kHz stereo sine: LUFS equals its peak level in dBFS", "[io][loudness]") {
    const std::vector<float> minus20 = test::sine(1000.0, 48000, 48000 * 10, 2, amplitudeFromDb(-20.0));
    CHECK(integrated(minus20, 2, 48000) == Approx(-20.0).margin(0.2));

    const std::vector<float> minus23 = test::sine(1000.0, 48000, 48000 * 20, 2, amplitudeFromDb(-23.0));
    CHECK(integrated(minus23, 2, 48000) == Approx(-23.0).margin(0.1)); // EBU Tech 3341 case 1

    const std::vector<float> mono = test::sine(1000.0, 48000, 48000 * 10, 1, amplitudeFromDb(-20.0));
    CHECK(integrated(mono, 1, 48000) == Approx(-23.01).margin(0.2));

    const std::vector<float> at44k = test::sine(1000.0, 44100, 44100 * 10, 2, amplitudeFromDb(-20.0));
    CHECK(integrated(at44k, 2, 44100) == Approx(-20.0).margin(0.2));
}

TEST_CASE("loudness does not depend on the block size", "[io][loudness]") {
    const std::vector<float> samples = test::sine(1000.0, 48000, 48000 * 5, 2, 0.3);
    const double reference = integrated(samples, 2, 48000);
    for (const int64_t block : {int64_t{1}, int64_t{13}, int64_t{4801}})
        CHECK(integrated(samples, 2, 48000, block) == Approx(reference).margin(1e-9));
}

TEST_CASE("true peak of a sine is its amplitude, silence is gated out", "[io][loudness]") {
    const std::vector<float> samples = test::sine(1000.0, 48000, 48000 * 3, 2, amplitudeFromDb(-20.0));
    LoudnessMeter meter(2, 48000);
    meter.add(samples.data(), 48000 * 3);
    CHECK(meter.truePeakDbtp() == Approx(-20.0).margin(0.2));

    const std::vector<float> silence(2 * 48000 * 3, 0.0f);
    LoudnessMeter quiet(2, 48000);
    quiet.add(silence.data(), 48000 * 3);
    CHECK(quiet.integratedLufs() == -300.0);
    CHECK(quiet.truePeakDbtp() == -300.0);

    LoudnessMeter unusable(0, 48000);
    unusable.add(samples.data(), 10);
    CHECK(unusable.integratedLufs() == -300.0);
}

TEST_CASE("measureSignal: peak, RMS, loudness and non-finite count", "[io][loudness]") {
    // 1 kHz at 48 kHz: 48 samples per period, so 1 s holds whole periods and the mean square is A^2 / 2.
    std::vector<float> samples = test::sine(1000.0, 48000, 48000 * 4, 2, 0.5);
    SignalStats stats = measureSignal(samples.data(), 48000 * 4, 2, 48000);
    CHECK(stats.frames == 48000 * 4);
    CHECK(stats.channels == 2);
    CHECK(stats.peak == Approx(0.5).margin(1e-6));
    CHECK(stats.peakDbfs == Approx(-6.0206).margin(0.001));
    CHECK(stats.rmsDbfs == Approx(-9.0309).margin(0.001)); // 0.5 / sqrt(2)
    CHECK(stats.integratedLufs == Approx(-6.02).margin(0.2));
    CHECK(stats.nonFiniteSamples == 0);

    samples[100] = NAN;
    samples[101] = INFINITY;
    stats = measureSignal(samples.data(), 48000 * 4, 2, 48000);
    CHECK(stats.nonFiniteSamples == 2);
    CHECK(stats.peak == Approx(0.5).margin(1e-6));
    CHECK(std::isfinite(stats.integratedLufs));
    CHECK(stats.integratedLufs == Approx(-6.02).margin(0.2));

    const std::vector<float> silence(2 * 4800, 0.0f);
    stats = measureSignal(silence.data(), 4800, 2, 48000);
    CHECK(stats.peakDbfs == -300.0);
    CHECK(stats.rmsDbfs == -300.0);
    CHECK(stats.integratedLufs == -300.0);
}

TEST_CASE("a layout weighs its channels as BS.1770-4: the LFE out, side surrounds +1.5 dB, back pairs 0 dB",
          "[io][loudness][layout]") {
    // The same 1 kHz sine, alone on one channel of a layout, against it alone on L.
    const std::vector<float> tone = test::sine(1000.0, 48000, 48000 * 4, 1, amplitudeFromDb(-20.0));
    const auto alone = [&](spatial::Layout layout, int channel) {
        const int channels = spatial::speakerLayout(layout).channels;
        std::vector<float> samples(tone.size() * size_t(channels), 0.0f);
        for (size_t i = 0; i < tone.size(); ++i)
            samples[i * size_t(channels) + size_t(channel)] = tone[i];
        LoudnessMeter meter(channels, 48000, layout);
        meter.add(samples.data(), int64_t(tone.size()));
        return meter.integratedLufs();
    };
    const double front = alone(spatial::Layout::Surround51, 0);
    CHECK(front == Approx(-23.01).margin(0.1)); // one channel of -20 dBFS peak: 3 LU below a stereo pair
    CHECK(alone(spatial::Layout::Surround51, 1) == Approx(front).margin(1e-9));
    CHECK(alone(spatial::Layout::Surround51, 2) == Approx(front).margin(1e-9)); // C
    CHECK(alone(spatial::Layout::Surround51, 3) == -300.0);                     // LFE: out
    CHECK(alone(spatial::Layout::Surround51, 4) - front ==
          Approx(10.0 * std::log10(1.41)).margin(1e-6)); // Ls
    CHECK(alone(spatial::Layout::Surround51, 5) - front ==
          Approx(10.0 * std::log10(1.41)).margin(1e-6));                        // Rs
    CHECK(alone(spatial::Layout::Surround71, 3) == -300.0);                     // LFE
    CHECK(alone(spatial::Layout::Surround71, 4) == Approx(front).margin(1e-9)); // Lb, 150 degrees
    CHECK(alone(spatial::Layout::Surround71, 7) - front ==
          Approx(10.0 * std::log10(1.41)).margin(1e-6)); // Rs
    // Quad: every channel counts at 0 dB (libebur128's default map would drop the fourth as an LFE).
    for (int c = 0; c < 4; ++c)
        CHECK(alone(spatial::Layout::Quad, c) == Approx(front).margin(1e-9));
}
