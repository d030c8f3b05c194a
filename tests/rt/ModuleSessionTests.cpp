// The audio thread never waits, with every module in the scene: the interactive score played through
// its gameplay session (music engine), the slot-machine banks, and an instrument plug-in through
// plug-in effects with MIDI, each rendered on a real-time thread while the control thread dispatches
// the scene ahead of it. Inside Engine::render() there is no allocation, free, lock or file I/O.
//
// Short form: 60 s of audio per scene. With -DSEGUE_LONG_TESTS=ON: a 10-minute session per scene.
#include "Interpose.h"
#include "TestSupport.h"

#include "segue/core/Engine.h"
#include "segue/core/Scene.h"
#include "segue/core/Threading.h"
#include "segue/music/MusicScene.h"
#include "segue/music/banks/BankScene.h"
#include "segue/plugins/PluginScene.h"

#include <catch2/catch.hpp>

#include <atomic>
#include <fstream>
#include <thread>

using namespace segue;
using namespace segue::test;

namespace {

constexpr double kSessionSeconds = SEGUE_LONG_TESTS ? 600.0 : 60.0;
constexpr int kBlockFrames = 256;

struct SessionResult {
    RenderCallCounts calls{};
    EngineStats stats{};
    int64_t frames = 0;
    double peak = 0.0;
};

// Renders `scenePath` on an audio thread for kSessionSeconds; the control thread keeps the timeline
// (and the modules' extensions) dispatched up to 8192 frames ahead of the audio thread.
SessionResult runSession(const std::string& scenePath, const std::string& eventsPath = {}) {
    music::registerSceneExtensions();
    music::registerBankSceneExtension();
    plugins::registerSceneTypes();
    auto scene = loadSceneFile(scenePath);
    REQUIRE(scene.ok());
    EngineConfig config{.sampleRate = scene->sampleRate,
                        .blockFrames = kBlockFrames,
                        .outputChannels = scene->outputChannels,
                        .voiceCapacity = 128,
                        .interpolation = scene->interpolation,
                        .renderMode = RenderMode::RealTime};
    auto created = Engine::create(config);
    REQUIRE(created.ok());
    Engine& engine = **created;
    auto instance = applyScene(engine, *scene);
    REQUIRE(instance.ok());
    if (!eventsPath.empty()) REQUIRE(music::attachEventScript(*instance, eventsPath).ok());
    SceneTimeline timeline(*scene, *instance);

    // Whole blocks: the audio thread renders only whole blocks up to the frame the control thread allows.
    const int64_t totalFrames = int64_t(kSessionSeconds * scene->sampleRate) / kBlockFrames * kBlockFrames;
    std::atomic<int64_t> allowedFrames{0}; // the audio thread renders up to here
    std::atomic<int64_t> renderedFrames{0};
    std::atomic<bool> running{true};
    double peak = 0.0;
    const auto before = RenderCallCounts::now();
    std::thread audio([&] {
        ScopedAudioThread role;
        std::vector<float> out(size_t(kBlockFrames * config.outputChannels));
        int64_t done = 0;
        while (running.load(std::memory_order_acquire) && done < totalFrames) {
            if (done + kBlockFrames > allowedFrames.load(std::memory_order_acquire)) {
                std::this_thread::yield();
                continue;
            }
            engine.render(out.data(), kBlockFrames);
            for (float v : out)
                peak = std::max(peak, double(std::abs(v)));
            done += kBlockFrames;
            renderedFrames.store(done, std::memory_order_release);
        }
    });
    while (renderedFrames.load(std::memory_order_acquire) < totalFrames) {
        const int64_t until = std::min(totalFrames, renderedFrames.load(std::memory_order_acquire) + 8192);
        timeline.dispatch(engine, until);
        engine.update();
        allowedFrames.store(until, std::memory_order_release);
        std::this_thread::yield();
    }
    running.store(false);
    audio.join();
    SessionResult result;
    result.calls = RenderCallCounts::now();
    result.calls.allocations -= before.allocations;
    result.calls.frees -= before.frees;
    result.calls.locks -= before.locks;
    result.calls.io -= before.io;
    engine.update();
    result.stats = engine.stats();
    result.frames = totalFrames;
    result.peak = peak;
    return result;
}

void requireNoWaiting(const SessionResult& r) {
    INFO("voices started " << r.stats.voicesStarted << ", peak " << r.peak);
    REQUIRE(r.calls.allocations == 0);
    REQUIRE(r.calls.frees == 0);
    REQUIRE(r.calls.locks == 0);
    REQUIRE(r.calls.io == 0);
}

} // namespace

TEST_CASE("The interactive score's session renders with no allocation, lock or I/O on the audio thread",
          "[rt][modules]") {
    const auto r =
        runSession(SEGUE_SOURCE_DIR "/content/score.json", SEGUE_SOURCE_DIR "/content/score-session.json");
    REQUIRE(r.stats.voicesStarted >= 10); // the score really played
    REQUIRE(r.peak > 0.01);
    requireNoWaiting(r);
}

TEST_CASE("The slot-machine banks render with no allocation, lock or I/O on the audio thread",
          "[rt][modules]") {
    const auto r = runSession(SEGUE_SOURCE_DIR "/content/slots.json");
    REQUIRE(r.stats.voicesStarted >= 50);
    REQUIRE(r.peak > 0.01);
    requireNoWaiting(r);
}

TEST_CASE(
    "An instrument plug-in through plug-in effects, played by MIDI, renders with no allocation, lock or I/O",
    "[rt][modules]") {
    // One bar of chords every second, the synth through filter, drive and reverb inserts whose
    // parameters the timeline automates.
    const std::string dir = makeTempDir("rt-plugins");
    std::string events;
    for (int second = 0; second < int(kSessionSeconds); ++second) {
        for (int n = 0; n < 4; ++n) {
            const int note = 48 + (second * 5 + n * 4) % 24;
            events += (events.empty() ? "" : ",\n") + std::string("    {\"time_s\": ") +
                      std::to_string(second + 0.1 * n) + ", \"note\": " + std::to_string(note) +
                      ", \"velocity\": 100, \"length_s\": 0.6, \"bus\": \"keys\", \"insert\": 0}";
        }
        events +=
            ",\n    {\"time_s\": " + std::to_string(second + 0.5) +
            ", \"set\": \"param\", \"bus\": \"keys\", \"insert\": 1, \"param\": \"cutoff_hz\", \"value\": " +
            std::to_string(300 + (second * 977) % 8000) + ", \"ramp_s\": 0.4}";
    }
    const std::string scene =
        "{\n  \"segue_scene\": 1, \"sample_rate\": 48000, \"channels\": 2, \"duration_s\": " +
        std::to_string(kSessionSeconds) + ",\n  \"sounds\": [],\n" +
        "  \"buses\": [{\"id\": \"keys\", \"gain_db\": -12, \"inserts\": [\n"
        "    {\"type\": \"plugin\", \"id\": \"org.segue.synth\"},\n"
        "    {\"type\": \"plugin\", \"id\": \"org.segue.filter\"},\n"
        "    {\"type\": \"plugin\", \"id\": \"org.segue.drive\"},\n"
        "    {\"type\": \"plugin\", \"id\": \"org.segue.reverb\"}]}],\n" +
        "  \"events\": [\n" + events + "\n  ]\n}\n";
    const std::string path = dir + "/plugins.json";
    std::ofstream(path) << scene;
    const auto r = runSession(path);
    REQUIRE(r.peak > 0.001); // the instrument sounded
    requireNoWaiting(r);
}

TEST_CASE("Ducking rules and a sidechained compressor render with no allocation, lock or I/O",
          "[rt][modules][ducking]") {
    // A looped bed on music, ducked by dialogue's voices and by sfx's level, and compressed with the
    // dialogue (which has a lookahead compressor of its own: a latency line on the sidechain) as its key.
    const std::string dir = makeTempDir("rt-ducking");
    writeWav(dir + "/bed.wav", sine(220.0, 48000, 48000, 2, 0.4), 2, 48000);
    writeWav(dir + "/line.wav", sine(600.0, 48000, 24000, 2, 0.5), 2, 48000);
    writeWav(dir + "/hit.wav", sine(90.0, 48000, 4800, 2, 0.8), 2, 48000);
    std::string events = "    {\"time_s\": 0, \"play\": \"bed\", \"bus\": \"music\", \"loop\": true}";
    for (int second = 0; second < int(kSessionSeconds); ++second) {
        events += ",\n    {\"time_s\": " + std::to_string(second + 0.1) +
                  ", \"play\": \"line\", \"bus\": \"dialogue\"}";
        events +=
            ",\n    {\"time_s\": " + std::to_string(second + 0.7) + ", \"play\": \"hit\", \"bus\": \"sfx\"}";
    }
    const std::string scene =
        "{\n  \"segue_scene\": 1, \"sample_rate\": 48000, \"channels\": 2,\n"
        "  \"sounds\": [{\"id\": \"bed\", \"file\": \"bed.wav\"}, {\"id\": \"line\", \"file\": "
        "\"line.wav\"},\n"
        "             {\"id\": \"hit\", \"file\": \"hit.wav\"}],\n"
        "  \"buses\": [\n"
        "    {\"id\": \"dialogue\", \"inserts\": [{\"type\": \"plugin\", \"id\": \"org.segue.compressor\",\n"
        "        \"params\": {\"lookahead_ms\": 5}}]},\n"
        "    {\"id\": \"sfx\"},\n"
        "    {\"id\": \"music\", \"inserts\": [{\"type\": \"plugin\", \"id\": \"org.segue.compressor\",\n"
        "        \"sidechain\": \"dialogue\", \"params\": {\"threshold_db\": -30, \"lookahead_ms\": 1}}]}],\n"
        "  \"ducking\": [\n"
        "    {\"target\": \"music\", \"source\": \"dialogue\", \"depth_db\": -9, \"attack_ms\": 20, "
        "\"hold_ms\": 100,\n"
        "     \"release_ms\": 300},\n"
        "    {\"target\": \"music\", \"source\": \"sfx\", \"trigger\": \"level\", \"threshold_db\": -20,\n"
        "     \"depth_db\": -15, \"attack_ms\": 2, \"release_ms\": 150}],\n"
        "  \"events\": [\n" +
        events + "\n  ]\n}\n";
    const std::string path = dir + "/ducking.json";
    std::ofstream(path) << scene;
    const auto r = runSession(path);
    REQUIRE(r.stats.voicesStarted >= 2 * int64_t(kSessionSeconds));
    REQUIRE(r.peak > 0.01);
    requireNoWaiting(r);
}
