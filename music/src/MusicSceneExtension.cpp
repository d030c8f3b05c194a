// The "music" scene extension: parses the section, builds a MusicEngine over the scene's Engine and
// advances it before every block (offline and in real time).
//
// Acid-style loops: an audio stem whose file is tagged as a loop (WAV acid chunk, AIFF basc) plays at its
// cue's tempo and, when the loop has a root note and the cue a key, in the cue's key (smallest
// interval). It is pre-rendered here, when the scene loads, with an exact length and a click-free seam
// (prepareLoop), cached by content, ratio, semitones and quality, and registered as a sound of its own;
// a loop at its native tempo and key, and every one-shot, plays its own file untouched. A cue with a
// stretched loop has no tail (tail_beats 0): the loop wraps instead. In a cue whose tempo moves (ramps or
// steps in its tempo map) the loop is laid along the map instead (prepareLoopAlongTempo): one sound from
// the pickup to the exit whose every beat lands where the cue's clock puts it, played like a stem that
// was recorded to that tempo map.
//
// Threads: [control].
#include "segue/music/MusicScene.h"
#include "segue/music/banks/Bank.h"
#include "segue/music/loops/LoopStretch.h"

#include "segue/core/scene/SceneJson.h"
#include "segue/core/scene/SceneReference.h"

#include <cmath>
#include <mutex>

namespace segue::music {

namespace {

class MusicSceneExtension final : public SceneExtension {
public:
    MusicSceneExtension(std::shared_ptr<const Score> score, Engine& engine)
        : m_score(std::move(score)), m_output(engine) {}

    Result<void> build(const MusicEngineConfig& config, std::map<std::string, MusicSound> sounds,
                       std::map<std::string, BusHandle> buses) {
        auto engine = MusicEngine::create(m_score, config, std::move(sounds), std::move(buses), m_output);
        if (!engine) return engine.error();
        m_engine = std::move(*engine);
        return {};
    }

    void dispatch(Engine&, int64_t untilFrame) override { m_engine->advance(untilFrame); }
    bool finished() const override { return m_engine->finished(); }
    // {"music": "intensity", ...}: ramps of the intensity from grid point to grid point.
    int resolveParameterTarget(const SceneParameterTarget& target) override {
        return target.module == "music" && target.name == "intensity" ? 0 : -1;
    }
    void driveParameterTarget(int, double value, int64_t frame, int64_t rampFrames) override {
        m_engine->setIntensity(value, frame, std::max<int64_t>(0, rampFrames));
    }
    MusicEngine& engine() { return *m_engine; }

private:
    std::shared_ptr<const Score> m_score;
    EngineMusicOutput m_output;
    std::unique_ptr<MusicEngine> m_engine;
};

constexpr int64_t kLoopExtensionFrames = 64;

// One cache per process: scenes loaded again (or other scenes using the same loops at the same tempo and
// key) find their loops rendered.
LoopCache& loopCache() {
    static LoopCache cache;
    return cache;
}

// Beats rendered past a tempo-following stem's exit, so that the cut at the exit never finds it ended.
constexpr double kAlongTempoExtraBeats = 0.25;

// [any] One tempo for the whole cue (no ramp, no second point).
bool constantTempo(const TempoMap& tempo) {
    for (const TempoPoint& p : tempo.points())
        if (p.bpm != tempo.points().front().bpm || (p.rampBeats > 0.0 && p.rampToBpm != p.bpm)) return false;
    return true;
}

// Replaces each acid-loop stem's sound by the loop rendered at the cue's tempo (and key): a sound of its
// own, "<sound>@<bpm>bpm<semitones>", shared by every stem that needs the same rendering.
Result<void> stretchLoops(Engine& engine, const SceneDesc& scene, Score& score,
                          std::map<std::string, MusicSound>& sounds) {
    std::map<std::string, std::shared_ptr<LoopSource>> sources; // by sound id; null: not a loop
    for (size_t c = 0; c < score.cues.size(); ++c) {
        Cue& cue = score.cues[c];
        for (size_t s = 0; s < cue.stems.size(); ++s) {
            Stem& stem = cue.stems[s];
            if (stem.sound.empty()) continue;
            const std::string where = scene.path + ": /music/cues/" + std::to_string(c) + " (" + cue.id + ")";
            auto known = sources.find(stem.sound);
            if (known == sources.end()) {
                std::shared_ptr<LoopSource> source;
                for (const SceneSound& sound : scene.sounds) {
                    if (sound.id != stem.sound) continue;
                    auto metadata = readLoopMetadata(sound.path);
                    if (!metadata)
                        return makeError(metadata.error().code, where + ": " + metadata.error().message);
                    if (metadata->kind == LoopKind::Loop && metadata->beats > 0) {
                        auto loaded = loadLoopSource(sound.path);
                        if (!loaded)
                            return makeError(loaded.error().code, where + ": " + loaded.error().message);
                        source = std::make_shared<LoopSource>(std::move(*loaded));
                    }
                }
                known = sources.emplace(stem.sound, std::move(source)).first;
            }
            if (!known->second) continue; // a one-shot or an untagged file: played as it is
            const LoopSource& source = *known->second;
            const double bpm = cue.tempo.bpmAtBeat(0.0);
            const int tonic = keyTonicPitchClass(cue.key);
            const Transpose transpose = tonic >= 0 ? Transpose::toKey(60 + tonic) : Transpose::none();
            if (!constantTempo(cue.tempo)) {
                // The tempo moves inside the cue: one sound laid along the cue's tempo map from the pickup
                // to a little past the exit (the cue is cut there), played like a recorded stem.
                auto along = prepareLoopAlongTempo(source, cue.tempo, -cue.pickupBeats,
                                                   cue.exitBeats + kAlongTempoExtraBeats, transpose,
                                                   StretchQuality::Finer, loopCache());
                if (!along) return makeError(along.error().code, where + ": " + along.error().message);
                char suffix[64];
                std::snprintf(suffix, sizeof suffix, "@%s-tempo%+.6g", cue.id.c_str(), (*along)->semitones);
                const std::string id = stem.sound + suffix;
                if (!sounds.count(id)) {
                    const PreparedLoop& loop = **along;
                    auto handle =
                        engine.loadSoundFromMemory(*loop.audio, loop.channels, loop.sampleRate, loop.name);
                    if (!handle) return makeError(handle.error().code, where + ": " + handle.error().message);
                    sounds[id] = MusicSound{*handle, loop.sampleRate, loop.frames};
                }
                stem.sound = id;
                cue.tailBeats = 0.0;
                continue;
            }
            auto prepared = prepareLoop(source, bpm, transpose, StretchQuality::Finer, loopCache());
            if (!prepared) return makeError(prepared.error().code, where + ": " + prepared.error().message);
            if ((*prepared)->passthrough) continue;
            char suffix[64];
            std::snprintf(suffix, sizeof suffix, "@%.6gbpm%+.6g", bpm, (*prepared)->semitones);
            const std::string id = stem.sound + suffix;
            if (!sounds.count(id)) {
                // The rendered loop is round(L) frames; a cue lasts ceil(L) on the music clock (it is
                // re-anchored on a whole frame at each start). The loop is extended by its own head
                // (seamless by construction), and the cue cut at its exit, so that no repetition ends a
                // frame early (a gap) or late (an overlap).
                const PreparedLoop& loop = **prepared;
                const size_t channels = size_t(loop.channels);
                std::vector<float> extended(*loop.audio);
                const int64_t extra = std::min<int64_t>(kLoopExtensionFrames, loop.frames);
                extended.insert(extended.end(), loop.audio->begin(),
                                loop.audio->begin() + long(size_t(extra) * channels));
                auto handle = engine.loadSoundFromMemory(std::move(extended), loop.channels, loop.sampleRate,
                                                         loop.name);
                if (!handle) return makeError(handle.error().code, where + ": " + handle.error().message);
                sounds[id] = MusicSound{*handle, loop.sampleRate, loop.frames + extra};
            }
            stem.sound = id;
            cue.tailBeats = 0.0; // a loop wraps instead of ringing on: nothing plays past the exit
        }
    }
    return {};
}

Result<std::unique_ptr<SceneExtension>> createExtension(Engine& engine, const SceneDesc& scene,
                                                        const SceneInstance& instance) {
    auto score = parseScore(scene);
    if (!score) return score.error();
    std::map<std::string, MusicSound> sounds;
    for (const auto& [id, handle] : instance.sounds) {
        auto info = engine.soundInfo(handle);
        if (!info)
            return makeError(info.error().code,
                             scene.path + ": /sounds: " + id + ": " + info.error().message);
        sounds[id] = MusicSound{handle, info->sampleRate, info->frames};
    }
    if (auto stretched = stretchLoops(engine, scene, *score, sounds); !stretched) return stretched.error();
    auto shared = std::make_shared<const Score>(std::move(*score));
    auto extension = std::make_unique<MusicSceneExtension>(shared, engine);
    const MusicEngineConfig config{.sampleRate = scene.sampleRate, .seed = scene.seed};
    if (auto built = extension->build(config, std::move(sounds), instance.buses); !built)
        return makeError(built.error().code, scene.path + ": /music: " + built.error().message);
    return std::unique_ptr<SceneExtension>(std::move(extension));
}

// A game parameter's music target: {"music": "intensity", "curve": ...} with values in 0..1, in a scene
// that has music.
Result<void> checkMusicTarget(const SceneDesc& scene, const SceneParameterTarget& target) {
    const scene::SceneContext context(scene.path);
    try {
        if (target.name != "intensity")
            scene::failUnknownName(context, target.pointer + "/music", "a music target (\"intensity\")",
                                   target.name, {"intensity"});
        if (!target.property.empty())
            context.expected(target.pointer + "/property", "no 'property' on the music intensity",
                             scene::foundName(target.property));
        if (!scene.sections.count("music"))
            context.expected(target.pointer + "/music", "a scene with a \"music\" section", "none");
        const auto& points = target.curve.points();
        for (size_t i = 0; i < points.size(); ++i)
            if (!(points[i].y >= 0.0 && points[i].y <= 1.0))
                context.expected(target.pointer + "/curve/" + std::to_string(i), "intensities (0 to 1)",
                                 "y " + scene::describeJson(scene::Json(points[i].y)));
        return {};
    } catch (const scene::SceneFailure& failure) {
        return failure.error;
    }
}

} // namespace

void registerSceneExtensions(SceneRegistry& registry) {
    registry.registerExtension("music", createExtension);
    registry.registerParameterTarget("music", checkMusicTarget);
    // parseScene refuses a scene whose score does not parse (all or nothing, before anything is loaded).
    registry.registerSectionCheck("music", [](const SceneDesc& scene) -> Result<void> {
        auto score = parseScore(scene);
        if (!score) return std::move(score).error();
        return {};
    });
}

void registerSceneExtensions() {
    static std::once_flag once;
    std::call_once(once, [] { registerSceneExtensions(SceneRegistry::global()); });
}

MusicEngine* findMusicEngine(const SceneInstance& instance) {
    for (const auto& extension : instance.extensions)
        if (auto* music = dynamic_cast<MusicSceneExtension*>(extension.get())) return &music->engine();
    return nullptr;
}

Result<void> attachEventScript(const SceneInstance& instance, const std::string& scriptPath) {
    MusicEngine* engine = findMusicEngine(instance);
    if (!engine)
        return makeError(ErrorCode::InvalidArgument,
                         scriptPath + ": the scene has no \"music\" section to drive");
    auto script = loadEventScript(scriptPath, engine->score(), engine->score().sampleRate);
    if (!script) return script.error();
    engine->setScript(std::move(*script));
    return {};
}

} // namespace segue::music
