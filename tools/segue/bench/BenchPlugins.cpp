// segue bench plugins: the cost of each built-in plug-in per block (48 kHz, 128 frames) in nanoseconds and
// in percent of the block's real-time budget (2.667 ms), with realistic input: stereo noise at -12 dBFS
// for effects, a held four-note chord for instruments, and a transport event every block. For the
// filter and the EQ, beside the cost, the error of the measured frequency response (DFT of the impulse
// response at 61 log-spaced frequencies, 20 Hz to 20 kHz) against the analytic response of their
// sections (segue/core/dsp/Svf.h: svfResponse of the documented designs), the largest in dB.
//
// The plug-ins run through their C ABI, as a host runs them (plugins/builtin/common/OfflineRunner.h). The
// cost is the thread's CPU time (CLOCK_THREAD_CPUTIME_ID), fastest of 3 runs of 4000 blocks: on a shared
// machine wall-clock time also counts the time other processes held the core (it is in the JSON too).
#include "BenchCheck.h"
#include "BenchClock.h"
#include "Commands.h"

#include "../../../plugins/builtin/common/OfflineRunner.h"
#include "segue/core/Threading.h"
#include "segue/core/dsp/Svf.h"
#include "segue/plugins/PluginHost.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <fstream>
#include <memory>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <time.h>
#include <vector>

namespace segue::cli {

namespace {

struct PluginsArgs {
    std::string json;
    bool quick = false;
};

constexpr double kRate = 48000.0;
constexpr uint32_t kBlock = 128;
constexpr size_t kImpulseFrames = 65536;

using Settings = std::vector<std::pair<std::string, double>>;

std::unique_ptr<plugins::PluginInstance> instantiate(const std::string& id, const Settings& settings,
                                                     uint32_t maxFrames) {
    Result<std::unique_ptr<plugins::PluginInstance>> created =
        plugins::PluginRegistry::global().instantiate(id);
    if (!created) {
        std::fprintf(stderr, "segue bench plugins: %s\n", created.error().describe().c_str());
        return nullptr;
    }
    std::vector<std::pair<uint32_t, double>> values;
    for (const auto& [name, value] : settings) {
        const plugins::ParamDesc* p = (*created)->findParam(name);
        if (!p) {
            std::fprintf(stderr, "segue bench plugins: %s has no parameter '%s'\n", id.c_str(), name.c_str());
            return nullptr;
        }
        values.emplace_back(p->id, value);
    }
    (*created)->setParams(values);
    if (Result<void> r = (*created)->activate(kRate, 1, maxFrames); !r) {
        std::fprintf(stderr, "segue bench plugins: %s: %s\n", id.c_str(), r.error().describe().c_str());
        return nullptr;
    }
    return std::move(*created);
}

double threadCpuNs() {
    return 1e9 * threadCpuSeconds();
}

struct Cost {
    double cpuNs = 0.0;  // thread CPU time per block (what the table shows: robust on a loaded machine)
    double wallNs = 0.0; // wall-clock time per block
    int64_t blocksProcessed = 0; // process() calls, warm-up included
    double outputRms = 0.0;      // over the last timed run, every output channel
    bool outputFinite = true;
};

// Per block: the fastest of `repeats` runs of `blocks` blocks after a warm-up.
std::optional<Cost> costPerBlock(const std::string& id, const Settings& settings, int blocks, int repeats) {
    std::unique_ptr<plugins::PluginInstance> instance = instantiate(id, settings, kBlock);
    if (!instance) return std::nullopt;
    const bool instrument = instance->info().kind == plugins::PluginKind::Instrument;
    builtin::OfflineRunner runner(instance->plugin(), uint32_t(instance->inputChannels()),
                                  uint32_t(instance->outputChannels()), kBlock);
    // One second of noise, replayed block by block.
    std::mt19937_64 random(7);
    std::normal_distribution<float> noise(0.0f, 0.25f);
    std::vector<std::vector<float>> input(runner.inputChannels(), std::vector<float>(48000));
    for (auto& channel : input)
        for (float& v : channel)
            v = noise(random);
    ScopedAudioThread audio;
    int64_t frame = 0;
    int64_t processed = 0;
    double sumSquares = 0.0;
    int64_t samples = 0;
    bool finite = true;
    auto block = [&] {
        const size_t at = size_t(frame % 47872); // a multiple of 128 below 48000
        for (uint32_t c = 0; c < runner.inputChannels(); ++c)
            std::copy(input[c].begin() + long(at), input[c].begin() + long(at + kBlock),
                      runner.in(c).begin());
        runner.transport(0, 120.0, double(frame) / kRate * 2.0);
        runner.process(kBlock);
        ++processed;
        frame += kBlock;
    };
    // The check: the plug-in really processed, and produced finite, audible output (not part of the timing).
    auto listen = [&] {
        for (uint32_t c = 0; c < runner.outputChannels(); ++c) {
            for (uint32_t n = 0; n < kBlock; ++n) {
                const float y = runner.out(c)[size_t(n)];
                finite = finite && std::isfinite(y);
                sumSquares += double(y) * double(y);
            }
            samples += kBlock;
        }
    };
    if (instrument)
        for (int note : {48, 60, 64, 67})
            runner.midi(0, 0x90, uint8_t(note), 100);
    for (int i = 0; i < 200; ++i)
        block();
    Cost best{1e300, 1e300};
    for (int r = 0; r < repeats; ++r) {
        const double cpuStart = threadCpuNs();
        const auto start = std::chrono::steady_clock::now();
        for (int i = 0; i < blocks; ++i)
            block();
        const double wall =
            std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start).count();
        best.cpuNs = std::min(best.cpuNs, (threadCpuNs() - cpuStart) / blocks);
        best.wallNs = std::min(best.wallNs, wall / blocks);
    }
    for (int i = 0; i < 50; ++i) {
        block();
        listen();
    }
    best.blocksProcessed = processed;
    best.outputRms = samples > 0 ? std::sqrt(sumSquares / double(samples)) : 0.0;
    best.outputFinite = finite;
    return best;
}

// The largest |measured - analytic| in dB over 20 Hz .. 20 kHz for one setting of a plug-in whose response
// is the product of the given SVF designs.
std::optional<double> responseError(const std::string& id, const Settings& settings,
                                    const std::vector<dsp::SvfDesign>& designs, double outputGain) {
    std::unique_ptr<plugins::PluginInstance> instance = instantiate(id, settings, 512);
    if (!instance) return std::nullopt;
    builtin::OfflineRunner runner(instance->plugin(), uint32_t(instance->inputChannels()),
                                  uint32_t(instance->outputChannels()), 512);
    std::vector<std::vector<float>> in(runner.inputChannels(), std::vector<float>(kImpulseFrames, 0.0f));
    for (auto& c : in)
        c[0] = 1.0f;
    std::vector<float> ir;
    {
        ScopedAudioThread audio;
        ir = runner.run(in, 512)[0];
    }
    double worst = 0.0;
    for (int i = 0; i <= 60; ++i) {
        const double hz = 20.0 * std::pow(1000.0, i / 60.0);
        std::complex<double> measured = 0.0;
        const double w = 2.0 * std::numbers::pi * hz / kRate;
        for (size_t n = 0; n < ir.size(); ++n)
            measured += double(ir[n]) * std::polar(1.0, -w * double(n));
        std::complex<double> analytic = outputGain;
        for (const dsp::SvfDesign& d : designs)
            analytic *= dsp::svfResponse(d, hz, kRate);
        worst = std::max(
            worst, std::fabs(20.0 * std::log10(std::abs(measured)) - 20.0 * std::log10(std::abs(analytic))));
    }
    return worst;
}

struct ResponseCase {
    std::string label;
    std::string id;
    Settings settings;
    std::vector<dsp::SvfDesign> designs;
    double outputGain = 1.0;
};

std::vector<ResponseCase> responseCases() {
    using dsp::SvfShape;
    std::vector<ResponseCase> cases;
    cases.push_back({"lowpass 1 kHz q 0.707",
                     "org.segue.filter",
                     {{"mode", 0}, {"cutoff_hz", 1000.0}, {"q", 0.7071067811865476}},
                     {dsp::svfDesign(SvfShape::Lowpass, 1000.0, 0.7071067811865476, 0.0, kRate)}});
    cases.push_back({"highpass 200 Hz q 2",
                     "org.segue.filter",
                     {{"mode", 1}, {"cutoff_hz", 200.0}, {"q", 2.0}},
                     {dsp::svfDesign(SvfShape::Highpass, 200.0, 2.0, 0.0, kRate)}});
    cases.push_back({"bandpass 3 kHz q 8",
                     "org.segue.filter",
                     {{"mode", 2}, {"cutoff_hz", 3000.0}, {"q", 8.0}},
                     {dsp::svfDesign(SvfShape::Bandpass, 3000.0, 8.0, 0.0, kRate)}});
    const std::vector<std::tuple<SvfShape, const char*, double, double, double>> bands{
        {SvfShape::LowShelf, "low_shelf", 120.0, 6.0, 0.7071067811865476},
        {SvfShape::Bell, "peak1", 350.0, -9.0, 1.5},
        {SvfShape::Bell, "peak2", 1800.0, 4.0, 0.8},
        {SvfShape::Bell, "peak3", 6000.0, -3.0, 4.0},
        {SvfShape::HighShelf, "high_shelf", 9000.0, -6.0, 0.7071067811865476}};
    ResponseCase eq{
        "5 bands, output -2 dB", "org.segue.eq", {{"output_gain_db", -2.0}}, {}, std::pow(10.0, -2.0 / 20.0)};
    for (const auto& [shape, name, hz, gainDb, q] : bands) {
        eq.settings.emplace_back(std::string(name) + "_hz", hz);
        eq.settings.emplace_back(std::string(name) + "_gain_db", gainDb);
        eq.settings.emplace_back(std::string(name) + "_q", q);
        eq.designs.push_back(dsp::svfDesign(shape, hz, q, gainDb, kRate));
    }
    cases.push_back(eq);
    cases.push_back({"bell 100 Hz +12 dB q 10",
                     "org.segue.eq",
                     {{"peak1_hz", 100.0}, {"peak1_gain_db", 12.0}, {"peak1_q", 10.0}},
                     {dsp::svfDesign(SvfShape::Bell, 100.0, 10.0, 12.0, kRate)}});
    return cases;
}

int runBenchPlugins(const PluginsArgs& args) {
    const int blocks = args.quick ? 500 : 4000;
    const int repeats = args.quick ? 1 : 3;
    const double budgetNs = 1e9 * kBlock / kRate;
    nlohmann::json report = {{"sample_rate", kRate},  {"block_frames", kBlock},
                             {"budget_ns", budgetNs}, {"blocks", blocks},
                             {"repeats", repeats},    {"plugins", nlohmann::json::array()}};
    const std::vector<ResponseCase> cases = responseCases();
    std::printf("%-22s %-11s %12s %9s   %s\n", "plug-in", "kind", "cpu ns/block", "% budget",
                "response error (max 20 Hz-20 kHz)");
    int status = 0;
    BenchChecks checks("plugins");
    int builtins = 0;
    for (const plugins::PluginInfo& info : plugins::PluginRegistry::global().plugins()) {
        if (!info.path.empty()) continue; // built-ins only
        // The EQ with all five bands in use (its defaults are flat, and flat bands are skipped).
        Settings settings;
        for (const ResponseCase& c : cases)
            if (c.id == info.id && c.id == "org.segue.eq" && settings.empty()) settings = c.settings;
        const std::optional<Cost> cost = costPerBlock(info.id, settings, blocks, repeats);
        if (!cost) {
            status = 2;
            continue;
        }
        ++builtins;
        const int64_t expectedBlocks = 200 + int64_t(blocks) * repeats + 50;
        char text[200];
        std::snprintf(text, sizeof text,
                      "%s: %lld blocks processed (expected %lld), output finite and audible (RMS %.1f dBFS, "
                      "expected > -60)",
                      info.id.c_str(), (long long)cost->blocksProcessed, (long long)expectedBlocks,
                      cost->outputRms > 0.0 ? 20.0 * std::log10(cost->outputRms) : -300.0);
        checks.expect(cost->blocksProcessed == expectedBlocks && cost->outputFinite && cost->outputRms > 1e-3,
                      text);
        const double ns = cost->cpuNs;
        nlohmann::json row = {{"id", info.id},
                              {"kind", plugins::toString(info.kind)},
                              {"cpu_ns_per_block", ns},
                              {"wall_ns_per_block", cost->wallNs},
                              {"budget_percent", 100.0 * ns / budgetNs}};
        std::string errors;
        for (const ResponseCase& c : cases) {
            if (c.id != info.id) continue;
            const std::optional<double> e = responseError(c.id, c.settings, c.designs, c.outputGain);
            if (!e) {
                status = 2;
                continue;
            }
            row["response_error_db"].push_back({{"setting", c.label}, {"max_error_db", *e}});
            checks.expect(*e < 0.01, info.id + " " + c.label +
                                         ": response within 0.01 dB of the analytic one (" +
                                         std::to_string(*e) + " dB)");
            char text[96];
            std::snprintf(text, sizeof text, "%s%.2e dB (%s)", errors.empty() ? "" : ", ", *e,
                          c.label.c_str());
            errors += text;
        }
        std::printf("%-22s %-11s %12.0f %8.2f%%   %s\n", info.id.c_str(), plugins::toString(info.kind), ns,
                    100.0 * ns / budgetNs, errors.empty() ? "-" : errors.c_str());
        report["plugins"].push_back(row);
    }
    checks.expect(builtins >= 9, "built-in plug-ins measured: " + std::to_string(builtins) + " (expected 9)");
    report["checks"] = checks.json();
    if (!args.json.empty()) std::ofstream(args.json) << report.dump(2) << "\n";
    const int checked = checks.finish();
    return status != 0 ? status : checked;
}

void addBenchPluginsCommand(CLI::App& bench, int& exitCode) {
    auto args = std::make_shared<PluginsArgs>();
    CLI::App* cmd =
        bench.add_subcommand("plugins", "Cost per block of each built-in plug-in, and the filter's and "
                                        "EQ's frequency-response error");
    cmd->add_option("--json", args->json, "Write every number to this JSON file");
    cmd->add_flag("--quick", args->quick, "Fewer blocks, one run");
    cmd->callback([args, &exitCode] { exitCode = runBenchPlugins(*args); });
}

const CommandRegistration kBenchPluginsRegistration{"bench", 60, addBenchPluginsCommand};

} // namespace

} // namespace segue::cli
