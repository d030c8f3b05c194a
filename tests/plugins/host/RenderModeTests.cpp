// The render mode reaches plug-ins: PluginNode sets SEGUE_PROCESS_OFFLINE on every process() call of an
// activation prepared with RenderMode::Offline, and the C++ helper layer shows it as AudioBlock::offline and
// offline(). The plug-in is compiled into this test. Also: param() inside activate() reads current values.
#include "segue/plugins/PluginHost.h"
#include "segue/plugins/PluginNode.h"
#include "segue_plugin/cpp/Factory.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <vector>

namespace {

using namespace segue;
using namespace segue::plugins;

static_assert(SEGUE_PROCESS_OFFLINE == (1u << 1) &&
              (SEGUE_PROCESS_OFFLINE & SEGUE_PROCESS_INPUT_SILENT) == 0);

// An instrument whose output says what it was told: 0.5 for AudioBlock::offline, plus 0.125 for offline().
class RenderModeProbe : public segue::sdk::Plugin {
public:
    static const segue_plugin_descriptor descriptor;
    explicit RenderModeProbe(const segue_host* host) : Plugin(host, &descriptor) {
        setAudioPorts(0, 1, false);
    }

private:
    void render(const segue::sdk::AudioBlock& block) override {
        const float y = (block.offline ? 0.5f : 0.25f) + (offline() ? 0.125f : 0.0f);
        std::fill(block.out(0), block.out(0) + block.frames, y);
    }
};

const char* const kFeatures[] = {nullptr};
const segue_plugin_descriptor RenderModeProbe::descriptor = {SEGUE_PLUGIN_VERSION_INIT,
                                                             "org.segue.test.render-mode",
                                                             "Render mode probe",
                                                             "Segue tests",
                                                             "1.0.0",
                                                             "",
                                                             SEGUE_PLUGIN_INSTRUMENT,
                                                             kFeatures};

float firstSample(PluginNode& node, int frames) {
    std::vector<float> buffer(size_t(frames), 1.0f);
    float* channels[1] = {buffer.data()};
    ProcessContext c;
    c.inputs = channels;
    c.outputs = channels;
    c.channels = 1;
    c.frames = frames;
    REQUIRE(node.process(c) == ProcessStatus::Continue);
    CHECK(std::count(buffer.begin(), buffer.end(), buffer[0]) == frames);
    return buffer[0];
}

} // namespace

TEST_CASE("PluginNode: SEGUE_PROCESS_OFFLINE on every call of an offline activation, and only then",
          "[plugins][host]") {
    auto library = PluginLibrary::fromFactory(segue::sdk::factoryOf<RenderModeProbe>());
    Result<std::unique_ptr<PluginInstance>> instance =
        PluginInstance::create(library, "org.segue.test.render-mode");
    REQUIRE(instance);
    PluginNode node(std::move(*instance));

    REQUIRE(node.prepare(NodePrepare{.sampleRate = 48000, .maxBlockFrames = 64, .channels = 1}));
    CHECK(firstSample(node, 64) == 0.25f); // the default: real time

    REQUIRE(node.prepare(NodePrepare{
        .sampleRate = 48000, .maxBlockFrames = 64, .channels = 1, .renderMode = RenderMode::Offline}));
    for (int frames : {64, 1, 17})
        CHECK(firstSample(node, frames) == 0.625f);

    REQUIRE(node.prepare(NodePrepare{
        .sampleRate = 48000, .maxBlockFrames = 64, .channels = 1, .renderMode = RenderMode::RealTime}));
    CHECK(firstSample(node, 64) == 0.25f);
    CHECK_FALSE(node.faulted());
}

namespace {

// An instrument that sizes itself in activate() from a parameter, as a delay sizes its line: its output
// is the value param(0) had inside activate().
class ActivateProbe : public segue::sdk::Plugin {
public:
    static const segue_plugin_descriptor descriptor;
    explicit ActivateProbe(const segue_host* host) : Plugin(host, &descriptor) {
        addParam(segue::sdk::numberParam(0, "size", "", 0.0, 10.0, 1.0));
        setAudioPorts(0, 1, false);
    }

private:
    bool activate(double, uint32_t, uint32_t) override {
        m_seen = float(param(0));
        return true;
    }
    void render(const segue::sdk::AudioBlock& block) override {
        std::fill(block.out(0), block.out(0) + block.frames, m_seen);
    }
    float m_seen = -1.0f;
};

const segue_plugin_descriptor ActivateProbe::descriptor = {SEGUE_PLUGIN_VERSION_INIT,
                                                           "org.segue.test.activate-params",
                                                           "Activate parameter probe",
                                                           "Segue tests",
                                                           "1.0.0",
                                                           "",
                                                           SEGUE_PLUGIN_INSTRUMENT,
                                                           kFeatures};

} // namespace

TEST_CASE("Plugin helper: param() inside activate() reads the values set before it", "[plugins][host]") {
    auto library = PluginLibrary::fromFactory(segue::sdk::factoryOf<ActivateProbe>());
    Result<std::unique_ptr<PluginInstance>> instance =
        PluginInstance::create(library, "org.segue.test.activate-params");
    REQUIRE(instance);
    PluginNode node(std::move(*instance));
    REQUIRE(node.prepare(NodePrepare{.sampleRate = 48000, .maxBlockFrames = 64, .channels = 1}));
    CHECK(firstSample(node, 64) == 1.0f);    // the default
    REQUIRE(node.setParameter("size", 7.0)); // before the next activation (scene params, state)
    REQUIRE(node.prepare(NodePrepare{.sampleRate = 48000, .maxBlockFrames = 64, .channels = 1}));
    CHECK(firstSample(node, 64) == 7.0f); // was 1: the previous activation's value
}
