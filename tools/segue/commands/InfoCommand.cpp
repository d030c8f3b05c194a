// segue info FILE [--json]: what a file is (container, encoding, rate, channels, length) and how loud
// (sample peak, RMS, EBU R128 integrated loudness). Exit 0, or 2 when the file cannot be decoded.
//
// Threads: [control] (the CLI's main thread).

#include "Commands.h"

#include "segue/core/AudioFile.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <memory>
#include <string>

namespace segue::cli {

namespace {

struct InfoArgs {
    std::string path;
    bool json = false;
};

constexpr double silenceDb = -300.0;

// "-6.02 dBFS", or a word for digital silence.
std::string levelText(double db, const char* unit, const char* silentText) {
    if (db <= silenceDb) return silentText;
    char text[64];
    std::snprintf(text, sizeof text, "%.2f %s", db, unit);
    return text;
}

int runInfo(const InfoArgs& args) {
    auto decoded = decodeAudioFile(args.path);
    if (!decoded) {
        std::fprintf(stderr, "segue info: %s\n", decoded.error().describe().c_str());
        return 2;
    }
    const AudioFileInfo& info = decoded->info;
    const SignalStats stats =
        measureSignal(decoded->samples.data(), info.frames, info.channels, info.sampleRate);

    if (args.json) {
        // Levels keep the library's -300 for silence, so that the field is always a number.
        const nlohmann::json out = {
            {"path", info.path},
            {"container", info.container},
            {"encoding", info.encoding},
            {"sampleRate", info.sampleRate},
            {"channels", info.channels},
            {"frames", info.frames},
            {"durationSeconds", info.durationSeconds()},
            {"peak", stats.peak},
            {"peakDbfs", stats.peakDbfs},
            {"rmsDbfs", stats.rmsDbfs},
            {"integratedLufs", stats.integratedLufs},
        };
        std::printf("%s\n", out.dump(2).c_str());
        return 0;
    }

    std::printf("%-12s %s\n", "file", info.path.c_str());
    std::printf("%-12s %s\n", "format", info.container.c_str());
    std::printf("%-12s %s\n", "encoding", info.encoding.c_str());
    std::printf("%-12s %d Hz\n", "sample rate", info.sampleRate);
    std::printf("%-12s %d\n", "channels", info.channels);
    std::printf("%-12s %lld\n", "frames", static_cast<long long>(info.frames));
    std::printf("%-12s %.3f s\n", "duration", info.durationSeconds());
    std::printf("%-12s %s\n", "peak",
                levelText(stats.peakDbfs, "dBFS", "-inf dBFS (digital silence)").c_str());
    std::printf("%-12s %s\n", "rms", levelText(stats.rmsDbfs, "dBFS", "-inf dBFS (digital silence)").c_str());
    std::printf(
        "%-12s %s\n", "loudness",
        levelText(stats.integratedLufs, "LUFS integrated", "none (everything below the R128 gate)").c_str());
    return 0;
}

} // namespace

void addInfoCommand(CLI::App& app, int& exitCode) {
    auto args = std::make_shared<InfoArgs>();
    CLI::App* cmd = app.add_subcommand("info", "Show an audio file's format, length, peak, RMS and loudness");
    cmd->add_option("file", args->path, "Audio file (WAV, AIFF, FLAC, Ogg ...)")->required();
    cmd->add_flag("--json", args->json, "Print one JSON object instead of a table");
    cmd->callback([args, &exitCode] { exitCode = runInfo(*args); });
}


namespace {
const CommandRegistration kInfoCommandRegistration{"", 40, addInfoCommand};
} // namespace

} // namespace segue::cli
