// The game-session soak: ONE engine through the C API, levels (the bundled demo, score and slots scenes)
// loaded and unloaded cycle after cycle beside a scene that stays, random plays, stops and gain changes
// from the game thread at 60 Hz, a 60 s file loading asynchronously meanwhile; offline and on the null
// output (real time). After every quiet point the engine's usage is back at its baseline, the heap is
// flat, nothing was dropped without a report, and no voice outlives its scene's fade. Short form in CI;
// -DSEGUE_LONG_TESTS=ON runs 1,000 level loads. The game thread's time in every API call is measured and
// printed (and written to build/tests/game-session-soak-*.json for docs/reliability.md), not asserted.
#include "segue/segue.h"

#include "TestSupport.h"

#include <catch2/catch.hpp>

#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <thread>
#include <vector>

using namespace segue::test;

namespace {

#if SEGUE_LONG_TESTS
constexpr int kOfflineCycles = 1001;
constexpr int kNullCycles = 61;
#else
constexpr int kOfflineCycles = 41;
constexpr int kNullCycles = 13;
#endif
constexpr int kSampleRate = 48000;
constexpr int64_t kGameFrame = kSampleRate / 60; // 800 frames: one game frame at 60 Hz
constexpr int64_t kUnloadFade = 4800;

size_t heapInUse() {
    return mallinfo2().uordblks;
}

// Longest and total time of each API function, in microseconds.
struct CallTimes {
    struct Entry {
        double maxUs = 0.0, totalUs = 0.0, maxWhileLoadingUs = 0.0;
        int64_t calls = 0;
    };
    std::map<std::string, Entry> entries;
    bool loading = false;
    template <class F> segue_result time(const char* name, F&& call) {
        const auto start = std::chrono::steady_clock::now();
        const segue_result r = call();
        const double us =
            std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
        Entry& e = entries[name];
        e.maxUs = std::max(e.maxUs, us);
        if (loading) e.maxWhileLoadingUs = std::max(e.maxWhileLoadingUs, us);
        e.totalUs += us;
        ++e.calls;
        return r;
    }
};

struct Session {
    segue_engine* engine = nullptr;
    segue_output output;
    CallTimes times;
    std::mt19937 random{12345};
    std::vector<segue_voice> ownVoices;
    segue_sound click{}, loop{}, big{};
    int64_t overflowReported = 0, voicesEnded = 0;
    int64_t voicesEndedByUnload = 0;

    explicit Session(segue_output out) : output(out) {
        segue_engine_config config = segue_engine_config_default();
        config.output = out;
        config.sample_rate = kSampleRate;
        config.block_frames = 512;
        config.voice_capacity = 512; // no stealing: every voice's end is the game's or its scene's doing
        REQUIRE(segue_engine_create(&config, &engine) == SEGUE_OK);
    }
    ~Session() { segue_engine_destroy(engine); }

    segue_engine_usage usage() {
        segue_engine_usage u{};
        u.struct_size = sizeof u;
        REQUIRE(segue_engine_get_usage(engine, &u) == SEGUE_OK);
        return u;
    }
    void drainEvents() {
        segue_event events[128];
        for (;;) {
            int32_t n = 0;
            REQUIRE(times.time("segue_engine_read_events", [&] {
                return segue_engine_read_events(engine, events, 128, &n);
            }) == SEGUE_OK);
            for (int32_t i = 0; i < n; ++i) {
                if (events[i].type == SEGUE_EVENT_OVERFLOW) overflowReported += events[i].count;
                if (events[i].type == SEGUE_EVENT_VOICE_ENDED) {
                    ++voicesEnded;
                    if (events[i].reason == SEGUE_END_SCENE_UNLOADED) ++voicesEndedByUnload;
                }
            }
            if (n < 128) return;
        }
    }
    // One game frame: advance the engine by 800 frames (offline: render them; null output: wait for them).
    void gameFrame() {
        if (output == SEGUE_OUTPUT_OFFLINE) {
            std::vector<float> out(size_t(kGameFrame) * 2);
            REQUIRE(times.time("segue_engine_render", [&] {
                return segue_engine_render(engine, out.data(), kGameFrame);
            }) == SEGUE_OK);
        } else {
            int64_t start = 0, now = 0;
            REQUIRE(segue_engine_rendered_frames(engine, &start) == SEGUE_OK);
            do {
                std::this_thread::sleep_for(std::chrono::milliseconds(4));
                REQUIRE(times.time("segue_engine_update", [&] { return segue_engine_update(engine); }) ==
                        SEGUE_OK);
                REQUIRE(segue_engine_rendered_frames(engine, &now) == SEGUE_OK);
            } while (now < start + kGameFrame);
        }
        drainEvents();
    }
    // What the game does in a frame: plays, stops and gain changes at random.
    void play(segue_scene level) {
        std::uniform_real_distribution<double> u(0.0, 1.0);
        if (u(random) < 0.3 && ownVoices.size() < 48) {
            segue_play_params p = segue_play_params_default();
            p.gain_db = -30.0 + 20.0 * u(random);
            p.pan = 2.0 * u(random) - 1.0;
            const bool looped = u(random) < 0.3;
            p.loop = looped ? 1 : 0;
            segue_voice v{};
            const segue_result r = times.time(
                "segue_voice_play", [&] { return segue_voice_play(engine, looped ? loop : click, &p, &v); });
            REQUIRE(r == SEGUE_OK);
            ownVoices.push_back(v);
        }
        if (big.id != 0 && u(random) < 0.05 && ownVoices.size() < 48) {
            // The 60 s sound may still be loading: the play returns at once and starts when it arrives.
            segue_play_params p = segue_play_params_default();
            p.gain_db = -40.0;
            segue_voice v{};
            REQUIRE(times.time("segue_voice_play", [&] { return segue_voice_play(engine, big, &p, &v); }) ==
                    SEGUE_OK);
            ownVoices.push_back(v);
        }
        if (!ownVoices.empty() && u(random) < 0.15) {
            const size_t i = size_t(random() % ownVoices.size());
            const segue_result r = times.time(
                "segue_voice_stop", [&] { return segue_voice_stop(engine, ownVoices[i], -1, 240); });
            REQUIRE((r == SEGUE_OK || r == SEGUE_ERROR_STALE_HANDLE));
            ownVoices.erase(ownVoices.begin() + std::ptrdiff_t(i));
        }
        if (!ownVoices.empty() && u(random) < 0.3) {
            const segue_voice v = ownVoices[size_t(random() % ownVoices.size())];
            const segue_result r = times.time("segue_voice_set_gain", [&] {
                return segue_voice_set_gain(engine, v, -40.0 + 30.0 * u(random), -1, 480);
            });
            REQUIRE((r == SEGUE_OK || r == SEGUE_ERROR_STALE_HANDLE));
        }
        if (level.id != 0 && u(random) < 0.1) {
            segue_bus bus{};
            REQUIRE(times.time("segue_scene_bus_find", [&] {
                return segue_scene_bus_find(engine, level, "master", &bus);
            }) == SEGUE_OK);
            REQUIRE(times.time("segue_bus_set_gain", [&] {
                return segue_bus_set_gain(engine, bus, -1.0 * u(random), -1, 480);
            }) == SEGUE_OK);
        }
        std::erase_if(ownVoices, [&](segue_voice v) {
            int32_t playing = 0;
            REQUIRE(times.time("segue_voice_playing",
                               [&] { return segue_voice_playing(engine, v, &playing); }) == SEGUE_OK);
            return playing == 0;
        });
    }
    void stopOwnVoices() {
        for (segue_voice v : ownVoices) {
            const segue_result r = segue_voice_stop(engine, v, -1, 0);
            REQUIRE((r == SEGUE_OK || r == SEGUE_ERROR_STALE_HANDLE));
        }
        ownVoices.clear();
    }
};

bool sameUsage(const segue_engine_usage& a, const segue_engine_usage& b) {
    return a.voices == b.voices && a.buses == b.buses && a.bus_slots_free == b.bus_slots_free &&
           a.streams == b.streams && a.sounds == b.sounds && a.nodes == b.nodes && a.scenes == b.scenes &&
           a.scenes_unloading == b.scenes_unloading && a.commands_waiting == 0;
}

std::string describe(const segue_engine_usage& u) {
    char text[256];
    std::snprintf(text, sizeof text,
                  "voices %d buses %d streams %d sounds %d nodes %d scenes %d unloading %d waiting %d",
                  u.voices, u.buses, u.streams, u.sounds, u.nodes, u.scenes, u.scenes_unloading,
                  u.commands_waiting);
    return text;
}

void runSession(segue_output output, int cycles, const std::string& label) {
    const std::string dir = makeTempDir("game-session");
    writeWav(dir + "/click.wav", sine(1500.0, kSampleRate, 2400), 1, kSampleRate);
    writeWav(dir + "/loop.wav", sine(330.0, kSampleRate, 24000), 1, kSampleRate);
    writeWav(dir + "/big.wav", sine(110.0, kSampleRate, int64_t(kSampleRate) * 60, 2, 0.25), 2, kSampleRate,
             true);
    // The scene that stays loaded through every level (a HUD's loop on a bus of its own).
    std::ofstream(dir + "/hud.json") << R"({"segue_scene": 1, "sample_rate": 48000, "channels": 2,
  "sounds": [{"id": "loop", "file": "loop.wav"}], "buses": [{"id": "music", "gain_db": -20.0}],
  "events": [{"time_s": 0.0, "play": "loop", "bus": "music", "loop": true}]})";
    const std::vector<std::string> levels = {
        sourcePath("content/demo.json"), sourcePath("content/score.json"), sourcePath("content/slots.json")};

    Session s(output);
    REQUIRE(segue_sound_load(s.engine, (dir + "/click.wav").c_str(), &s.click) == SEGUE_OK);
    REQUIRE(segue_sound_load(s.engine, (dir + "/loop.wav").c_str(), &s.loop) == SEGUE_OK);
    segue_scene hud{};
    REQUIRE(segue_scene_load(s.engine, (dir + "/hud.json").c_str(), &hud) == SEGUE_OK);
    for (int i = 0; i < 4; ++i)
        s.gameFrame();

    const int64_t gameFramesPerLevel = output == SEGUE_OUTPUT_OFFLINE ? 30 : 20; // 0.5 s, 0.33 s
    segue_engine_usage baseline{};
    size_t heapBefore = 0, heapAfter = 0;
    int quietChecks = 0;
    for (int cycle = 0; cycle < cycles; ++cycle) {
        segue_scene level{};
        const std::string& path = levels[size_t(cycle) % levels.size()];
        INFO(label << " cycle " << cycle << " " << path);
        REQUIRE(s.times.time("segue_scene_load",
                             [&] { return segue_scene_load(s.engine, path.c_str(), &level); }) == SEGUE_OK);
        // Every level also streams in a 60 s file while it plays: the calls are timed against that load.
        REQUIRE(s.times.time("segue_sound_load_async", [&] {
            return segue_sound_load_async(s.engine, (dir + "/big.wav").c_str(), &s.big);
        }) == SEGUE_OK);
        s.times.loading = true;
        for (int64_t f = 0; f < gameFramesPerLevel; ++f) {
            s.play(level);
            s.gameFrame();
            if (s.times.loading) {
                segue_sound_state state = 0;
                REQUIRE(segue_sound_state_get(s.engine, s.big, &state) == SEGUE_OK);
                s.times.loading = state == SEGUE_SOUND_LOADING;
            }
        }
        REQUIRE(s.times.time("segue_scene_unload",
                             [&] { return segue_scene_unload(s.engine, level, kUnloadFade); }) == SEGUE_OK);
        REQUIRE(s.times.time("segue_sound_unload", [&] { return segue_sound_unload(s.engine, s.big); }) ==
                SEGUE_OK);
        s.big = {};
        s.times.loading = false;
        if (cycle % 2 == 1) continue; // the next level loads while this one fades out
        // A quiet point: the fade rendered, the game's own voices stopped.
        s.stopOwnVoices();
        // Real time: the unload's fade starts after the lookahead (200 ms) already sent.
        for (int i = 0; i < (output == SEGUE_OUTPUT_OFFLINE ? 10 : 30); ++i)
            s.gameFrame();
        segue_engine_usage now = s.usage();
        // An unloaded sound that was still loading goes once its load ends (offline renders never wait
        // for it): give the loader up to 2 s of wall time.
        for (int wait = 0; wait < 2000 && cycle > 4 && now.sounds > baseline.sounds; ++wait) {
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
            REQUIRE(segue_engine_update(s.engine) == SEGUE_OK);
            now = s.usage();
        }
        if (cycle == 4) { // warm-up done: first-use allocations (tables, stdio, the 60 s file) are behind us
            baseline = now;
            heapBefore = heapInUse();
        } else if (cycle > 4) {
            INFO("usage " << describe(now) << ", baseline " << describe(baseline));
            REQUIRE(sameUsage(now, baseline));
            ++quietChecks;
            heapAfter = heapInUse();
        }
        REQUIRE(now.voices == 1); // the HUD's loop alone: no voice outlived its level's fade
    }
    s.drainEvents();
    segue_engine_stats stats{};
    REQUIRE(segue_engine_get_stats(s.engine, &stats) == SEGUE_OK);

    std::printf(
        "game session (%s): %d level loads, %d quiet checks, heap %zu -> %zu bytes, %lld voices ended "
        "(%lld by unloads), %lld commands dropped, %lld deferred, %lld late, %lld events dropped, "
        "%lld reported\n",
        label.c_str(), cycles, quietChecks, heapBefore, heapAfter, (long long)s.voicesEnded,
        (long long)s.voicesEndedByUnload, (long long)stats.commands_dropped,
        (long long)stats.commands_deferred, (long long)stats.commands_late, (long long)stats.events_dropped,
        (long long)s.overflowReported);
    std::ofstream json(std::string(SEGUE_BINARY_DIR) + "/tests/game-session-soak-" + label + ".json");
    json << "{\"label\": \"" << label << "\", \"level_loads\": " << cycles
         << ", \"heap_before\": " << heapBefore << ", \"heap_after\": " << heapAfter
         << ", \"commands_dropped\": " << stats.commands_dropped
         << ", \"commands_late\": " << stats.commands_late << ", \"calls\": {";
    bool first = true;
    for (const auto& [name, e] : s.times.entries) {
        std::printf(
            "  %-26s %8lld calls  max %9.1f us  max while the 60 s file loaded %9.1f us  mean %7.1f us\n",
            name.c_str(), (long long)e.calls, e.maxUs, e.maxWhileLoadingUs, e.totalUs / double(e.calls));
        json << (first ? "" : ", ") << "\"" << name << "\": {\"calls\": " << e.calls
             << ", \"max_us\": " << e.maxUs << ", \"max_while_loading_us\": " << e.maxWhileLoadingUs
             << ", \"mean_us\": " << e.totalUs / double(e.calls) << "}";
        first = false;
    }
    json << "}}\n";

    CHECK(quietChecks == (cycles - 5) / 2);
    CHECK(stats.commands_dropped == 0);
    CHECK(s.overflowReported == stats.events_dropped); // nothing dropped without a report
    CHECK(s.voicesEndedByUnload > 0);
    CHECK(double(heapAfter) <= double(heapBefore) * 1.01);
}

} // namespace

// SEGUE_SOAK_CYCLES=N overrides the count (odd, so the last cycle is a quiet point), for a long run
// without a rebuild.
int cycles(int fallback) {
    const char* text = std::getenv("SEGUE_SOAK_CYCLES");
    return text ? std::max(7, std::atoi(text) | 1) : fallback;
}

TEST_CASE("Game session soak: one engine, offline, levels loaded and unloaded", "[capi][soak]") {
    runSession(SEGUE_OUTPUT_OFFLINE, cycles(kOfflineCycles), "offline");
}

TEST_CASE("Game session soak: one engine on the null output (real time)", "[capi][soak]") {
    runSession(SEGUE_OUTPUT_NULL, cycles(kNullCycles), "null");
}
