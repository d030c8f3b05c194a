// Snapshots (docs/parameters.md#snapshots): fade envelopes, the blending rule of overlapping snapshots
// against an independent computation, an intensity driven by a parameter, bit-identical renders at any
// block size, and the section's checks.
#include "DcSceneFixture.h"
#include "TestSupport.h"
#include "segue/core/Scene.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>

using namespace segue;
using Catch::Matchers::Contains;

namespace {

struct Fixture : test::DcSceneFixture {
    Fixture() : DcSceneFixture("scene-snapshots") {}
};

struct Rendered {
    std::vector<float> left;
    std::vector<double> drivenDb; // the timeline's drivenBusGainDb("world") at every probe frame
};

// Renders `frames` frames in blocks of `block` (the engine's block size too), calling `script` before
// each block's dispatch, and reads the driven gain of bus "world" that the scene's own sets schedule at
// the frames in `probes`.
template <class Script>
Rendered render(const SceneDesc& desc, int block, int64_t frames, Script&& script,
                const std::vector<int64_t>& probes = {}) {
    auto engine = Engine::create(
        EngineConfig{.sampleRate = 48000, .blockFrames = block, .renderMode = RenderMode::Offline});
    REQUIRE(engine.ok());
    auto instance = applyScene(**engine, desc);
    REQUIRE(instance.ok());
    SceneTimeline timeline(desc, *instance);
    Rendered r;
    std::vector<float> out(size_t(frames) * 2);
    for (int64_t frame = 0; frame < frames; frame += block) {
        const int n = int(std::min<int64_t>(block, frames - frame));
        script(timeline, frame);
        timeline.dispatch(**engine, frame + n);
        (*engine)->update();
        (*engine)->render(out.data() + frame * 2, n);
    }
    for (int64_t i = 0; i < frames; ++i)
        r.left.push_back(out[size_t(i) * 2]);
    // The schedule alone: a second timeline given the scene's sets without dispatching (a dispatched one
    // forgets the motions behind it).
    SceneTimeline schedule(desc, *instance);
    for (const SceneEvent& e : desc.events) {
        if (e.action == SceneAction::SetParameter)
            REQUIRE(schedule.setParameter(e.param, e.value, e.frame).ok());
        if (e.action == SceneAction::StartSnapshot || e.action == SceneAction::StopSnapshot)
            REQUIRE(schedule.setSnapshot(e.param, e.action == SceneAction::StartSnapshot, e.frame).ok());
    }
    for (const int64_t p : probes) {
        Result<double> db = schedule.drivenBusGainDb("world", p);
        REQUIRE(db.ok());
        r.drivenDb.push_back(*db);
    }
    return r;
}

// Three snapshots over bus "world" (gain_db -3): A overrides to -20 dB (priority 0, fades in over 0.5 s,
// out over 0.25 s), B offsets by -6 dB (priority 5, in over 1 s), C overrides to -40 dB (priority 10,
// active from the start, its intensity the parameter "menu").
const char* kThreeSnapshots = R"({"segue_scene": 1,
  "sounds": [{"id": "dc", "file": "dc.wav"}],
  "buses": [{"id": "world", "gain_db": -3, "inserts": [{"type": "filter", "params": {"cutoff_hz": 8000}}]}],
  "snapshots": [
    {"id": "high", "mode": "override", "priority": 10, "active": true,
     "targets": [{"bus": "world", "property": "gain_db", "value": -40}]},
    {"id": "pause", "priority": 0, "fade_in_s": 0.5, "fade_out_s": 0.25,
     "targets": [{"bus": "world", "property": "gain_db", "value": -20},
                 {"bus": "world", "insert": 0, "param": "cutoff_hz", "value": 500}]},
    {"id": "duck", "mode": "offset", "priority": 5, "fade_in_s": 1.0,
     "targets": [{"bus": "world", "property": "gain_db", "value": -6}]}],
  "parameters": [
    {"id": "menu", "min": 0, "max": 1,
     "targets": [{"snapshot": "high", "property": "intensity", "curve": [[0, 0], [1, 1]]}]}],
  "events": [{"frame": 0, "play": "dc", "bus": "world", "loop": true},
             {"frame": 4800, "snapshot": "pause", "action": "start"},
             {"frame": 9600, "snapshot": "duck", "action": "start"},
             {"frame": 20000, "snapshot": "pause", "action": "stop"},
             {"frame": 24000, "set": "parameter", "parameter": "menu", "value": 0.5}]})";

// The documented rule, computed independently: weights from the fades (on the 64-frame grid), then
// priority order, override p += w (v - p), offset p += w v.
double expectedDb(int64_t f) {
    // pause: starts at 4,800 (a grid point), rises 1/24,000 per frame; stopped at 20,032 (20,000 on the
    // grid) from 15,232/24,000, falls 1/12,000 per frame.
    double pause = 0.0;
    if (f >= 4800 && f < 20032) pause = double(f - 4800) / 24000.0;
    if (f >= 20032) pause = std::max(0.0, 15232.0 / 24000.0 - double(f - 20032) / 12000.0);
    const double duck = f < 9600 ? 0.0 : std::min(1.0, double(f - 9600) / 48000.0);
    const double high = f < 24000 ? 0.0 : 0.5;
    double p = -3.0;
    p += pause * (-20.0 - p); // priority 0
    p += duck * -6.0;         // priority 5
    p += high * (-40.0 - p);  // priority 10
    return p;
}

} // namespace

TEST_CASE("Snapshots: three overlapping snapshots follow the documented blending rule",
          "[scene][snapshots]") {
    Fixture f;
    auto desc = f.load(kThreeSnapshots);
    if (!desc.ok()) FAIL(desc.error().message);
    REQUIRE(desc->snapshots.size() == 3);
    std::vector<int64_t> probes;
    for (int64_t g = 0; g < 64000; g += 640)
        probes.push_back(g); // 100 grid points
    const Rendered r = render(
        *desc, 256, 64000, [](SceneTimeline&, int64_t) {}, probes);
    // The rule, to 1e-6 dB, at every probe.
    for (size_t i = 0; i < probes.size(); ++i) {
        INFO("frame " << probes[i]);
        CHECK(std::fabs(r.drivenDb[i] - expectedDb(probes[i])) < 1e-6);
    }
    // And the mix: the bus gain at each grid point is what the rule gives (the level at 0 dB from the
    // first frames, where only the bus's -3 dB applies). Float audio: 2e-6 relative (1.7e-5 dB).
    const double zeroDb = double(r.left[2000]) / std::pow(10.0, -3.0 / 20.0);
    REQUIRE(zeroDb > 0.1);
    for (int64_t g = 6400; g < 64000; g += 640) {
        INFO("frame " << g << " expected " << expectedDb(g) << " dB");
        CHECK(std::fabs(double(r.left[size_t(g)]) / zeroDb / std::pow(10.0, expectedDb(g) / 20.0) - 1.0) <
              2e-6);
    }
    // Spot values of the rule: at 12,800 pause 1/3, duck 1/15: -3 -> -8.6667 -> -9.0667 dB.
    CHECK(expectedDb(12800) == Approx(-9.0666667).margin(1e-6));
}

TEST_CASE("Snapshots: weights follow the fades from where they are", "[scene][snapshots]") {
    Fixture f;
    auto desc = f.load(kThreeSnapshots);
    REQUIRE(desc.ok());
    auto engine = Engine::create(EngineConfig{.sampleRate = 48000, .blockFrames = 512});
    REQUIRE(engine.ok());
    auto instance = applyScene(**engine, *desc);
    REQUIRE(instance.ok());
    SceneTimeline timeline(*desc, *instance);
    CHECK(timeline.snapshotWeight("pause", 0).value() == 0.0);
    CHECK(*timeline.snapshotActive("high"));
    CHECK(timeline.snapshotWeight("high", 0).value() == 0.0); // active, but its intensity is 0
    // Started at 1,000: on the grid at 1,024; weight 1 after 24,000 frames.
    REQUIRE(timeline.setSnapshot("pause", true, 1000).ok());
    CHECK(*timeline.snapshotActive("pause"));
    CHECK(timeline.snapshotWeight("pause", 1023).value() == 0.0);
    CHECK(timeline.snapshotWeight("pause", 13024).value() == Approx(0.5).margin(1e-12));
    CHECK(timeline.snapshotWeight("pause", 25024).value() == 1.0);
    // Stopped at 13,056 (a grid point) from 12,032 / 24,000: falls 1/12,000 per frame, 0 at 19,072.
    REQUIRE(timeline.setSnapshot("pause", false, 13056).ok());
    CHECK_FALSE(*timeline.snapshotActive("pause"));
    const double w0 = 12032.0 / 24000.0;
    CHECK(timeline.snapshotWeight("pause", 13056).value() == Approx(w0).margin(1e-12));
    CHECK(timeline.snapshotWeight("pause", 16056).value() == Approx(w0 - 0.25).margin(1e-12));
    CHECK(timeline.snapshotWeight("pause", 19071).value() > 0.0);
    CHECK(timeline.snapshotWeight("pause", 19072).value() == 0.0);
    // Started again at 16,000: rises from where the fade-out had got to, at the fade-in rate.
    REQUIRE(timeline.setSnapshot("pause", true, 16000).ok());
    const double from = w0 - (16000.0 - 13056.0) / 12000.0;
    CHECK(timeline.snapshotWeight("pause", 16000 + 2400).value() == Approx(from + 0.1).margin(1e-12));
    // Errors.
    Result<void> unknown = timeline.setSnapshot("paws", true, -1);
    REQUIRE_FALSE(unknown.ok());
    CHECK(unknown.error().code == ErrorCode::NotFound);
    CHECK(unknown.error().message == "no snapshot 'paws' (the scene has: pause, duck, high)");
    CHECK(timeline.drivenBusGainDb("nowhere", 0).error().code == ErrorCode::NotFound);
}

TEST_CASE("Snapshots: bit-identical at block sizes 1, 64, 479 and 4096", "[scene][snapshots]") {
    Fixture f;
    auto desc = f.load(kThreeSnapshots);
    REQUIRE(desc.ok());
    // The game stops "duck" from code at frame 30,000 and sets the intensity's parameter at 33,333, in the
    // blocks that hold those frames.
    const auto scriptFor = [](int block) {
        return [block](SceneTimeline& timeline, int64_t frame) {
            if (frame <= 30000 && frame + block > 30000)
                REQUIRE(timeline.setSnapshot("duck", false, 30000).ok());
            if (frame <= 33333 && frame + block > 33333)
                REQUIRE(timeline.setParameter("menu", 0.9, 33333).ok());
        };
    };
    const Rendered reference = render(*desc, 4096, 48000, scriptFor(4096));
    for (const int block : {1, 64, 479}) {
        INFO("block " << block);
        const Rendered out = render(*desc, block, 48000, scriptFor(block));
        size_t first = 0;
        while (first < out.left.size() && out.left[first] == reference.left[first])
            ++first;
        INFO("first difference at frame " << first);
        CHECK(first == out.left.size());
    }
}

TEST_CASE("Snapshots: the section's checks name the place", "[scene][snapshots]") {
    Fixture f;
    const auto error = [&](const std::string& snapshots, const std::string& rest = "") {
        auto desc = f.load(R"({"segue_scene": 1, "sounds": [{"id": "dc", "file": "dc.wav"}],
          "buses": [{"id": "world", "inserts": [{"type": "filter"}]}], "snapshots": )" +
                           snapshots + rest + "}");
        REQUIRE_FALSE(desc.ok());
        return desc.error().message;
    };
    CHECK_THAT(error(R"([{"id": "a", "mode": "blend"}])"), Contains("/snapshots/0/mode"));
    CHECK_THAT(error(R"([{"id": "a"}, {"id": "a"}])"), Contains("/snapshots/1/id"));
    CHECK_THAT(error(R"([{"id": "a", "fade_in_s": -1}])"), Contains("/snapshots/0/fade_in_s"));
    CHECK_THAT(error(R"([{"id": "a", "targets": [{"bus": "wrld", "property": "gain_db", "value": 0}]}])"),
               Contains("/snapshots/0/targets/0/bus") && Contains("did you mean 'world'"));
    CHECK_THAT(error(R"([{"id": "a", "targets": [{"bus": "world", "property": "mute", "value": 1}]}])"),
               Contains("/snapshots/0/targets/0/property"));
    CHECK_THAT(error(R"([{"id": "a", "targets": [{"bus": "world", "property": "gain_db", "value": 30}]}])"),
               Contains("/snapshots/0/targets/0/value"));
    CHECK_THAT(
        error(
            R"([{"id": "a", "targets": [{"bus": "world", "insert": 0, "param": "cutoff_hz", "value": 1}]}])"),
        Contains("/snapshots/0/targets/0/value"));
    CHECK_THAT(error(R"([{"id": "a", "targets": [{"bus": "world", "property": "gain_db", "value": 0},
                                                 {"bus": "world", "property": "gain_db", "value": -6}]}])"),
               Contains("/snapshots/0/targets/1") && Contains("first at /snapshots/0/targets/0"));
    CHECK_THAT(error(R"([{"id": "a", "colour": 1}])"), Contains("/snapshots/0") && Contains("colour"));
    CHECK_THAT(error(R"([{"id": "a"}])", R"(, "events": [{"frame": 0, "snapshot": "b", "action": "start"}])"),
               Contains("/events/0/snapshot"));
    CHECK_THAT(error(R"([{"id": "a"}])", R"(, "events": [{"frame": 0, "snapshot": "a", "action": "pause"}])"),
               Contains("/events/0/action"));
    CHECK_THAT(error(R"([{"id": "a"}])", R"(, "events": [{"frame": 0, "snapshot": "a"}])"),
               Contains("/events/0/action"));
    CHECK_THAT(
        error(
            R"([{"id": "a"}])",
            R"(, "parameters": [{"id": "p", "targets": [{"snapshot": "b", "property": "intensity", "curve": [[0, 0], [1, 1]]}]}])"),
        Contains("/parameters/0/targets/0/snapshot"));
    CHECK_THAT(
        error(
            R"([{"id": "a"}])",
            R"(, "parameters": [{"id": "p", "targets": [{"snapshot": "a", "property": "intensity", "curve": [[0, 0], [1, 2]]}]}])"),
        Contains("/parameters/0/targets/0/curve/1"));
    CHECK_THAT(
        error(
            R"([{"id": "a"}])",
            R"(, "parameters": [{"id": "p", "targets": [{"snapshot": "a", "property": "intensity", "curve": [[0, 0], [1, 1]]}]},
                                                            {"id": "q", "targets": [{"snapshot": "a", "property": "intensity", "curve": [[0, 0], [1, 1]]}]}])"),
        Contains("/parameters/1/targets/0") && Contains("first at /parameters/0/targets/0"));
}

TEST_CASE("Snapshots and parameters drive a send's level per sample, frame-exact at any block size",
          "[scene][snapshots]") {
    Fixture f;
    // Only the pre-fader send from "dry" (at -144 dB) reaches the output, through "fx".
    auto desc = f.load(R"({"segue_scene": 1,
  "sounds": [{"id": "dc", "file": "dc.wav"}],
  "buses": [{"id": "fx"},
            {"id": "dry", "gain_db": -144, "sends": [{"to": "fx", "gain_db": -6, "tap": "pre"}]}],
  "snapshots": [{"id": "cave", "fade_in_s": 0.5,
                 "targets": [{"bus": "dry", "send": "fx", "value": -3}]}],
  "parameters": [{"id": "wet", "min": 0, "max": 1, "default": 1, "seek_per_s": 1,
                  "targets": [{"bus": "dry", "send": "fx", "curve": [[0, -30], [1, 0]]}]}],
  "events": [{"frame": 0, "play": "dc", "bus": "dry", "loop": true},
             {"frame": 4800, "set": "parameter", "parameter": "wet", "value": 0.5},
             {"frame": 38400, "snapshot": "cave", "action": "start"}]})");
    if (!desc.ok()) FAIL(desc.error().message);
    // wet 1 -> 0.5 from 4,800 at 1 per second: 24,000 frames; then cave from 38,400 over 24,000 frames.
    const auto expected = [](int64_t g) {
        const double wet = g < 4800 ? 1.0 : std::max(0.5, 1.0 - double(g - 4800) / 48000.0);
        const double w = g < 38400 ? 0.0 : std::min(1.0, double(g - 38400) / 24000.0);
        double p = -6.0 + (-30.0 + 30.0 * wet);
        p += w * (-3.0 - p);
        return p;
    };
    const Rendered r = render(*desc, 512, 64000, [](SceneTimeline&, int64_t) {});
    const double zeroDb = double(r.left[2000]) / std::pow(10.0, -6.0 / 20.0);
    REQUIRE(zeroDb > 0.1);
    for (int64_t g = 3200; g < 64000; g += 640) {
        INFO("frame " << g << " expected " << expected(g) << " dB");
        CHECK(std::fabs(double(r.left[size_t(g)]) / zeroDb / std::pow(10.0, expected(g) / 20.0) - 1.0) <
              2e-6);
    }
    for (const int block : {1, 64, 479, 4096}) {
        INFO("block " << block);
        const Rendered out = render(*desc, block, 64000, [](SceneTimeline&, int64_t) {});
        CHECK(out.left == r.left);
    }
}

TEST_CASE("Engine::setSendGain ramps per sample from its frame, and setSend refuses a 17th send",
          "[engine]") {
    auto engine = Engine::create(
        EngineConfig{.sampleRate = 48000, .blockFrames = 256, .renderMode = RenderMode::Offline});
    REQUIRE(engine.ok());
    Engine& e = **engine;
    BusHandle fx = *e.createBus(BusDesc{.name = "fx"});
    BusHandle dry = *e.createBus(BusDesc{.name = "dry"});
    REQUIRE(e.setSend(dry, fx, 0.0, SendTap::PreFader).ok());
    e.setBusGain(dry, -144.0, 0, 0);
    auto sound = e.loadSoundFromMemory(std::vector<float>(4800, 0.5f), 1, 48000, "dc");
    REQUIRE(sound.ok());
    PlayParams params;
    params.bus = dry;
    params.loop = LoopMode::Loop;
    params.startFrame = 0;
    e.play(*sound, params);
    // -20 dB over 1,000 frames from frame 3,000.
    REQUIRE(e.setSendGain(dry, fx, -20.0, 3000, 1000));
    std::vector<float> out(size_t(8192) * 2);
    for (int64_t frame = 0; frame < 8192; frame += 256) {
        e.update();
        e.render(out.data() + frame * 2, 256);
    }
    const double full = out[2999 * 2];
    REQUIRE(full > 0.1);
    CHECK(out[3000 * 2] == out[2999 * 2]);
    for (const int64_t k : {1, 250, 500, 999, 1000, 2000}) {
        const double g = k >= 1000 ? 0.1 : 1.0 + (0.1 - 1.0) * double(k) / 1000.0; // linear in amplitude
        INFO("frame " << 3000 + k);
        CHECK(std::fabs(double(out[size_t(3000 + k) * 2]) / full - g) < 1e-6);
    }
    for (int i = 0; i < 15; ++i)
        REQUIRE(e.setSend(dry, *e.createBus(BusDesc{.name = "aux" + std::to_string(i)}), -6.0).ok());
    Result<void> seventeenth = e.setSend(dry, *e.createBus(BusDesc{.name = "one-more"}), -6.0);
    REQUIRE_FALSE(seventeenth.ok());
    CHECK(seventeenth.error().code == ErrorCode::CapacityExceeded);
    CHECK_THAT(seventeenth.error().message, Contains("at most 16 sends"));
}
