// The HRTF of a binaural scene ("layout": "binaural", "hrtf"; docs/scene-format.md): loaded on [control]
// for EngineConfig::hrtf by whoever builds the engine for the scene (segue render, play).
#include "segue/core/Scene.h"
#include "segue/core/spatial/Hrtf.h"

namespace segue {

Result<std::shared_ptr<const spatial::Hrtf>> loadSceneHrtf(const SceneDesc& scene, int sampleRate) {
    if (!scene.binaural) return std::shared_ptr<const spatial::Hrtf>{};
    auto hrtf = spatial::Hrtf::load(scene.hrtfPath, spatial::HrtfConfig{.sampleRate = sampleRate});
    if (hrtf) return std::move(*hrtf);
    // Hrtf's message names the SOFA file; this names the scene and the key that chose it.
    const bool fallback = scene.hrtfPath == kDefaultHrtfPath;
    return makeError(hrtf.error().code, scene.path + ": " + (fallback ? "/layout" : "/hrtf") +
                                            ": expected a " + "SOFA file (AES69 HRIRs)" +
                                            (fallback ? " (the default, Debian's libmysofa-data)" : "") +
                                            ": " + hrtf.error().message);
}

} // namespace segue
