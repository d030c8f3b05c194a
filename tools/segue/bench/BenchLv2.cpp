// segue bench lv2 [--json FILE] [--blocks N]: the cost of hosting an LV2 plug-in through Segue (the
// bridge segue-lv2.so behind a PluginNode: event translation, block splitting, fault checks, channel
// copy) against running the same plug-in alone through lilv (ports connected once, run() per block).
// 48 kHz, 128-frame blocks, stereo noise at -12 dBFS in, default parameters. Beside the cost, the
// largest difference between the two outputs (the error column: 0 when the host adds nothing to the
// signal).
#include "BenchCheck.h"
#include "Commands.h"

#include "segue/core/Threading.h"
#include "segue/plugins/Lv2Host.h"
#include "segue/plugins/PluginNode.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <xmmintrin.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <random>
#include <vector>

namespace segue::cli {

namespace {

struct Lv2BenchArgs {
    std::string json;
    int blocks = 4000;
};

constexpr int kRate = 48000;
constexpr int kBlock = 128;
constexpr int kRepeats = 5;

const char* const kPlugins[] = {
    "http://plugin.org.uk/swh-plugins/amp", "http://drobilla.net/plugins/mda/Overdrive",
    "http://drobilla.net/plugins/mda/Delay", "http://drobilla.net/plugins/mda/Ambience",
    "http://drobilla.net/plugins/mda/JX10"};

struct Figures {
    std::string uri;
    double directUs = 0.0, segueUs = 0.0, maxAbs = 0.0;
    std::string problem;
    int64_t segueBlocks = 0; // process() calls of the hosted plug-in that did not fault (last run)
    double outputRms = 0.0;  // of lilv's output, left channel
    bool outputFinite = true;
};

std::vector<float> noise(int frames, uint32_t seed) {
    std::mt19937 random(seed);
    std::uniform_real_distribution<float> u(-0.25f, 0.25f);
    std::vector<float> x(static_cast<size_t>(frames));
    for (float& v : x)
        v = u(random);
    return x;
}

Figures measure(const std::string& uri, int blocks) {
    namespace lv2 = plugins::lv2;
    Figures f;
    f.uri = uri;
    const int total = blocks * kBlock;
    const std::vector<float> left = noise(total, 1), right = noise(total, 2);
    std::vector<float> outDirect(static_cast<size_t>(total)), outSegue(static_cast<size_t>(total));

    f.directUs = 1e30;
    for (int r = 0; r < kRepeats; ++r) {
        std::string error;
        std::unique_ptr<lv2::DirectRunner> direct = lv2::DirectRunner::create(uri, kRate, kBlock, error);
        if (!direct) {
            f.problem = error;
            return f;
        }
        const auto start = std::chrono::steady_clock::now();
        for (int b = 0; b < blocks; ++b) {
            const size_t at = size_t(b) * kBlock;
            for (int c = 0; c < direct->inputCount(); ++c)
                std::copy_n((c == 0 ? left : right).data() + at, kBlock, direct->input(c));
            direct->run();
            std::copy_n(direct->output(0), kBlock, outDirect.data() + at);
        }
        const double us =
            std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
        f.directUs = std::min(f.directUs, us / blocks);
    }

    f.segueUs = 1e30;
    for (int r = 0; r < kRepeats; ++r) {
        Result<std::shared_ptr<plugins::PluginNode>> created =
            plugins::PluginNode::create(std::string(lv2::kIdPrefix) + uri);
        if (!created) {
            f.problem = created.error().message;
            return f;
        }
        plugins::PluginNode& node = **created;
        if (Result<void> p =
                node.prepare(NodePrepare{.sampleRate = kRate, .maxBlockFrames = kBlock, .channels = 2});
            !p) {
            f.problem = p.error().message;
            return f;
        }
        std::vector<float> l(kBlock), rr(kBlock);
        float* buffers[2] = {l.data(), rr.data()};
        ProcessContext context;
        context.inputs = buffers;
        context.outputs = buffers;
        context.channels = 2;
        context.frames = kBlock;
        const auto start = std::chrono::steady_clock::now();
        f.segueBlocks = 0;
        {
            ScopedAudioThread audio;
            for (int b = 0; b < blocks; ++b) {
                const size_t at = size_t(b) * kBlock;
                std::copy_n(left.data() + at, kBlock, l.data());
                std::copy_n(right.data() + at, kBlock, rr.data());
                context.engineFrame = int64_t(at);
                f.segueBlocks += node.process(context) != ProcessStatus::Faulted;
                std::copy_n(l.data(), kBlock, outSegue.data() + at);
            }
        }
        const double us =
            std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
        f.segueUs = std::min(f.segueUs, us / blocks);
    }
    double sum = 0.0;
    for (int i = 0; i < total; ++i) {
        f.maxAbs = std::max(f.maxAbs, double(std::fabs(outDirect[size_t(i)] - outSegue[size_t(i)])));
        f.outputFinite = f.outputFinite && std::isfinite(outDirect[size_t(i)]);
        sum += double(outDirect[size_t(i)]) * double(outDirect[size_t(i)]);
    }
    f.outputRms = total > 0 ? std::sqrt(sum / total) : 0.0;
    return f;
}

int runBenchLv2(const Lv2BenchArgs& args) {
    _mm_setcsr(_mm_getcsr() | 0x8040u); // flush-to-zero and denormals-are-zero, as on the audio thread
    std::printf("segue bench lv2: %d blocks of %d frames at %d Hz, best of %d runs\n", args.blocks, kBlock,
                kRate, kRepeats);
    std::printf("%-44s %12s %12s %12s %10s %12s\n", "plug-in", "lilv us/blk", "segue us/blk", "overhead us",
                "overhead", "max |diff|");
    nlohmann::json results = nlohmann::json::array();
    // The checks: every plug-in installed (tools/bootstrap.sh installs swh-lv2 and mda-lv2), run for every
    // block through both paths with the same finite output, and audible where it is an effect.
    BenchChecks checks("lv2");
    std::vector<std::pair<bool, std::string>> lines; // reported after the table
    for (const char* uri : kPlugins) {
        if (!plugins::lv2::findPlugin(uri)) {
            std::printf("%-44s not installed\n", uri);
            checks.expect(false, std::string(uri) + ": installed (swh-lv2 and mda-lv2, tools/bootstrap.sh)");
            continue;
        }
        const Figures f = measure(uri, args.blocks);
        if (!f.problem.empty()) {
            std::printf("%-44s %s\n", uri, f.problem.c_str());
            checks.expect(false, std::string(uri) + ": measured (" + f.problem + ")");
            continue;
        }
        const bool instrument = std::string(uri).find("JX10") != std::string::npos; // no notes: silence
        char text[240];
        std::snprintf(text, sizeof text,
                      "%s: %lld of %d blocks processed by the host, max |diff| %.3g (expected 0), output %s "
                      "(RMS %.1f dBFS)",
                      uri, (long long)f.segueBlocks, args.blocks, f.maxAbs,
                      instrument ? "silent without notes" : "audible",
                      f.outputRms > 0.0 ? 20.0 * std::log10(f.outputRms) : -300.0);
        const bool level = instrument ? f.outputRms == 0.0 : f.outputRms > 1e-3;
        lines.emplace_back(f.segueBlocks == args.blocks && f.maxAbs == 0.0 && f.outputFinite && level, text);
        const double overhead = f.segueUs - f.directUs;
        std::printf("%-44s %12.3f %12.3f %12.3f %9.1f%% %12.3g\n", uri, f.directUs, f.segueUs, overhead,
                    100.0 * overhead / f.directUs, f.maxAbs);
        results.push_back({{"plugin", uri},
                           {"lilv_us_per_block", f.directUs},
                           {"segue_us_per_block", f.segueUs},
                           {"overhead_us_per_block", overhead},
                           {"overhead_percent", 100.0 * overhead / f.directUs},
                           {"max_abs_difference", f.maxAbs}});
    }
    for (const auto& [ok, line] : lines)
        checks.expect(ok, line);
    if (!args.json.empty()) {
        std::ofstream(args.json) << nlohmann::json{{"bench", "lv2"},         {"sample_rate", kRate},
                                                   {"block_frames", kBlock}, {"blocks", args.blocks},
                                                   {"results", results},     {"checks", checks.json()}}
                                        .dump(2)
                                 << "\n";
    }
    return checks.finish();
}

void addBenchLv2(CLI::App& bench, int& exitCode) {
    auto args = std::make_shared<Lv2BenchArgs>();
    CLI::App* cmd = bench.add_subcommand(
        "lv2", "Cost per block of an LV2 plug-in hosted through Segue against lilv alone");
    cmd->add_option("--json", args->json, "Also write the figures as JSON");
    cmd->add_option("--blocks", args->blocks, "Blocks per run (default 4000)");
    cmd->callback([args, &exitCode] { exitCode = runBenchLv2(*args); });
}

} // namespace

static const CommandRegistration registration{"bench", 40, addBenchLv2};

} // namespace segue::cli
