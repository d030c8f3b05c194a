// segue render SCENE.json -o OUT.wav: offline render with a summary.
#include "CliSupport.h"
#include "Commands.h"
#include "EventLog.h"
#include "OutputFormat.h"
#include "SceneSetup.h"
#include "TimelineRecorder.h"

#include "segue/core/Drivers.h"
#include "segue/core/spatial/Downmix.h"
#include "segue/music/MusicScene.h"
#include "segue/music/banks/BankScene.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <unistd.h>

namespace segue::cli {

namespace {

struct RenderArgs {
    std::string scene;
    std::string output;
    double seconds = 0.0;
    int sampleRate = 0;
    int blockFrames = 512;
    std::string format;
    std::string bits; // empty: 16 for PCM formats
    uint64_t seed = 0;
    bool seedGiven = false;
    std::string interpolation;
    std::string summaryJson;
    bool quiet = false;
    bool noStreaming = false;
    bool noSummary = false;
    std::string events;
    std::string log;      // --log FILE.jsonl
    std::string timeline; // --timeline FILE.png|.svg
    std::string downmix;  // --downmix mono|stereo
    std::string layout;   // --layout mono|stereo|quad|5.1|7.1|binaural: overrides the scene's
    double downmixLfeDb = -std::numeric_limits<double>::infinity(); // --downmix-lfe-db: -inf drops the LFE
};

// "5.1 (L R C LFE Ls Rs)".
std::string describeLayout(spatial::Layout layout) {
    const spatial::SpeakerLayout& speakers = spatial::speakerLayout(layout);
    std::string text = std::string(spatial::toString(layout)) + " (";
    for (int c = 0; c < speakers.channels; ++c)
        text += std::string(c > 0 ? " " : "") + speakers.names[size_t(c)];
    return text + ")";
}

int runRender(const RenderArgs& args) {
    const auto commandStarted = std::chrono::steady_clock::now();
    const std::optional<OutputFormat> chosen =
        chooseOutputFormat("render", args.output, args.format, args.bits);
    if (!chosen) return kExitUsage;
    const std::optional<FileFormat> format = chosen->format;
    const std::optional<SampleFormat> sampleFormat = chosen->sampleFormat;
    if (!args.timeline.empty() && !timelineExtensionKnown(args.timeline))
        return fail(kExitUsage, "render", "--timeline: expected a .png or .svg file name, found '%s'",
                    args.timeline.c_str());
    if (args.blockFrames < 1 || args.blockFrames > 8192)
        return fail(kExitUsage, "render", "--block-size: expected 1..8192, found %d", args.blockFrames);
    SceneOverrides overrides{.sampleRate = args.sampleRate,
                             .blockFrames = args.blockFrames,
                             .interpolation = args.interpolation,
                             .mode = RenderMode::Offline,
                             .noStreaming = args.noStreaming,
                             .eventsPath = args.events,
                             .layout = args.layout,
                             .command = "render"};
    auto scene = loadScene(args.scene, overrides);
    if (!scene) return kExitRuntime;
    const spatial::Layout sceneLayout = outputLayoutOf(scene->engine->config());
    std::optional<spatial::Layout> downmixTo;
    spatial::DownmixOptions downmix;
    if (!args.downmix.empty()) {
        spatial::Layout target = spatial::Layout::Stereo;
        (void)spatial::parseLayout(args.downmix, target); // CLI11 took only mono or stereo
        downmix.lfeGainLinear = std::isfinite(args.downmixLfeDb) ? dbToLinear(args.downmixLfeDb) : 0.0;
        if (auto matrix = spatial::downmixMatrix(sceneLayout, target, downmix); !matrix)
            return fail(kExitUsage, "render", "--downmix %s: %s (the scene's layout is %s)",
                        args.downmix.c_str(), matrix.error().message.c_str(), spatial::toString(sceneLayout));
        downmixTo = target;
    }
    const std::optional<spatial::Layout> writtenLayout = downmixTo ? downmixTo : scene->desc.outputLayout;
    const int writtenChannels =
        downmixTo ? spatial::speakerLayout(*downmixTo).channels : scene->desc.outputChannels;
    if (!checkOutputFormat("render", args.output, *chosen, scene->desc.sampleRate, writtenChannels,
                           writtenLayout))
        return kExitUsage;
    JsonOutput json("render", args.summaryJson);

    OfflineRenderOptions options;
    options.outputPath = args.output;
    options.writer.format = *format;
    options.writer.sampleFormat = *sampleFormat;
    options.writer.ditherSeed = args.seedGiven ? args.seed : scene->desc.seed + 1;
    options.seconds = args.seconds > 0.0 ? args.seconds : scene->desc.durationSeconds;
    options.loudness = args.noSummary ? LoudnessMeasurement::Off : LoudnessMeasurement::Background;
    options.downmixTo = downmixTo;
    options.downmix = downmix;
    const bool terminal = !args.quiet && ::isatty(STDERR_FILENO);
    int lastPercent = -1;
    const int rate = scene->desc.sampleRate;
    if (terminal) {
        options.progress = [&](int64_t done, int64_t total) {
            if (total > 0) {
                const int percent = int(done * 100 / total);
                if (percent == lastPercent) return;
                lastPercent = percent;
                const int bar = percent / 4;
                std::fprintf(stderr, "\r[%-25.*s] %3d%%  %.1f s", bar, "#########################", percent,
                             double(done) / rate);
            } else if (done % (rate / 2) < 512) {
                std::fprintf(stderr, "\rrendering... %.1f s", double(done) / rate);
            }
        };
    }
    // The event log and the timeline read the same event stream, taken after every block.
    std::unique_ptr<EventLog> log;
    std::unique_ptr<TimelineRecorder> timeline;
    if (!args.log.empty() || !args.timeline.empty()) {
        if (!(log = EventLog::open(args.log, *scene))) return kExitRuntime;
        if (!args.timeline.empty()) {
            timeline = std::make_unique<TimelineRecorder>(*scene, args.scene);
            log->addObserver(timeline.get());
        }
        options.progress = [&log, &timeline, previous = options.progress](int64_t done, int64_t total) {
            log->drain();
            if (timeline) timeline->sample();
            if (previous) previous(done, total);
        };
    }
    auto summary = renderOffline(*scene->engine, scene->timeline.get(), options);
    if (terminal) std::fprintf(stderr, "\r%60s\r", "");
    if (!summary) return fail(kExitRuntime, "render", "%s", summary.error().describe().c_str());
    if (log && !log->close()) return kExitRuntime;
    if (log && !args.log.empty())
        std::printf("log        %s (%lld events)\n", args.log.c_str(), (long long)log->linesWritten());
    if (timeline) {
        // The waveform and the loudness per second come from the file as written.
        auto written = decodeAudioFile(args.output, AudioLimits{.maxChannels = spatial::kMaxSpeakers});
        if (!written)
            return fail(kExitRuntime, "render", "--timeline: %s", written.error().describe().c_str());
        if (auto ok = writeTimeline(args.timeline, timeline->finish(*written)); !ok)
            return fail(kExitRuntime, "render", "--timeline: %s", ok.error().describe().c_str());
        std::printf("timeline   %s\n", args.timeline.c_str());
    }
    const RenderSummary& s = *summary;
    // End to end: from reading the scene to the last figure (what a user waits for, less process start).
    const double endToEndSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - commandStarted).count();
    std::printf("rendered   %s\n", args.output.c_str());
    std::printf("scene      %s\n", args.scene.c_str());
    std::printf("format     %s %s, %d Hz, %d ch\n", toString(*format), toString(*sampleFormat), s.sampleRate,
                s.channels);
    if (downmixTo)
        std::printf("layout     %s, downmixed to %s (ITU-R BS.775; LFE %s)\n",
                    describeLayout(sceneLayout).c_str(), describeLayout(*downmixTo).c_str(),
                    downmix.lfeGainLinear > 0.0 ? "added at --downmix-lfe-db" : "dropped");
    else if (scene->desc.binaural)
        std::printf("layout     binaural (L R: %s)\n", scene->desc.hrtfPath.c_str());
    else if (scene->desc.outputLayout)
        std::printf("layout     %s\n", describeLayout(sceneLayout).c_str());
    std::printf("duration   %.3f s (%lld frames)\n", s.durationSeconds, (long long)s.frames);
    if (s.loudnessMeasured) {
        std::printf("peak       %.2f dBFS (true peak %.2f dBTP)\n", s.peakDbfs, s.truePeakDbtp);
        std::printf("loudness   %.2f LUFS integrated\n", s.integratedLufs);
    } else {
        std::printf("peak       %.2f dBFS (true peak not measured: --no-summary)\n", s.peakDbfs);
        std::printf("loudness   not measured (--no-summary)\n");
    }
    std::printf("voices     %lld started, %d at most at once, %lld stolen\n", (long long)s.voicesStarted,
                s.peakVoices, (long long)s.voicesStolen);
    const int latencyFrames = scene->engine->outputLatencyFrames();
    if (latencyFrames > 0)
        std::printf("latency    %d frames (%.2f ms): inserts' latency, every path aligned to it\n",
                    latencyFrames, 1000.0 * latencyFrames / s.sampleRate);
    std::printf("speed      %.1fx real time (%.3f s; engine render %.3f s, stream waits %.3f s, file %.3f s, "
                "end to end with the scene %.3f s)\n",
                s.realTimeFactor, s.wallSeconds, s.renderSeconds, s.streamWaitSeconds, s.writeSeconds,
                endToEndSeconds);
    const MemoryFootprint memory = scene->engine->memoryFootprint();
    std::printf(
        "memory     engine %.2f MB (%lld voice slots of %lld B, sounds %.2f MB), peak resident %.1f MB\n",
        double(memory.total()) / 1e6, (long long)memory.voiceSlots, (long long)memory.bytesPerVoiceSlot,
        double(memory.soundBytes) / 1e6, double(s.peakResidentBytes) / 1e6);
    if (s.streamStarvedFrames > 0 || s.commandsDropped > 0)
        std::printf("warnings   %lld starved stream frames, %lld dropped commands\n",
                    (long long)s.streamStarvedFrames, (long long)s.commandsDropped);
    // The modules' part of the scene: what the music engine and the short-cue banks did.
    nlohmann::json modules = nlohmann::json::object();
    if (const music::MusicEngine* musicEngine = music::findMusicEngine(scene->instance)) {
        const music::MusicStats m = musicEngine->stats();
        std::printf("music      %lld cues started, %lld transitions, %lld stingers (%lld rejected)\n",
                    (long long)m.cuesStarted, (long long)m.transitions, (long long)m.stingersPlayed,
                    (long long)m.stingersRejected);
        modules["music"] = {{"cues_started", m.cuesStarted},
                            {"transitions", m.transitions},
                            {"stingers_played", m.stingersPlayed},
                            {"stingers_rejected", m.stingersRejected}};
    }
    if (const music::BankPlayer* banks = music::findBankPlayer(scene->instance)) {
        int64_t triggers = 0, plays = 0, dropped = 0, repeats = 0;
        const int bankCount = int(banks->set().banks.size());
        for (int b = 0; b < bankCount; ++b) {
            const music::BankStats& st = banks->stats(b);
            triggers += st.triggers;
            plays += st.plays;
            dropped += st.droppedCooldown + st.droppedRate + st.rejected;
            repeats += st.immediateRepeats;
        }
        std::printf("banks      %d banks, %lld triggers, %lld plays, %lld dropped, %lld immediate repeats\n",
                    bankCount, (long long)triggers, (long long)plays, (long long)dropped, (long long)repeats);
        modules["banks"] = {{"banks", bankCount},
                            {"triggers", triggers},
                            {"plays", plays},
                            {"dropped", dropped},
                            {"immediate_repeats", repeats}};
    }
    if (s.faultyNodes > 0)
        std::printf("faults     %lld plug-in inserts bypassed (NaN, Inf, runaway output or an exception)\n",
                    (long long)s.faultyNodes);
    if (!args.summaryJson.empty()) {
        nlohmann::json j = {
            {"output", args.output},
            {"scene", args.scene},
            {"sample_rate", s.sampleRate},
            {"channels", s.channels},
            {"layout", writtenLayout ? nlohmann::json(spatial::toString(*writtenLayout)) : nlohmann::json()},
            {"scene_layout", spatial::toString(sceneLayout)},
            {"frames", s.frames},
            {"duration_s", s.durationSeconds},
            {"peak_dbfs", s.peakDbfs},
            {"loudness_measured", s.loudnessMeasured},
            {"true_peak_dbtp", s.truePeakDbtp},
            {"integrated_lufs", s.integratedLufs},
            {"voices_started", s.voicesStarted},
            {"peak_voices", s.peakVoices},
            {"voices_stolen", s.voicesStolen},
            {"stream_starved_frames", s.streamStarvedFrames},
            {"faulty_nodes", s.faultyNodes},
            {"output_latency_frames", latencyFrames},
            {"real_time_factor", s.realTimeFactor},
            {"wall_s", s.wallSeconds},
            {"end_to_end_s", endToEndSeconds},
            {"engine_render_s", s.renderSeconds},
            {"stream_wait_s", s.streamWaitSeconds},
            {"write_s", s.writeSeconds},
            {"loudness_hand_off_s", s.loudnessHandOffSeconds},
            {"loudness_wait_s", s.loudnessWaitSeconds},
            {"peak_resident_bytes", s.peakResidentBytes},
            {"engine_bytes", memory.total()},
            {"sound_bytes", memory.soundBytes},
            {"bytes_per_voice_slot", memory.bytesPerVoiceSlot}};
        if (!modules.empty()) j["modules"] = modules;
        if (!json.write(j)) return kExitRuntime;
    }
    return kExitOk;
}

} // namespace

void addRenderCommand(CLI::App& app, int& exitCode) {
    auto args = std::make_shared<RenderArgs>();
    CLI::App* cmd = app.add_subcommand("render", "Render a scene to an audio file, faster than real time");
    cmd->add_option("scene", args->scene, "Scene file (JSON)")->required();
    cmd->add_option("-o,--output", args->output,
                    "Output file: .wav .flac .aiff .caf .w64 .rf64 .au .ogg .opus .mp3")
        ->required();
    cmd->add_option("--seconds", args->seconds,
                    "Length (> 0); default: the scene's duration_s, else until silence")
        ->check(positiveSeconds());
    cmd->add_option("--sample-rate", args->sampleRate, "Override the scene's sample rate (8000..192000)");
    cmd->add_option("--block-size", args->blockFrames, "Frames per render block (1..8192)");
    cmd->add_option(
        "--format", args->format,
        "wav | flac | aiff | caf | w64 | rf64 | au | ogg | opus | mp3 (default: from the extension)");
    cmd->add_option("--bits", args->bits, "16 | 24 | 32f for PCM formats (default 16, TPDF-dithered)");
    cmd->add_option("--interpolation", args->interpolation, "linear | cubic | sinc (default: the scene's)")
        ->check(CLI::IsMember(std::vector<std::string>{"linear", "cubic", "sinc"}));
    cmd->add_option("--json", args->summaryJson, "Also write the summary as JSON to FILE ('-': stdout)");
    cmd->add_option("--events", args->events, "Music event script (JSON) replacing the scene's own");
    cmd->add_option("--log", args->log,
                    "Write every engine, music and bank event with its frame and time to FILE (JSON lines)");
    cmd->add_option("--timeline", args->timeline,
                    "Draw the cues, requests, stingers, intensity, voices and loudness over the waveform "
                    "to FILE (.png or .svg)");
    cmd->add_option("--layout", args->layout,
                    "Override the scene's output layout: mono | stereo | quad | 5.1 | 7.1 | binaural (stereo "
                    "for headphones, the scene's \"hrtf\" or MIT KEMAR)")
        ->check(CLI::IsMember(std::vector<std::string>{"mono", "stereo", "quad", "5.1", "7.1", "binaural"}));
    cmd->add_option("--downmix", args->downmix,
                    "Fold a quad, 5.1 or 7.1 render into stereo or mono (ITU-R BS.775; the LFE is dropped)")
        ->check(CLI::IsMember(std::vector<std::string>{"stereo", "mono"}));
    cmd->add_option(
           "--downmix-lfe-db", args->downmixLfeDb,
           "With --downmix: add the LFE to every output channel at this gain (dB) instead of dropping it")
        ->check(CLI::Range(-144.0, 24.0));
    cmd->add_flag("-q,--quiet", args->quiet, "No progress bar");
    cmd->add_flag("--no-stream", args->noStreaming, "Decode every sound into memory (no disk streaming)");
    cmd->add_flag("--no-summary", args->noSummary,
                  "Skip the loudness and true peak of the summary (measured on a second thread otherwise)");
    auto* seed = cmd->add_option("--seed", args->seed, "Seed (dither); default: the scene's seed");
    cmd->callback([args, seed, &exitCode] {
        args->seedGiven = seed->count() > 0;
        if (std::isfinite(args->downmixLfeDb) && args->downmix.empty()) {
            exitCode = fail(kExitUsage, "render", "--downmix-lfe-db: only with --downmix mono or stereo");
            return;
        }
        exitCode = runRender(*args);
    });
}

namespace {
const CommandRegistration kRenderCommandRegistration{"", 10, addRenderCommand};
} // namespace

} // namespace segue::cli
