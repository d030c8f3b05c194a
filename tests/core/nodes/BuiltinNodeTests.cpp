// BuiltinNode, the shared frame of the built-in nodes: any channel count (a 7.1 bus's eight), each channel
// processed as a node of its own would process it.
#include "NodeTestUtil.h"

#include "segue/core/Scene.h"

#include <catch2/catch.hpp>

using namespace segue;
using namespace segue::test;

namespace {

std::shared_ptr<Node> makeNode(const std::string& type) {
    auto node = createBuiltinNode(SceneInsert{.type = type, .params = {}}, "/test");
    REQUIRE(node.ok());
    return *node;
}

} // namespace

TEST_CASE("Built-in nodes process 8 channels exactly as 8 one-channel nodes do", "[nodes][layout]") {
    constexpr int kChannels = 8;
    constexpr int64_t kFrames = 24000;
    std::vector<std::vector<float>> input;
    for (int c = 0; c < kChannels; ++c)
        input.push_back(c % 2 ? whiteNoise(kFrames, 100 + uint32_t(c), 0.3f)
                              : sineWave(110.0 * (c + 1), 48000, kFrames, 0.4));
    // Automation of every node's parameters (ids 0, 1, 2 exist on filter and delay; gain has 0).
    const std::map<std::string, std::vector<TimedParameter>> automation = {
        {"gain", {{1000, 0, -12.0}, {9000, 0, 3.0}, {15000, 0, -60.0}}},
        {"filter", {{2000, 1, 300.0}, {7000, 2, 4.0}, {12000, 0, 1.0}, {18000, 1, 5000.0}}},
        {"delay", {{0, 0, 0.011}, {3000, 1, 0.8}, {8000, 0, 0.037}, {16000, 2, 0.25}}},
    };
    const std::vector<int> blocks = {479, 1, 64, 4096, 333};
    for (const auto& [type, events] : automation) {
        INFO(type);
        auto wide = makeNode(type);
        REQUIRE(
            wide->prepare(NodePrepare{.sampleRate = 48000, .maxBlockFrames = 4096, .channels = kChannels}));
        const RenderResult together = renderNode(*wide, input, events, blocks);
        double changed = 0.0;
        for (int c = 0; c < kChannels; ++c) {
            INFO("channel " << c);
            auto single = makeNode(type);
            REQUIRE(single->prepare(NodePrepare{.sampleRate = 48000, .maxBlockFrames = 4096, .channels = 1}));
            const RenderResult alone = renderNode(*single, {input[size_t(c)]}, events, blocks);
            CHECK(bitIdentical({together.channels[size_t(c)]}, alone.channels));
            for (int64_t i = 0; i < kFrames; ++i)
                changed +=
                    std::fabs(double(together.channels[size_t(c)][size_t(i)]) - input[size_t(c)][size_t(i)]);
        }
        CHECK(changed > 100.0); // the node really worked on every channel
    }
}
