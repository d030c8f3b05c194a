#include "NodeTestUtil.h"
#include "nodes/DelayNode.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace segue;
using namespace segue::nodes;
using segue::test::renderNode;
using segue::test::TimedParameter;

namespace {

std::unique_ptr<DelayNode> makeDelay(double timeSeconds, double feedback, double mix, int rate = 48000,
                                     int channels = 1) {
    auto node = std::make_unique<DelayNode>();
    REQUIRE(node->setInitialParameter(DelayNode::kTimeSeconds, timeSeconds));
    REQUIRE(node->setInitialParameter(DelayNode::kFeedback, feedback));
    REQUIRE(node->setInitialParameter(DelayNode::kMix, mix));
    REQUIRE(node->prepare(NodePrepare{.sampleRate = rate, .maxBlockFrames = 512, .channels = channels}).ok());
    return node;
}

std::vector<float> impulse(int64_t frames) {
    std::vector<float> x(size_t(frames), 0.0f);
    x[0] = 1.0f;
    return x;
}

} // namespace

TEST_CASE("delay: an impulse reappears at round(time_s x rate) with gain mix x feedback^n", "[nodes]") {
    SECTION("0.1 s at 48 kHz: echoes at 4800, 9600, 14400") {
        auto node = makeDelay(0.1, 0.5, 0.25);
        const auto out = renderNode(*node, {impulse(20000)}, {}, {512});
        const std::vector<float>& y = out.channels[0];
        CHECK(y[0] == Approx(0.75).epsilon(1e-7)); // dry: 1 - mix
        CHECK(y[4800] == Approx(0.25).epsilon(1e-7));
        CHECK(y[9600] == Approx(0.125).epsilon(1e-7));
        CHECK(y[14400] == Approx(0.0625).epsilon(1e-7));
        CHECK(y[19200] == Approx(0.03125).epsilon(1e-7));
        int nonZero = 0;
        for (float x : y)
            nonZero += x != 0.0f;
        CHECK(nonZero == 5); // nothing anywhere else
    }
    SECTION("0.0123 s at 44.1 kHz rounds to 542 frames") {
        auto node = makeDelay(0.0123, 0.0, 1.0, 44100);
        const auto out = renderNode(*node, {impulse(2000)}, {}, {100});
        CHECK(out.channels[0][0] == 0.0f); // mix 1: no dry
        CHECK(out.channels[0][541] == 0.0f);
        CHECK(out.channels[0][542] == 1.0f);
        CHECK(out.channels[0][1084] == 0.0f); // no feedback: one echo only
    }
    SECTION("successive repeats decay by the feedback factor") {
        auto node = makeDelay(0.01, 0.8, 1.0);
        const auto out = renderNode(*node, {impulse(48000)}, {}, {333});
        for (int n = 1; n < 20; ++n) {
            const double ratio =
                double(out.channels[0][size_t(480 * (n + 1))]) / double(out.channels[0][size_t(480 * n)]);
            REQUIRE(ratio == Approx(0.8).epsilon(1e-5));
        }
    }
}

TEST_CASE("delay: the longest delay is 2 s at the prepared rate", "[nodes]") {
    auto node = makeDelay(2.0, 0.0, 1.0, 8000);
    const auto out = renderNode(*node, {impulse(16001)}, {}, {4096});
    CHECK(out.channels[0][16000] == 1.0f);
}

TEST_CASE("delay: tailFrames covers the decay to -90 dB", "[nodes]") {
    // feedback 0.5: 0.5^15 = -90.3 dB, so 15 repeats after the first echo.
    auto node = makeDelay(0.1, 0.5, 1.0);
    CHECK(node->tailFrames() == 4800 * 16);
    CHECK(DelayNode::tailFramesFor(4800, 0.0) == 4800);
    // feedback 0.95: ceil(4.5 / -log10(0.95)) = ceil(202.01) = 203 repeats.
    CHECK(DelayNode::tailFramesFor(100, 0.95) == 100 * 204);
    // Past tailFrames the output is at least 90 dB below the first echo.
    const auto out = renderNode(*node, {impulse(4800 * 20)}, {}, {512});
    float late = 0.0f;
    for (size_t i = size_t(node->tailFrames()) + 1; i < out.channels[0].size(); ++i)
        late = std::max(late, std::abs(out.channels[0][i]));
    CHECK(late < std::pow(10.0f, -90.0f / 20.0f));
}

TEST_CASE("delay: sleeps only after the line has drained", "[nodes]") {
    auto node = makeDelay(0.01, 0.5, 0.5); // 480 frames, line of 96001
    const auto out = renderNode(*node, {impulse(96001 * 3)}, {}, {4800});
    CHECK(out.statuses[0] == ProcessStatus::Continue);
    CHECK(out.statuses[1] == ProcessStatus::Continue); // echoes still in the line
    CHECK(out.statuses.back() == ProcessStatus::Sleep);
}

TEST_CASE("delay: output does not depend on the block split, with time changes and ramps", "[nodes]") {
    const int64_t frames = 1000;
    const std::vector<std::vector<float>> input{test::whiteNoise(frames, 11), test::whiteNoise(frames, 12)};
    const std::vector<TimedParameter> events{{50, DelayNode::kTimeSeconds, 0.002},
                                             {60, DelayNode::kTimeSeconds, 0.004}, // waits for the crossfade
                                             {333, DelayNode::kFeedback, 0.9},
                                             {334, DelayNode::kMix, 0.1},
                                             {900, DelayNode::kTimeSeconds, 0.001}};
    auto reference = makeDelay(0.003, 0.4, 0.6, 48000, 2);
    const auto whole = renderNode(*reference, input, events, {1000});
    for (int block : {1, 7, 479}) {
        auto node = makeDelay(0.003, 0.4, 0.6, 48000, 2);
        INFO("block size " << block);
        CHECK(test::bitIdentical(whole.channels, renderNode(*node, input, events, {block}).channels));
    }
}

TEST_CASE("delay: a time change crossfades over 20 ms instead of jumping", "[nodes]") {
    // A constant input through a 100% wet delay: the crossfade between two taps of a constant is constant.
    auto node = makeDelay(0.001, 0.0, 1.0);
    const std::vector<float> input(4800, 0.5f);
    const auto out = renderNode(*node, {input}, {{1000, DelayNode::kTimeSeconds, 0.01}}, {256});
    for (size_t i = 48; i < 4800; ++i)
        REQUIRE(out.channels[0][i] == Approx(0.5).epsilon(1e-6));
}
