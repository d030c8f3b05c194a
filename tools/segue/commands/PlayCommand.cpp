// segue play SCENE.json: real-time playback through PortAudio (or the null driver); segue devices.
#include "CliSupport.h"
#include "Commands.h"
#include "RealtimeOutput.h"
#include "SceneSetup.h"

#include "segue/core/Drivers.h"

#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

namespace segue::cli {

namespace {

struct PlayArgs {
    std::string scene;
    std::string device;
    double seconds = 0.0;
    double latencySeconds = 0.0;
    int blockFrames = 512;
    int framesPerBuffer = 0;
    bool null = false;
    bool verbose = false;
    std::string events;
};

int runPlay(const PlayArgs& args) {
    int status = kExitOk;
    auto scene = loadRealtimeScene(args.scene, args.events, args.blockFrames, args.verbose, "play", status);
    if (!scene) return status;
    Engine& engine = *scene->engine;
    const int rate = engine.config().sampleRate;
    // Events are sent ahead of the play position with their frames, so they land sample-exactly.
    const int64_t lookaheadFrames = rate / 5;
    const double seconds = args.seconds > 0.0 ? args.seconds : scene->desc.durationSeconds;
    const int64_t endFrame = seconds > 0.0 ? int64_t(std::llround(seconds * rate)) : -1;
    auto output = RealtimeOutput::start(*scene, args.scene,
                                        {.null = args.null,
                                         .device = args.device,
                                         .latencySeconds = args.latencySeconds,
                                         .framesPerBuffer = args.framesPerBuffer,
                                         .blockFrames = args.blockFrames,
                                         .lookaheadFrames = lookaheadFrames},
                                        "play");
    if (!output) return kExitRuntime;
    int64_t quietSince = -1;
    for (;;) {
        const int64_t now = engine.renderedFrames();
        if (endFrame >= 0 && now >= endFrame) break;
        scene->timeline->dispatch(engine, now + lookaheadFrames);
        if (endFrame < 0 && scene->timeline->finished() && engine.idle()) {
            if (quietSince < 0) quietSince = now;
            if (now - quietSince > rate / 4) break;
        }
        engine.update();
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    const EngineStats stats = engine.stats();
    const int64_t underruns = output->underruns();
    output.reset();
    std::printf("played %.3f s, %lld voices, %lld underruns, %lld starved stream frames\n",
                double(stats.renderedFrames) / rate, (long long)stats.voicesStarted, (long long)underruns,
                (long long)stats.streamStarvedFrames);
    return kExitOk;
}

int runDevices(bool verbose) {
    configureAudioBackendMessages(verbose);
    auto devices = listOutputDevices();
    if (!devices) return fail(kExitRuntime, "devices", "%s", devices.error().describe().c_str());
    if (devices->empty()) std::printf("no output devices (`segue play --null` renders without one)\n");
    for (const OutputDevice& d : *devices)
        std::printf("%c %3d  %-40s %-10s %2d ch  %6.0f Hz  %.1f ms\n", d.isDefault ? '*' : ' ', d.index,
                    d.name.c_str(), d.hostApi.c_str(), d.maxOutputChannels, d.defaultSampleRate,
                    d.defaultLowLatencySeconds * 1000.0);
    return kExitOk;
}

} // namespace

void addPlayCommand(CLI::App& app, int& exitCode) {
    auto args = std::make_shared<PlayArgs>();
    CLI::App* cmd = app.add_subcommand("play", "Play a scene in real time");
    cmd->add_option("scene", args->scene, "Scene file (JSON)")->required();
    CLI::Option* device =
        cmd->add_option("--device", args->device, "Output device (a part of its name; see `segue devices`)");
    cmd->add_option("--seconds", args->seconds, "Stop after this long (> 0; default: the scene's duration)")
        ->check(positiveSeconds());
    CLI::Option* latency =
        cmd->add_option("--latency", args->latencySeconds, "Suggested output latency in seconds");
    cmd->add_option("--block-size", args->blockFrames, "Engine block size (1..8192)");
    CLI::Option* bufferFrames = cmd->add_option("--buffer-frames", args->framesPerBuffer,
                                                "PortAudio frames per buffer (0: driver's choice)");
    cmd->add_flag("--null", args->null, "Render in real time to no device")
        ->excludes(device)
        ->excludes(latency)
        ->excludes(bufferFrames);
    cmd->add_flag("-v,--verbose", args->verbose, "Show ALSA's and JACK's own messages");
    cmd->add_option("--events", args->events, "Music event script (JSON) replacing the scene's own");
    cmd->callback([args, &exitCode] { exitCode = runPlay(*args); });
}

void addDevicesCommand(CLI::App& app, int& exitCode) {
    auto verbose = std::make_shared<bool>(false);
    CLI::App* cmd = app.add_subcommand("devices", "List audio output devices");
    cmd->add_flag("-v,--verbose", *verbose, "Show ALSA's and JACK's own messages");
    cmd->callback([verbose, &exitCode] { exitCode = runDevices(*verbose); });
}

namespace {
const CommandRegistration kPlayCommandRegistration{"", 20, addPlayCommand};
const CommandRegistration kDevicesCommandRegistration{"", 30, addDevicesCommand};
} // namespace

} // namespace segue::cli
