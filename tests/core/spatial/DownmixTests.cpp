// Downmix (spatial/Downmix.h) against the ITU-R BS.775 formulas written out again, on random signals.
#include "segue/core/spatial/Downmix.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

using namespace segue;
using namespace segue::spatial;

namespace {

constexpr double k = 0.70710678118654752; // 1/sqrt(2): BS.775's 0.7071

std::vector<float> noise(int channels, int64_t frames, uint32_t seed) {
    std::mt19937 random(seed);
    std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
    std::vector<float> out(size_t(channels) * size_t(frames));
    for (float& x : out)
        x = uniform(random);
    return out;
}

// The largest |out - formula| over the frames; `formula` maps one input frame to the output frame.
template <typename Formula>
double worstError(Layout from, Layout to, const DownmixOptions& options, Formula formula) {
    const int in = speakerLayout(from).channels, out = speakerLayout(to).channels;
    constexpr int64_t kFrames = 4096;
    const std::vector<float> x = noise(in, kFrames, 7u + uint32_t(in));
    std::vector<float> y(size_t(out) * kFrames, 99.0f);
    auto matrix = downmixMatrix(from, to, options);
    REQUIRE(matrix.ok());
    CHECK(matrix->inputChannels == in);
    CHECK(matrix->outputChannels == out);
    applyDownmix(*matrix, x.data(), kFrames, y.data());
    double worst = 0.0;
    for (int64_t f = 0; f < kFrames; ++f) {
        double expected[2] = {0.0, 0.0};
        formula(x.data() + f * in, expected);
        for (int o = 0; o < out; ++o)
            worst = std::max(worst, std::fabs(double(y[size_t(f * out + o)]) - expected[o]));
    }
    return worst;
}

} // namespace

TEST_CASE("Downmix to stereo: BS.775 from 5.1 and quad, surrounds at -3 dB from 7.1, the LFE dropped",
          "[spatial][downmix]") {
    // 5.1: L R C LFE Ls Rs.
    CHECK(worstError(Layout::Surround51, Layout::Stereo, {}, [](const float* x, double* y) {
              y[0] = x[0] + k * x[2] + k * x[4];
              y[1] = x[1] + k * x[2] + k * x[5];
          }) < 1e-6);
    // 7.1: L R C LFE Lb Rb Ls Rs.
    CHECK(worstError(Layout::Surround71, Layout::Stereo, {}, [](const float* x, double* y) {
              y[0] = x[0] + k * x[2] + k * x[4] + k * x[6];
              y[1] = x[1] + k * x[2] + k * x[5] + k * x[7];
          }) < 1e-6);
    // Quad: FL FR BL BR.
    CHECK(worstError(Layout::Quad, Layout::Stereo, {}, [](const float* x, double* y) {
              y[0] = x[0] + k * x[2];
              y[1] = x[1] + k * x[3];
          }) < 1e-6);
    // The LFE, when asked for, at its gain in both.
    CHECK(
        worstError(Layout::Surround51, Layout::Stereo, {.lfeGainLinear = 0.5}, [](const float* x, double* y) {
            y[0] = x[0] + k * x[2] + 0.5 * x[3] + k * x[4];
            y[1] = x[1] + k * x[2] + 0.5 * x[3] + k * x[5];
        }) < 1e-6);
}

TEST_CASE("Downmix to mono: BS.775's M = 0.7071 (L + R) + C + 0.5 (Ls + Rs)", "[spatial][downmix]") {
    CHECK(worstError(Layout::Surround51, Layout::Mono, {}, [](const float* x, double* y) {
              y[0] = k * x[0] + k * x[1] + x[2] + 0.5 * x[4] + 0.5 * x[5];
          }) < 1e-6);
    CHECK(worstError(Layout::Surround71, Layout::Mono, {}, [](const float* x, double* y) {
              y[0] = k * x[0] + k * x[1] + x[2] + 0.5 * (x[4] + x[5] + x[6] + x[7]);
          }) < 1e-6);
    CHECK(worstError(Layout::Quad, Layout::Mono, {}, [](const float* x, double* y) {
              y[0] = k * x[0] + k * x[1] + 0.5 * x[2] + 0.5 * x[3];
          }) < 1e-6);
    CHECK(worstError(Layout::Stereo, Layout::Mono, {},
                     [](const float* x, double* y) { y[0] = k * x[0] + k * x[1]; }) < 1e-6);
}

TEST_CASE("Downmix coefficients are the standard's, and a layout to itself is the identity",
          "[spatial][downmix]") {
    auto m = downmixMatrix(Layout::Surround51, Layout::Stereo);
    REQUIRE(m.ok());
    const double expectedLeft[6] = {1.0, 0.0, k, 0.0, k, 0.0};
    const double expectedRight[6] = {0.0, 1.0, k, 0.0, 0.0, k};
    for (int c = 0; c < 6; ++c) {
        CHECK(m->gains[0][size_t(c)] == Approx(expectedLeft[c]).margin(1e-15));
        CHECK(m->gains[1][size_t(c)] == Approx(expectedRight[c]).margin(1e-15));
    }
    CHECK(std::fabs(m->gains[0][2] - 0.7071) < 1e-4); // BS.775 prints four digits
    for (const Layout layout : {Layout::Mono, Layout::Stereo}) {
        const int channels = speakerLayout(layout).channels;
        const std::vector<float> x = noise(channels, 100, 3);
        std::vector<float> y(x.size());
        auto identity = downmixMatrix(layout, layout);
        REQUIRE(identity.ok());
        applyDownmix(*identity, x.data(), 100, y.data());
        CHECK(y == x);
    }
    // A full-scale 5.1 frame on L, C and Ls sums above full scale: nothing is normalised.
    const float frame[6] = {1.0f, 0.0f, 1.0f, 1.0f, 1.0f, 0.0f};
    float out[2] = {0.0f, 0.0f};
    applyDownmix(*m, frame, 1, out);
    CHECK(out[0] == Approx(1.0 + 2.0 * k).margin(1e-6));
    CHECK(out[1] == Approx(k).margin(1e-6));
}

TEST_CASE("Downmix refuses upmixes, targets other than mono or stereo and a bad LFE gain",
          "[spatial][downmix]") {
    auto up = downmixMatrix(Layout::Mono, Layout::Stereo);
    REQUIRE_FALSE(up.ok());
    CHECK(up.error().code == ErrorCode::InvalidArgument);
    CHECK(up.error().message == "downmix from mono to stereo: expected a target with at most the source's 1 "
                                "channels (a downmix, not an "
                                "upmix)");
    auto toQuad = downmixMatrix(Layout::Surround71, Layout::Quad);
    REQUIRE_FALSE(toQuad.ok());
    CHECK(toQuad.error().message == "downmix from 7.1 to quad: expected mono or stereo as the target");
    auto lfe = downmixMatrix(Layout::Surround51, Layout::Stereo, {.lfeGainLinear = -1.0});
    REQUIRE_FALSE(lfe.ok());
    CHECK(lfe.error().message == "downmix: LFE gain: expected a finite linear gain >= 0, found -1.000000");
}
