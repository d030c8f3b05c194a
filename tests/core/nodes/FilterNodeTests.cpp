#include "NodeTestUtil.h"
#include "nodes/FilterNode.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <random>

using namespace segue;
using namespace segue::nodes;
using segue::test::renderNode;
using segue::test::TimedParameter;

namespace {

constexpr int kRate = 48000;

std::unique_ptr<FilterNode> makeFilter(int mode, double cutoffHz, double q, int channels = 1,
                                       int rate = kRate) {
    auto node = std::make_unique<FilterNode>();
    REQUIRE(node->setInitialParameter(FilterNode::kMode, mode));
    REQUIRE(node->setInitialParameter(FilterNode::kCutoffHz, cutoffHz));
    REQUIRE(node->setInitialParameter(FilterNode::kQ, q));
    REQUIRE(node->prepare(NodePrepare{.sampleRate = rate, .maxBlockFrames = 512, .channels = channels}).ok());
    return node;
}

// Steady-state gain in dB of a sine through the filter: RMS over the second half of one second.
double sineGainDb(FilterNode& node, double frequencyHz) {
    const std::vector<float> input = test::sineWave(frequencyHz, kRate, kRate, 0.5);
    const auto out = renderNode(node, {input}, {}, {512});
    const double in = test::rms(input, kRate / 2, kRate);
    return 20.0 * std::log10(test::rms(out.channels[0], kRate / 2, kRate) / in);
}

// The magnitude of the analog 2-pole prototype at the bilinear-warped frequency: what a TPT SVF gives.
double bilinearLowpassDb(double frequencyHz, double cutoffHz, double q) {
    const double w =
        std::tan(std::numbers::pi * frequencyHz / kRate) / std::tan(std::numbers::pi * cutoffHz / kRate);
    return -10.0 * std::log10((1.0 - w * w) * (1.0 - w * w) + (w / q) * (w / q));
}

} // namespace

TEST_CASE("filter: 1 kHz lowpass falls 12 dB/oct and passes the low band", "[nodes]") {
    const double q = 1.0 / std::sqrt(2.0);
    SECTION("10 kHz, a decade above the cutoff, is about 40 dB down (42.7 dB after bilinear warping)") {
        auto node = makeFilter(FilterNode::kLowpass, 1000.0, q);
        const double gainDb = sineGainDb(*node, 10000.0);
        const double expectedDb = bilinearLowpassDb(10000.0, 1000.0, q); // -42.7 dB
        CHECK(expectedDb == Approx(-42.7).margin(0.1));
        CHECK(gainDb == Approx(expectedDb).margin(0.2));
        CHECK(gainDb < -38.0);
        CHECK(gainDb > -44.0);
    }
    SECTION("100 Hz passes within 0.1 dB") {
        auto node = makeFilter(FilterNode::kLowpass, 1000.0, q);
        CHECK(std::abs(sineGainDb(*node, 100.0)) < 0.1);
    }
    SECTION("at the cutoff a Butterworth section is 3.01 dB down") {
        auto node = makeFilter(FilterNode::kLowpass, 1000.0, q);
        CHECK(sineGainDb(*node, 1000.0) == Approx(-3.01).margin(0.05));
    }
}

TEST_CASE("filter: highpass and bandpass responses", "[nodes]") {
    const double q = 1.0 / std::sqrt(2.0);
    auto highpass = makeFilter(FilterNode::kHighpass, 1000.0, q);
    // |H_hp| = w^2 |H_lp|: about -40 dB a decade below the cutoff.
    const double w = std::tan(std::numbers::pi * 100.0 / kRate) / std::tan(std::numbers::pi * 1000.0 / kRate);
    const double expectedDb = bilinearLowpassDb(100.0, 1000.0, q) + 40.0 * std::log10(w);
    CHECK(expectedDb == Approx(-40.0).margin(0.1));
    CHECK(sineGainDb(*highpass, 100.0) == Approx(expectedDb).margin(0.2));
    auto highpass2 = makeFilter(FilterNode::kHighpass, 1000.0, q);
    CHECK(std::abs(sineGainDb(*highpass2, 10000.0)) < 0.1);
    auto bandpass = makeFilter(FilterNode::kBandpass, 1000.0, 2.0);
    CHECK(std::abs(sineGainDb(*bandpass, 1000.0)) < 0.05); // normalised: 0 dB at the centre
    auto bandpass2 = makeFilter(FilterNode::kBandpass, 1000.0, 2.0);
    CHECK(sineGainDb(*bandpass2, 100.0) < -25.0);
}

TEST_CASE("filter: the SVF step stays bounded with random per-sample coefficients at q 20", "[nodes]") {
    // Raw kernel, no smoothing: every sample a new cutoff between 20 Hz and 20 kHz, for 10 s.
    std::mt19937 random(1234);
    std::uniform_real_distribution<double> log2Cutoff(std::log2(20.0), std::log2(20000.0));
    std::uniform_real_distribution<double> noise(-1.0, 1.0);
    SvfState state;
    double peak = 0.0;
    bool finite = true;
    for (int i = 0; i < 10 * kRate; ++i) {
        const double g = std::tan(std::numbers::pi * std::exp2(log2Cutoff(random)) / kRate);
        const auto y = state.step(SvfCoefficients::make(g, 1.0 / 20.0), noise(random));
        finite = finite && std::isfinite(y.low) && std::isfinite(y.band) && std::isfinite(y.high);
        peak = std::max({peak, std::abs(y.low), std::abs(y.band), std::abs(y.high)});
    }
    CHECK(finite);
    CHECK(peak < 200.0);
    CHECK(peak > 1.0); // it did resonate
}

TEST_CASE("filter: node with its cutoff changed every sample (q 20) for 10 s stays finite and bounded",
          "[nodes]") {
    auto node = makeFilter(FilterNode::kLowpass, 1000.0, 20.0);
    const int64_t frames = 10 * kRate;
    std::mt19937 random(99);
    std::uniform_real_distribution<double> log2Cutoff(std::log2(20.0), std::log2(20000.0));
    std::vector<TimedParameter> events;
    events.reserve(size_t(frames));
    for (int64_t i = 0; i < frames; ++i)
        events.push_back({i, FilterNode::kCutoffHz, std::exp2(log2Cutoff(random))});
    const auto out = renderNode(*node, {test::whiteNoise(frames, 5, 1.0f)}, events, {512});
    float peak = 0.0f;
    bool finite = true;
    for (float x : out.channels[0]) {
        finite = finite && std::isfinite(x);
        peak = std::max(peak, std::abs(x));
    }
    CHECK(finite);
    CHECK(peak < 100.0f);
}

TEST_CASE("filter: output does not depend on the block split", "[nodes]") {
    const int64_t frames = 1000;
    const std::vector<std::vector<float>> input{test::whiteNoise(frames, 1), test::whiteNoise(frames, 2)};
    const std::vector<TimedParameter> events{{0, FilterNode::kCutoffHz, 300.0},
                                             {123, FilterNode::kQ, 8.0},
                                             {480, FilterNode::kCutoffHz, 5000.0},
                                             {481, FilterNode::kMode, 2.0},
                                             {700, FilterNode::kCutoffHz, 40.0}};
    auto reference = makeFilter(FilterNode::kLowpass, 1000.0, 0.7, 2);
    const auto whole = renderNode(*reference, input, events, {1000});
    for (int block : {1, 7, 479}) {
        auto node = makeFilter(FilterNode::kLowpass, 1000.0, 0.7, 2);
        const auto split = renderNode(*node, input, events, {block});
        INFO("block size " << block);
        CHECK(test::bitIdentical(whole.channels, split.channels));
    }
    auto mixed = makeFilter(FilterNode::kLowpass, 1000.0, 0.7, 2);
    CHECK(test::bitIdentical(whole.channels, renderNode(*mixed, input, events, {1, 7, 479, 13}).channels));
}

TEST_CASE("filter: a parameter event takes effect at its frame, not at the block start", "[nodes]") {
    const std::vector<float> input = test::whiteNoise(512, 3);
    auto plain = makeFilter(FilterNode::kLowpass, 1000.0, 0.7);
    auto changed = makeFilter(FilterNode::kLowpass, 1000.0, 0.7);
    const auto a = renderNode(*plain, {input}, {}, {512});
    const auto b = renderNode(*changed, {input}, {{100, FilterNode::kCutoffHz, 8000.0}}, {512});
    for (int i = 0; i < 100; ++i)
        REQUIRE(a.channels[0][size_t(i)] == b.channels[0][size_t(i)]);
    CHECK(a.channels[0][100] != b.channels[0][100]);
}

TEST_CASE("filter: sleeps once silent input has drained the state, and reports its tail", "[nodes]") {
    auto node = makeFilter(FilterNode::kLowpass, 1000.0, 0.7);
    std::vector<float> input(48000, 0.0f);
    input[0] = 1.0f;
    const auto out = renderNode(*node, {input}, {}, {480});
    CHECK(out.statuses.front() == ProcessStatus::Continue); // the impulse block is not silent
    CHECK(out.statuses.back() == ProcessStatus::Sleep);
    const double q = 0.7;
    const int64_t expectedTail =
        int64_t(std::ceil(std::log(1e6) * 2.0 * q / (2.0 * std::numbers::pi * 1000.0) * kRate)) + 1;
    CHECK(node->tailFrames() == expectedTail);
    // The impulse response really is 90 dB below its peak after tailFrames.
    float peak = 0.0f, late = 0.0f;
    for (size_t i = 0; i < out.channels[0].size(); ++i) {
        if (int64_t(i) < expectedTail)
            peak = std::max(peak, std::abs(out.channels[0][i]));
        else
            late = std::max(late, std::abs(out.channels[0][i]));
    }
    INFO("peak " << peak << " late " << late);
    CHECK(late < peak * std::pow(10.0f, -90.0f / 20.0f));
}

TEST_CASE("filter: cutoff is clamped below Nyquist at low rates", "[nodes]") {
    auto node = makeFilter(FilterNode::kLowpass, 20000.0, 0.7, 1, 8000);
    const std::vector<float> input = test::whiteNoise(8000, 9);
    const auto out = renderNode(*node, {input}, {}, {64});
    for (float x : out.channels[0])
        REQUIRE(std::isfinite(x));
}
