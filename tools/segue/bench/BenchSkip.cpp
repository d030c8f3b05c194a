// segue bench skip: what skipping saves, each figure next to the proof that the output did not change
// (bit-exact, or within a stated bound where an inaudible voice was dropped).
//
// Workloads (48 kHz stereo, 512-frame blocks, cubic):
//   voices       10,000 looped voices of which 64 are audible (the rest at -100 dB) against the 64 alone
//   virtual      the cost of a virtual voice against a real one (same voices, all virtual vs all mixed)
//   buses        32 effect buses (filter + delay inserts) with no input against none
//   stems        8 stems on muted buses next to one audible stem against the audible stem alone
//   latency      8 buses of 4 voices, one through org.segue.compressor with 5 ms of lookahead (240 frames,
//                ratio 1: a pure delay): the 7 others through latency lines, against a lookahead of 0 (no
//                lines); the check is the output 240 frames late, bit-exact
// Each output check is also a BenchChecks check (BenchCheck.h), with the outputs audible and the voices
// really virtual or really mixed: a failed one makes the bench exit with status 3.
#include "BenchCheck.h"
#include "Commands.h"

#include "segue/core/AudioFile.h"
#include "segue/core/Engine.h"
#include "segue/core/Scene.h"
#include "segue/core/Threading.h"
#include "segue/plugins/PluginNode.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <unistd.h>
#include <vector>

namespace segue::cli {

namespace {

struct SkipArgs {
    std::string json;
    bool quick = false;
};

constexpr int kRate = 48000;
constexpr int kBlock = 512;
constexpr int kWarmupBlocks = 8;

struct Scenario {
    std::unique_ptr<Engine> engine;
    std::vector<float> output;
    double secondsPerBlock = 0.0;
};

std::string writeTone(const std::string& dir) {
    const std::string path = dir + "/tone.wav";
    std::vector<float> samples(44100);
    for (size_t i = 0; i < samples.size(); ++i) {
        double v = 0.0;
        for (int h = 1; h <= 6; ++h)
            v += std::sin(2.0 * std::numbers::pi * 441.0 * h * double(i) / 44100.0) / h;
        samples[i] = float(0.25 * v);
    }
    auto writer = AudioFileWriter::create(path, {.format = FileFormat::Wav,
                                                 .sampleFormat = SampleFormat::Float32,
                                                 .sampleRate = 44100,
                                                 .channels = 1});
    if (writer) {
        (void)(*writer)->write(samples.data(), int64_t(samples.size()));
        (void)(*writer)->close();
    }
    return path;
}

// Builds an engine with `setup`, renders kWarmupBlocks, then times `blocks` blocks (fastest of `repeats`
// runs), and keeps the whole output of the first run.
Scenario run(const EngineConfig& config, const std::function<void(Engine&)>& setup, int blocks, int repeats) {
    Scenario best;
    best.secondsPerBlock = 1e9;
    for (int r = 0; r < repeats; ++r) {
        auto created = Engine::create(config);
        if (!created) {
            std::fprintf(stderr, "segue bench skip: %s\n", created.error().describe().c_str());
            std::exit(2);
        }
        std::unique_ptr<Engine> engine = std::move(*created);
        setup(*engine);
        std::vector<float> out(size_t(blocks) * kBlock * size_t(config.outputChannels));
        // Warm-up: the first blocks apply the start commands (10,000 of them in the largest case); the
        // table is about the steady state of a playing scene. The warm-up output is kept for the checks.
        std::vector<float> warm(size_t(kWarmupBlocks) * kBlock * size_t(config.outputChannels));
        {
            ScopedAudioThread audio;
            for (int b = 0; b < kWarmupBlocks; ++b)
                engine->render(warm.data() + size_t(b) * kBlock * size_t(config.outputChannels), kBlock);
        }
        engine->update();
        const auto start = std::chrono::steady_clock::now();
        {
            ScopedAudioThread audio;
            for (int b = 0; b < blocks; ++b)
                engine->render(out.data() + size_t(b) * kBlock * size_t(config.outputChannels), kBlock);
        }
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (seconds / blocks < best.secondsPerBlock) best.secondsPerBlock = seconds / blocks;
        if (r == 0) {
            warm.insert(warm.end(), out.begin(), out.end());
            best.output = std::move(warm);
        }
        best.engine = std::move(engine);
    }
    return best;
}

struct Difference {
    double maxAbs = 0.0;
    bool identical = true;
};

Difference compare(const std::vector<float>& a, const std::vector<float>& b) {
    Difference d;
    d.identical = a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
    for (size_t i = 0; i < std::min(a.size(), b.size()); ++i)
        d.maxAbs = std::max(d.maxAbs, double(std::fabs(a[i] - b[i])));
    return d;
}

double rms(const std::vector<float>& samples) {
    double sum = 0.0;
    for (float x : samples)
        sum += double(x) * double(x);
    return samples.empty() ? 0.0 : std::sqrt(sum / double(samples.size()));
}

// A bit-exact comparison of two silent outputs proves nothing: the output must be audible (> -60 dBFS RMS).
void expectAudible(BenchChecks& checks, const std::vector<float>& output, const std::string& workload) {
    const double level = rms(output);
    char text[128];
    std::snprintf(text, sizeof text, "%s: output audible, RMS %.1f dBFS (expected > -60)", workload.c_str(),
                  level > 0.0 ? 20.0 * std::log10(level) : -300.0);
    checks.expect(level > 1e-3, text);
}

EngineStats statsOf(Engine& engine) {
    engine.update();
    return engine.stats();
}

int runBenchSkip(const SkipArgs& args) {
    BenchChecks checks("skip");
    const std::string dir =
        (std::filesystem::temp_directory_path() / ("segue-bench-skip-" + std::to_string(::getpid())))
            .string();
    std::filesystem::create_directories(dir);
    const std::string tone = writeTone(dir);
    const int blocks = args.quick ? 40 : 200;
    const int repeats = args.quick ? 1 : 3;
    nlohmann::json report = {{"sample_rate", kRate}, {"block_frames", kBlock}, {"blocks", blocks}};
    std::printf("segue bench skip: 48 kHz stereo, %d-frame blocks, %d blocks per run, fastest of %d\n\n",
                kBlock, blocks, repeats);
    std::printf("%-34s %14s %14s %10s   %s\n", "workload", "skipping", "reference", "ratio", "output check");

    EngineConfig base{.sampleRate = kRate,
                      .blockFrames = kBlock,
                      .outputChannels = 2,
                      .voiceCapacity = 10000,
                      .commandQueueCapacity = 16384,
                      .eventQueueCapacity = 16384};
    auto pitch = [](int i) { return 0.5 + 1.5 * double((i * 7919) % 1000) / 1000.0; };

    // 1. 10,000 voices, 64 audible, against the 64 alone.
    auto voices = [&](int total, bool onlyAudible) {
        return [=](Engine& e) {
            const SoundHandle s = *e.loadSound(tone);
            for (int i = 0; i < total; ++i) {
                const bool audible = i % (total / 64) == 0;
                if (onlyAudible && !audible) continue;
                e.play(s, {.gainDb = audible ? -24.0 : -100.0,
                           .pitchRatio = pitch(i),
                           .loop = LoopMode::Loop,
                           .startFrame = 0});
            }
        };
    };
    {
        const Scenario skipping = run(base, voices(10000, false), blocks, repeats);
        const Scenario alone = run(base, voices(10000, true), blocks, repeats);
        EngineConfig noSkip = base;
        noSkip.virtualThresholdDb = -INFINITY;
        const Scenario mixedAll = run(noSkip, voices(10000, false), std::min(blocks, 20), 1);
        const Difference vsAlone = compare(skipping.output, alone.output);
        std::vector<float> head(alone.output.begin(),
                                alone.output.begin() + std::ptrdiff_t(mixedAll.output.size()));
        const Difference vsAll = compare(head, mixedAll.output);
        // Bound: 9,936 voices at -100 dB of a tone whose peak is 0.25 * H(6) = 0.61.
        const double bound = 9936.0 * std::pow(10.0, -100.0 / 20.0) * 0.61;
        const double ratio = skipping.secondsPerBlock / alone.secondsPerBlock;
        std::printf(
            "%-34s %11.1f us %11.1f us %9.2fx   %s vs 64 alone; max %.2e vs mixing all (bound %.2e)\n",
            "10,000 voices, 64 audible", skipping.secondsPerBlock * 1e6, alone.secondsPerBlock * 1e6, ratio,
            vsAlone.identical ? "bit-exact" : "DIFFERS", vsAll.maxAbs, bound);
        report["voices"] = {{"skipping_us_per_block", skipping.secondsPerBlock * 1e6},
                            {"alone_us_per_block", alone.secondsPerBlock * 1e6},
                            {"mix_all_us_per_block", mixedAll.secondsPerBlock * 1e6},
                            {"ratio", ratio},
                            {"bit_exact_vs_alone", vsAlone.identical},
                            {"max_abs_vs_mix_all", vsAll.maxAbs},
                            {"bound_vs_mix_all", bound},
                            {"virtual_voices", skipping.engine->stats().virtualVoices}};
        expectAudible(checks, alone.output, "10,000 voices");
        checks.expect(vsAlone.identical, "10,000 voices: output bit-exact against the 64 audible alone");
        checks.expect(vsAll.maxAbs <= bound, "10,000 voices: against mixing all, max difference " +
                                                 std::to_string(vsAll.maxAbs) + " within the bound " +
                                                 std::to_string(bound));
        const EngineStats st = statsOf(*skipping.engine);
        const int inaudible = 10000 - (10000 + 155) / 156; // voices i with i % 156 != 0: 9,935
        checks.expect(st.activeVoices == 10000 && st.virtualVoices == inaudible,
                      "10,000 voices: 10,000 playing of which " + std::to_string(inaudible) +
                          " virtual (found " + std::to_string(st.activeVoices) + " and " +
                          std::to_string(st.virtualVoices) + ")");
    }

    // 2. A virtual voice against a real one: 2,000 voices, all inaudible, with and without skipping.
    {
        auto inaudible = [&](Engine& e) {
            const SoundHandle s = *e.loadSound(tone);
            for (int i = 0; i < 2000; ++i)
                e.play(s,
                       {.gainDb = -100.0, .pitchRatio = pitch(i), .loop = LoopMode::Loop, .startFrame = 0});
        };
        EngineConfig noSkip = base;
        noSkip.virtualThresholdDb = -INFINITY;
        const Scenario virt = run(base, inaudible, blocks, repeats);
        const Scenario real = run(noSkip, inaudible, blocks, repeats);
        const double perVirtual = virt.secondsPerBlock / (2000.0 * kBlock) * 1e9;
        const double perReal = real.secondsPerBlock / (2000.0 * kBlock) * 1e9;
        std::printf("%-34s %8.4f ns/vf %8.4f ns/vf %9.2f%%   virtual voices advance without mixing\n",
                    "a virtual voice vs a real one", perVirtual, perReal, 100.0 * perVirtual / perReal);
        report["virtual"] = {{"virtual_ns_per_voice_frame", perVirtual},
                             {"real_ns_per_voice_frame", perReal},
                             {"percent", 100.0 * perVirtual / perReal}};
        const EngineStats v = statsOf(*virt.engine);
        const EngineStats r = statsOf(*real.engine);
        checks.expect(v.activeVoices == 2000 && v.virtualVoices == 2000,
                      "virtual voices: 2,000 playing, all virtual (found " + std::to_string(v.activeVoices) +
                          ", " + std::to_string(v.virtualVoices) + " virtual)");
        checks.expect(r.activeVoices == 2000 && r.virtualVoices == 0 && r.virtualVoiceFrames == 0,
                      "real voices: 2,000 playing, none virtual (found " + std::to_string(r.activeVoices) +
                          ", " + std::to_string(r.virtualVoices) + " virtual)");
    }

    // 3. 32 silent effect buses against none, next to 16 audible voices.
    {
        auto music = [&](bool withBuses) {
            return [=](Engine& e) {
                const SoundHandle s = *e.loadSound(tone);
                for (int i = 0; i < 16; ++i)
                    e.play(
                        s,
                        {.gainDb = -24.0, .pitchRatio = pitch(i), .loop = LoopMode::Loop, .startFrame = 0});
                if (!withBuses) return;
                for (int b = 0; b < 32; ++b) {
                    auto bus = e.createBus({.name = "fx" + std::to_string(b)});
                    auto filter = createBuiltinNode({"filter", {{"cutoff_hz", 800.0}}, ""}, "/bench");
                    auto delay =
                        createBuiltinNode({"delay", {{"time_s", 0.3}, {"feedback", 0.5}}, ""}, "/bench");
                    (void)e.setInserts(*bus, {*filter, *delay});
                }
            };
        };
        const Scenario with = run(base, music(true), blocks, repeats);
        const Scenario without = run(base, music(false), blocks, repeats);
        const Difference d = compare(with.output, without.output);
        const double ratio = with.secondsPerBlock / without.secondsPerBlock;
        std::printf("%-34s %11.1f us %11.1f us %9.2fx   %s\n", "32 silent effect buses",
                    with.secondsPerBlock * 1e6, without.secondsPerBlock * 1e6, ratio,
                    d.identical ? "bit-exact" : "DIFFERS");
        report["silent_buses"] = {{"with_us_per_block", with.secondsPerBlock * 1e6},
                                  {"without_us_per_block", without.secondsPerBlock * 1e6},
                                  {"ratio", ratio},
                                  {"bit_exact", d.identical}};
        expectAudible(checks, without.output, "32 silent effect buses");
        checks.expect(d.identical, "32 silent effect buses: output bit-exact against none");
        checks.expect(statsOf(*with.engine).activeVoices == 16, "32 silent effect buses: 16 voices playing");
    }

    // 4. 8 muted stems beside one audible stem, against the audible stem alone.
    {
        auto stems = [&](bool withMuted) {
            return [=](Engine& e) {
                const SoundHandle s = *e.loadSound(tone);
                auto lead = e.createBus({.name = "lead"});
                e.play(s, {.bus = *lead, .gainDb = -12.0, .loop = LoopMode::Loop, .startFrame = 0});
                for (int i = 0; i < 8; ++i) {
                    auto bus = e.createBus({.name = "stem" + std::to_string(i), .muted = true});
                    auto filter = createBuiltinNode({"filter", {{"cutoff_hz", 2000.0}}, ""}, "/bench");
                    (void)e.setInserts(*bus, {*filter});
                    if (withMuted)
                        e.play(s, {.bus = *bus,
                                   .gainDb = -12.0,
                                   .pitchRatio = pitch(i),
                                   .loop = LoopMode::Loop,
                                   .startFrame = 0});
                }
            };
        };
        const Scenario with = run(base, stems(true), blocks, repeats);
        const Scenario without = run(base, stems(false), blocks, repeats);
        const Difference d = compare(with.output, without.output);
        const double ratio = with.secondsPerBlock / without.secondsPerBlock;
        std::printf("%-34s %11.1f us %11.1f us %9.2fx   %s\n", "8 muted stems + 1 audible",
                    with.secondsPerBlock * 1e6, without.secondsPerBlock * 1e6, ratio,
                    d.identical ? "bit-exact" : "DIFFERS");
        report["muted_stems"] = {{"with_us_per_block", with.secondsPerBlock * 1e6},
                                 {"without_us_per_block", without.secondsPerBlock * 1e6},
                                 {"ratio", ratio},
                                 {"bit_exact", d.identical}};
        expectAudible(checks, without.output, "8 muted stems");
        checks.expect(d.identical, "8 muted stems: output bit-exact against the audible stem alone");
        checks.expect(statsOf(*with.engine).activeVoices == 9, "8 muted stems: 9 voices playing");
    }
    // 5. Latency compensation: 7 latency lines against none.
    {
        auto graph = [&](double lookaheadMs) {
            return [=](Engine& e) {
                const SoundHandle s = *e.loadSound(tone);
                for (int b = 0; b < 8; ++b) {
                    auto bus = e.createBus({.name = "group" + std::to_string(b)});
                    if (b == 0) {
                        auto node = plugins::PluginNode::create("org.segue.compressor");
                        if (node && (*node)->setParameter("ratio", 1.0) &&
                            (*node)->setParameter("lookahead_ms", lookaheadMs))
                            (void)e.setInserts(*bus, {*node});
                    }
                    for (int v = 0; v < 4; ++v)
                        e.play(s, {.bus = *bus,
                                   .gainDb = -30.0,
                                   .pitchRatio = pitch(b * 4 + v),
                                   .loop = LoopMode::Loop,
                                   .startFrame = 0});
                }
            };
        };
        const Scenario with = run(base, graph(5.0), blocks, repeats);
        const Scenario without = run(base, graph(0.0), blocks, repeats);
        const int latency = with.engine->outputLatencyFrames();
        const size_t shift = size_t(latency) * 2;
        bool aligned = latency == 240 && without.engine->outputLatencyFrames() == 0;
        for (size_t i = 0; aligned && i + shift < with.output.size(); ++i)
            aligned = i < shift ? with.output[i] == 0.0f : with.output[i] == without.output[i - shift];
        const double ratio = with.secondsPerBlock / without.secondsPerBlock;
        std::printf("%-34s %11.1f us %11.1f us %9.2fx   %s\n", "7 latency lines (240 frames)",
                    with.secondsPerBlock * 1e6, without.secondsPerBlock * 1e6, ratio,
                    aligned ? "bit-exact, 240 frames late" : "DIFFERS");
        report["latency_lines"] = {{"with_us_per_block", with.secondsPerBlock * 1e6},
                                   {"without_us_per_block", without.secondsPerBlock * 1e6},
                                   {"ratio", ratio},
                                   {"latency_frames", latency},
                                   {"bit_exact_shifted", aligned}};
        expectAudible(checks, without.output, "latency lines");
        checks.expect(aligned, "latency lines: output bit-exact and 240 frames late (latency " +
                                   std::to_string(latency) + " frames)");
    }
    // 6. Full virtual re-decisions: N looped voices frozen on a bus at -140 dB, the bus gain raised by
    // 0.01 dB before every block (each raise re-decides every voice, frozen ones too), against no raise.
    for (const int voices : {1000, 10000}) {
        const auto measure = [&](bool raise, int& virtualVoices, float& peak) {
            EngineConfig config = base;
            config.voiceCapacity = voices + 16;
            config.commandQueueCapacity = voices + 1024;
            auto created = Engine::create(config);
            std::unique_ptr<Engine> engine = std::move(*created);
            const SoundHandle s = *engine->loadSound(tone);
            auto bus = engine->createBus({.name = "far", .gainDb = -140.0});
            for (int v = 0; v < voices; ++v)
                engine->play(s,
                             {.bus = *bus, .pitchRatio = pitch(v), .loop = LoopMode::Loop, .startFrame = 0});
            std::vector<float> out(size_t(kBlock) * 2);
            const auto block = [&](int k) {
                if (raise) engine->setBusGain(*bus, -140.0 + 0.01 * (k % 100), -1, 0);
                engine->update();
                ScopedAudioThread audio;
                engine->render(out.data(), kBlock);
                for (float x : out)
                    peak = std::max(peak, std::fabs(x));
            };
            for (int k = 0; k < kWarmupBlocks; ++k)
                block(k);
            peak = 0.0f;
            const int timed = args.quick ? 20 : 100;
            const auto start = std::chrono::steady_clock::now();
            for (int k = 0; k < timed; ++k)
                block(kWarmupBlocks + k);
            const double seconds =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            virtualVoices = engine->stats().virtualVoices;
            return seconds / timed;
        };
        int virtualRaised = 0, virtualSteady = 0;
        float peakRaised = 0.0f, peakSteady = 0.0f;
        const double raised = measure(true, virtualRaised, peakRaised);
        const double steady = measure(false, virtualSteady, peakSteady);
        // The workload: every voice alive and virtual, nothing audible (a -140 dB bus mixes to 0).
        const bool ok =
            virtualRaised == voices && virtualSteady == voices && peakRaised == 0.0f && peakSteady == 0.0f;
        checks.expect(ok, std::to_string(voices) + " frozen voices: " + std::to_string(virtualRaised) +
                              " virtual with the gain raised, " + std::to_string(virtualSteady) +
                              " without, output peak " + std::to_string(peakRaised) +
                              " (expected all, and 0)");
        char label[64];
        std::snprintf(label, sizeof label, "%d frozen voices, gain raised", voices);
        std::printf("%-34s %11.1f us %11.1f us %9.2fx   %s\n", label, raised * 1e6, steady * 1e6,
                    raised / steady, ok ? "all virtual, silent" : "WORKLOAD WRONG");
        report["redecide_" + std::to_string(voices)] = {{"raised_us_per_block", raised * 1e6},
                                                        {"steady_us_per_block", steady * 1e6},
                                                        {"block_us", 1e6 * kBlock / kRate},
                                                        {"virtual_voices", virtualRaised},
                                                        {"workload_ok", ok}};
    }
    std::filesystem::remove_all(dir);
    report["checks"] = checks.json();
    if (!args.json.empty()) std::ofstream(args.json) << report.dump(2) << "\n";
    return checks.finish();
}

void addBenchSkipCommand(CLI::App& bench, int& exitCode) {
    auto args = std::make_shared<SkipArgs>();
    CLI::App* cmd = bench.add_subcommand("skip", "What virtual voices, sleeping nodes and silent buses save");
    cmd->add_option("--json", args->json, "Write every number to this JSON file");
    cmd->add_flag("--quick", args->quick, "Fewer blocks, one run");
    cmd->callback([args, &exitCode] { exitCode = runBenchSkip(*args); });
}

const CommandRegistration kBenchSkipRegistration{"bench", 40, addBenchSkipCommand};

} // namespace

} // namespace segue::cli
