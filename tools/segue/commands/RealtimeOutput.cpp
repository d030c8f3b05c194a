// RealtimeOutput.h: starting play's and monitor's output.
#include "RealtimeOutput.h"

#include "CliSupport.h"

#include "segue/core/Scene.h"

#include <cstdio>

namespace segue::cli {

std::unique_ptr<LoadedScene> loadRealtimeScene(const std::string& path, const std::string& eventsPath,
                                               int blockFrames, bool verbose, const char* command,
                                               int& status) {
    if (blockFrames < 1 || blockFrames > 8192) {
        status = fail(kExitUsage, command, "--block-size: expected 1..8192, found %d", blockFrames);
        return nullptr;
    }
    configureAudioBackendMessages(verbose);
    SceneOverrides overrides{.blockFrames = blockFrames,
                             .mode = RenderMode::RealTime,
                             .eventsPath = eventsPath,
                             .command = command};
    auto scene = loadScene(path, overrides);
    if (!scene) status = kExitRuntime;
    return scene;
}

std::unique_ptr<RealtimeOutput> RealtimeOutput::start(LoadedScene& scene, const std::string& scenePath,
                                                      const RealtimeOptions& options, const char* command) {
    Engine& engine = *scene.engine;
    scene.timeline->dispatch(engine, options.lookaheadFrames);
    // The voices of the first events are queued; their streams are primed on the loader thread. Nothing
    // renders yet, so wait for that: otherwise a streamed sound that starts at frame 0 plays its first
    // block as silence (the null output renders its first block at once, before the loader has read).
    engine.update();
    engine.waitForStreams(options.blockFrames);

    std::unique_ptr<RealtimeOutput> out(new RealtimeOutput);
    if (options.null) {
        auto started = NullOutput::start(engine);
        if (!started) {
            fail(kExitRuntime, command, "%s", started.error().describe().c_str());
            return nullptr;
        }
        out->m_null = std::move(*started);
        std::printf("playing %s on the null output\n", scenePath.c_str());
    } else {
        PortAudioOptions pa{.deviceName = options.device,
                            .latencySeconds = options.latencySeconds,
                            .framesPerBuffer = options.framesPerBuffer};
        auto started = PortAudioOutput::start(engine, pa);
        if (!started) {
            fail(kExitRuntime, command,
                 "%s\n  (no sound hardware? `segue %s --null` renders in real time to no device; "
                 "--verbose shows the audio back ends' own messages)",
                 started.error().describe().c_str(), command);
            return nullptr;
        }
        out->m_device = std::move(*started);
        std::printf("playing %s on '%s' (latency %.1f ms)\n", scenePath.c_str(),
                    out->m_device->deviceName().c_str(), out->m_device->outputLatencySeconds() * 1000.0);
    }
    std::fflush(stdout);
    return out;
}

void RealtimeOutput::stop() {
    m_device.reset();
    m_null.reset();
}

RealtimeOutput::~RealtimeOutput() {
    stop();
}

} // namespace segue::cli
