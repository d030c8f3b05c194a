// segue bench parameters: what game parameters cost next to the mix they drive.
//
// Workload (48 kHz stereo, 512-frame blocks, cubic): a 64-voice mix (64 looped voices of a six-harmonic
// tone on 16 buses, 4 a bus) rendered by its scene's timeline, with
//   none        no parameters;
//   60 Hz       1,000 global parameters (seek 2 per second), each driving the gains of 4 of the 16 buses
//               (4,000 targets, 250 drivers a bus), every one set to a new value every game frame (800
//               frames);
//   50 moving   the same sets every game frame, but only 50 parameters change: the other 950 are set to
//               the value they rest at (a game that sets every parameter every frame), which costs a
//               lookup and nothing else;
//   per block   the same as 60 Hz, every one set before every block.
// Each row gives the control thread's cost (the sets, by GameParameterHandle as a game loop makes them, and
// SceneTimeline::dispatch: the curves, the motions, the commands) and the audio thread's (Engine::render: the per-sample gain ramps), in ns per block and in
// % of the mix's own block time (the render of `none`), fastest of the runs.
// Checks (BenchCheck.h): the mix is audible; every set was accepted; the targets really moved (the output
// differs from `none` while the parameters sweep); and once every parameter has been set to 1 and its
// motion is over, every bus sits at 250 x curve(1) = -6 dB: the output is `none`'s times 10^(-6/20), to
// 1e-5.
#include "BenchCheck.h"
#include "BenchClock.h"
#include "Commands.h"

#include "segue/core/AudioFile.h"
#include "segue/core/Engine.h"
#include "segue/core/Scene.h"
#include "segue/core/Threading.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <unistd.h>
#include <vector>

namespace segue::cli {

namespace {

struct ParametersArgs {
    std::string json;
    bool quick = false;
};

constexpr int kRate = 48000;
constexpr int kBlock = 512;
constexpr int kGameFrame = 800; // 60 Hz
constexpr int kBuses = 16;
constexpr int kVoices = 64;
constexpr int kParameters = 1000;
constexpr int kTargetsEach = 4;
constexpr double kFullOffsetDb = -6.0; // a bus's offset with every parameter at 1

constexpr int kMovingFew = 50; // the "few moving" row: the parameters that change; the rest are set unchanged

enum class Updates { None, GameFrame, GameFrameFew, Block };

std::string writeTone(const std::string& dir) {
    const std::string path = dir + "/tone.wav";
    std::vector<float> samples(48000);
    for (size_t i = 0; i < samples.size(); ++i) {
        double v = 0.0;
        for (int h = 1; h <= 6; ++h)
            v += std::sin(2.0 * std::numbers::pi * 480.0 * h * double(i) / 48000.0) / h;
        samples[i] = float(0.05 * v);
    }
    auto writer = AudioFileWriter::create(path, {.format = FileFormat::Wav,
                                                 .sampleFormat = SampleFormat::Float32,
                                                 .sampleRate = kRate,
                                                 .channels = 1});
    if (writer) {
        (void)(*writer)->write(samples.data(), int64_t(samples.size()));
        (void)(*writer)->close();
    }
    return path;
}

std::string sceneText(bool withParameters) {
    nlohmann::json scene = {
        {"segue_scene", 1}, {"sample_rate", kRate}, {"sounds", {{{"id", "tone"}, {"file", "tone.wav"}}}}};
    nlohmann::json buses = nlohmann::json::array(), events = nlohmann::json::array();
    for (int b = 0; b < kBuses; ++b)
        buses.push_back({{"id", "bus" + std::to_string(b)}, {"gain_db", -3.0}});
    for (int v = 0; v < kVoices; ++v)
        events.push_back({{"frame", 0},
                          {"play", "tone"},
                          {"bus", "bus" + std::to_string(v % kBuses)},
                          {"loop", true},
                          {"pitch_semitones", double(v % 12) - 6.0},
                          {"pan", double(v % 9) / 4.0 - 1.0}});
    scene["buses"] = buses;
    scene["events"] = events;
    if (withParameters) {
        nlohmann::json parameters = nlohmann::json::array();
        const double perDriver = kFullOffsetDb / (kParameters * kTargetsEach / kBuses);
        for (int p = 0; p < kParameters; ++p) {
            nlohmann::json targets = nlohmann::json::array();
            for (int k = 0; k < kTargetsEach; ++k)
                targets.push_back(
                    {{"bus", "bus" + std::to_string((kTargetsEach * p + k) % kBuses)},
                     {"property", "gain_db"},
                     {"curve",
                      {{0, 0}, {{"x", 0.5}, {"y", 0.4 * perDriver}, {"shape", "s_curve"}}, {1, perDriver}}}});
            parameters.push_back({{"id", "p" + std::to_string(p)},
                                  {"min", 0},
                                  {"max", 1},
                                  {"seek_per_s", 2},
                                  {"targets", targets}});
        }
        scene["parameters"] = parameters;
    }
    return scene.dump();
}

struct Measured {
    double controlNsPerBlock = 1e18, audioNsPerBlock = 1e18;
    std::vector<float> sweep;   // the output of the timed blocks (parameters sweeping)
    std::vector<float> settled; // one block after every parameter was set to 1 and had arrived
    int64_t setsRefused = 0, sets = 0;
};

Measured run(const std::string& dir, Updates updates, int blocks, int repeats) {
    Measured best;
    const SceneDesc desc = [&] {
        std::ofstream(dir + "/scene.json") << sceneText(updates != Updates::None);
        auto loaded = loadSceneFile(dir + "/scene.json");
        if (!loaded) {
            std::fprintf(stderr, "segue bench parameters: %s\n", loaded.error().describe().c_str());
            std::exit(2);
        }
        return std::move(*loaded);
    }();
    std::vector<std::string> ids;
    for (const SceneParameter& p : desc.parameters)
        ids.push_back(p.id);
    for (int r = 0; r < repeats; ++r) {
        auto created = Engine::create(EngineConfig{.sampleRate = kRate,
                                                   .blockFrames = kBlock,
                                                   .outputChannels = 2,
                                                   .voiceCapacity = 256,
                                                   .commandQueueCapacity = 65536,
                                                   .renderMode = RenderMode::Offline});
        if (!created) {
            std::fprintf(stderr, "segue bench parameters: %s\n", created.error().describe().c_str());
            std::exit(2);
        }
        Engine& engine = **created;
        auto instance = applyScene(engine, desc);
        if (!instance) {
            std::fprintf(stderr, "segue bench parameters: %s\n", instance.error().describe().c_str());
            std::exit(2);
        }
        SceneTimeline timeline(desc, *instance);
        // The game finds its parameters once and sets them by handle every frame.
        std::vector<GameParameterHandle> handles;
        for (const std::string& id : ids)
            if (auto found = timeline.findParameter(id)) handles.push_back(*found);
        std::vector<float> out(size_t(kBlock) * 2);
        Measured m;
        m.sweep.reserve(size_t(blocks) * kBlock * 2);
        int64_t frame = 0, nextGameFrame = 0;
        double controlSeconds = 0.0, audioSeconds = 0.0;
        const auto block = [&](bool timed, bool sweep, bool keep) {
            const double c0 = threadCpuSeconds();
            const bool gameFrames = updates == Updates::GameFrame || updates == Updates::GameFrameFew;
            const bool setNow = updates == Updates::Block || (gameFrames && frame >= nextGameFrame);
            if (setNow && !ids.empty()) {
                m.setsRefused += int64_t(ids.size() - handles.size()); // not found
                for (size_t p = 0; p < handles.size(); ++p) {
                    const bool still = updates == Updates::GameFrameFew && int(p) >= kMovingFew;
                    const double value =
                        !sweep ? 1.0
                        : still
                            ? desc.parameters[p].defaultValue // set every frame, never changed
                            : 0.5 + 0.45 * std::sin(2.0 * std::numbers::pi * double(frame) / 24000.0 + double(p));
                    ++m.sets;
                    if (!timeline.setParameter(handles[p], value, frame)) ++m.setsRefused;
                }
                while (nextGameFrame <= frame)
                    nextGameFrame += kGameFrame;
            }
            timeline.dispatch(engine, frame + kBlock);
            engine.update();
            const double c1 = threadCpuSeconds();
            {
                ScopedAudioThread audio;
                engine.render(out.data(), kBlock);
            }
            const double c2 = threadCpuSeconds();
            if (timed) {
                controlSeconds += c1 - c0;
                audioSeconds += c2 - c1;
            }
            if (keep) m.sweep.insert(m.sweep.end(), out.begin(), out.end());
            frame += kBlock;
        };
        for (int b = 0; b < 8; ++b) // warm-up: the starts, the first ramps
            block(false, true, false);
        for (int b = 0; b < blocks; ++b)
            block(true, true, true);
        // Every parameter to 1, then long enough for a motion of the whole range (0.5 s at 2 per second).
        nextGameFrame = frame;
        for (int b = 0; b < kRate / kBlock + 4; ++b)
            block(false, false, false);
        m.settled = out;
        m.controlNsPerBlock = controlSeconds / blocks * 1e9;
        m.audioNsPerBlock = audioSeconds / blocks * 1e9;
        if (m.controlNsPerBlock + m.audioNsPerBlock < best.controlNsPerBlock + best.audioNsPerBlock) {
            const int64_t sets = m.sets, refused = m.setsRefused;
            best = std::move(m);
            best.sets = sets;
            best.setsRefused = refused;
        }
    }
    return best;
}

double rms(const std::vector<float>& samples) {
    double sum = 0.0;
    for (float x : samples)
        sum += double(x) * double(x);
    return samples.empty() ? 0.0 : std::sqrt(sum / double(samples.size()));
}

int runBenchParameters(const ParametersArgs& args) {
    BenchChecks checks("parameters");
    const std::string dir =
        (std::filesystem::temp_directory_path() / ("segue-bench-parameters-" + std::to_string(::getpid())))
            .string();
    std::filesystem::create_directories(dir);
    writeTone(dir);
    const int blocks = args.quick ? 30 : 400;
    const int repeats = args.quick ? 1 : 3;
    std::printf(
        "segue bench parameters: 48 kHz stereo, %d-frame blocks, a %d-voice mix on %d buses, %d blocks "
        "per run, fastest of %d (thread CPU time)\n\n",
        kBlock, kVoices, kBuses, blocks, repeats);
    const Measured none = run(dir, Updates::None, blocks, repeats);
    const Measured game = run(dir, Updates::GameFrame, blocks, repeats);
    const Measured few = run(dir, Updates::GameFrameFew, blocks, repeats);
    const Measured perBlock = run(dir, Updates::Block, blocks, repeats);
    const double mixNs = none.audioNsPerBlock;
    nlohmann::json report = {{"sample_rate", kRate},      {"block_frames", kBlock},
                             {"voices", kVoices},         {"buses", kBuses},
                             {"parameters", kParameters}, {"targets_each", kTargetsEach},
                             {"blocks", blocks},          {"mix_ns_per_block", mixNs}};
    std::printf("%-28s %14s %14s %14s %12s\n", "updates", "control ns/blk", "audio ns/blk", "extra ns/blk",
                "% of the mix");
    const auto row = [&](const char* name, const char* key, const Measured& m) {
        const double extra = m.controlNsPerBlock + m.audioNsPerBlock - mixNs - none.controlNsPerBlock;
        std::printf("%-28s %14.0f %14.0f %14.0f %11.2f%%\n", name, m.controlNsPerBlock, m.audioNsPerBlock,
                    extra, 100.0 * extra / mixNs);
        report[key] = {
            {"control_ns_per_block", m.controlNsPerBlock},
            {"audio_ns_per_block", m.audioNsPerBlock},
            {"extra_ns_per_block", extra},
            {"percent_of_mix", 100.0 * extra / mixNs},
            {"control_percent_of_mix", 100.0 * (m.controlNsPerBlock - none.controlNsPerBlock) / mixNs},
            {"audio_percent_of_mix", 100.0 * (m.audioNsPerBlock - mixNs) / mixNs},
            {"sets", m.sets}};
    };
    row("none (the 64-voice mix)", "none", none);
    row("1,000 x 4 targets, 60 Hz", "game_frame", game);
    row("1,000 x 4 targets, 60 Hz, 50 moving", "game_frame_few_moving", few);
    row("1,000 x 4 targets, per block", "per_block", perBlock);
    std::printf("\n");

    const double level = rms(none.sweep);
    checks.expect(level > 1e-3, "the mix is audible: RMS " +
                                    std::to_string(20.0 * std::log10(std::max(level, 1e-15))) +
                                    " dBFS (expected > -60)");
    for (const auto& [name, m] :
         {std::pair{"60 Hz", &game}, std::pair{"60 Hz, 50 moving", &few}, std::pair{"per block", &perBlock}}) {
        checks.expect(m->sets > 0 && m->setsRefused == 0, std::string(name) + ": " + std::to_string(m->sets) +
                                                              " sets, " + std::to_string(m->setsRefused) +
                                                              " refused (expected none)");
        // Every bus carries moving drivers; with 50 of 1,000 moving, a bus moves by about 5% as much.
        const double moved = m == &few ? 0.995 : 0.97;
        checks.expect(rms(m->sweep) < moved * level,
                      std::string(name) + ": the targets moved: RMS " + std::to_string(rms(m->sweep)) +
                          " while sweeping, against " + std::to_string(level) + " without parameters (expected < " +
                          std::to_string(moved * level) + ")");
        // Settled: every bus at its own -3 dB plus 250 x curve(1) = -6 dB, so the output is none's x
        // 10^(-6/20).
        const double expected = std::pow(10.0, kFullOffsetDb / 20.0);
        double worst = 0.0;
        for (size_t i = 0; i < m->settled.size(); ++i)
            worst = std::max(worst, std::fabs(double(m->settled[i]) - expected * double(none.settled[i])));
        checks.expect(rms(none.settled) > 1e-3 && worst < 1e-5 * 1.0,
                      std::string(name) + ": settled at -6 dB on every bus: max |out - none x 10^(-6/20)| " +
                          std::to_string(worst) + " (expected < 1e-5)");
    }
    std::filesystem::remove_all(dir);
    report["checks"] = checks.json();
    if (!args.json.empty()) std::ofstream(args.json) << report.dump(2) << "\n";
    return checks.finish();
}

void addBenchParametersCommand(CLI::App& bench, int& exitCode) {
    auto args = std::make_shared<ParametersArgs>();
    CLI::App* cmd =
        bench.add_subcommand("parameters", "What 1,000 game parameters cost next to a 64-voice mix");
    cmd->add_option("--json", args->json, "Write every number to this JSON file");
    cmd->add_flag("--quick", args->quick, "Fewer blocks, one run");
    cmd->callback([args, &exitCode] { exitCode = runBenchParameters(*args); });
}

const CommandRegistration kBenchParametersRegistration{"bench", 45, addBenchParametersCommand};

} // namespace

} // namespace segue::cli
