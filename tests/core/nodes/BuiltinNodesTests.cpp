#include "segue/core/Scene.h"

#include <catch2/catch.hpp>

using namespace segue;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

TEST_CASE("createBuiltinNode: creates nodes by type with parameters by name", "[nodes]") {
    auto node = createBuiltinNode(SceneInsert{.type = "filter", .params = {{"cutoff_hz", 800.0}, {"q", 0.7}}},
                                  "/buses/0/inserts/0");
    REQUIRE(node.ok());
    CHECK(std::string((*node)->typeName()) == "filter");
    REQUIRE((*node)->parameterCount() == 3);
    CHECK((*node)->parameterInfo(0).name == "mode");
    CHECK((*node)->parameterInfo(1).name == "cutoff_hz");
    CHECK((*node)->parameterInfo(1).unit == "Hz");
    CHECK((*node)->parameterInfo(1).minValue == 20.0);
    CHECK((*node)->parameterInfo(1).maxValue == 20000.0);
    CHECK((*node)->parameterInfo(2).name == "q");
    for (const char* type : {"gain", "filter", "delay"}) {
        auto n = createBuiltinNode(SceneInsert{.type = type, .params = {}}, "/x");
        REQUIRE(n.ok());
        CHECK(std::string((*n)->typeName()) == type);
        CHECK((*n)->prepare(NodePrepare{}).ok());
    }
}

TEST_CASE("createBuiltinNode: unknown types, unknown parameters and out-of-range values", "[nodes]") {
    SECTION("unknown type") {
        auto node = createBuiltinNode(SceneInsert{.type = "reverb", .params = {}}, "/buses/2/inserts/1");
        REQUIRE_FALSE(node.ok());
        CHECK(node.error().code == ErrorCode::SceneSchema);
        CHECK(node.error().message ==
              "/buses/2/inserts/1/type: unknown node type 'reverb'; expected one of gain, filter, delay");
    }
    SECTION("unknown parameter") {
        auto node = createBuiltinNode(SceneInsert{.type = "filter", .params = {{"cutof", 800.0}}},
                                      "/master/inserts/0");
        REQUIRE_FALSE(node.ok());
        CHECK(node.error().code == ErrorCode::SceneSchema);
        CHECK(node.error().message == "/master/inserts/0/params/cutof: unknown parameter 'cutof' of "
                                      "'filter'; expected one of mode, cutoff_hz, q");
    }
    SECTION("out of range") {
        auto node = createBuiltinNode(SceneInsert{.type = "delay", .params = {{"feedback", 1.2}}},
                                      "/buses/0/inserts/3");
        REQUIRE_FALSE(node.ok());
        CHECK(node.error().code == ErrorCode::SceneSchema);
        CHECK(node.error().message ==
              "/buses/0/inserts/3/params/feedback: expected number from 0 to 0.95 for "
              "'feedback' of 'delay', found number 1.2");
    }
    SECTION("cutoff below 20 Hz") {
        auto node = createBuiltinNode(SceneInsert{.type = "filter", .params = {{"cutoff_hz", 5.0}}}, "/w");
        REQUIRE_FALSE(node.ok());
        CHECK_THAT(node.error().message,
                   StartsWith("/w/params/cutoff_hz: expected number from 20 to 20000 (Hz)"));
    }
    SECTION("a mode must be a whole number") {
        auto node = createBuiltinNode(SceneInsert{.type = "filter", .params = {{"mode", 1.5}}}, "/w");
        REQUIRE_FALSE(node.ok());
        CHECK_THAT(node.error().message, Contains("expected integer from 0 to 2"));
    }
}
