// The "music" scene extension: parses the section, builds a MusicEngine over the scene's Engine and
// advances it before every block (offline and in real time).
//
// Threads: [control].
#include "segue/music/MusicScene.h"

#include <mutex>

namespace segue::music {

namespace {

class MusicSceneExtension final : public SceneExtension {
public:
    MusicSceneExtension(std::shared_ptr<const Score> score, Engine& engine) : m_score(std::move(score)), m_output(engine) {}

    Result<void> build(const MusicEngineConfig& config, std::map<std::string, MusicSound> sounds,
                       std::map<std::string, BusHandle> buses) {
        auto engine = MusicEngine::create(m_score, config, std::move(sounds), std::move(buses), m_output);
        if (!engine) return engine.error();
        m_engine = std::move(*engine);
        return {};
    }

    void dispatch(Engine&, int64_t untilFrame) override { m_engine->advance(untilFrame); }
    bool finished() const override { return m_engine->finished(); }
    MusicEngine& engine() { return *m_engine; }

private:
    std::shared_ptr<const Score> m_score;
    EngineMusicOutput m_output;
    std::unique_ptr<MusicEngine> m_engine;
};

Result<std::unique_ptr<SceneExtension>> createExtension(Engine& engine, const SceneDesc& scene, const SceneInstance& instance) {
    auto score = parseScore(scene);
    if (!score) return score.error();
    auto shared = std::make_shared<const Score>(std::move(*score));
    std::map<std::string, MusicSound> sounds;
    for (const auto& [id, handle] : instance.sounds) {
        auto info = engine.soundInfo(handle);
        if (!info) return makeError(info.error().code, scene.path + ": /sounds: " + id + ": " + info.error().message);
        sounds[id] = MusicSound{handle, info->sampleRate, info->frames};
    }
    auto extension = std::make_unique<MusicSceneExtension>(shared, engine);
    const MusicEngineConfig config{.sampleRate = scene.sampleRate, .seed = scene.seed};
    if (auto built = extension->build(config, std::move(sounds), instance.buses); !built)
        return makeError(built.error().code, scene.path + ": /music: " + built.error().message);
    return std::unique_ptr<SceneExtension>(std::move(extension));
}

} // namespace

void registerSceneExtensions() {
    static std::once_flag once;
    std::call_once(once, [] { registerSceneExtension("music", createExtension); });
}

MusicEngine* findMusicEngine(const SceneInstance& instance) {
    for (const auto& extension : instance.extensions)
        if (auto* music = dynamic_cast<MusicSceneExtension*>(extension.get())) return &music->engine();
    return nullptr;
}

Result<void> attachEventScript(const SceneInstance& instance, const std::string& scriptPath) {
    MusicEngine* engine = findMusicEngine(instance);
    if (!engine) return makeError(ErrorCode::InvalidArgument, scriptPath + ": the scene has no \"music\" section to drive");
    auto script = loadEventScript(scriptPath, engine->score(), engine->score().sampleRate);
    if (!script) return script.error();
    engine->setScript(std::move(*script));
    return {};
}

} // namespace segue::music
