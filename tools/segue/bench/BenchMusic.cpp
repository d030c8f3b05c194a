// segue bench music: what the interactive music engine costs per block with many containers and stems,
// next to the proof that it stayed exact (every transition performed on the frame it was scheduled for,
// no event or command lost), and how fast the repetition report simulates (simulated hours per second).
//
// Workloads (48 kHz stereo, 512-frame blocks, cubic):
//   render S stems   a synthetic score of 8 categories, 24 containers (8 shuffle roots, each over two
//                    nested random containers) and 32 cues of S stems (4 or 16) that follow intensity
//                    through curves at beat boundaries; next-bar transitions with equal-power fades, a
//                    category change every 6 s and a continuous intensity ramp; rendered by the scene
//                    timeline. Control (music engine + timeline) and render are timed apart.
//   report           `segue music report` on the synthetic score and on content/score.json with its
//                    session script
#include "BenchCheck.h"
#include "BenchClock.h"
#include "Commands.h"
#include "commands/SceneSetup.h"

#include "segue/core/AudioFile.h"
#include "segue/core/Engine.h"
#include "segue/core/Scene.h"
#include "segue/core/Threading.h"
#include "segue/music/MusicScene.h"
#include "segue/music/RepetitionReport.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <unistd.h>

namespace segue::cli {

namespace {

struct MusicArgs {
    std::string json;
    std::string score = "content/score.json";
    std::string events = "content/score-session.json";
    bool quick = false;
};

constexpr int kRate = 48000;
constexpr int kBlock = 512;
constexpr int kCategories = 8;
constexpr int kCuesPerCategory = 4;

// Times are the calling thread's CPU time (BenchClock.h).
struct Clock {
    static double now() { return threadCpuSeconds(); }
};
double since(double t) {
    return Clock::now() - t;
}

bool writeStem(const std::string& path, int index) {
    // Two bars at 120 bpm (4 s), mono: a few partials with a slow tremolo.
    const int64_t frames = int64_t(kRate) * 4;
    std::vector<float> samples(static_cast<size_t>(frames));
    const double hz = 110.0 * (1.0 + 0.25 * (index % 8));
    for (int64_t i = 0; i < frames; ++i) {
        const double t = double(i) / kRate;
        double v = 0.0;
        for (int h = 1; h <= 3; ++h)
            v += std::sin(2.0 * std::numbers::pi * hz * h * t) / h;
        samples[size_t(i)] = float(0.05 * v * (0.75 + 0.25 * std::sin(2.0 * std::numbers::pi * 0.5 * t)));
    }
    auto writer = AudioFileWriter::create(path, {.format = FileFormat::Wav,
                                                 .sampleFormat = SampleFormat::Float32,
                                                 .sampleRate = kRate,
                                                 .channels = 1});
    if (!writer) return false;
    if (!(*writer)->write(samples.data(), frames)) return false;
    return bool((*writer)->close());
}

// The synthetic scene text: `stems` stems per cue, sounds stem0..stem15 in `dir`, a script of `seconds`.
std::string syntheticScene(const std::string& dir, int stems, int seconds) {
    using nlohmann::json;
    json sounds = json::array();
    for (int i = 0; i < 16; ++i)
        sounds.push_back({{"id", "stem" + std::to_string(i)},
                          {"file", dir + "/stem" + std::to_string(i) + ".wav"},
                          {"stream", "memory"}});
    json cues = json::array(), containers = json::array(), categories = json::object();
    for (int c = 0; c < kCategories; ++c) {
        const std::string cat = "cat" + std::to_string(c);
        json rootItems = json::array();
        for (int half = 0; half < 2; ++half) {
            json items = json::array();
            for (int k = 0; k < kCuesPerCategory / 2; ++k) {
                const int cueIndex = c * kCuesPerCategory + half * 2 + k;
                json stemList = json::array();
                for (int s = 0; s < stems; ++s) {
                    const double from = double(s) / stems;
                    stemList.push_back(
                        {{"sound", "stem" + std::to_string((cueIndex + s) % 16)},
                         {"intensity_curve", json::array({json::array({0.0, s == 0 ? 0.0 : -60.0}),
                                                          json::array({std::min(1.0, from + 0.2), 0.0})})},
                         {"change_at", s % 2 ? "beat" : "immediate"},
                         {"gain_db", -6.0}});
                }
                const std::string id = "cue" + std::to_string(cueIndex);
                cues.push_back({{"id", id},
                                {"stems", stemList},
                                {"tempo_bpm", 120},
                                {"length_bars", 2},
                                {"loops", 2},
                                {"tail_beats", 0},
                                {"categories", json::array({cat})}});
                items.push_back({{"cue", id}, {"weight", 1.0 + k}});
            }
            const std::string sub = cat + "-" + std::to_string(half);
            containers.push_back({{"id", sub}, {"mode", "random"}, {"avoid_last", 1}, {"items", items}});
            rootItems.push_back({{"container", sub}});
        }
        containers.push_back(
            {{"id", cat}, {"mode", "shuffle"}, {"avoid_last", 1}, {"loop_count", 0}, {"items", rootItems}});
        categories[cat] = cat;
    }
    json script = json::array();
    for (int t = 6, c = 1; t < seconds; t += 6, ++c)
        script.push_back({{"time_s", t}, {"category", "cat" + std::to_string(c % kCategories)}});
    for (int t = 0; t < seconds; t += 4)
        script.push_back({{"time_s", t}, {"intensity", 0.5 + 0.5 * std::sin(t * 0.3)}, {"ramp_s", 3}});
    json music = {{"cues", cues},
                  {"containers", containers},
                  {"categories", categories},
                  {"transitions", json::array({{{"from", "*"},
                                                {"to", "*"},
                                                {"exit", "next_bar"},
                                                {"fade_out", {{"beats", 1}, {"curve", "equal_power"}}},
                                                {"fade_in", {{"beats", 1}, {"curve", "equal_power"}}}}})},
                  {"initial", {{"category", "cat0"}, {"intensity", 0.5}}},
                  {"script", script},
                  {"script_duration_s", seconds}};
    json scene = {
        {"segue_scene", 1}, {"sample_rate", kRate}, {"seed", 5}, {"sounds", sounds}, {"music", music}};
    return scene.dump();
}

struct RenderFigures {
    double controlPerBlock = 0.0, renderPerBlock = 0.0, realTime = 0.0;
    int64_t scheduled = 0, performed = 0, offFrame = 0, cueStarts = 0, commandsDropped = 0;
    int peakVoices = 0;
    bool ok = false;
};

bool renderSynthetic(const std::string& dir, int stems, int seconds, RenderFigures& f) {
    auto scene = parseScene(syntheticScene(dir, stems, seconds), dir + "/synthetic.json");
    if (!scene)
        return std::fprintf(stderr, "segue bench music: %s\n", scene.error().describe().c_str()), false;
    auto engine = Engine::create(EngineConfig{.sampleRate = kRate,
                                              .blockFrames = kBlock,
                                              .outputChannels = 2,
                                              .voiceCapacity = 512,
                                              .renderMode = RenderMode::Offline});
    if (!engine) return false;
    auto instance = applyScene(**engine, *scene);
    if (!instance)
        return std::fprintf(stderr, "segue bench music: %s\n", instance.error().describe().c_str()), false;
    SceneTimeline timeline(*scene, *instance);
    music::MusicEngine* musicEngine = music::findMusicEngine(*instance);
    if (!musicEngine) return false;
    const int64_t frames = int64_t(kRate) * seconds;
    std::vector<float> out(size_t(kBlock) * 2);
    std::map<std::string, int64_t> pending; // destination cue -> scheduled frame
    double control = 0.0, render = 0.0;
    for (int64_t frame = 0; frame < frames; frame += kBlock) {
        const auto c0 = Clock::now();
        timeline.dispatch(**engine, frame + kBlock);
        auto events = musicEngine->takeEvents();
        (*engine)->update();
        control += since(c0);
        for (const auto& e : events) {
            if (e.type == music::MusicEventType::TransitionScheduled) ++f.scheduled, pending[e.cue] = e.frame;
            if (e.type == music::MusicEventType::TransitionPerformed) {
                ++f.performed;
                const auto it = pending.find(e.cue);
                if (it == pending.end() || it->second != e.frame) ++f.offFrame;
            }
            if (e.type == music::MusicEventType::CueStart) ++f.cueStarts;
        }
        const auto r0 = Clock::now();
        {
            ScopedAudioThread audio;
            (*engine)->render(out.data(), kBlock);
        }
        render += since(r0);
    }
    f.peakVoices = (*engine)->stats().peakVoices;
    const double blocks = double(frames) / kBlock;
    f.controlPerBlock = control / blocks;
    f.renderPerBlock = render / blocks;
    f.realTime = double(seconds) / (control + render);
    f.commandsDropped = (*engine)->stats().commandsDropped;
    f.ok = f.offFrame == 0 && f.performed > 0 && f.commandsDropped == 0 &&
           musicEngine->stats().eventsDropped == 0;
    return true;
}

int runBenchMusic(const MusicArgs& args) {
    // A bad --score fails before the workloads run (its report reads it again, below).
    if (std::filesystem::exists(args.score) && !readScene(args.score, "bench music")) return 2;
    const std::string dir =
        (std::filesystem::temp_directory_path() / ("segue-bench-music-" + std::to_string(::getpid())))
            .string();
    std::filesystem::create_directories(dir);
    for (int i = 0; i < 16; ++i)
        if (!writeStem(dir + "/stem" + std::to_string(i) + ".wav", i))
            return std::fprintf(stderr, "segue bench music: cannot write %s\n", dir.c_str()), 2;
    music::registerSceneExtensions();
    const int seconds = args.quick ? 20 : 90;
    nlohmann::json report = {{"sample_rate", kRate},
                             {"block_frames", kBlock},
                             {"audio_s", seconds},
                             {"categories", kCategories},
                             {"containers", kCategories * 3},
                             {"cues", kCategories * kCuesPerCategory}};
    std::printf("segue bench music: 48 kHz stereo, %d-frame blocks, %d containers, %d cues, %d s of a "
                "scripted session%s\n\n",
                kBlock, kCategories * 3, kCategories * kCuesPerCategory, seconds,
                args.quick ? " (quick)" : "");
    std::printf("%-34s %12s %12s %10s   %s\n", "workload", "control", "render", "speed", "check");
    int status = 0;
    nlohmann::json rows = nlohmann::json::array();
    for (int stems : {4, 16}) {
        RenderFigures f;
        if (!renderSynthetic(dir, stems, seconds, f)) return 2;
        status |= f.ok ? 0 : 1;
        char name[64], check[256];
        std::snprintf(name, sizeof name, "32 cues x %d stems", stems);
        std::snprintf(check, sizeof check,
                      "%s: %lld transitions, %lld off their scheduled frame; %lld cue starts; peak %d "
                      "voices; %lld dropped",
                      f.ok ? "ok" : "FAILED", (long long)f.performed, (long long)f.offFrame,
                      (long long)f.cueStarts, f.peakVoices, (long long)f.commandsDropped);
        std::printf("%-34s %7.2f us/b %7.2f us/b %7.0f xRT   %s\n", name, f.controlPerBlock * 1e6,
                    f.renderPerBlock * 1e6, f.realTime, check);
        rows.push_back({{"stems_per_cue", stems},
                        {"control_us_per_block", f.controlPerBlock * 1e6},
                        {"render_us_per_block", f.renderPerBlock * 1e6},
                        {"real_time_factor", f.realTime},
                        {"transitions", f.performed},
                        {"transitions_off_frame", f.offFrame},
                        {"cue_starts", f.cueStarts},
                        {"peak_voices", f.peakVoices},
                        {"commands_dropped", f.commandsDropped},
                        {"ok", f.ok}});
    }
    report["render"] = rows;

    // The repetition report.
    std::printf("\n%-34s %12s %12s %10s   %s\n", "repetition report", "simulated", "cpu", "speed", "check");
    nlohmann::json reports = nlohmann::json::array();
    // strict: no container with avoid-last-N may repeat at once (the synthetic score has no reset timeout;
    // the demo's explore container starts afresh after 120 s without a pick, by design).
    auto timeReport = [&](const std::string& name, const SceneDesc& scene, const std::string& events,
                          double hours, bool strict) {
        music::ReportOptions options{.hours = hours};
        options.eventsPath = events;
        const auto t0 = Clock::now();
        auto r = music::simulateRepetition(scene, options);
        const double cpu = since(t0);
        if (!r) {
            std::fprintf(stderr, "segue bench music: %s\n", r.error().describe().c_str());
            status = 2;
            return;
        }
        int64_t picks = 0;
        double worstRepeat = 0.0;
        for (const auto& c : r->containers) {
            picks += c.picks;
            if (c.avoidLastN > 0 && c.items.size() > 1)
                worstRepeat = std::max(worstRepeat, c.immediateRepeatRate);
        }
        const bool ok = picks > 0 && (!strict || worstRepeat == 0.0);
        status |= ok ? 0 : 1;
        char check[200];
        std::snprintf(check, sizeof check,
                      "%s: %lld picks, %lld transitions, immediate repeats %.3f%% where avoided%s",
                      ok ? "ok" : "FAILED", (long long)picks, (long long)r->transitions, worstRepeat * 100.0,
                      strict ? "" : " (across reset timeouts)");
        const double wall = std::max(1e-9, cpu);
        std::printf("%-34s %10.0f h %10.3f s %8.0f h/s   %s\n", name.c_str(), r->simulatedSeconds / 3600.0,
                    wall, r->simulatedSeconds / 3600.0 / wall, check);
        reports.push_back({{"scene", name},
                           {"simulated_hours", r->simulatedSeconds / 3600.0},
                           {"cpu_s", wall},
                           {"simulated_hours_per_s", r->simulatedSeconds / 3600.0 / wall},
                           {"picks", picks},
                           {"transitions", r->transitions},
                           {"ok", ok}});
    };
    {
        auto scene = parseScene(syntheticScene(dir, 16, 600), dir + "/synthetic.json");
        if (!scene) return 2;
        timeReport("synthetic, 16 stems", *scene, "", args.quick ? 10.0 : 100.0, true);
    }
    if (std::filesystem::exists(args.score)) {
        auto scene = readScene(args.score, "bench music"); // the commands' one way to read a scene
        if (!scene) return 2;
        const std::string events = std::filesystem::exists(args.events) ? args.events : "";
        timeReport(std::filesystem::path(args.score).filename().string() +
                       (events.empty() ? "" : " + session"),
                   *scene, events, args.quick ? 10.0 : 100.0, false);
    } else {
        std::printf("%-34s skipped: %s not found\n", "demo score", args.score.c_str());
    }
    report["report"] = reports;
    std::filesystem::remove_all(dir);
    if (!args.json.empty()) {
        std::ofstream out(args.json);
        out << report.dump(2) << "\n";
        if (!out)
            return std::fprintf(stderr, "segue bench music: --json: cannot write %s\n", args.json.c_str()), 2;
    }
    if ((status & 2) != 0) return 2;
    if (status != 0) {
        std::fprintf(stderr, "segue bench music: a check FAILED (see the check column): the figures above "
                             "measure the wrong work\n");
        return BenchChecks::kFailedStatus;
    }
    std::printf("segue bench music: all checks passed\n");
    return 0;
}

void addBenchMusicCommand(CLI::App& bench, int& exitCode) {
    auto args = std::make_shared<MusicArgs>();
    CLI::App* cmd =
        bench.add_subcommand("music", "The music engine's cost per block, and the repetition report's speed");
    cmd->add_option("--json", args->json, "Write every number to this JSON file");
    cmd->add_option("--score", args->score,
                    "Scene for the demo row of the report (default content/score.json)");
    cmd->add_option("--events", args->events, "Its event script (default content/score-session.json)");
    cmd->add_flag("--quick", args->quick, "Shorter session, fewer simulated hours");
    cmd->callback([args, &exitCode] { exitCode = runBenchMusic(*args); });
}

const CommandRegistration kBenchMusicRegistration{"bench", 61, addBenchMusicCommand};

} // namespace

} // namespace segue::cli
