// applyScene: builds a parsed scene in an Engine, all or nothing.
//
// Order (so that a failure leaves the engine as it was found):
//   1. check everything that can be checked without changing the engine: the rate, free bus names, bus
//      capacity, each sound file exists and is a file, each insert node is created and prepares;
//   2. load every sound (a failure unloads the ones already loaded);
//   3. only then create buses (parents first), sends, solo flags, insert chains and master settings.
// Step 3 can only fail if the engine refuses an edit the checks above could not foresee; then the buses
// created so far are destroyed (with their sends and inserts) and the sounds unloaded.
//
// Threads: [control].

#include "segue/core/Scene.h"

#include <filesystem>
#include <set>

namespace segue {

namespace {

std::string busPointer(const SceneDesc& scene, size_t index) {
    if (scene.buses[index].id == "master") return "/master";
    return "/buses/" + std::to_string(index);
}

Error prefixed(const SceneDesc& scene, const std::string& pointer, const Error& error) {
    return makeError(error.code, scene.path + ": " + pointer + ": " + error.message);
}

} // namespace

Result<SceneInstance> applyScene(Engine& engine, const SceneDesc& scene, const SceneRegistry& registry) {
    return applyScene(engine, scene, ApplyOptions{.registry = &registry});
}

Result<SceneInstance> applyScene(Engine& engine, const SceneDesc& scene, const ApplyOptions& options) {
    const SceneRegistry& registry = options.registry ? *options.registry : SceneRegistry::global();
    const EngineConfig& config = engine.config();
    if (config.sampleRate != scene.sampleRate)
        return makeError(
            ErrorCode::InvalidArgument,
            scene.path + ": /sample_rate: expected the engine's rate " + std::to_string(config.sampleRate) +
                " Hz (event times are converted at the scene's rate), found " +
                std::to_string(scene.sampleRate) + " Hz; parse the scene with that sample rate override");
    if (scene.outputLayout && *scene.outputLayout != outputLayoutOf(config))
        return makeError(ErrorCode::InvalidArgument, scene.path +
                                                         ": /layout: expected the engine's layout \"" +
                                                         spatial::toString(outputLayoutOf(config)) +
                                                         "\" (EngineConfig::outputLayout), found \"" +
                                                         spatial::toString(*scene.outputLayout) + "\"");
    if (scene.binaural && !engine.config().hrtf)
        return makeError(ErrorCode::InvalidArgument,
                         scene.path + ": /layout: \"binaural\" needs an engine with EngineConfig::hrtf set " +
                             "(loadSceneHrtf), found one without");

    // ---- 1. checks ------------------------------------------------------------------------------------
    size_t newBuses = 0;
    for (size_t i = 0; i < scene.buses.size(); ++i) {
        if (scene.buses[i].id == "master") continue;
        ++newBuses;
        if (engine.findBus(options.busNamePrefix + scene.buses[i].id))
            return makeError(
                ErrorCode::InvalidArgument,
                scene.path + ": " + busPointer(scene, i) +
                    "/id: expected a bus name not used in the engine yet, found \"" + options.busNamePrefix +
                    scene.buses[i].id +
                    "\" (it already exists; give each scene instance its own ApplyOptions::busNamePrefix)");
    }
    const EngineUsage usage = engine.usage();
    if (int64_t(newBuses) > int64_t(usage.busSlotsFree))
        return makeError(
            ErrorCode::CapacityExceeded,
            scene.path + ": /buses: expected at most " + std::to_string(usage.busSlotsFree) +
                " buses (the free slots of EngineConfig::busCapacity, which includes master and the " +
                std::to_string(usage.buses - 1) + " buses of other scenes), found " +
                std::to_string(newBuses));

    const NodePrepare prepare{.sampleRate = config.sampleRate,
                              .maxBlockFrames = config.blockFrames,
                              .channels = config.outputChannels,
                              .renderMode = config.renderMode};
    std::vector<std::vector<std::shared_ptr<Node>>> chains(scene.buses.size());
    for (size_t i = 0; i < scene.buses.size(); ++i) {
        for (size_t j = 0; j < scene.buses[i].inserts.size(); ++j) {
            const std::string where = busPointer(scene, i) + "/inserts/" + std::to_string(j);
            Result<std::shared_ptr<Node>> node =
                createBuiltinNode(scene.buses[i].inserts[j], where, registry);
            if (!node) return makeError(node.error().code, scene.path + ": " + node.error().message);
            if (Result<void> prepared = (*node)->prepare(prepare); !prepared)
                return prefixed(scene, where, prepared.error());
            if (const SceneInsert& insert = scene.buses[i].inserts[j];
                !insert.sidechain.empty() && (*node)->sidechainChannels() <= 0)
                return makeError(ErrorCode::SceneSchema,
                                 scene.path + ": " + insert.sidechainPointer +
                                     ": expected no 'sidechain' on a '" + insert.type +
                                     "' insert (it has no sidechain input), found string \"" +
                                     insert.sidechain + "\"");
            chains[i].push_back(std::move(*node));
        }
    }

    for (size_t i = 0; i < scene.sounds.size(); ++i) {
        namespace fs = std::filesystem;
        const std::string pointer = "/sounds/" + std::to_string(i) + "/file";
        std::error_code ec;
        const fs::file_status status = fs::status(scene.sounds[i].path, ec);
        if (!fs::exists(status))
            return makeError(ErrorCode::FileNotFound, scene.path + ": " + pointer +
                                                          ": expected an audio file, found no file at " +
                                                          scene.sounds[i].path);
        if (fs::is_directory(status))
            return makeError(ErrorCode::FileUnreadable, scene.path + ": " + pointer +
                                                            ": expected an audio file, found a folder at " +
                                                            scene.sounds[i].path);
    }

    // ---- 2. sounds ------------------------------------------------------------------------------------
    SceneInstance instance;
    instance.group = engine.createVoiceGroup();
    instance.originFrame = options.originFrame;
    const auto unloadAll = [&] {
        for (const auto& [id, handle] : instance.sounds)
            engine.unloadSound(handle);
    };
    for (size_t i = 0; i < scene.sounds.size(); ++i) {
        const SceneSound& sound = scene.sounds[i];
        Result<SoundHandle> handle = engine.loadSound(sound.path, LoadOptions{.stream = sound.stream});
        if (!handle) {
            unloadAll();
            return prefixed(scene, "/sounds/" + std::to_string(i) + "/file", handle.error());
        }
        instance.sounds[sound.id] = *handle;
    }

    // ---- 3. buses -------------------------------------------------------------------------------------
    instance.buses["master"] = engine.masterBus();
    std::vector<BusHandle> created;
    bool masterChainSet = false;
    const auto fail = [&](const std::string& pointer, const Error& error) -> Error {
        for (auto it = created.rbegin(); it != created.rend(); ++it)
            (void)engine.destroyBus(*it);
        if (masterChainSet) (void)engine.setInserts(engine.masterBus(), {});
        unloadAll();
        return prefixed(scene, pointer, error);
    };

    // Parents first: repeat passes over the file order until every bus is created (the parser has
    // rejected unknown parents and cycles, so each pass creates at least one).
    std::set<size_t> pending;
    for (size_t i = 0; i < scene.buses.size(); ++i)
        if (scene.buses[i].id != "master") pending.insert(i);
    while (!pending.empty()) {
        bool progressed = false;
        for (auto it = pending.begin(); it != pending.end();) {
            const SceneBus& bus = scene.buses[*it];
            const auto parent = instance.buses.find(bus.parent);
            if (parent == instance.buses.end()) {
                ++it;
                continue;
            }
            Result<BusHandle> handle = engine.createBus(BusDesc{.name = options.busNamePrefix + bus.id,
                                                                .parent = parent->second,
                                                                .gainDb = bus.gainDb,
                                                                .muted = bus.muted});
            if (!handle) return fail(busPointer(scene, *it), handle.error());
            instance.buses[bus.id] = *handle;
            created.push_back(*handle);
            it = pending.erase(it);
            progressed = true;
        }
        if (!progressed)
            return fail(
                busPointer(scene, *pending.begin()) + "/parent",
                makeError(ErrorCode::Internal, "unresolvable parent (the parser should have caught it)"));
    }

    const int64_t now = engine.renderedFrames();
    for (size_t i = 0; i < scene.buses.size(); ++i) {
        const SceneBus& bus = scene.buses[i];
        const BusHandle handle = instance.buses[bus.id];
        for (size_t j = 0; j < bus.sends.size(); ++j) {
            const SceneSend& send = bus.sends[j];
            const BusHandle to = instance.buses[send.to];
            if (Result<void> r = engine.setSend(handle, to, send.gainDb, send.tap); !r)
                return fail(busPointer(scene, i) + "/sends/" + std::to_string(j), r.error());
        }
        if (!chains[i].empty()) {
            if (Result<void> r = engine.setInserts(handle, chains[i]); !r)
                return fail(busPointer(scene, i) + "/inserts", r.error());
            masterChainSet = masterChainSet || bus.id == "master";
        }
        if (bus.id == "master") {
            engine.setBusGain(handle, bus.gainDb, now, 0);
            engine.setBusMute(handle, bus.muted, now);
        } else if (bus.soloed) {
            engine.setBusSolo(handle, true, now);
        }
    }
    // Sidechains and ducking rules, once every bus and chain exists (the parser checked names and cycles).
    for (size_t i = 0; i < scene.buses.size(); ++i)
        for (size_t j = 0; j < scene.buses[i].inserts.size(); ++j)
            if (const SceneInsert& insert = scene.buses[i].inserts[j]; !insert.sidechain.empty())
                if (Result<void> r = engine.setInsertSidechain(instance.buses[scene.buses[i].id], int(j),
                                                               instance.buses[insert.sidechain]);
                    !r)
                    return fail(insert.sidechainPointer, r.error());
    for (const SceneDuckRule& rule : scene.ducking)
        if (Result<DuckRuleHandle> r = engine.addDuckRule({.target = instance.buses[rule.target],
                                                           .source = instance.buses[rule.source],
                                                           .trigger = rule.trigger,
                                                           .depthDb = rule.depthDb,
                                                           .thresholdDb = rule.thresholdDb,
                                                           .attackFrames = rule.attackFrames,
                                                           .holdFrames = rule.holdFrames,
                                                           .releaseFrames = rule.releaseFrames});
            !r)
            return fail(rule.pointer, r.error());
    // ---- 4. modules' extensions (music, banks ...) -----------------------------------------------------
    for (const auto& [section, factory] : registry.extensions()) {
        if (!scene.sections.count(section)) continue;
        Result<std::unique_ptr<SceneExtension>> extension = factory(engine, scene, instance);
        if (!extension) {
            instance.extensions.clear();
            Error error = std::move(extension).error();
            for (auto it = created.rbegin(); it != created.rend(); ++it)
                (void)engine.destroyBus(*it);
            if (masterChainSet) (void)engine.setInserts(engine.masterBus(), {});
            unloadAll();
            return error;
        }
        instance.extensions.push_back(std::move(*extension));
    }
    return instance;
}

} // namespace segue
