#include "NodeTestUtil.h"
#include "nodes/GainNode.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace segue;
using namespace segue::nodes;
using segue::test::renderNode;
using segue::test::TimedParameter;

namespace {
std::unique_ptr<GainNode> makeGain(double gainDb, int channels = 1) {
    auto node = std::make_unique<GainNode>();
    REQUIRE(node->setInitialParameter(GainNode::kGainDb, gainDb));
    REQUIRE(
        node->prepare(NodePrepare{.sampleRate = 48000, .maxBlockFrames = 512, .channels = channels}).ok());
    return node;
}
} // namespace

TEST_CASE("gain: a static gain multiplies exactly", "[nodes]") {
    auto node = makeGain(-6.0);
    const std::vector<float> input = test::whiteNoise(256, 4);
    const auto out = renderNode(*node, {input}, {}, {64});
    const double g = std::pow(10.0, -6.0 / 20.0);
    for (size_t i = 0; i < input.size(); ++i)
        REQUIRE(out.channels[0][i] == float(double(input[i]) * g));
}

TEST_CASE("gain: -144 dB is silence", "[nodes]") {
    auto node = makeGain(-144.0);
    const auto out = renderNode(*node, {test::whiteNoise(64, 4)}, {}, {64});
    for (float x : out.channels[0])
        REQUIRE(x == 0.0f);
}

TEST_CASE("gain: a change ramps over 5 ms from the event's frame", "[nodes]") {
    auto node = makeGain(-144.0);
    const std::vector<float> ones(1000, 1.0f);
    const auto out = renderNode(*node, {ones}, {{10, GainNode::kGainDb, 0.0}}, {128});
    const std::vector<float>& y = out.channels[0];
    CHECK(y[9] == 0.0f);
    CHECK(y[10] == Approx(1.0 / 240.0).epsilon(1e-6)); // 240 frames = 5 ms at 48 kHz
    CHECK(y[10 + 119] == Approx(0.5).epsilon(1e-6));
    CHECK(y[10 + 238] < 1.0f);
    CHECK(y[10 + 239] == 1.0f); // exactly at the target
    CHECK(y[999] == 1.0f);
}

TEST_CASE("gain: output does not depend on the block split", "[nodes]") {
    const int64_t frames = 1000;
    const std::vector<std::vector<float>> input{test::whiteNoise(frames, 7), test::whiteNoise(frames, 8)};
    const std::vector<TimedParameter> events{{3, GainNode::kGainDb, -20.0},
                                             {100, GainNode::kGainDb, 6.0},
                                             {101, GainNode::kGainDb, -3.0},
                                             {999, GainNode::kGainDb, 0.0}};
    auto reference = makeGain(0.0, 2);
    const auto whole = renderNode(*reference, input, events, {1000});
    for (int block : {1, 7, 479}) {
        auto node = makeGain(0.0, 2);
        INFO("block size " << block);
        CHECK(test::bitIdentical(whole.channels, renderNode(*node, input, events, {block}).channels));
    }
}

TEST_CASE("gain: sleeps on silent input once its ramp is done", "[nodes]") {
    auto node = makeGain(0.0);
    const auto out =
        renderNode(*node, {std::vector<float>(512, 0.0f)}, {{0, GainNode::kGainDb, -6.0}}, {128});
    CHECK(out.statuses[0] == ProcessStatus::Continue); // ramping: frames 0..239
    CHECK(out.statuses[1] == ProcessStatus::Sleep);    // the ramp ended inside frames 128..255
    CHECK(out.statuses[3] == ProcessStatus::Sleep);
}
