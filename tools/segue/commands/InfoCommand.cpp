// segue info FILE [--json FILE|-]: what a file is (container, encoding, rate, channels, length), how loud
// (sample peak, RMS, EBU R128 integrated loudness) and, for acid / basc / smpl files, its loop metadata
// (tempo derived from beats and length, stored tempo, meter, root, flags). Exit 0, or 2 when the file
// cannot be decoded; a malformed loop chunk is reported (stderr and "loop.error") with exit 0.
//
// Threads: [control] (the CLI's main thread).

#include "CliSupport.h"
#include "Commands.h"

#include "segue/core/AudioFile.h"
#include "segue/music/loops/LoopMetadata.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <memory>
#include <string>

namespace segue::cli {

namespace {

struct InfoArgs {
    std::string path;
    std::string json; // a file, "-" for stdout; empty: none
};

constexpr double silenceDb = -300.0;

// "-6.02 dBFS", or a word for digital silence.
std::string levelText(double db, const char* unit, const char* silentText) {
    if (db <= silenceDb) return silentText;
    char text[64];
    std::snprintf(text, sizeof text, "%.2f %s", db, unit);
    return text;
}

// The loop part of `segue info`: null when the file has no loop metadata.
nlohmann::json loopJson(const Result<music::LoopMetadata>& loop) {
    if (!loop) return {{"error", loop.error().describe()}};
    const music::LoopMetadata& m = *loop;
    if (!m.hasLoopMetadata() && m.sampleLoops.empty()) return nullptr;
    nlohmann::json j = {
        {"chunk", m.chunk == music::LoopChunk::Acid   ? "acid"
                  : m.chunk == music::LoopChunk::Basc ? "basc"
                                                      : "none"},
        {"kind", m.kind == music::LoopKind::Loop ? "loop" : "one-shot"},
        {"beats", m.beats},
        {"meter", std::to_string(m.meterNumerator) + "/" + std::to_string(m.meterDenominator)},
        {"bpm", m.bpm},
        {"stored_bpm", m.storedBpm},
        {"root_note", m.rootNote ? nlohmann::json(*m.rootNote) : nlohmann::json(nullptr)},
        {"root_name", m.rootNote ? nlohmann::json(music::noteName(*m.rootNote)) : nlohmann::json(nullptr)},
        {"loop_start_frame", m.loopStartFrame},
        {"loop_end_frame", m.loopEndFrame},
    };
    if (m.chunk == music::LoopChunk::Acid)
        j["flags"] = {{"one_shot", m.flags.oneShot},       {"root_note_set", m.flags.rootNoteSet},
                      {"stretch", m.flags.stretch},        {"disk_based", m.flags.diskBased},
                      {"high_octave", m.flags.highOctave}, {"raw", m.flags.raw}};
    nlohmann::json loops = nlohmann::json::array();
    for (const music::SampleLoop& l : m.sampleLoops)
        loops.push_back({{"start_frame", l.startFrame}, {"end_frame", l.endFrame}, {"mode", l.mode}});
    j["sample_loops"] = loops;
    return j;
}

void printLoop(const Result<music::LoopMetadata>& loop) {
    if (!loop) {
        std::printf("%-12s invalid: %s\n", "loop", loop.error().describe().c_str());
        return;
    }
    const music::LoopMetadata& m = *loop;
    if (!m.hasLoopMetadata() && m.sampleLoops.empty()) return;
    if (m.hasLoopMetadata()) {
        std::printf("%-12s %s (%s chunk)\n", "loop", m.kind == music::LoopKind::Loop ? "loop" : "one-shot",
                    m.chunk == music::LoopChunk::Acid ? "acid" : "basc");
        std::printf("%-12s %d in %d/%d\n", "beats", m.beats, m.meterNumerator, m.meterDenominator);
        if (m.kind == music::LoopKind::Loop)
            std::printf("%-12s %.3f bpm from beats and length", "tempo", m.bpm);
        else
            std::printf("%-12s not stretched (one-shot)", "tempo");
        if (m.chunk == music::LoopChunk::Acid) std::printf(", %.3f bpm stored", m.storedBpm);
        std::printf("\n%-12s %s\n", "root",
                    m.rootNote ? music::noteName(*m.rootNote).c_str() : "none (not transposed)");
        if (m.chunk == music::LoopChunk::Acid)
            std::printf("%-12s 0x%02x%s%s%s%s%s\n", "acid flags", m.flags.raw,
                        m.flags.oneShot ? " one-shot" : "", m.flags.rootNoteSet ? " root-set" : "",
                        m.flags.stretch ? " stretch" : "", m.flags.diskBased ? " disk-based" : "",
                        m.flags.highOctave ? " high-octave" : "");
    }
    for (const music::SampleLoop& l : m.sampleLoops)
        std::printf("%-12s %lld..%lld (%s)\n", "smpl loop", static_cast<long long>(l.startFrame),
                    static_cast<long long>(l.endFrame),
                    l.mode == 0   ? "forward"
                    : l.mode == 1 ? "ping-pong"
                                  : "backward");
}

int runInfo(const InfoArgs& args) {
    auto decoded = decodeAudioFile(args.path, AudioLimits{.maxChannels = spatial::kMaxSpeakers});
    if (!decoded) return fail(kExitRuntime, "info", "%s", decoded.error().describe().c_str());
    JsonOutput json("info", args.json);
    const AudioFileInfo& info = decoded->info;
    const SignalStats stats =
        measureSignal(decoded->samples.data(), info.frames, info.channels, info.sampleRate);
    const Result<music::LoopMetadata> loop = music::readLoopMetadata(args.path);
    if (!loop) fail(kExitRuntime, "info", "%s", loop.error().describe().c_str());

    if (json.wanted()) {
        // Levels keep the library's -300 for silence, so that the field is always a number.
        nlohmann::json out = {
            {"path", info.path},
            {"container", info.container},
            {"encoding", info.encoding},
            {"sample_rate", info.sampleRate},
            {"channels", info.channels},
            {"frames", info.frames},
            {"duration_s", info.durationSeconds()},
            {"peak", stats.peak},
            {"peak_dbfs", stats.peakDbfs},
            {"rms_dbfs", stats.rmsDbfs},
            {"integrated_lufs", stats.integratedLufs},
        };
        out["loop"] = loopJson(loop);
        if (!json.write(out)) return kExitRuntime;
        if (args.json == "-") return kExitOk;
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
    printLoop(loop);
    return kExitOk;
}

} // namespace

void addInfoCommand(CLI::App& app, int& exitCode) {
    auto args = std::make_shared<InfoArgs>();
    CLI::App* cmd = app.add_subcommand("info", "Show an audio file's format, length, peak, RMS and loudness");
    cmd->add_option("file", args->path, "Audio file (WAV, AIFF, FLAC, Ogg ...)")->required();
    cmd->add_option("--json", args->json,
                    "Also write the facts as JSON to FILE ('-': stdout, instead of the table)");
    cmd->callback([args, &exitCode] { exitCode = runInfo(*args); });
}

namespace {
const CommandRegistration kInfoCommandRegistration{"", 40, addInfoCommand};
} // namespace

} // namespace segue::cli
