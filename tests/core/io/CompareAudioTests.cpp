// compareAudio against exact positions and analytic SNRs.

#include "TestSupport.h"

#include "segue/core/AudioFile.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <vector>

using namespace segue;

namespace {

DecodedAudio makeAudio(std::vector<float> samples, int channels, int sampleRate = 48000) {
    DecodedAudio audio;
    audio.info.channels = channels;
    audio.info.sampleRate = sampleRate;
    audio.info.frames = int64_t(samples.size()) / channels;
    audio.samples = std::move(samples);
    return audio;
}

// 1 kHz at 48 kHz, 1 s: whole periods, so sum a^2 = N A^2 / 2 with A = 0.5.
DecodedAudio reference() {
    return makeAudio(test::sine(1000.0, 48000, 48000, 2, 0.5), 2);
}

} // namespace

TEST_CASE("identical audio: infinite SNR, no differing frame", "[io][compare]") {
    const CompareResult result = compareAudio(reference(), reference());
    CHECK(result.maxAbsDiff == 0.0);
    CHECK(result.maxAbsFrame == -1);
    CHECK(result.firstDiffFrame == -1);
    CHECK(result.firstDiffChannel == -1);
    CHECK(result.snrDb == std::numeric_limits<double>::infinity());
    CHECK(result.diffRmsDbfs == -300.0);
    CHECK_FALSE(result.lengthMismatch());
    CHECK_FALSE(result.formatMismatch());
}

TEST_CASE("one changed sample is found at its frame and channel", "[io][compare]") {
    const DecodedAudio a = reference();
    DecodedAudio b = reference();
    b.samples[2 * 1234 + 1] += 0.25f;
    b.samples[2 * 2000 + 0] += 0.125f;
    const CompareResult result = compareAudio(a, b);
    CHECK(result.firstDiffFrame == 1234);
    CHECK(result.firstDiffChannel == 1);
    CHECK(result.maxAbsDiff == Approx(0.25).margin(1e-7));
    CHECK(result.maxAbsFrame == 1234);
    // sum a^2 = 96000 * 0.125 = 12000; sum diff^2 = 0.25^2 + 0.125^2 = 0.078125.
    CHECK(result.snrDb == Approx(10.0 * std::log10(12000.0 / 0.078125)).margin(0.01));
    CHECK(result.diffRmsDbfs == Approx(20.0 * std::log10(std::sqrt(0.078125 / 96000.0))).margin(0.01));
}

TEST_CASE("a constant offset gives the analytic SNR and difference RMS", "[io][compare]") {
    const DecodedAudio a = reference();
    DecodedAudio b = reference();
    for (float& sample : b.samples)
        sample += 0.001f;
    const CompareResult result = compareAudio(a, b);
    // SNR = 10 log10((A^2 / 2) / offset^2) = 10 log10(0.125 / 1e-6) = 50.97 dB.
    CHECK(result.snrDb == Approx(10.0 * std::log10(0.125 / 1e-6)).margin(0.1));
    CHECK(result.diffRmsDbfs == Approx(-60.0).margin(0.01));
    CHECK(result.maxAbsDiff == Approx(0.001).margin(1e-6));
    CHECK(result.firstDiffFrame == 0);
    CHECK(result.firstDiffChannel == 0);
}

TEST_CASE("uniform noise of known width gives the analytic SNR", "[io][compare]") {
    const DecodedAudio a = reference();
    DecodedAudio b = reference();
    const double width = 0.01; // noise uniform on [-width, width): variance width^2 / 3
    uint64_t state = 0x12345678u;
    for (float& sample : b.samples) {
        state = state * 6364136223846793005ull + 1442695040888963407ull; // fixed LCG, top 53 bits
        const double uniform = double(state >> 11) * 0x1.0p-53;
        sample = float(double(sample) + width * (2.0 * uniform - 1.0));
    }
    const CompareResult result = compareAudio(a, b);
    // 10 log10(0.125 / (1e-4 / 3)) = 35.74 dB; with 96000 samples the estimate's spread is about 0.013 dB.
    CHECK(result.snrDb == Approx(10.0 * std::log10(0.125 / (width * width / 3.0))).margin(0.1));
    CHECK(result.maxAbsDiff <= width + 1e-6);
    CHECK(result.maxAbsDiff > 0.99 * width);
}

TEST_CASE("length and format mismatches are reported, the common part still compared", "[io][compare]") {
    const DecodedAudio a = reference();
    std::vector<float> shorter = test::sine(1000.0, 48000, 47990, 2, 0.5);
    const CompareResult result = compareAudio(a, makeAudio(shorter, 2));
    CHECK(result.framesA == 48000);
    CHECK(result.framesB == 47990);
    CHECK(result.lengthMismatch());
    CHECK_FALSE(result.formatMismatch());
    CHECK(result.firstDiffFrame == -1); // identical over the common length

    const CompareResult otherRate =
        compareAudio(a, makeAudio(test::sine(1000.0, 48000, 48000, 2, 0.5), 2, 44100));
    CHECK(otherRate.formatMismatch());
    CHECK(otherRate.sampleRateB == 44100);

    const CompareResult mono = compareAudio(a, makeAudio(test::sine(1000.0, 48000, 48000, 1, 0.5), 1));
    CHECK(mono.formatMismatch());
    CHECK(mono.channelsA == 2);
    CHECK(mono.channelsB == 1);
    CHECK(mono.firstDiffFrame == -1); // channel 0 agrees
}
