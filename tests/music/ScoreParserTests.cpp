// The music section's errors about names (music/src/ScoreParser.cpp): the one style of every section
// (segue/core/scene/SceneReference.h), `found string "<name>"` with a suggestion when one is close, and
// the scene refused when it is read (the section's check), not only when it is applied.
#include "MusicTestScene.h"
#include "TestSupport.h"

using namespace segue;
using namespace segue::music;

namespace {

const std::string kPath = "/tmp/score-errors.json";

// The error of a scene whose music section is `music` (one sound "s", one bus "fx").
std::string errorOf(const std::string& music) {
    registerSceneExtensions();
    const std::string text = R"({"segue_scene": 1, "sounds": [{"id": "s", "file": "s.wav"}],
                                 "buses": [{"id": "fx"}], "music": )" +
                             music + "}";
    auto scene = parseScene(text, kPath);
    REQUIRE_FALSE(scene);
    return scene.error().message;
}

const std::string kCue = R"({"id": "box", "sound": "s", "length_bars": 1, "categories": ["battle"]})";

} // namespace

TEST_CASE("score errors: a name that refers to nothing reads found string \"...\"", "[music][score]") {
    CHECK(errorOf(R"({"cues": [)" + kCue + R"(], "stingers": [{"id": "hit", "cue": "crate"}]})") ==
          kPath + ": /music/stingers/0/cue: expected a cue id (one of box), found string \"crate\"");
    CHECK(errorOf(R"({"cues": [)" + kCue + R"(], "stingers": [{"id": "hit", "cue": "bax"}]})") ==
          kPath + ": /music/stingers/0/cue: expected a cue id (one of box), found string \"bax\" (did you "
                  "mean 'box'?)");
    CHECK(errorOf(R"({"cues": [)" + kCue + R"(], "initial": {"category": "batle"}})") ==
          kPath + ": /music/initial/category: expected a category id (one of battle), found string \"batle\" "
                  "(did you mean 'battle'?)");
    CHECK(errorOf(R"({"cues": [{"id": "c", "sound": "clonk", "length_bars": 1}]})") ==
          kPath + ": /music/cues/0/sound: expected a sound id (one of s), found string \"clonk\"");
    CHECK(
        errorOf(R"({"cues": [)" + kCue + R"(], "bus": "fz"})") ==
        kPath +
            ": /music/bus: expected a bus id (one of master, fx), found string \"fz\" (did you mean 'fx'?)");
    // A name quoted as JSON: a quote in it is escaped, not doubled.
    CHECK(errorOf(R"({"cues": [)" + kCue + R"(], "stingers": [{"id": "hit", "cue": "a\"b"}]})") ==
          kPath + ": /music/stingers/0/cue: expected a cue id (one of box), found string \"a\\\"b\"");
}

TEST_CASE("score errors: a name given twice names where it was first", "[music][score]") {
    CHECK(errorOf(R"({"cues": [)" + kCue + ", " + kCue + "]}") ==
          kPath + ": /music/cues/1/id: expected a unique cue id, found string \"box\" again (first at "
                  "/music/cues/0/id)");
    CHECK(errorOf(R"({"cues": [)" + kCue +
                  R"(], "stingers": [{"id": "hit", "cue": "box"}, {"id": "hit", "cue": "box"}]})") ==
          kPath + ": /music/stingers/1/id: expected a unique stinger id, found string \"hit\" again "
                  "(first at /music/stingers/0/id)");
    CHECK(errorOf(R"({"cues": [)" + kCue +
                  R"(], "containers": [{"id": "k", "items": ["box"]}, {"id": "k", "items": ["box"]}]})") ==
          kPath + ": /music/containers/1/id: expected a unique container id, found string \"k\" again "
                  "(first at /music/containers/0/id)");
}
