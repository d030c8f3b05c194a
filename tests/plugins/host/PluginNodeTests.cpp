// PluginNode on buses of more than two channels (segue/plugins/PluginNode.h, "Channels"): a plug-in must
// declare the bus's channels, else Engine::setInserts and the scene refuse it, naming it and both counts;
// one that does keeps every channel in its place.
#include "../support/PluginTestUtil.h"

#include "segue/core/Scene.h"
#include "segue/plugins/PluginNode.h"

#include <catch2/catch.hpp>

#include <fstream>

using namespace segue;
using namespace segue::plugins;

namespace {

std::unique_ptr<Engine> layoutEngine(spatial::Layout layout) {
    auto engine = Engine::create(EngineConfig{.sampleRate = 48000,
                                              .blockFrames = 256,
                                              .outputChannels = spatial::speakerLayout(layout).channels,
                                              .outputLayout = layout,
                                              .renderMode = RenderMode::Offline});
    REQUIRE(engine.ok());
    return std::move(*engine);
}

std::shared_ptr<PluginNode> plugin(const std::string& id) {
    (void)test::registryWithTestPlugins();
    auto node = PluginNode::create(id);
    if (!node) FAIL(node.error().message);
    return *node;
}

const std::string kRule =
    " (on a bus of more than 2 channels a plug-in must take exactly the bus's channels, "
    "declared through segue.audio-ports/1)";

} // namespace

TEST_CASE(
    "plug-in inserts: a plug-in that cannot take a 5.1 bus's six channels is refused, named with the counts",
    "[plugins][layout]") {
    auto engine = layoutEngine(spatial::Layout::Surround51);
    const auto refused = engine->setInserts(engine->masterBus(), {plugin("org.segue.reverb")});
    REQUIRE_FALSE(refused.ok());
    CHECK(refused.error().code == ErrorCode::InvalidArgument);
    CHECK(refused.error().message ==
          "bus 'master' insert 0 (plugin): plug-in 'org.segue.reverb' (effect) takes 2 "
          "input and 2 output channels, the bus carries 6" +
              kRule);
    auto bus = engine->createBus({.name = "keys"});
    REQUIRE(bus.ok());
    const auto synth = engine->setInserts(*bus, {plugin("org.segue.synth")});
    REQUIRE_FALSE(synth.ok());
    CHECK(synth.error().message ==
          "bus 'keys' insert 0 (plugin): plug-in 'org.segue.synth' (instrument) takes 2 "
          "output channels, the bus carries 6" +
              kRule);
    // A six-channel plug-in on a 7.1 bus: refused too.
    auto wide = layoutEngine(spatial::Layout::Surround71);
    const auto six = wide->setInserts(wide->masterBus(), {plugin("org.segue.test.surround6")});
    REQUIRE_FALSE(six.ok());
    CHECK(six.error().message ==
          "bus 'master' insert 0 (plugin): plug-in 'org.segue.test.surround6' (effect) "
          "takes 6 input and 6 output channels, the bus carries 8" +
              kRule);
    CHECK(engine->usage().nodes == 0);
    CHECK(wide->usage().nodes == 0);
    CHECK(wide->setInserts(wide->masterBus(), {plugin("org.segue.test.surround8")}).ok());
}

TEST_CASE("plug-in inserts: a plug-in with the bus's channels keeps each channel in its place",
          "[plugins][layout]") {
    auto engine = layoutEngine(spatial::Layout::Surround51);
    auto source = engine->createBus({.name = "source"});
    REQUIRE(source.ok());
    REQUIRE(engine->setInserts(*source, {plugin("org.segue.test.surround6-source")}).ok());
    REQUIRE(engine->setInserts(engine->masterBus(), {plugin("org.segue.test.surround6")}).ok());
    std::vector<float> out(size_t(512) * 6);
    engine->render(out.data(), 256);
    engine->render(out.data() + 256 * 6, 256);
    for (const int64_t frame : {0, 100, 511}) {
        for (int c = 0; c < 6; ++c) {
            INFO("frame " << frame << ", channel " << c);
            CHECK(out[size_t(frame) * 6 + size_t(c)] == float(c + 1) / 16.0f * (float(c + 1) / 8.0f));
        }
    }
    // A stereo engine still takes any plug-in: the six-channel one plays its first two channels there.
    auto stereo = Engine::create(EngineConfig{.sampleRate = 48000, .blockFrames = 256});
    REQUIRE(stereo.ok());
    REQUIRE((*stereo)->setInserts((*stereo)->masterBus(), {plugin("org.segue.test.surround6")}).ok());
}

TEST_CASE("plug-in inserts: a 5.1 scene refuses a stereo plug-in at its insert's pointer",
          "[plugins][layout]") {
    (void)test::registryWithTestPlugins();
    const std::string dir = test::makeTempDir("plugin-layout-scene");
    const std::string path = dir + "/scene.json";
    std::ofstream(path) << R"({"segue_scene": 1, "layout": "5.1",
      "buses": [{"id": "fx", "inserts": [{"type": "gain"}, {"type": "plugin", "id": "org.segue.delay"}]}]})";
    auto desc = loadSceneFile(path);
    if (!desc) FAIL(desc.error().message);
    auto engine = layoutEngine(spatial::Layout::Surround51);
    auto instance = applyScene(*engine, *desc);
    REQUIRE_FALSE(instance.ok());
    CHECK(instance.error().message ==
          path +
              ": /buses/0/inserts/1: plug-in 'org.segue.delay' (effect) takes 2 input "
              "and 2 output channels, the bus carries 6" +
              kRule);
    CHECK_FALSE(engine->findBus("fx").ok());
}
