// The LV2 worker through the bridge in the two render modes (plugins/lv2/src/Lv2Worker.h): offline, work
// scheduled in run() is done inside that process() call and answered after its run(), so the render is
// the same on every run and at every block size; in real time, work runs on the worker thread and
// process() neither allocates nor locks.
//
// The plug-in is the tests' own worker probe (worker-probe.lv2, built with the tests): a MIDI program
// change p makes its worker build a 1000-frame sample, a ramp from p/128 down (work() allocates it: one
// malloc), and a note-on plays the installed sample from its frame. Debian's eg-sampler (lv2-examples)
// uses the worker too, but only for patch:Set messages, which the bridge never sends (it sends MIDI and
// control ports), and for a state restore while active, which the bridge does synchronously.
#include "TestSupport.h"
#include "segue/core/Engine.h"
#include "segue/core/Scene.h"
#include "segue/plugins/Lv2Host.h"
#include "segue/plugins/PluginNode.h"
#include "segue/plugins/PluginScene.h"
#include "segue/plugins/Validator.h"

#include <catch2/catch.hpp>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace {

using namespace segue;
using namespace segue::plugins;

// The LV2 world is scanned once per process: the probe's bundle goes on LV2_PATH before anything in this
// binary can scan it, in front of the caller's LV2_PATH or of lilv's default folders (Debian's lilv).
const bool kProbeOnLv2Path = [] {
    const char* current = std::getenv("LV2_PATH");
    const std::string rest = current && *current
                                 ? current
                                 : "~/.lv2:/usr/lib/x86_64-linux-gnu/lv2:/usr/lib/lv2:/usr/local/lib/lv2";
    setenv("LV2_PATH", (std::string(SEGUE_TEST_LV2_DIR) + ":" + rest).c_str(), 1);
    return true;
}();

const char* kProbe = "lv2:http://segue.test/lv2/worker-probe";
constexpr int kSampleFrames = 1000;

double toDb(double linear) {
    return 20.0 * std::log10(linear);
}

NodeEvent midiEvent(uint8_t status, uint8_t data1, uint8_t data2 = 0) {
    NodeEvent e;
    e.type = NodeEventType::Midi;
    e.midi[0] = status, e.midi[1] = data1, e.midi[2] = data2;
    return e;
}
NodeEvent programChange(uint8_t program) {
    return midiEvent(0xC0, program);
}
NodeEvent noteOn() {
    return midiEvent(0x90, 60, 100);
}

struct Timed {
    int64_t frame; // engine frame
    NodeEvent event;
};

// The probe as a mono node; renders blocks and counts what process() allocates and locks (through the
// test binary's interposer, tests/plugins/support/ValidatorInterpose.cpp).
struct Rig {
    std::shared_ptr<PluginNode> node;
    std::vector<float> buffer;
    int64_t frame = 0;
    long allocations = 0, locks = 0;

    Rig(RenderMode mode, int maxFrames) {
        REQUIRE(kProbeOnLv2Path);
        REQUIRE(lv2::findPlugin(kProbe) != nullptr);
        Result<std::shared_ptr<PluginNode>> created = PluginNode::create(kProbe);
        REQUIRE(created);
        node = *created;
        CHECK(node->instance().info().kind == PluginKind::Instrument);
        prepare(mode, maxFrames);
    }

    void prepare(RenderMode mode, int maxFrames) {
        REQUIRE(node->prepare(NodePrepare{
            .sampleRate = 48000, .maxBlockFrames = maxFrames, .channels = 1, .renderMode = mode}));
        buffer.assign(size_t(maxFrames), 0.0f);
    }

    // One block of `frames` with `events` (offsets inside the block); returns its output.
    std::vector<float> block(int frames, std::vector<NodeEvent> events = {}) {
        std::fill(buffer.begin(), buffer.begin() + frames, 0.0f);
        float* channels[1] = {buffer.data()};
        ProcessContext c;
        c.inputs = channels;
        c.outputs = channels;
        c.channels = 1;
        c.frames = frames;
        c.events = events.empty() ? nullptr : events.data();
        c.eventCount = int(events.size());
        c.engineFrame = frame;
        c.inputSilent = true;
        const long a0 = rt::g_allocations.load(), l0 = rt::g_locks.load();
        rt::t_watching = true;
        const ProcessStatus status = node->process(c);
        rt::t_watching = false;
        allocations += rt::g_allocations.load() - a0;
        locks += rt::g_locks.load() - l0;
        REQUIRE(status == ProcessStatus::Continue);
        frame += frames;
        return std::vector<float>(buffer.begin(), buffer.begin() + frames);
    }
};

struct Render {
    std::vector<float> out;
    std::vector<long> allocationsPerBlock;
};

// `frames` of the probe in blocks of `blockFrames`, the events at their engine frames (sorted).
Render render(RenderMode mode, int blockFrames, int64_t frames, const std::vector<Timed>& timeline) {
    Rig rig(mode, blockFrames);
    Render r;
    size_t next = 0;
    for (int64_t start = 0; start < frames; start += blockFrames) {
        const int n = int(std::min<int64_t>(blockFrames, frames - start));
        std::vector<NodeEvent> events;
        for (; next < timeline.size() && timeline[next].frame < start + n; ++next) {
            NodeEvent e = timeline[next].event;
            e.frameOffset = int(timeline[next].frame - start);
            events.push_back(e);
        }
        const long before = rig.allocations;
        const std::vector<float> y = rig.block(n, events);
        r.out.insert(r.out.end(), y.begin(), y.end());
        r.allocationsPerBlock.push_back(rig.allocations - before);
    }
    CHECK(rig.locks == 0);
    CHECK_FALSE(rig.node->faulted());
    return r;
}

float peakOf(const std::vector<float>& y, size_t from, size_t to) {
    float peak = 0.0f;
    for (size_t i = from; i < to; ++i)
        peak = std::max(peak, std::fabs(y[i]));
    return peak;
}

// Where the output is not exactly 0: [first, last].
std::pair<long, long> soundingRange(const std::vector<float>& y, size_t from, size_t to) {
    long first = -1, last = -1;
    for (size_t i = from; i < to; ++i)
        if (y[i] != 0.0f) {
            if (first < 0) first = long(i);
            last = long(i);
        }
    return {first, last};
}

} // namespace

TEST_CASE("lv2 worker: offline, the work is done in the process() call that scheduled it, and the render is the "
          "same on every run and at every block size",
          "[plugins][lv2]") {
    // Load sample 64 (peak 0.5) at frame 0 and play it at 700; load sample 32 (peak 0.25) at 2500, which
    // frees the first through the worker from work_response(), and play it at 3000.
    const std::vector<Timed> timeline{
        {0, programChange(64)}, {700, noteOn()}, {2500, programChange(32)}, {3000, noteOn()}};
    const int64_t frames = 4096;
    const Render reference = render(RenderMode::Offline, 512, frames, timeline);
    const std::vector<float>& y = reference.out;
    REQUIRE(y.size() == size_t(frames));

    // The first sample sounds from the note's frame exactly, for its 1000 frames, at -6.02 dBFS.
    CHECK(soundingRange(y, 0, 2500) == std::pair<long, long>{700, 700 + kSampleFrames - 1});
    CHECK(y[700] == 0.5f);
    CHECK(toDb(peakOf(y, 0, 2500)) == Approx(-6.0206).margin(1e-4));
    CHECK(y[700 + kSampleFrames - 1] == Approx(0.5 / kSampleFrames).margin(1e-9));
    // The second from 3000, at -12.04 dBFS.
    CHECK(soundingRange(y, 2500, size_t(frames)) == std::pair<long, long>{3000, 3000 + kSampleFrames - 1});
    CHECK(y[3000] == 0.25f);
    CHECK(toDb(peakOf(y, 2500, size_t(frames))) == Approx(-12.0412).margin(1e-4));
    // work() ran inside process(): the block of each program change allocated the sample (1 allocation),
    // and no other block allocated. Blocks of 512: the changes are in blocks 0 and 4 (2048..2559).
    REQUIRE(reference.allocationsPerBlock.size() == 8);
    for (size_t b = 0; b < 8; ++b) {
        INFO("block " << b);
        CHECK(reference.allocationsPerBlock[b] == (b == 0 || b == 4 ? 1 : 0));
    }

    // Again, and at other block sizes (a prime, a small one, 1): bit for bit the same.
    for (int blockFrames : {512, 251, 64, 1}) {
        INFO("blocks of " << blockFrames);
        const Render again = render(RenderMode::Offline, blockFrames, frames, timeline);
        REQUIRE(again.out.size() == y.size());
        const auto diff = std::mismatch(y.begin(), y.end(), again.out.begin());
        INFO("first difference at frame " << (diff.first - y.begin()));
        CHECK(diff.first == y.end());
    }
}

TEST_CASE("lv2 worker: offline, a response is delivered right after the run() that scheduled its work",
          "[plugins][lv2]") {
    // One block of 512. The bridge splits it at the parameter change (frame 300) into two run() calls.
    // The sample loaded at frame 0 is installed after the first run(): the note at 100 (inside that run)
    // finds no sample, the note at 400 (the second run) plays it, at gain 0.5: 0.25, -12.04 dBFS.
    Rig rig(RenderMode::Offline, 512);
    const ParamDesc* gain = rig.node->instance().findParam("gain");
    REQUIRE(gain != nullptr);
    std::vector<NodeEvent> events{programChange(64), noteOn(), {}, noteOn()};
    events[1].frameOffset = 100;
    events[2].type = NodeEventType::Parameter;
    events[2].frameOffset = 300;
    events[2].parameterId = gain->id;
    events[2].value = 0.5;
    events[3].frameOffset = 400;
    const std::vector<float> y = rig.block(512, events);
    CHECK(soundingRange(y, 0, 512) == std::pair<long, long>{400, 511});
    CHECK(y[400] == 0.25f);
    CHECK(toDb(peakOf(y, 0, 512)) == Approx(-12.0412).margin(1e-4));
    CHECK(rig.allocations == 1); // the sample, built inside this process() call
    CHECK(rig.locks == 0);
}

TEST_CASE("lv2 worker: in real time, work runs on the worker thread and process() never allocates or locks",
          "[plugins][lv2]") {
    REQUIRE(rt::g_interposed.load());
    Rig rig(RenderMode::RealTime, 256);
    rig.block(256, {programChange(64)});
    // The answer comes when the worker thread has built the sample: some later block (when depends on
    // the thread, which is what an offline render avoids). A note at frame 0 of every block until then;
    // the bound is only there so a broken worker fails instead of hanging.
    int blocks = 0;
    std::vector<float> y;
    for (; blocks < 20000; ++blocks) {
        y = rig.block(256, {noteOn()});
        if (y[0] != 0.0f) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    INFO("blocks before the sample arrived: " << blocks);
    REQUIRE(y[0] == 0.5f);
    CHECK(toDb(peakOf(y, 0, 256)) == Approx(-6.0206).margin(1e-4));
    CHECK(rig.allocations == 0); // work() allocated on the worker thread
    CHECK(rig.locks == 0);
}

TEST_CASE("lv2 worker: the mode follows each activation (real time, offline, real time again)",
          "[plugins][lv2]") {
    REQUIRE(rt::g_interposed.load());
    Rig rig(RenderMode::RealTime, 256);
    rig.block(256, {programChange(64)}); // the worker thread may or may not have answered
    CHECK(rig.allocations == 0);

    // Offline activation: the request made before is done by now (by the thread or at activation) and
    // answered after the first run(); from the second block the sample plays from the note's frame.
    rig.prepare(RenderMode::Offline, 256);
    rig.allocations = 0;
    rig.block(256);
    NodeEvent note = noteOn();
    note.frameOffset = 17;
    std::vector<float> y = rig.block(256, {note});
    CHECK(soundingRange(y, 0, 256) == std::pair<long, long>{17, 255});
    CHECK(y[17] == 0.5f);
    // And offline, a new load is done in its own block: playable from the next one, allocated inside.
    rig.block(256, {programChange(32)});
    CHECK(rig.allocations == 1);
    y = rig.block(256, {noteOn()});
    CHECK(y[0] == 0.25f);

    // Real time again: the worker thread is back, process() allocates nothing.
    rig.prepare(RenderMode::RealTime, 256);
    rig.allocations = 0;
    rig.block(256, {programChange(96)});
    int blocks = 0;
    for (; blocks < 20000; ++blocks) {
        y = rig.block(256, {noteOn()});
        if (y[0] == 0.75f) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    INFO("blocks before the sample arrived: " << blocks);
    CHECK(y[0] == 0.75f);
    CHECK(rig.allocations == 0);
    CHECK(rig.locks == 0);
}

TEST_CASE("lv2 worker: a scene rendered offline by the engine is the same on every run and at every block "
          "size",
          "[plugins][lv2]") {
    // The path of `segue render`: EngineConfig::renderMode Offline reaches the insert through the scene.
    REQUIRE(lv2::findPlugin(kProbe) != nullptr);
    plugins::registerSceneTypes();
    const std::string path = test::makeTempDir("lv2-worker") + "/scene.json";
    std::ofstream(path) << R"({"segue_scene": 1,
      "buses": [{"id": "inst", "inserts": [{"type": "plugin", "id": "lv2:http://segue.test/lv2/worker-probe"}]}],
      "events": [
        {"frame": 0, "midi": [192, 64], "bus": "inst", "insert": 0},
        {"frame": 700, "note": 60, "velocity": 100, "length_frames": 100, "bus": "inst", "insert": 0},
        {"frame": 2500, "midi": [192, 32], "bus": "inst", "insert": 0},
        {"frame": 3000, "note": 60, "velocity": 100, "length_frames": 100, "bus": "inst", "insert": 0}
      ]})";
    Result<SceneDesc> desc = loadSceneFile(path);
    if (!desc) FAIL(desc.error().message);
    const int64_t frames = 4096;
    const auto renderScene = [&](int blockFrames) {
        auto engine = Engine::create(
            EngineConfig{.sampleRate = 48000, .blockFrames = blockFrames, .renderMode = RenderMode::Offline});
        REQUIRE(engine.ok());
        Result<SceneInstance> instance = applyScene(**engine, *desc);
        if (!instance) FAIL(instance.error().message);
        SceneTimeline timeline(*desc, *instance);
        std::vector<float> out(size_t(frames) * 2, 0.0f); // interleaved stereo
        for (int64_t done = 0; done < frames;) {
            const int n = int(std::min<int64_t>(blockFrames, frames - done));
            timeline.dispatch(**engine, done + n);
            (*engine)->waitForStreams(n);
            (*engine)->render(out.data() + size_t(done) * 2, n);
            (*engine)->update();
            done += n;
        }
        CHECK((*engine)->stats().faultyNodes == 0);
        return out;
    };
    const std::vector<float> reference = renderScene(512);
    // The probe is mono: both channels carry it, sounding from the notes' frames exactly.
    std::vector<float> left(static_cast<size_t>(frames), 0.0f);
    for (size_t i = 0; i < size_t(frames); ++i)
        left[i] = reference[2 * i];
    CHECK(soundingRange(left, 0, 2500) == std::pair<long, long>{700, 700 + kSampleFrames - 1});
    CHECK(soundingRange(left, 2500, size_t(frames)) == std::pair<long, long>{3000, 3000 + kSampleFrames - 1});
    CHECK(reference[2 * 700 + 1] == reference[2 * 700]);
    // A bus at 0 dB: the samples' own peaks.
    CHECK(toDb(peakOf(left, 0, 2500)) == Approx(-6.0206).margin(1e-4));
    CHECK(toDb(peakOf(left, 2500, size_t(frames))) == Approx(-12.0412).margin(1e-4));
    for (int blockFrames : {512, 251, 1}) {
        INFO("blocks of " << blockFrames);
        const std::vector<float> again = renderScene(blockFrames);
        const auto diff = std::mismatch(reference.begin(), reference.end(), again.begin());
        INFO("first difference at sample " << (diff.first - reference.begin()));
        CHECK(diff.first == reference.end());
    }
}

namespace {

// What is written to stderr (file descriptor 2) while `body` runs: fd 2 goes to a temporary file meanwhile.
template <class Body> std::string stderrDuring(Body body) {
    std::fflush(stderr);
    char path[] = "/tmp/segue-lv2-log-XXXXXX";
    const int file = mkstemp(path);
    REQUIRE(file >= 0);
    const int saved = dup(2);
    REQUIRE(saved >= 0);
    dup2(file, 2);
    body();
    std::fflush(stderr);
    dup2(saved, 2);
    close(saved);
    std::ifstream in(path, std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    close(file);
    unlink(path);
    return text;
}

} // namespace

TEST_CASE("lv2 log: a worker response or inline work that logs after run() never writes from process() or "
          "reset()",
          "[plugins][lv2]") {
    // Offline, the probe's work() runs inline and its work_response() after each run(), both inside the
    // process() call, and both log a line through the host's log: the bridge drops them (no I/O on the
    // audio thread) instead of printing "lv2: worker probe: ..." to stderr.
    Rig rig(RenderMode::Offline, 512);
    std::vector<float> first;
    const std::string written = stderrDuring([&] {
        (void)rig.block(512, {programChange(64)}); // work(load), then the response installs sample 64
        (void)rig.block(512, {programChange(32)}); // ... and frees sample 64: work(free) from the response
        rig.node->reset();                         // [audio]
        first = rig.block(512, {noteOn()});
    });
    CHECK(written.size() == 0);
    INFO("stderr: " << written);
    // The work was done: the note plays sample 32 (peak 0.25, -12.04 dBFS) from the block's first frame.
    REQUIRE(first.size() == 512);
    CHECK(first[0] == 0.25f);
    CHECK(rig.allocations == 1 + 1); // the two samples, allocated by work() inside process()
}
