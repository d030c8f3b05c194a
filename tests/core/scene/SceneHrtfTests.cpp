// "layout": "binaural" and "hrtf" in scene files (SceneParser.cpp, SceneHrtf.cpp): what the parser keeps,
// how the path resolves, and the errors of a missing or bad SOFA file.
#include "TestSupport.h"
#include "segue/core/Scene.h"
#include "segue/core/spatial/Hrtf.h"

#include <catch2/catch.hpp>

#include <fstream>

using namespace segue;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

namespace {

const std::string kFile = "scenes/room/binaural.json";

SceneDesc parse(const std::string& top) {
    auto parsed = parseScene(R"({"segue_scene": 1, "sample_rate": 48000)" + top + "}", kFile);
    INFO((parsed.ok() ? std::string() : parsed.error().message));
    REQUIRE(parsed.ok());
    return std::move(*parsed);
}

} // namespace

TEST_CASE("scene binaural: the layout is stereo, the hrtf resolves against the scene's folder", "[scene]") {
    const SceneDesc plain = parse("");
    CHECK_FALSE(plain.binaural);
    CHECK(plain.hrtfPath == kDefaultHrtfPath);

    const SceneDesc binaural = parse(R"(, "layout": "binaural")");
    CHECK(binaural.binaural);
    CHECK(binaural.outputChannels == 2);
    REQUIRE(binaural.outputLayout.has_value());
    CHECK(*binaural.outputLayout == spatial::Layout::Stereo);
    CHECK(binaural.hrtfPath == kDefaultHrtfPath);

    const SceneDesc relative = parse(R"(, "layout": "binaural", "channels": 2, "hrtf": "../heads/kemar.sofa")");
    CHECK(relative.hrtfPath == "scenes/heads/kemar.sofa");
    const SceneDesc absolute = parse(R"(, "hrtf": "/data/h.sofa")");
    CHECK_FALSE(absolute.binaural);
    CHECK(absolute.hrtfPath == "/data/h.sofa");

    auto loaded = loadSceneHrtf(plain, 48000);
    REQUIRE(loaded.ok());
    CHECK(*loaded == nullptr); // not binaural: no Hrtf
}

TEST_CASE("scene binaural: errors name the scene, the pointer and the SOFA file", "[scene]") {
    auto wrongChannels = parseScene(R"({"segue_scene": 1, "layout": "binaural", "channels": 1})", kFile);
    REQUIRE_FALSE(wrongChannels.ok());
    CHECK_THAT(wrongChannels.error().message, StartsWith(kFile + ": /channels: "));
    CHECK_THAT(wrongChannels.error().message, Contains("/layout \"binaural\""));

    auto notString = parseScene(R"({"segue_scene": 1, "layout": "binaural", "hrtf": 3})", kFile);
    REQUIRE_FALSE(notString.ok());
    CHECK_THAT(notString.error().message, StartsWith(kFile + ": /hrtf: "));

    auto unknown = parseScene(R"({"segue_scene": 1, "layout": "binaurl"})", kFile);
    REQUIRE_FALSE(unknown.ok());
    CHECK_THAT(unknown.error().message, Contains("binaural"));

    const std::string dir = test::makeTempDir("scene-hrtf");
    {
        const SceneDesc missing = parse(R"(, "layout": "binaural", "hrtf": "nowhere.sofa")");
        SceneDesc scene = missing;
        scene.path = dir + "/scene.json";
        scene.hrtfPath = dir + "/nowhere.sofa";
        auto loaded = loadSceneHrtf(scene, 48000);
        REQUIRE_FALSE(loaded.ok());
        INFO(loaded.error().message);
        CHECK(loaded.error().code == ErrorCode::FileNotFound);
        CHECK_THAT(loaded.error().message, StartsWith(dir + "/scene.json: /hrtf: "));
        CHECK_THAT(loaded.error().message, Contains(dir + "/nowhere.sofa"));
    }
    {
        std::ofstream(dir + "/bad.sofa") << "not a SOFA file";
        SceneDesc scene = parse(R"(, "layout": "binaural")");
        scene.path = dir + "/scene.json";
        scene.hrtfPath = dir + "/bad.sofa";
        auto loaded = loadSceneHrtf(scene, 48000);
        REQUIRE_FALSE(loaded.ok());
        INFO(loaded.error().message);
        CHECK(loaded.error().code == ErrorCode::UnsupportedFormat);
        CHECK_THAT(loaded.error().message, StartsWith(dir + "/scene.json: /hrtf: "));
        CHECK_THAT(loaded.error().message, Contains(dir + "/bad.sofa"));
    }
}
