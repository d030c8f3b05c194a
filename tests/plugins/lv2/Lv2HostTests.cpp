// LV2 hosting through the bridge (plugins/lv2): real Debian LV2 plug-ins as PluginNodes.
//
// The plug-ins come from Debian packages (swh-lv2, mda-lv2); a test whose plug-in is not installed says
// so and passes without checking (CI installs them). The refused-plug-in test makes its own bundle.
#include "segue/plugins/Lv2Host.h"
#include "segue/plugins/PluginHost.h"
#include "segue/plugins/PluginNode.h"
#include "segue/plugins/Validator.h"

#include <catch2/catch.hpp>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

using namespace segue;
using namespace segue::plugins;

const char* kAmp = "lv2:http://plugin.org.uk/swh-plugins/amp";
const char* kLimiter = "lv2:http://plugin.org.uk/swh-plugins/fastLookaheadLimiter";
const char* kJx10 = "lv2:http://drobilla.net/plugins/mda/JX10";
const char* kDx10 = "lv2:http://drobilla.net/plugins/mda/DX10";
const char* kMbeq = "lv2:http://plugin.org.uk/swh-plugins/mbeq";

bool installed(const char* id, const char* package) {
    if (lv2::findPlugin(id)) return true;
    WARN(std::string("skipped: LV2 plug-in ") + id + " is not installed (Debian package " + package + ")");
    return false;
}

// A node with `channels` and blocks of `maxFrames`; renders blocks with the given input and events.
struct Rig {
    std::shared_ptr<PluginNode> node;
    int channels = 2;
    std::vector<std::vector<float>> buffers;
    std::vector<float*> pointers;

    Rig(const std::string& id, int maxFrames, int rate = 48000) {
        Result<std::shared_ptr<PluginNode>> created = PluginNode::create(id);
        REQUIRE(created);
        node = *created;
        REQUIRE(node->prepare(
            NodePrepare{.sampleRate = rate, .maxBlockFrames = maxFrames, .channels = channels}));
        buffers.assign(size_t(channels), std::vector<float>(size_t(maxFrames), 0.0f));
        for (auto& b : buffers)
            pointers.push_back(b.data());
    }

    // In place, like the engine: the buffers hold the input and receive the output.
    ProcessStatus block(int frames, float input, const std::vector<NodeEvent>& events = {},
                        int64_t engineFrame = 0) {
        for (auto& b : buffers)
            std::fill(b.begin(), b.begin() + frames, input);
        ProcessContext c;
        c.inputs = pointers.data();
        c.outputs = pointers.data();
        c.channels = channels;
        c.frames = frames;
        c.events = events.empty() ? nullptr : events.data();
        c.eventCount = int(events.size());
        c.engineFrame = engineFrame;
        c.inputSilent = input == 0.0f;
        return node->process(c);
    }
};

uint32_t paramId(PluginNode& node, const std::string& name) {
    const ParamDesc* p = node.instance().findParam(name);
    REQUIRE(p != nullptr);
    return p->id;
}

NodeEvent paramEvent(int frame, uint32_t id, double value) {
    NodeEvent e;
    e.frameOffset = frame;
    e.type = NodeEventType::Parameter;
    e.parameterId = id;
    e.value = value;
    return e;
}

NodeEvent midiEvent(int frame, uint8_t status, uint8_t data1, uint8_t data2) {
    NodeEvent e;
    e.frameOffset = frame;
    e.type = NodeEventType::Midi;
    e.midi[0] = status, e.midi[1] = data1, e.midi[2] = data2;
    return e;
}

} // namespace

TEST_CASE("lv2: an effect's parameter change lands on the exact frame", "[plugins][lv2]") {
    if (!installed(kAmp, "swh-lv2")) return;
    Rig rig(kAmp, 512);
    const uint32_t gain = paramId(*rig.node, "gain");
    CHECK(rig.node->instance().info().kind == PluginKind::Effect);
    // -6.0206 dB halves the amplitude; the change is at frame 137 of a 512-frame block.
    REQUIRE(rig.block(512, 0.5f, {paramEvent(0, gain, 0.0)}) == ProcessStatus::Continue);
    REQUIRE(rig.block(512, 0.5f, {paramEvent(137, gain, -20.0 * std::log10(2.0))}) ==
            ProcessStatus::Continue);
    for (int c = 0; c < rig.channels; ++c) {
        const std::vector<float>& y = rig.buffers[size_t(c)];
        for (int i = 0; i < 137; ++i)
            REQUIRE(y[size_t(i)] == Approx(0.5).margin(1e-6));
        for (int i = 137; i < 512; ++i)
            REQUIRE(y[size_t(i)] == Approx(0.25).margin(1e-6));
    }
    CHECK_FALSE(rig.node->faulted());
}

TEST_CASE("lv2: a MIDI note-on at an exact frame starts the synth's output there", "[plugins][lv2]") {
    // mda DX10 starts a note at the event's frame (mda JX10 does not: it starts notes on its own 32-frame
    // grid, which is the plug-in's behaviour, not the host's).
    if (!installed(kDx10, "mda-lv2")) return;
    for (int frame : {0, 1, 200, 511}) {
        Rig rig(kDx10, 512);
        CHECK(rig.node->instance().info().kind == PluginKind::Instrument);
        CHECK(rig.node->latencyFrames() == 0);
        REQUIRE(rig.block(512, 0.0f) == ProcessStatus::Continue); // silence before
        for (const auto& b : rig.buffers)
            CHECK(*std::max_element(b.begin(), b.end()) == 0.0f);
        rig.block(512, 0.0f, {midiEvent(frame, 0x90, 60, 100)}, 512);
        std::vector<float> y = rig.buffers[0];
        rig.block(512, 0.0f, {}, 1024);
        y.insert(y.end(), rig.buffers[0].begin(), rig.buffers[0].end());
        const auto first = std::find_if(y.begin(), y.end(), [](float v) { return v != 0.0f; });
        INFO("note-on at frame " << frame);
        REQUIRE(first != y.end());
        // Exactly 0 before the note; sounding from its frame (an envelope that starts at 0 makes the very
        // first sample 0, so the first non-zero sample is the frame or the next one).
        CHECK(first - y.begin() >= frame);
        CHECK(first - y.begin() <= frame + 1);
        float peak = 0.0f;
        for (float v : y)
            peak = std::max(peak, std::fabs(v));
        CHECK(peak > 0.01f); // audible (above -40 dBFS) within 1024 frames
    }
}

TEST_CASE("lv2: the reported latency is the measured impulse delay, to the frame", "[plugins][lv2]") {
    if (!installed(kLimiter, "swh-lv2")) return;
    for (int rate : {44100, 48000, 96000}) {
        Rig rig(kLimiter, 256, rate);
        const int latency = rig.node->latencyFrames();
        INFO("rate " << rate << ", reported latency " << latency);
        REQUIRE(latency > 0);
        // An impulse (-12 dBFS, under the limit) at frame 0, then silence.
        std::vector<float> y;
        for (int b = 0; b < 64 && int(y.size()) < latency + 1024; ++b) {
            std::vector<float> x(256, 0.0f);
            for (auto& buf : rig.buffers)
                std::fill(buf.begin(), buf.end(), 0.0f);
            if (b == 0)
                for (auto& buf : rig.buffers)
                    buf[0] = 0.25f;
            ProcessContext c;
            c.inputs = rig.pointers.data();
            c.outputs = rig.pointers.data();
            c.channels = rig.channels;
            c.frames = 256;
            c.engineFrame = int64_t(b) * 256;
            rig.node->process(c);
            y.insert(y.end(), rig.buffers[0].begin(), rig.buffers[0].end());
        }
        float peak = 0.0f;
        for (float v : y)
            peak = std::max(peak, std::fabs(v));
        REQUIRE(peak > 0.0f);
        const auto first =
            std::find_if(y.begin(), y.end(), [&](float v) { return std::fabs(v) > 1e-3f * peak; });
        CHECK(first - y.begin() == latency);
    }
}

TEST_CASE("lv2: state round trip restores the parameters byte for byte", "[plugins][lv2]") {
    if (!installed(kJx10, "mda-lv2")) return;
    Result<std::shared_ptr<PluginNode>> a = PluginNode::create(kJx10);
    REQUIRE(a);
    PluginInstance& ia = (*a)->instance();
    REQUIRE(ia.params().size() >= 20);
    std::vector<std::pair<uint32_t, double>> values;
    for (size_t i = 0; i < ia.params().size(); ++i) {
        const ParamDesc& p = ia.params()[i];
        const double t = double((i * 7) % 10) / 9.0;
        values.emplace_back(p.id, p.stepped() ? std::round(p.minValue + t * (p.maxValue - p.minValue))
                                              : p.minValue + t * (p.maxValue - p.minValue));
    }
    ia.setParams(values);
    Result<std::string> saved = ia.saveState();
    REQUIRE(saved);
    CHECK(saved->rfind("segue-lv2-state 1\n", 0) == 0);

    Result<std::shared_ptr<PluginNode>> b = PluginNode::create(kJx10);
    REQUIRE(b);
    PluginInstance& ib = (*b)->instance();
    REQUIRE(ib.loadState(*saved));
    Result<std::string> again = ib.saveState();
    REQUIRE(again);
    CHECK(*again == *saved);
    for (const auto& [id, v] : values) {
        Result<double> got = ib.paramValue(id);
        REQUIRE(got);
        CHECK(*got == Approx(v).margin(1e-6 * (1.0 + std::fabs(v))));
    }
    // And the restored instance renders like the original, sample for sample.
    REQUIRE((*a)->prepare(NodePrepare{.sampleRate = 48000, .maxBlockFrames = 256, .channels = 2}));
    REQUIRE((*b)->prepare(NodePrepare{.sampleRate = 48000, .maxBlockFrames = 256, .channels = 2}));
    std::vector<float> ya(256), yb(256), zero(256, 0.0f);
    float* outA[2] = {ya.data(), zero.data()};
    float* outB[2] = {yb.data(), zero.data()};
    const NodeEvent on = midiEvent(10, 0x90, 64, 90);
    for (auto [node, out] : {std::pair{*a, outA}, std::pair{*b, outB}}) {
        std::fill(out[0], out[0] + 256, 0.0f);
        ProcessContext c;
        c.inputs = out;
        c.outputs = out;
        c.channels = 1;
        c.frames = 256;
        c.events = &on;
        c.eventCount = 1;
        node->process(c);
    }
    CHECK(ya == yb);
    // Garbage, truncated and another plug-in's states are refused and change nothing.
    CHECK_FALSE(ib.loadState("not a state"));
    CHECK_FALSE(ib.loadState(saved->substr(0, saved->size() / 2)));
    std::string other = *saved;
    other.replace(other.find("JX10"), 4, "DX10");
    CHECK_FALSE(ib.loadState(other));
    Result<std::string> unchanged = ib.saveState();
    REQUIRE(unchanged);
    CHECK(*unchanged == *saved);
}

TEST_CASE("lv2: a plug-in requiring a feature Segue lacks is refused with the reason", "[plugins][lv2]") {
    // A bundle of our own: a plug-in that requires an unknown feature (its binary need not exist: it is
    // refused before anything is loaded).
    namespace fs = std::filesystem;
    const fs::path dir = fs::temp_directory_path() / ("segue-lv2-refused-" + std::to_string(getpid()));
    fs::create_directories(dir / "refused.lv2");
    std::ofstream(dir / "refused.lv2" / "manifest.ttl")
        << "@prefix lv2: <http://lv2plug.in/ns/lv2core#> .\n"
           "<http://segue.test/lv2/refused> a lv2:Plugin ; lv2:binary <refused.so> ; "
           "<http://www.w3.org/2000/01/rdf-schema#seeAlso> <refused.ttl> .\n";
    std::ofstream(dir / "refused.lv2" / "refused.ttl")
        << "@prefix lv2: <http://lv2plug.in/ns/lv2core#> .\n"
           "@prefix doap: <http://usefulinc.com/ns/doap#> .\n"
           "<http://segue.test/lv2/refused> a lv2:Plugin ; doap:name \"Refused\" ;\n"
           "  lv2:requiredFeature <http://segue.test/ns#unobtainium> ;\n"
           "  lv2:port [ a lv2:AudioPort, lv2:InputPort ; lv2:index 0 ; lv2:symbol \"in\" ; lv2:name \"In\" "
           "] ,\n"
           "           [ a lv2:AudioPort, lv2:OutputPort ; lv2:index 1 ; lv2:symbol \"out\" ; lv2:name "
           "\"Out\" ] .\n";
    const char* previous = std::getenv("LV2_PATH");
    const std::string saved = previous ? previous : "";
    setenv("LV2_PATH", dir.c_str(), 1);
    ValidateOptions options;
    options.path = "lv2:http://segue.test/lv2/refused";
    options.timeoutSeconds = 30.0;
    Result<ValidateReport> report = validatePlugins(options);
    if (previous)
        setenv("LV2_PATH", saved.c_str(), 1);
    else
        unsetenv("LV2_PATH");
    fs::remove_all(dir);
    REQUIRE(report);
    REQUIRE(report->results.size() == 1); // nothing runs after a failed load
    const TestResult& load = report->results[0];
    CHECK(load.test == "load");
    CHECK_FALSE(load.passed);
    INFO(load.reason);
    CHECK(load.reason.find("refused: requires feature http://segue.test/ns#unobtainium") !=
          std::string::npos);
}

TEST_CASE("lv2: a plug-in whose binary does not load with RTLD_NOW fails the load test, not the tool",
          "[plugins][lv2]") {
    if (!installed(kMbeq, "swh-lv2")) return;
    ValidateOptions options;
    options.path = kMbeq;
    options.timeoutSeconds = 30.0;
    Result<ValidateReport> report = validatePlugins(options);
    REQUIRE(report);
    REQUIRE(report->results.size() == 1);
    CHECK(report->results[0].test == "load");
    CHECK_FALSE(report->results[0].passed);
    INFO(report->results[0].reason);
    CHECK(report->results[0].reason.find("undefined symbol") != std::string::npos);
    // And creating it in this process fails cleanly with no instance left behind.
    Result<std::shared_ptr<PluginNode>> node = PluginNode::create(kMbeq);
    CHECK_FALSE(node);
}

TEST_CASE("lv2: a plug-in whose audio ports do not match a 5.1 bus is refused, named with the counts",
          "[plugins][lv2][layout]") {
    if (!installed(kAmp, "swh-lv2")) return;
    Result<std::shared_ptr<PluginNode>> amp = PluginNode::create(kAmp);
    REQUIRE(amp);
    const Result<void> refused =
        (*amp)->prepare(NodePrepare{.sampleRate = 48000, .maxBlockFrames = 256, .channels = 6});
    REQUIRE_FALSE(refused);
    CHECK(refused.error().message ==
          std::string("plug-in '") + kAmp +
              "' (effect) takes 1 input and 1 output channels, the bus carries 6 (on a bus of more than 2 "
              "channels a "
              "plug-in must take exactly the bus's channels, declared through segue.audio-ports/1)");
    // The same node prepares for a stereo bus (a mono plug-in feeds both channels there).
    CHECK((*amp)->prepare(NodePrepare{.sampleRate = 48000, .maxBlockFrames = 256, .channels = 2}));
    if (!installed(kJx10, "mda-lv2")) return;
    Result<std::shared_ptr<PluginNode>> jx10 = PluginNode::create(kJx10);
    REQUIRE(jx10);
    const Result<void> synth =
        (*jx10)->prepare(NodePrepare{.sampleRate = 48000, .maxBlockFrames = 256, .channels = 8});
    REQUIRE_FALSE(synth);
    CHECK_THAT(synth.error().message,
               Catch::StartsWith(std::string("plug-in '") + kJx10 +
                                 "' (instrument) takes 2 output channels, the bus carries 8"));
}
