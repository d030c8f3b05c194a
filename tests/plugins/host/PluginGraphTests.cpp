// Plug-ins in the mixer graph (segue/plugins/PluginNode.h), driven by scene files and the engine:
// sample-accurate parameter automation and MIDI from the timeline, latency, fault containment, the
// skipping rule, and no allocation or lock while the engine renders built-in plug-ins.
#include "../support/PluginTestUtil.h"

#include "segue/core/Scene.h"
#include "segue/plugins/PluginNode.h"

#include <catch2/catch.hpp>

#include <dlfcn.h>

#include <cmath>
#include <fstream>

using namespace segue;
using namespace segue::plugins;

namespace {

struct Render {
    std::vector<float> out; // interleaved stereo
    std::vector<EngineEvent> events;
    EngineStats stats;
    float at(int64_t frame, int channel) const { return out[size_t(frame) * 2 + size_t(channel)]; }
};

// Parses `sceneJson` (sounds relative to `dir`), renders `frames` in blocks of `block` with the timeline.
// `watch` counts allocations and locks inside Engine::render (through the test binary's interposer).
Render renderScene(const std::string& dir, const std::string& sceneJson, int64_t frames, int block,
                   bool watch = false, long* allocations = nullptr, long* locks = nullptr) {
    (void)test::registryWithTestPlugins();
    const std::string path = dir + "/scene.json";
    std::ofstream(path) << sceneJson;
    Result<SceneDesc> desc = loadSceneFile(path);
    if (!desc) FAIL(desc.error().message);
    auto engine = Engine::create(
        EngineConfig{.sampleRate = 48000, .blockFrames = block, .renderMode = RenderMode::Offline});
    REQUIRE(engine.ok());
    Result<SceneInstance> instance = applyScene(**engine, *desc);
    if (!instance) FAIL(instance.error().message);
    SceneTimeline timeline(*desc, *instance);
    Render r;
    r.out.assign(size_t(frames) * 2, 0.0f);
    const long a0 = rt::g_allocations.load(), l0 = rt::g_locks.load();
    for (int64_t done = 0; done < frames;) {
        const int n = int(std::min<int64_t>(block, frames - done));
        timeline.dispatch(**engine, done + n);
        (*engine)->waitForStreams(n);
        rt::t_watching = watch;
        (*engine)->render(r.out.data() + size_t(done) * 2, n);
        rt::t_watching = false;
        (*engine)->update();
        for (const EngineEvent& e : (*engine)->takeEvents())
            r.events.push_back(e);
        done += n;
    }
    if (allocations) *allocations = rt::g_allocations.load() - a0;
    if (locks) *locks = rt::g_locks.load() - l0;
    r.stats = (*engine)->stats();
    return r;
}

std::string soundsDir() {
    const std::string dir = test::makeTempDir("plugin-graph");
    // 0.9 DC (loud: panned hard left it makes the NaN test plug-in fail), a 0.3 sine, an impulse of 0.5.
    test::writeWav(dir + "/loud.wav", std::vector<float>(9600, 0.9f), 1, 48000);
    test::writeWav(dir + "/tone.wav", test::sine(441.0, 48000, 24000, 1, 0.3), 1, 48000);
    std::vector<float> impulse(2000, 0.0f);
    impulse[0] = 0.5f;
    test::writeWav(dir + "/impulse.wav", impulse, 1, 48000);
    return dir;
}

int countFaults(const Render& r) {
    int n = 0;
    for (const EngineEvent& e : r.events)
        n += e.type == EngineEventType::PluginFault ? 1 : 0;
    return n;
}

} // namespace

TEST_CASE("PluginNode: parameter automation and MIDI from the scene timeline land on their frames",
          "[plugins][graph]") {
    const std::string dir = soundsDir();
    const std::string scene = R"({"segue_scene": 1,
      "buses": [{"id": "inst", "inserts": [{"type": "plugin", "id": "org.segue.test.probe"}]}],
      "events": [
        {"frame": 1000, "set": "param", "bus": "inst", "insert": 0, "param": "level", "value": 0.25},
        {"frame": 1234, "note": 60, "velocity": 90, "length_frames": 333, "bus": "inst", "insert": 0},
        {"frame": 1500, "midi": [177, 7, 100], "bus": "inst", "insert": 0},
        {"frame": 2000, "set": "param", "bus": "inst", "insert": 0, "param": "level", "value": 0.75, "ramp_frames": 100},
        {"frame": 3001, "midi": [224, 0, 64], "bus": "inst", "insert": 0}
      ]})";
    // The same frames whatever the block size: primes, 1, larger than the events' spacing.
    for (int block : {256, 97, 1, 1024}) {
        DYNAMIC_SECTION("blocks of " << block) {
            const Render r = renderScene(dir, scene, 4096, block);
            // Channel 0: the parameter. 0 (default) before 1000, 0.25 from 1000 on, then the ramp's points on
            // the absolute 32-frame grid: 2000 (its start, 0.25), 2016, 2048, 2080 and its end at 2100
            // (0.75).
            CHECK(r.at(999, 0) == 0.0f);
            CHECK(r.at(1000, 0) == 0.25f);
            CHECK(r.at(1999, 0) == 0.25f);
            CHECK(r.at(2000, 0) == 0.25f);
            CHECK(r.at(2015, 0) == 0.25f);
            CHECK(r.at(2016, 0) == float(0.25 + 0.5 * 16.0 / 100.0));
            CHECK(r.at(2047, 0) == float(0.25 + 0.5 * 16.0 / 100.0));
            CHECK(r.at(2048, 0) == float(0.25 + 0.5 * 48.0 / 100.0));
            CHECK(r.at(2080, 0) == float(0.25 + 0.5 * 80.0 / 100.0));
            CHECK(r.at(2099, 0) == float(0.25 + 0.5 * 80.0 / 100.0));
            CHECK(r.at(2100, 0) == 0.75f);
            CHECK(r.at(4095, 0) == 0.75f);
            int steps = 0;
            for (int64_t f = 1; f < 4096; ++f)
                steps += r.at(f, 0) != r.at(f - 1, 0) ? 1 : 0;
            CHECK(steps == 5); // 1000, 2016, 2048, 2080, 2100
            // Channel 1: each MIDI message at its frame, with its bytes.
            std::vector<std::pair<int64_t, float>> midi;
            for (int64_t f = 0; f < 4096; ++f)
                if (r.at(f, 1) != 0.0f) midi.emplace_back(f, r.at(f, 1));
            REQUIRE(midi.size() == 4);
            const auto code = [](int status, int d1, int d2) {
                return (float(status) + float(d1) / 128.0f + float(d2) / 16384.0f) / 256.0f;
            };
            CHECK(midi[0].first == 1234);
            CHECK(midi[0].second == code(0x90, 60, 90));
            CHECK(midi[1].first == 1500);
            CHECK(midi[1].second == code(0xB1, 7, 100));
            CHECK(midi[2].first == 1567); // the note's off: 1234 + 333
            CHECK(midi[2].second == code(0x80, 60, 0));
            CHECK(midi[3].first == 3001);
            CHECK(midi[3].second == code(0xE0, 0, 64));
            CHECK(countFaults(r) == 0);
        }
    }
}

TEST_CASE("PluginNode: a CC mapped in the scene automates a parameter at the CC's frame",
          "[plugins][graph]") {
    const std::string dir = soundsDir();
    const Render r = renderScene(dir, R"({"segue_scene": 1,
      "buses": [{"id": "inst", "inserts": [{"type": "plugin", "id": "org.segue.test.probe", "cc_map": {"74": "level"}}]}],
      "events": [{"frame": 700, "midi": [176, 74, 127], "bus": "inst", "insert": 0},
                 {"frame": 900, "midi": [176, 74, 0], "bus": "inst", "insert": 0}]})",
                                 1024, 128);
    // CC 74 -> level = min + cc / 127 * (max - min), instead of reaching the plug-in as MIDI.
    CHECK(r.at(699, 0) == 0.0f);
    CHECK(r.at(700, 0) == 1.0f);
    CHECK(r.at(899, 0) == 1.0f);
    CHECK(r.at(900, 0) == -1.0f);
    for (int64_t f = 0; f < 1024; ++f)
        CHECK(r.at(f, 1) == 0.0f);
}

TEST_CASE("PluginNode: a latency-declaring plug-in reports it, and the engine delays the dry path to match",
          "[plugins][graph]") {
    const std::string dir = soundsDir();
    // The same impulse at frame 500 through a dry bus and through the 48-frame delay that declares 48:
    // the engine compensates, so both arrive 48 frames late, together.
    const Render r = renderScene(dir, R"({"segue_scene": 1,
      "sounds": [{"id": "imp", "file": "impulse.wav"}],
      "buses": [{"id": "dry"}, {"id": "late", "inserts": [{"type": "plugin", "id": "org.segue.test.latency"}]}],
      "events": [{"frame": 500, "play": "imp", "bus": "dry", "pan": -1},
                 {"frame": 500, "play": "imp", "bus": "late", "pan": 1}]})",
                                 2048, 100);
    int64_t dryAt = -1, lateAt = -1;
    for (int64_t f = 0; f < 2048; ++f) {
        if (dryAt < 0 && r.at(f, 0) != 0.0f) dryAt = f;
        if (lateAt < 0 && r.at(f, 1) != 0.0f) lateAt = f;
    }
    CHECK(dryAt == 548);
    CHECK(lateAt == 548);
    CHECK(r.at(548, 1) == r.at(548, 0)); // delayed, not changed
    CHECK(r.at(548, 0) != 0.0f);

    Result<std::shared_ptr<PluginNode>> node = PluginNode::create("org.segue.test.latency");
    REQUIRE(node.ok());
    CHECK((*node)->latencyFrames() == 0); // known after activation
    REQUIRE((*node)->prepare(NodePrepare{.sampleRate = 48000, .maxBlockFrames = 256, .channels = 2}).ok());
    CHECK((*node)->latencyFrames() == 48);
    CHECK((*node)->tailFrames() == 48);
}

TEST_CASE(
    "PluginNode: a faulted plug-in with latency is bypassed with its delay: the mix stays bit-identical",
    "[plugins][graph]") {
    const std::string dir = soundsDir();
    // A tone through a dry bus and through the 48-frame delay; one delay faults at frame 6000. The engine
    // compensated the dry path for 48 frames, so the bypass must keep delaying by 48.
    const auto scene = [](const char* id) {
        return std::string(R"({"segue_scene": 1,
      "sounds": [{"id": "tone", "file": "tone.wav"}],
      "buses": [{"id": "dry"}, {"id": "late", "inserts": [{"type": "plugin", "id": ")") +
               id + R"("}]}],
      "events": [{"frame": 100, "play": "tone", "bus": "dry", "pan": -1},
                 {"frame": 100, "play": "tone", "bus": "late", "pan": 1}]})";
    };
    const Render healthy = renderScene(dir, scene("org.segue.test.latency"), 24000, 256);
    const Render faulty = renderScene(dir, scene("org.segue.test.latency-fault"), 24000, 256);
    REQUIRE(countFaults(faulty) == 1);
    REQUIRE(faulty.out.size() == healthy.out.size());
    size_t differing = 0;
    for (size_t i = 0; i < healthy.out.size(); ++i)
        differing += std::memcmp(&healthy.out[i], &faulty.out[i], sizeof(float)) != 0;
    CHECK(differing == 0); // without the delay, every frame from 5888 on differed
    CHECK(healthy.at(7000, 1) != 0.0f);
}

namespace {

// Two buses of music and a third bus with `badInsert` (or none): the mix of the other two must not change.
std::string faultScene(const std::string& badInsert, const std::string& extraEvents = "") {
    return std::string(R"({"segue_scene": 1,
      "sounds": [{"id": "tone", "file": "tone.wav"}, {"id": "loud", "file": "loud.wav"}],
      "buses": [{"id": "music", "inserts": [{"type": "plugin", "id": "org.segue.filter", "params": {"cutoff_hz": 2500}}]},
                {"id": "verb", "inserts": [{"type": "plugin", "id": "org.segue.reverb"}]},
                {"id": "bad", "gain_db": -6, "inserts": [)") +
           badInsert + R"(]}],
      "events": [{"frame": 0, "play": "tone", "bus": "music"},
                 {"frame": 300, "play": "tone", "bus": "verb", "pan": 0.5},
                 {"frame": 1000, "play": "loud", "bus": "bad", "pan": -1})" +
           extraEvents + "]}";
}

} // namespace

TEST_CASE("PluginNode: a NaN-producing plug-in is bypassed, reported once, and the mix stays bit-identical",
          "[plugins][graph]") {
    const std::string dir = soundsDir();
    const Render clean = renderScene(dir, faultScene(""), 24000, 256);
    const Render faulty =
        renderScene(dir, faultScene(R"({"type": "plugin", "id": "org.segue.test.nan"})"), 24000, 256);
    // NaN from the first loud block (frame 1000, in the block at 768): bypassed from then on, as if absent.
    REQUIRE(countFaults(faulty) == 1);
    for (const EngineEvent& e : faulty.events) {
        if (e.type != EngineEventType::PluginFault) continue;
        CHECK(e.frame == 768);
        CHECK(e.insert == 0);
        CHECK(e.bus.valid());
    }
    CHECK(faulty.stats.faultyNodes == 1);
    CHECK(clean.stats.faultyNodes == 0);
    CHECK(countFaults(clean) == 0);
    REQUIRE(faulty.out.size() == clean.out.size());
    size_t differing = 0;
    for (size_t i = 0; i < clean.out.size(); ++i)
        differing += std::memcmp(&clean.out[i], &faulty.out[i], sizeof(float)) != 0;
    CHECK(differing == 0);
    for (float x : faulty.out)
        REQUIRE(std::isfinite(x));
}

TEST_CASE("PluginNode: an exception across the ABI is contained the same way", "[plugins][graph]") {
    const std::string dir = soundsDir();
    // The throwing transformer is unity gain until a program change (frame 5000) makes it throw.
    const std::string pc = R"(, {"frame": 5000, "midi": [192, 3], "bus": "bad", "insert": 0})";
    const Render faulty =
        renderScene(dir, faultScene(R"({"type": "plugin", "id": "org.segue.test.throw"})", pc), 24000, 128);
    const Render clean = renderScene(dir, faultScene(R"({"type": "gain"})", pc), 24000, 128);
    REQUIRE(countFaults(faulty) == 1);
    for (const EngineEvent& e : faulty.events)
        if (e.type == EngineEventType::PluginFault) CHECK(e.frame == 4992); // the block holding frame 5000
    CHECK(faulty.stats.faultyNodes == 1);
    CHECK(faulty.out == clean.out);

    // The node says why.
    Result<std::shared_ptr<PluginNode>> node = PluginNode::create("org.segue.test.throw");
    REQUIRE(node.ok());
    REQUIRE((*node)->prepare(NodePrepare{.sampleRate = 48000, .maxBlockFrames = 64, .channels = 2}).ok());
    std::vector<float> l(64, 0.1f), r(64, 0.1f);
    float* chans[2] = {l.data(), r.data()};
    NodeEvent pcEvent;
    pcEvent.type = NodeEventType::Midi;
    pcEvent.frameOffset = 10;
    pcEvent.midi[0] = 0xC0;
    pcEvent.midi[1] = 3;
    ProcessContext context;
    context.inputs = chans;
    context.outputs = chans;
    context.channels = 2;
    context.frames = 64;
    context.events = &pcEvent;
    context.eventCount = 1;
    CHECK((*node)->process(context) == ProcessStatus::Faulted);
    CHECK((*node)->faulted());
    CHECK((*node)->faultReason() == FaultReason::ProcessError);
    CHECK(l == std::vector<float>(64, 0.1f)); // the input, untouched
    context.eventCount = 0;
    CHECK((*node)->process(context) == ProcessStatus::Continue); // bypassed, not reported again
}

TEST_CASE("PluginNode: a plug-in whose tail has ended is not called until an event or input",
          "[plugins][graph]") {
    (void)test::registryWithTestPlugins();
    void* library = dlopen(test::testPlugin("probe").c_str(), RTLD_NOW | RTLD_LOCAL);
    REQUIRE(library != nullptr);
    const auto calls = reinterpret_cast<long (*)()>(dlsym(library, "segue_test_counter_calls"));
    REQUIRE(calls != nullptr);

    auto created = Engine::create(
        EngineConfig{.sampleRate = 48000, .blockFrames = 64, .renderMode = RenderMode::Offline});
    REQUIRE(created.ok());
    Engine& engine = **created;
    Result<BusHandle> bus = engine.createBus(BusDesc{.name = "fx"});
    REQUIRE(bus.ok());
    Result<std::shared_ptr<PluginNode>> node = PluginNode::create("org.segue.test.counter");
    REQUIRE(node.ok());
    REQUIRE(engine.setInserts(*bus, {*node}).ok());
    std::vector<float> dc(1000, 0.5f);
    Result<SoundHandle> sound = engine.loadSoundFromMemory(dc, 1, 48000, "dc");
    REQUIRE(sound.ok());

    const long start = calls();
    std::vector<float> out(64 * 2);
    const auto renderBlocks = [&](int blocks) {
        for (int b = 0; b < blocks; ++b) {
            engine.render(out.data(), 64);
            engine.update();
        }
    };
    const auto callsSince = [&](long from) { return calls() - from; };

    // Frames 0..999 sound (blocks 0..15), then silence. The tail is 100 frames, so the instance sleeps on
    // frame 1100 exactly: block 16 is processed (24 + 64 silent frames), block 17 (1088..1151) renders
    // 12 frames and zeros, and block 18, silent, returns SLEEP (the promise of a silent block). Then
    // nothing.
    REQUIRE(engine.play(*sound, PlayParams{.bus = *bus, .startFrame = 0}).valid());
    renderBlocks(40);
    CHECK(callsSince(start) == 19);
    renderBlocks(100);
    CHECK(callsSince(start) == 19);

    // An event wakes it on its frame (5 into its block): that block, the next one, where the tail
    // (58 + 42 frames) ends, and the one that returns SLEEP.
    const uint8_t cc[3] = {0xB0, 1, 64};
    const int64_t eventFrame = engine.renderedFrames() + 10 * 64 + 5;
    engine.sendMidi(*bus, 0, cc, eventFrame);
    renderBlocks(9);
    CHECK(callsSince(start) == 19);
    renderBlocks(40);
    CHECK(callsSince(start) == 19 + 3);

    // Input that is not silent wakes it too: the sound again (1000 frames from a block start: 16 blocks,
    // the last with 24 silent frames), one silent block, the one in which the tail ends, and SLEEP.
    const long beforeSound = calls();
    REQUIRE(
        engine.play(*sound, PlayParams{.bus = *bus, .startFrame = engine.renderedFrames() + 64 * 5}).valid());
    renderBlocks(60);
    CHECK(callsSince(beforeSound) == 16 + 3);
    renderBlocks(20);
    CHECK(callsSince(beforeSound) == 16 + 3);
    dlclose(library);
}

TEST_CASE("PluginNode: the engine renders built-in plug-ins without allocating or locking",
          "[plugins][graph][rt]") {
    REQUIRE(rt::g_interposed.load());
    const std::string dir = soundsDir();
    long allocations = -1, locks = -1;
    const Render r = renderScene(dir, R"({"segue_scene": 1,
      "sounds": [{"id": "tone", "file": "tone.wav"}],
      "buses": [{"id": "synth", "inserts": [{"type": "plugin", "id": "org.segue.synth"},
                                           {"type": "plugin", "id": "org.segue.drive"}]},
                {"id": "fx", "inserts": [{"type": "plugin", "id": "org.segue.filter"},
                                        {"type": "plugin", "id": "org.segue.reverb"}]}],
      "events": [{"frame": 0, "play": "tone", "bus": "fx"},
                 {"frame": 100, "note": 60, "velocity": 100, "length_frames": 20000, "bus": "synth", "insert": 0},
                 {"frame": 4000, "note": 67, "velocity": 70, "length_frames": 9000, "bus": "synth", "insert": 0},
                 {"frame": 2000, "set": "param", "bus": "fx", "insert": 0, "param": "cutoff_hz", "value": 300, "ramp_frames": 12000},
                 {"frame": 9000, "midi": [176, 1, 90], "bus": "synth", "insert": 1}]})",
                                 36000, 256, true, &allocations, &locks);
    CHECK(allocations == 0);
    CHECK(locks == 0);
    CHECK(countFaults(r) == 0);
    float peak = 0.0f;
    for (float x : r.out)
        peak = std::max(peak, std::fabs(x));
    CHECK(peak > 0.01f); // it really rendered something
}
