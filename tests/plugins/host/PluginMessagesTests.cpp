// Messages of the plug-in host in any script: a plug-in insert with long accented values, an unknown id in
// CJK, parameter names with accents; cut on character boundaries, never thrown (the insert's JSON is
// walked by the scene layer's describeJson).
#include "../support/PluginTestUtil.h"

#include "segue/core/Engine.h"
#include "segue/core/MessageText.h"
#include "segue/core/Scene.h"

#include <catch2/catch.hpp>

#include <string>

using namespace segue;

namespace {

const std::string kE = "\xC3\xA9"; // é

std::string repeated(const std::string& s, int n) {
    std::string out;
    for (int i = 0; i < n; ++i)
        out += s;
    return out;
}

// The error of applying a scene whose one bus has `insert` as its only insert.
std::string applyError(const std::string& insert) {
    (void)test::registryWithTestPlugins();
    const std::string text =
        R"({"segue_scene": 1, "buses": [{"id": "réverbération", "inserts": [)" + insert + "]}]}";
    Result<SceneDesc> desc = parseScene(text, "scènes/plug-in.json");
    if (!desc) return desc.error().message;
    auto engine = Engine::create(EngineConfig{.sampleRate = 48000, .renderMode = RenderMode::Offline});
    REQUIRE(engine.ok());
    Result<SceneInstance> instance = applyScene(**engine, *desc);
    REQUIRE_FALSE(instance.ok());
    return instance.error().message;
}

} // namespace

TEST_CASE("plug-in messages: long accented values are cut on a character boundary", "[plugins][messages]") {
    const std::string longer = "musique " + repeated(kE, 62); // 70 characters
    const std::string shown = "\"musique " + repeated(kE, 49) + "...\"";
    const std::string param = applyError(
        R"({"type": "plugin", "id": "org.segue.filter", "params": {"cutoff_hz": ")" + longer + "\"}}");
    CHECK(isValidUtf8(param));
    CHECK(
        param.find("/params/cutoff_hz: expected number from 20 to 20000 (Hz) for 'cutoff_hz', found string " +
                   shown) != std::string::npos);

    const std::string id = applyError(R"({"type": "plugin", "id": ")" + longer + "\"}");
    CHECK(isValidUtf8(id));
    // A name is shown whole (SceneReference.h: a name is never shortened), still valid UTF-8.
    CHECK(id.find("found string \"" + longer + "\"") != std::string::npos);
    CHECK(id.find("/buses/0/inserts/0/id: expected the id of an installed plug-in (one of ") !=
          std::string::npos);

    const std::string cjk =
        applyError(R"({"type": "plugin", "id": "org.segue.filter", "params": {"周波数": 1}})");
    CHECK(cjk.find("/params/周波数: unknown parameter '周波数' of 'org.segue.filter'; expected one of ") !=
          std::string::npos);
}

TEST_CASE("plug-in messages: rejected state names the plug-in", "[plugins][messages]") {
    const std::string message = applyError(
        R"({"type": "plugin", "id": "org.segue.filter", "state_text": "état 🎵 ne veut rien dire"})");
    CHECK(isValidUtf8(message));
    CHECK(message.find("/state_text: plug-in 'org.segue.filter' rejected the state (") != std::string::npos);
}

TEST_CASE("plug-in messages: an enum whose range has no end is named in at most 1,024 values",
          "[plugins][messages]") {
    // org.segue.test.hostile-enum: "mode" from -1e300 to 1e300, every value named "v". Listing the names
    // used to loop forever (x + 1 == x at 1e300).
    const std::string message =
        applyError(R"({"type": "plugin", "id": "org.segue.test.hostile-enum", "params": {"mode": "nope"}})");
    std::string names = "v";
    for (int i = 1; i < 1024; ++i)
        names += ", v";
    CHECK(message == "scènes/plug-in.json: /buses/0/inserts/0/params/mode: expected one of " + names +
                         " for 'mode', found string \"nope\"");
}
