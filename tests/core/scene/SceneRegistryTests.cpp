// SceneRegistry (core/src/scene/SceneExtensions.cpp): a registry the caller owns is the one parseScene,
// loadSceneFile and applyScene consult; the process-wide one (the free functions) does not see it.
#include "TestSupport.h"
#include "segue/core/Scene.h"

#include <catch2/catch.hpp>

#include <algorithm>

using namespace segue;
using Catch::Matchers::Contains;

namespace {

std::unique_ptr<Engine> makeEngine() {
    auto engine = Engine::create(
        EngineConfig{.sampleRate = 48000, .blockFrames = 256, .renderMode = RenderMode::Offline});
    REQUIRE(engine.ok());
    return std::move(*engine);
}

struct CountingExtension final : SceneExtension {
    void dispatch(Engine&, int64_t) override {}
    bool finished() const override { return true; }
};

bool contains(const std::vector<std::string>& names, const std::string& name) {
    return std::find(names.begin(), names.end(), name) != names.end();
}

} // namespace

TEST_CASE("scene registry: a section and an extension registered in a registry the caller owns", "[scene]") {
    SceneRegistry mine;
    int created = 0;
    mine.registerExtension("registry_test_section",
                           [&](Engine&, const SceneDesc& scene,
                               const SceneInstance&) -> Result<std::unique_ptr<SceneExtension>> {
                               ++created;
                               CHECK(scene.sections.at("registry_test_section") == R"({"a":1})");
                               return std::unique_ptr<SceneExtension>(std::make_unique<CountingExtension>());
                           });
    CHECK(mine.sections() == std::vector<std::string>{"registry_test_section"});
    CHECK(mine.extensions().size() == 1);
    CHECK_FALSE(contains(registeredSceneSections(), "registry_test_section"));

    const std::string text = R"({"segue_scene": 1, "sample_rate": 48000, "registry_test_section": {"a": 1}})";
    // The process-wide registry does not know the key: an unknown key, named by its pointer.
    Result<SceneDesc> withGlobal = parseScene(text, "registry.json");
    REQUIRE_FALSE(withGlobal);
    CHECK_THAT(withGlobal.error().message, Contains("registry.json") && Contains("registry_test_section"));
    // The caller's does: the section's text is kept, and applyScene creates the extension once.
    Result<SceneDesc> withMine = parseScene(text, "registry.json", 0, mine);
    REQUIRE(withMine);
    CHECK(withMine->sections.count("registry_test_section") == 1);
    auto engine = makeEngine();
    Result<SceneInstance> applied = applyScene(*engine, *withMine, mine);
    REQUIRE(applied);
    CHECK(applied->extensions.size() == 1);
    CHECK(created == 1);
    // Applied through the process-wide registry, the same scene has no extension.
    auto other = makeEngine();
    Result<SceneInstance> plain = applyScene(*other, *withMine);
    REQUIRE(plain);
    CHECK(plain->extensions.empty());
    CHECK(created == 1);
}

TEST_CASE("scene registry: a node type registered in a registry the caller owns", "[scene]") {
    SceneRegistry mine;
    int calls = 0;
    mine.registerNodeType(
        "registry_test_node",
        [&](const SceneInsert& insert, const std::string& where) -> Result<std::shared_ptr<Node>> {
            ++calls;
            CHECK(insert.type == "registry_test_node");
            return makeError(ErrorCode::SceneSchema, where + ": refused by the test's factory");
        });
    CHECK(mine.nodeTypes() == std::vector<std::string>{"registry_test_node"});
    CHECK(mine.findNodeFactory("registry_test_node") != nullptr);
    CHECK(findNodeFactory("registry_test_node") == nullptr);

    const std::string text = R"({"segue_scene": 1, "sample_rate": 48000,
      "buses": [{"id": "fx", "inserts": [{"type": "registry_test_node"}]}]})";
    Result<SceneDesc> withGlobal = parseScene(text, "nodes.json");
    REQUIRE_FALSE(withGlobal);
    CHECK_THAT(withGlobal.error().message, Contains("/buses/0/inserts/0") && Contains("registry_test_node"));
    Result<SceneDesc> withMine = parseScene(text, "nodes.json", 0, mine);
    REQUIRE(withMine);
    // applyScene asks the caller's registry for the node: its factory's error comes back, with the file.
    auto engine = makeEngine();
    Result<SceneInstance> applied = applyScene(*engine, *withMine, mine);
    REQUIRE_FALSE(applied);
    CHECK_THAT(applied.error().message,
               Contains("nodes.json") && Contains("/buses/0/inserts/0: refused by the test's factory"));
    CHECK(calls == 1);
}

TEST_CASE("scene registry: a section check refuses the scene when it is parsed, all or nothing", "[scene]") {
    SceneRegistry mine;
    std::vector<std::string> order;
    int soundsSeen = -1;
    mine.registerSectionCheck("checked_a", [&](const SceneDesc& scene) -> Result<void> {
        order.push_back("a");
        soundsSeen = int(scene.sounds.size()); // the core part is read before any check runs
        if (scene.sections.at("checked_a") == R"({"bad":true})")
            return makeError(ErrorCode::SceneSchema,
                             scene.path + ": /checked_a/bad: expected nothing, found it");
        return {};
    });
    mine.registerSectionCheck("checked_b", [&](const SceneDesc&) -> Result<void> {
        order.push_back("b");
        return makeError(ErrorCode::SceneSchema, "b refuses");
    });
    CHECK(contains(mine.sections(), "checked_a")); // a check claims its section, as an extension does
    CHECK(contains(mine.sections(), "checked_b"));
    const std::string sounds = R"("sounds": [{"id": "k", "file": "k.wav"}, {"id": "h", "file": "h.wav"}])";

    auto fine = parseScene(R"({"segue_scene": 1, )" + sounds + R"(, "checked_a": {"bad": false}})",
                           "/tmp/c.json", 0, mine);
    REQUIRE(fine.ok());
    CHECK(order == std::vector<std::string>{"a"}); // b's section is absent: its check does not run
    CHECK(soundsSeen == 2);

    order.clear();
    auto bad = parseScene(R"({"segue_scene": 1, "checked_a": {"bad": true}, "checked_b": 1})", "/tmp/c.json",
                          0, mine);
    REQUIRE_FALSE(bad.ok());
    CHECK(bad.error().code == ErrorCode::SceneSchema);
    CHECK(bad.error().message == "/tmp/c.json: /checked_a/bad: expected nothing, found it");
    CHECK(order == std::vector<std::string>{"a"}); // the first failure ends the load

    order.clear();
    auto second =
        parseScene(R"({"segue_scene": 1, "checked_b": 1, "checked_a": {}})", "/tmp/c.json", 0, mine);
    REQUIRE_FALSE(second.ok());
    CHECK(second.error().message == "b refuses");
    CHECK(order == std::vector<std::string>{"a", "b"}); // registration order, not file order

    // The process-wide registry does not know these checks.
    registerSceneSection("checked_a");
    CHECK(parseScene(R"({"segue_scene": 1, "checked_a": {"bad": true}})", "/tmp/c.json").ok());
}
