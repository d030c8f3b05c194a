// segue compare A B [--max-abs X] [--min-snr-db Y] [--json FILE|-]: golden-audio comparison of two files.
//
// Prints where and by how much B differs from A: the largest absolute difference and its frame, the
// first differing frame and channel, the SNR of A against the difference, the RMS of the difference, and
// any length or format (channels, sample rate) mismatch.
//
// Pass/fail: a length or format mismatch always fails. With neither tolerance given, B must be
// bit-identical to A (--max-abs 0). With tolerances, each one given must hold. Exit 0 within tolerance,
// 1 outside it, 2 when a file cannot be decoded (or a difference file cannot be written).
//
// On a failure, --diff-wav FILE writes B - A as a 32-bit float WAV and --diff-png FILE a picture of A, B
// and B - A (waveforms and spectrograms; see DiffPicture.h). Nothing is written when the files match.
//
// Threads: [control] (the CLI's main thread).

#include "CliSupport.h"
#include "Commands.h"
#include "DiffPicture.h"

#include "segue/core/AudioFile.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace segue::cli {

namespace {

struct CompareArgs {
    std::string pathA;
    std::string pathB;
    double maxAbs = 0.0;
    double minSnrDb = 0.0;
    std::string json;    // a file, "-" for stdout; empty: none
    std::string diffWav; // written on a failure only
    std::string diffPng;
    // Set after parsing: which tolerances the user gave.
    bool maxAbsGiven = false;
    bool minSnrGiven = false;
};

std::string format(const char* pattern, double value) {
    char text[64];
    std::snprintf(text, sizeof text, pattern, value);
    return text;
}

std::string describeFile(const AudioFileInfo& info) {
    return info.path + ": " + info.container + " " + info.encoding + ", " + std::to_string(info.sampleRate) +
           " Hz, " + std::to_string(info.channels) + " ch, " + std::to_string(info.frames) + " frames";
}

nlohmann::json fileJson(const AudioFileInfo& info) {
    return {{"path", info.path},         {"container", info.container},
            {"encoding", info.encoding}, {"sample_rate", info.sampleRate},
            {"channels", info.channels}, {"frames", info.frames}};
}

// A finite double, or null (JSON has no infinity).
nlohmann::json finiteOrNull(double value) {
    return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json();
}

int runCompare(const CompareArgs& args) {
    auto a = decodeAudioFile(args.pathA, AudioLimits{.maxChannels = spatial::kMaxSpeakers});
    if (!a) return fail(kExitRuntime, "compare", "%s", a.error().describe().c_str());
    auto b = decodeAudioFile(args.pathB, AudioLimits{.maxChannels = spatial::kMaxSpeakers});
    if (!b) return fail(kExitRuntime, "compare", "%s", b.error().describe().c_str());
    JsonOutput json("compare", args.json);
    const CompareResult result = compareAudio(*a, *b);

    // Tolerances: bit-identical unless the user chose some.
    const bool anyTolerance = args.maxAbsGiven || args.minSnrGiven;
    const double maxAbs =
        args.maxAbsGiven ? args.maxAbs : (anyTolerance ? std::numeric_limits<double>::infinity() : 0.0);

    std::vector<std::string> failures;
    if (result.lengthMismatch())
        failures.push_back("length mismatch: A has " + std::to_string(result.framesA) + " frames, B has " +
                           std::to_string(result.framesB));
    if (result.formatMismatch())
        failures.push_back("format mismatch: A is " + std::to_string(result.channelsA) + " ch at " +
                           std::to_string(result.sampleRateA) + " Hz, B is " +
                           std::to_string(result.channelsB) + " ch at " + std::to_string(result.sampleRateB) +
                           " Hz");
    if (result.maxAbsDiff > maxAbs)
        failures.push_back(
            "max abs diff " + format("%.9g", result.maxAbsDiff) + " at frame " +
            std::to_string(result.maxAbsFrame) + " exceeds " +
            (maxAbs == 0.0 ? std::string("0 (bit-identical required)") : format("%.9g", maxAbs)));
    if (args.minSnrGiven && !(result.snrDb >= args.minSnrDb))
        failures.push_back("SNR " + format("%.2f", result.snrDb) + " dB is below " +
                           format("%.2f", args.minSnrDb) + " dB");
    const bool pass = failures.empty();
    const bool identical = result.firstDiffFrame < 0;
    if (!pass) {
        if (!args.diffWav.empty()) {
            if (auto ok = writeDifferenceWav(args.diffWav, *a, *b); !ok)
                return fail(kExitRuntime, "compare", "--diff-wav: %s", ok.error().describe().c_str());
        }
        if (!args.diffPng.empty()) {
            const DiffPictureInfo info{.nameA = args.pathA, .nameB = args.pathB, .maxAbsTolerance = maxAbs};
            if (auto ok = writeDifferencePicture(args.diffPng, *a, *b, info); !ok)
                return fail(kExitRuntime, "compare", "--diff-png: %s", ok.error().describe().c_str());
        }
    }

    if (json.wanted()) {
        nlohmann::json tolerance = {{"max_abs", finiteOrNull(maxAbs)}};
        tolerance["min_snr_db"] = args.minSnrGiven ? nlohmann::json(args.minSnrDb) : nlohmann::json();
        const nlohmann::json out = {
            {"a", fileJson(a->info)},
            {"b", fileJson(b->info)},
            {"identical", identical && !result.lengthMismatch() && !result.formatMismatch()},
            {"max_abs_diff", result.maxAbsDiff},
            {"max_abs_frame", result.maxAbsFrame},
            {"first_diff_frame", result.firstDiffFrame},
            {"first_diff_channel", result.firstDiffChannel},
            {"snr_db", finiteOrNull(result.snrDb)}, // null: no difference at all (+infinity)
            {"diff_rms_dbfs", result.diffRmsDbfs},
            {"length_mismatch", result.lengthMismatch()},
            {"format_mismatch", result.formatMismatch()},
            {"tolerance", tolerance},
            {"pass", pass},
            {"failures", failures},
            {"diff_wav", !pass && !args.diffWav.empty() ? nlohmann::json(args.diffWav) : nlohmann::json()},
            {"diff_png", !pass && !args.diffPng.empty() ? nlohmann::json(args.diffPng) : nlohmann::json()},
        };
        if (!json.write(out)) return kExitRuntime;
        if (args.json == "-") return pass ? kExitOk : kExitCheckFailed;
    }

    std::printf("%-13s %s\n", "A", describeFile(a->info).c_str());
    std::printf("%-13s %s\n", "B", describeFile(b->info).c_str());
    if (a->info.encoding != b->info.encoding || a->info.container != b->info.container)
        std::printf("%-13s containers/encodings differ (%s %s vs %s %s); samples are compared as float\n",
                    "note", a->info.container.c_str(), a->info.encoding.c_str(), b->info.container.c_str(),
                    b->info.encoding.c_str());
    if (identical) {
        std::printf("%-13s 0 (identical over %lld common frames)\n", "max abs diff",
                    static_cast<long long>(std::min(result.framesA, result.framesB)));
        std::printf("%-13s none\n", "first diff");
        std::printf("%-13s inf dB\n", "snr");
        std::printf("%-13s -inf dBFS\n", "diff rms");
    } else {
        std::printf("%-13s %.9g (%.2f dBFS) at frame %lld\n", "max abs diff", result.maxAbsDiff,
                    20.0 * std::log10(result.maxAbsDiff), static_cast<long long>(result.maxAbsFrame));
        std::printf("%-13s frame %lld, channel %d\n", "first diff",
                    static_cast<long long>(result.firstDiffFrame), result.firstDiffChannel);
        std::printf("%-13s %.2f dB\n", "snr", result.snrDb);
        std::printf("%-13s %.2f dBFS\n", "diff rms", result.diffRmsDbfs);
    }
    if (result.lengthMismatch())
        std::printf("%-13s A %lld frames, B %lld frames (MISMATCH)\n", "length",
                    static_cast<long long>(result.framesA), static_cast<long long>(result.framesB));
    if (result.formatMismatch())
        std::printf("%-13s A %d ch %d Hz, B %d ch %d Hz (MISMATCH)\n", "format", result.channelsA,
                    result.sampleRateA, result.channelsB, result.sampleRateB);
    if (pass) {
        std::printf("%-13s PASS\n", "result");
    } else {
        std::printf("%-13s FAIL\n", "result");
        for (const std::string& failure : failures)
            std::printf("  %s\n", failure.c_str());
        if (!args.diffWav.empty())
            std::printf("%-13s %s (B - A, %lld frames)\n", "difference", args.diffWav.c_str(),
                        static_cast<long long>(differenceFrames(*a, *b)));
        if (!args.diffPng.empty())
            std::printf("%-13s %s (A and B, |B - A| in dBFS per channel, spectrograms)\n", "picture",
                        args.diffPng.c_str());
    }
    return pass ? kExitOk : kExitCheckFailed;
}

} // namespace

void addCompareCommand(CLI::App& app, int& exitCode) {
    auto args = std::make_shared<CompareArgs>();
    CLI::App* cmd = app.add_subcommand("compare", "Compare two audio files (golden-audio check)");
    cmd->add_option("a", args->pathA, "Reference file")->required();
    cmd->add_option("b", args->pathB, "File to check against the reference")->required();
    const CLI::Validator nonNegative(
        [](std::string& text) -> std::string {
            char* end = nullptr;
            const double value = std::strtod(text.c_str(), &end);
            if (end == text.c_str() || *end != '\0' || !(value >= 0.0))
                return "expected a linear amplitude >= 0 (for example 1e-4), got '" + text + "'";
            return {};
        },
        "LINEAR>=0");
    CLI::Option* maxAbs =
        cmd->add_option("--max-abs", args->maxAbs,
                        "Largest allowed |A - B| per sample, linear (default: 0, bit-identical, "
                        "unless --min-snr-db is given)")
            ->check(nonNegative);
    CLI::Option* minSnr =
        cmd->add_option("--min-snr-db", args->minSnrDb, "Smallest allowed SNR of A against A - B, dB");
    cmd->add_option("--json", args->json,
                    "Also write the result as JSON to FILE ('-': stdout, instead of the report)");
    cmd->add_option("--diff-wav", args->diffWav, "On a failure, write B - A to this WAV (32-bit float)");
    cmd->add_option("--diff-png", args->diffPng,
                    "On a failure, write a labelled PNG: A and B, |B - A| in dBFS per channel with the "
                    "tolerance and the worst frame, spectrograms");
    cmd->callback([args, maxAbs, minSnr, &exitCode] {
        args->maxAbsGiven = maxAbs->count() > 0;
        args->minSnrGiven = minSnr->count() > 0;
        exitCode = runCompare(*args);
    });
}

namespace {
const CommandRegistration kCompareCommandRegistration{"", 50, addCompareCommand};
} // namespace

} // namespace segue::cli
