#pragma once
// A scene folder for the scene tests that measure levels: `dc.wav` (4,800 frames of 0.25 at 48 kHz, exact
// in every format, looped for a constant signal) and the scene text written to `scene.json` and loaded.
#include "TestSupport.h"
#include "segue/core/Scene.h"

#include <fstream>
#include <string>
#include <vector>

namespace segue::test {

struct DcSceneFixture {
    std::string dir;
    std::string scenePath;
    explicit DcSceneFixture(const std::string& name)
        : dir(makeTempDir(name)), scenePath(dir + "/scene.json") {
        writeWav(dir + "/dc.wav", std::vector<float>(4800, 0.25f), 1, 48000);
    }
    Result<SceneDesc> load(const std::string& text) const {
        std::ofstream(scenePath) << text;
        return loadSceneFile(scenePath);
    }
};

} // namespace segue::test
