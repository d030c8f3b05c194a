// segue loop tag IN.wav --beats N [--root C] [--bpm X] [--meter 4/4] [--one-shot] -o OUT.wav
//   writes an acid chunk (the audio is copied bit-exact).
// segue stretch IN.wav -o OUT.wav --bpm X [--key K | --semitones S] [--quality fast|finer|short]
//   pre-renders a loop at a tempo (and key), seamless, exactly round(L) frames, tagged with its new tempo.
//
// Threads: [control] (the CLI's main thread).

#include "CliSupport.h"
#include "Commands.h"

#include "segue/core/AudioFile.h"
#include "segue/music/loops/LoopMetadata.h"
#include "segue/music/loops/LoopStretch.h"

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

namespace segue::cli {

namespace {

using namespace segue::music;

Result<std::pair<int, int>> parseMeter(const std::string& text) {
    const auto slash = text.find('/');
    try {
        if (slash != std::string::npos) {
            size_t a = 0, b = 0;
            const int num = std::stoi(text.substr(0, slash), &a);
            const int den = std::stoi(text.substr(slash + 1), &b);
            if (a == slash && slash + 1 + b == text.size()) return std::pair{num, den};
        }
    } catch (...) {
    }
    return makeError(ErrorCode::InvalidArgument,
                     "--meter: expected n/d such as 4/4 or 7/8, found '" + text + "'");
}

struct TagArgs {
    std::string input, output, root, meter = "4/4";
    int beats = 0;
    double bpm = 0.0;
    bool oneShot = false;
};

int runTag(const TagArgs& args) {
    AcidTag tag{.beats = args.beats, .kind = args.oneShot ? LoopKind::OneShot : LoopKind::Loop};
    auto meter = parseMeter(args.meter);
    if (!meter) return fail(kExitUsage, "loop tag", "%s", meter.error().message.c_str());
    tag.meterNumerator = meter->first;
    tag.meterDenominator = meter->second;
    if (!args.root.empty()) {
        auto note = parseNoteName(args.root);
        if (!note) return fail(kExitUsage, "loop tag", "--root: %s", note.error().message.c_str());
        tag.rootNote = *note;
    }
    if (args.bpm != 0.0) tag.bpm = args.bpm;
    auto tagged = tagLoopFile(args.input, args.output, tag);
    if (!tagged) return fail(kExitRuntime, "loop tag", "%s", tagged.error().describe().c_str());
    const LoopMetadata& m = *tagged;
    std::printf("tagged     %s\n", args.output.c_str());
    std::printf("kind       %s\n", m.kind == LoopKind::Loop ? "loop" : "one-shot");
    std::printf("beats      %d (%d/%d)\n", m.beats, m.meterNumerator, m.meterDenominator);
    std::printf("tempo      %.3f bpm stored, %.3f bpm from beats and length\n", m.storedBpm, m.bpm);
    std::printf("root       %s\n", m.rootNote ? noteName(*m.rootNote).c_str() : "none (not transposed)");
    return kExitOk;
}

void addLoopTagCommand(CLI::App& app, int& exitCode) {
    auto args = std::make_shared<TagArgs>();
    CLI::App* cmd =
        app.add_subcommand("tag", "Write an acid chunk (tempo, key, loop/one-shot); audio copied bit-exact");
    cmd->add_option("input", args->input, "WAV (or AIFF) file, PCM or float")->required();
    cmd->add_option("-o,--output", args->output, "Output WAV")->required();
    cmd->add_option("--beats", args->beats, "Beats in the file (in meter-denominator units)")->required();
    cmd->add_option("--root", args->root, "Root note: C, F#, Bb, A3 ... (default: none, never transposed)");
    cmd->add_option("--bpm", args->bpm, "Stored tempo (default: from beats and length)");
    cmd->add_option("--meter", args->meter, "Meter n/d (default 4/4)");
    cmd->add_flag("--one-shot", args->oneShot, "Mark as a one-shot: never stretched or transposed");
    cmd->callback([args, &exitCode] { exitCode = runTag(*args); });
}

struct StretchArgs {
    std::string input, output, key, quality = "finer", bits = "16";
    double bpm = 0.0;
    double semitones = 0.0;
    bool semitonesGiven = false;
    int beats = 0;
    int repeats = 1;
};

int runStretch(const StretchArgs& args) {
    auto quality = parseStretchQuality(args.quality);
    if (!quality) return fail(kExitUsage, "stretch", "--quality: %s", quality.error().message.c_str());
    // The output carries an acid chunk, which only WAV has: no other extension is taken for WAV.
    if (const auto format = fileFormatForPath(args.output); !format || *format != FileFormat::Wav)
        return fail(kExitUsage, "stretch", "-o %s: stretch writes tagged WAV files; give a .wav name",
                    args.output.c_str());
    if (!args.key.empty() && args.semitonesGiven)
        return fail(kExitUsage, "stretch", "give --key or --semitones, not both");
    const LoopSampleFormat format = args.bits == "24"    ? LoopSampleFormat::Int24
                                    : args.bits == "32f" ? LoopSampleFormat::Float32
                                                         : LoopSampleFormat::Int16;
    if (args.bits != "16" && args.bits != "24" && args.bits != "32f")
        return fail(kExitUsage, "stretch", "--bits: expected 16, 24 or 32f, found '%s'", args.bits.c_str());
    if (args.repeats < 1 || args.repeats > 1000)
        return fail(kExitUsage, "stretch", "--repeats: expected 1..1000, found %d", args.repeats);
    Transpose transpose = Transpose::none();
    if (!args.key.empty()) {
        auto note = parseNoteName(args.key);
        if (!note) return fail(kExitUsage, "stretch", "--key: %s", note.error().message.c_str());
        transpose = Transpose::toKey(*note);
    } else if (args.semitonesGiven) {
        transpose = Transpose::bySemitones(args.semitones);
    }
    LoopOverrides overrides;
    if (args.beats > 0) {
        overrides.beats = args.beats;
        overrides.kind = LoopKind::Loop;
    }
    auto source = loadLoopSource(args.input, overrides);
    if (!source) return fail(kExitRuntime, "stretch", "%s", source.error().describe().c_str());
    if (!source->metadata.hasLoopMetadata() && args.beats <= 0)
        return fail(kExitUsage, "stretch", "%s: no acid/basc chunk: give --beats", args.input.c_str());
    LoopCache cache;
    const auto t0 = std::chrono::steady_clock::now();
    auto prepared = prepareLoop(*source, args.bpm, transpose, *quality, cache);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!prepared) return fail(kExitRuntime, "stretch", "%s", prepared.error().describe().c_str());
    const PreparedLoop& loop = **prepared;
    // N repetitions in a row: lengths from the cumulative rounding, wrapping the seamless buffer.
    const int channels = loop.channels;
    std::vector<float> out;
    const int64_t totalFrames = loop.repetitionStartFrame(args.repeats);
    out.reserve(size_t(totalFrames) * size_t(channels));
    for (int64_t n = 0; n < totalFrames; ++n)
        for (int c = 0; c < channels; ++c)
            out.push_back((*loop.audio)[size_t((n % loop.frames) * channels + c)]);
    AcidTag tag{.beats = loop.beats * args.repeats,
                .meterNumerator = loop.meterNumerator,
                .meterDenominator = loop.meterDenominator,
                .rootNote = loop.rootNote,
                .bpm = loop.kind == LoopKind::Loop ? std::optional<double>(loop.targetBpm) : std::nullopt,
                .kind = loop.kind};
    if (auto written =
            writeLoopWav(args.output, out.data(), totalFrames, channels, loop.sampleRate, format, tag);
        !written)
        return fail(kExitRuntime, "stretch", "%s", written.error().describe().c_str());
    std::printf("wrote      %s\n", args.output.c_str());
    if (loop.kind == LoopKind::OneShot) {
        std::printf("one-shot   copied unchanged (one-shots are never stretched)\n");
        return kExitOk;
    }
    std::printf("tempo      %.3f -> %.3f bpm (time ratio %.6f)\n", loop.sourceBpm, loop.targetBpm,
                loop.timeRatio);
    std::printf("pitch      %+.3f semitones%s\n", loop.semitones,
                source->metadata.rootNote ? "" : " (no root note: not transposed)");
    if (loop.rootNote) std::printf("root       %s\n", noteName(*loop.rootNote).c_str());
    std::printf("length     %lld frames per loop (exact %.3f), %lld in all\n", (long long)loop.frames,
                loop.exactFrames, (long long)totalFrames);
    std::printf("processing %s, %s, %.3f s (%.1fx real time)\n",
                loop.passthrough ? "passthrough (bit-exact)" : "stretched", toString(loop.quality), seconds,
                seconds > 0 ? double(loop.frames) / loop.sampleRate / seconds : 0.0);
    return kExitOk;
}

void addStretchCommand(CLI::App& app, int& exitCode) {
    auto args = std::make_shared<StretchArgs>();
    CLI::App* cmd = app.add_subcommand("stretch", "Pre-render an acid loop at a tempo and key (Rubber Band)");
    cmd->add_option("input", args->input, "Acidized WAV (or AIFF with basc)")->required();
    cmd->add_option("-o,--output", args->output, "Output WAV, tagged with its new tempo and key")->required();
    cmd->add_option("--bpm", args->bpm, "Target tempo (20..400)")->required();
    cmd->add_option("--key", args->key, "Target key: transposed by the smallest interval from the root");
    auto* semitones = cmd->add_option("--semitones", args->semitones, "Explicit transposition (-24..24)");
    cmd->add_option("--quality", args->quality, "fast (R2) | finer (R3, default) | short (R3 short window)");
    cmd->add_option("--beats", args->beats, "Override (or supply) the beat count");
    cmd->add_option("--repeats", args->repeats,
                    "Write N repetitions in a row (cumulative rounding, no drift)");
    cmd->add_option("--bits", args->bits, "16 | 24 | 32f");
    cmd->callback([args, semitones, &exitCode] {
        args->semitonesGiven = semitones->count() > 0;
        exitCode = runStretch(*args);
    });
}

const CommandRegistration r{"loop", 10, addLoopTagCommand};
const CommandRegistration kStretchRegistration{"", 60, addStretchCommand};

} // namespace

} // namespace segue::cli
