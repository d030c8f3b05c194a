#include "SceneSetup.h"

#include "CliSupport.h"

#include "segue/music/MusicScene.h"
#include "segue/music/banks/BankScene.h"
#include "segue/plugins/PluginScene.h"

#include <cstdint>
#include <cstdio>

namespace segue::cli {

void registerSceneModules() {
    music::registerSceneExtensions();    // "music"
    music::registerBankSceneExtension(); // "banks"
    plugins::registerSceneTypes();       // plug-in inserts
}

std::optional<SceneDesc> readScene(const std::string& path, const std::string& command,
                                   int sampleRateOverride) {
    registerSceneModules();
    auto desc = loadSceneFile(path, sampleRateOverride);
    if (!desc) {
        fail(kExitRuntime, command.c_str(), "%s", desc.error().describe().c_str());
        return std::nullopt;
    }
    return std::move(*desc);
}

std::unique_ptr<LoadedScene> loadScene(const std::string& path, const SceneOverrides& overrides) {
    auto scene = std::make_unique<LoadedScene>();
    auto desc = readScene(path, overrides.command, overrides.sampleRate);
    if (!desc) return nullptr;
    scene->desc = std::move(*desc);
    if (overrides.noStreaming)
        for (SceneSound& sound : scene->desc.sounds)
            sound.stream = StreamMode::Memory;
    if (!overrides.layout.empty()) {
        SceneDesc& desc = scene->desc;
        desc.binaural = overrides.layout == "binaural";
        spatial::Layout layout = spatial::Layout::Stereo;
        if (!desc.binaural) (void)spatial::parseLayout(overrides.layout, layout);
        desc.outputLayout = layout;
        desc.outputChannels = spatial::speakerLayout(layout).channels;
    }
    EngineConfig config;
    config.sampleRate = scene->desc.sampleRate;
    config.outputChannels = scene->desc.outputChannels;
    config.outputLayout = scene->desc.outputLayout;
    config.blockFrames = overrides.blockFrames;
    config.interpolation = scene->desc.interpolation;
    config.renderMode = overrides.mode;
    config.voiceCapacity = 256;
    if (overrides.noStreaming) config.streamThresholdFrames = INT64_MAX;
    auto hrtf = loadSceneHrtf(scene->desc, config.sampleRate); // binaural scenes: EngineConfig::hrtf
    if (!hrtf) {
        fail(kExitRuntime, overrides.command.c_str(), "%s", hrtf.error().describe().c_str());
        return nullptr;
    }
    config.hrtf = std::move(*hrtf);
    if (!overrides.interpolation.empty() &&
        !parseInterpolationTier(overrides.interpolation.c_str(), config.interpolation)) {
        fail(kExitUsage, overrides.command.c_str(),
             "--interpolation: expected linear, cubic or sinc, found '%s'", overrides.interpolation.c_str());
        return nullptr;
    }
    auto engine = Engine::create(config);
    if (!engine) {
        fail(kExitRuntime, overrides.command.c_str(), "%s", engine.error().describe().c_str());
        return nullptr;
    }
    scene->engine = std::move(*engine);
    auto instance = applyScene(*scene->engine, scene->desc);
    if (!instance) {
        fail(kExitRuntime, overrides.command.c_str(), "%s", instance.error().describe().c_str());
        return nullptr;
    }
    scene->instance = std::move(*instance);
    if (!overrides.eventsPath.empty()) {
        if (auto attached = music::attachEventScript(scene->instance, overrides.eventsPath); !attached) {
            fail(kExitRuntime, overrides.command.c_str(), "--events: %s",
                 attached.error().describe().c_str());
            return nullptr;
        }
    }
    scene->timeline = std::make_unique<SceneTimeline>(scene->desc, scene->instance);
    return scene;
}

} // namespace segue::cli
