#include "TestSupport.h"
#include "segue/core/Scene.h"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

using namespace segue;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

namespace {

const std::string kFile = "scenes/bad.json";

// Parses `text` and checks the code and that the message starts with "<file>: <pointer>: ".
std::string expectError(const std::string& text, ErrorCode code, const std::string& pointer) {
    auto parsed = parseScene(text, kFile);
    REQUIRE_FALSE(parsed.ok());
    INFO(parsed.error().message);
    CHECK(parsed.error().code == code);
    CHECK_THAT(parsed.error().message, StartsWith(kFile + ": " + pointer + ": "));
    return parsed.error().message;
}

std::string withEvents(const std::string& events) {
    return R"({"segue_scene": 1, "sounds": [{"id": "kick", "file": "kick.wav"}],
              "buses": [{"id": "fx", "inserts": [{"type": "filter"}]}], "events": )" +
           events + "}";
}

} // namespace

TEST_CASE("scene errors: malformed JSON reports line and column", "[scene]") {
    SECTION("a stray comma") {
        auto parsed = parseScene(
            "{\n  \"segue_scene\": 1,\n  \"sounds\": [\n    {\"id\": \"a\",, \"file\": \"a.wav\"}\n]}",
            kFile);
        REQUIRE_FALSE(parsed.ok());
        CHECK(parsed.error().code == ErrorCode::SceneSyntax);
        CHECK_THAT(parsed.error().message, StartsWith(kFile + ":4:16: malformed JSON: "));
    }
    SECTION("a missing closing brace at the end") {
        auto parsed = parseScene("{\"segue_scene\": 1,\n \"seed\": 3\n", kFile);
        REQUIRE_FALSE(parsed.ok());
        CHECK(parsed.error().code == ErrorCode::SceneSyntax);
        CHECK_THAT(parsed.error().message, StartsWith(kFile + ":3:1: malformed JSON: "));
    }
    SECTION("empty text") {
        auto parsed = parseScene("", kFile);
        REQUIRE_FALSE(parsed.ok());
        CHECK(parsed.error().code == ErrorCode::SceneSyntax);
        CHECK_THAT(parsed.error().message, StartsWith(kFile + ":1:1: "));
    }
}

TEST_CASE("scene errors: version", "[scene]") {
    CHECK(expectError(R"({"segue_scene": 2, "whatever": 1})", ErrorCode::SceneSchema, "/segue_scene") ==
          kFile + ": /segue_scene: expected scene format version 1 (the only one this Segue reads), found "
                  "version 2");
    expectError(R"({"segue_scene": "1"})", ErrorCode::SceneSchema, "/segue_scene");
    expectError(R"({"segue_scene": 1.0})", ErrorCode::SceneSchema, "/segue_scene");
    CHECK_THAT(expectError(R"({"sample_rate": 48000})", ErrorCode::SceneSchema, "/segue_scene"),
               Contains("found nothing"));
    CHECK(expectError("[1, 2]", ErrorCode::SceneSchema, "(root)") ==
          kFile + ": (root): expected a scene (object), found array of 2");
}

TEST_CASE("scene errors: wrong types and ranges name the pointer, the expectation and the value", "[scene]") {
    CHECK(expectError(withEvents(R"([{"time_s": 0, "play": "kick", "gain_db": "loud"}])"),
                      ErrorCode::SceneSchema, "/events/0/gain_db") ==
          kFile + ": /events/0/gain_db: expected number from -144 to 24 (dB), found string \"loud\"");
    CHECK(expectError(R"({"segue_scene": 1, "sample_rate": 4000})", ErrorCode::SceneSchema, "/sample_rate") ==
          kFile + ": /sample_rate: expected integer from 8000 to 192000, found integer 4000");
    CHECK(
        expectError(R"({"segue_scene": 1, "channels": 3})", ErrorCode::SceneSchema, "/channels") ==
        kFile +
            ": /channels: expected 1 or 2 without a \"layout\" (3 channels need one: \"quad\" 4, \"5.1\" 6, "
            "\"7.1\" 8), found integer 3");
    CHECK(expectError(R"({"segue_scene": 1, "channels": 9})", ErrorCode::SceneSchema, "/channels") ==
          kFile + ": /channels: expected integer from 1 to 8, found integer 9");
    CHECK(
        expectError(R"({"segue_scene": 1, "channels": 2, "layout": "5.1"})", ErrorCode::SceneSchema,
                    "/channels") ==
        kFile +
            ": /channels: expected 6 (the channels of /layout \"5.1\"), or no \"channels\", found integer 2");
    CHECK(expectError(R"({"segue_scene": 1, "layout": "5.2"})", ErrorCode::SceneSchema, "/layout") ==
          kFile + ": /layout: expected one of mono|stereo|quad|5.1|7.1|binaural, found string \"5.2\"");
    expectError(R"({"segue_scene": 1, "layout": 6})", ErrorCode::SceneSchema, "/layout");
    expectError(R"({"segue_scene": 1, "duration_s": 0})", ErrorCode::SceneSchema, "/duration_s");
    CHECK(expectError(R"({"segue_scene": 1, "seed": -1})", ErrorCode::SceneSchema, "/seed") ==
          kFile + ": /seed: expected unsigned integer, found integer -1");
    CHECK(expectError(R"({"segue_scene": 1, "interpolation": "cubik"})", ErrorCode::SceneSchema,
                      "/interpolation") ==
          kFile + ": /interpolation: expected one of linear|cubic|sinc, found string \"cubik\"");
    expectError(R"({"segue_scene": 1, "sounds": {"id": "a"}})", ErrorCode::SceneSchema, "/sounds");
    expectError(R"({"segue_scene": 1, "buses": [{"id": "b", "muted": "yes"}]})", ErrorCode::SceneSchema,
                "/buses/0/muted");
    expectError(withEvents(R"([{"time_s": 0, "play": "kick", "pan": 1.5}])"), ErrorCode::SceneSchema,
                "/events/0/pan");
    expectError(withEvents(R"([{"time_s": 0, "play": "kick", "loop_start": 10, "loop_end": 10}])"),
                ErrorCode::SceneSchema, "/events/0/loop_end");
    expectError(withEvents(R"([{"time_s": 0, "play": "kick", "fade_in": {"seconds": 1, "frames": 4}}])"),
                ErrorCode::SceneSchema, "/events/0/fade_in/frames");
    expectError(withEvents(R"([{"time_s": 0, "play": "kick", "fade_in": {"seconds": 1, "curve": "log"}}])"),
                ErrorCode::SceneSchema, "/events/0/fade_in/curve");
    expectError(withEvents(R"([{"time_s": 0, "set": "bus_mute", "bus": "fx", "value": 1}])"),
                ErrorCode::SceneSchema, "/events/0/value");
    expectError(withEvents(R"([{"time_s": 0, "set": "volume", "bus": "fx", "value": 1}])"),
                ErrorCode::SceneSchema, "/events/0/set");
}

TEST_CASE("scene errors: unknown keys are reported with the valid ones", "[scene]") {
    const std::string message = expectError(
        withEvents(R"([{"time_s": 0, "play": "kick"}, {"time_s": 1, "play": "kick", "gian_db": -6}])"),
        ErrorCode::SceneSchema, "/events/1/gian_db");
    CHECK_THAT(message,
               Contains("unknown key 'gian_db'; expected one of time_s, frame, play, bus, voice, gain_db"));
    CHECK_THAT(message, Contains("(did you mean 'gain_db'?)"));
    expectError(R"({"segue_scene": 1, "sampel_rate": 44100})", ErrorCode::SceneSchema, "/sampel_rate");
    expectError(R"({"segue_scene": 1, "buses": [{"id": "b", "sends": [{"to": "master", "level": 1}]}]})",
                ErrorCode::SceneSchema, "/buses/0/sends/0/level");
    expectError(
        R"({"segue_scene": 1, "buses": [{"id": "b", "inserts": [{"type": "delay", "params": {"time": 1}}]}]})",
        ErrorCode::SceneSchema, "/buses/0/inserts/0/params/time");
    // A key with a slash is escaped in the pointer (RFC 6901).
    expectError(R"({"segue_scene": 1, "a/b~c": 1})", ErrorCode::SceneSchema, "/a~1b~0c");
    // An event with no action: the typo is reported first.
    CHECK_THAT(expectError(withEvents(R"([{"time_s": 0, "plya": "kick"}])"), ErrorCode::SceneSchema,
                           "/events/0/plya"),
               Contains("did you mean 'play'?"));
    expectError(withEvents(R"([{"time_s": 0}])"), ErrorCode::SceneSchema, "/events/0");
    expectError(withEvents(R"([{"time_s": 0, "play": "kick", "stop": "x"}])"), ErrorCode::SceneSchema,
                "/events/0");
    // Keys of another event kind are unknown here.
    expectError(withEvents(R"([{"time_s": 0, "play": "kick", "fade_out": {"frames": 1}}])"),
                ErrorCode::SceneSchema, "/events/0/fade_out");
}

TEST_CASE("scene errors: a key given twice", "[scene]") {
    CHECK(expectError(
              R"({"segue_scene": 1, "buses": [{"id": "a"}, {"id": "b", "gain_db": -3, "gain_db": -6}]})",
              ErrorCode::SceneSchema, "/buses/1/gain_db") ==
          kFile + ": /buses/1/gain_db: expected each key once, found key 'gain_db' again");
}

TEST_CASE("scene errors: missing required keys", "[scene]") {
    CHECK(expectError(R"({"segue_scene": 1, "sounds": [{"id": "a"}]})", ErrorCode::SceneSchema,
                      "/sounds/0/file") ==
          kFile + ": /sounds/0/file: expected a path to an audio file (required key 'file'), found nothing");
    expectError(R"({"segue_scene": 1, "buses": [{"parent": "master"}]})", ErrorCode::SceneSchema,
                "/buses/0/id");
    expectError(R"({"segue_scene": 1, "buses": [{"id": "x", "inserts": [{"params": {}}]}]})",
                ErrorCode::SceneSchema, "/buses/0/inserts/0/type");
    CHECK_THAT(expectError(withEvents(R"([{"play": "kick"}])"), ErrorCode::SceneSchema, "/events/0/time_s"),
               Contains("found neither"));
    expectError(withEvents(R"([{"time_s": 1, "frame": 48000, "play": "kick"}])"), ErrorCode::SceneSchema,
                "/events/0/frame");
    expectError(withEvents(R"([{"time_s": 1, "set": "bus_gain_db", "bus": "fx"}])"), ErrorCode::SceneSchema,
                "/events/0/value");
    expectError(withEvents(R"([{"time_s": 1, "play": "kick", "fade_in": {"curve": "linear"}}])"),
                ErrorCode::SceneSchema, "/events/0/fade_in/seconds");
}

TEST_CASE("scene errors: negative times and frames", "[scene]") {
    CHECK(expectError(withEvents(R"([{"time_s": -1, "play": "kick"}])"), ErrorCode::SceneSchema,
                      "/events/0/time_s") ==
          kFile + ": /events/0/time_s: expected number >= 0 (seconds), found integer -1");
    CHECK(expectError(withEvents(R"([{"time_s": -0.5, "play": "kick"}])"), ErrorCode::SceneSchema,
                      "/events/0/time_s") ==
          kFile + ": /events/0/time_s: expected number >= 0 (seconds), found number -0.5");
    CHECK(expectError(withEvents(R"([{"frame": -3, "play": "kick"}])"), ErrorCode::SceneSchema,
                      "/events/0/frame") ==
          kFile + ": /events/0/frame: expected integer from 0 to 9007199254740992, found integer -3");
    expectError(withEvents(R"([{"frame": 2.5, "play": "kick"}])"), ErrorCode::SceneSchema, "/events/0/frame");
    expectError(
        withEvents(
            R"([{"time_s": 0, "play": "kick", "voice": "v"}, {"time_s": 1, "set": "gain_db", "voice": "v", "value": 0, "ramp_s": -1}])"),
        ErrorCode::SceneSchema, "/events/1/ramp_s");
}

TEST_CASE("scene errors: references to unknown sounds, buses and voices", "[scene]") {
    CHECK(expectError(withEvents(R"([{"time_s": 0, "play": "kik"}])"), ErrorCode::SceneSchema,
                      "/events/0/play") == kFile + ": /events/0/play: expected the id of a sound in /sounds, "
                                                   "found string \"kik\" (did you mean 'kick'?)");
    expectError(withEvents(R"([{"time_s": 0, "play": "kick", "bus": "fxx"}])"), ErrorCode::SceneSchema,
                "/events/0/bus");
    expectError(R"({"segue_scene": 1, "buses": [{"id": "a", "parent": "nowhere"}]})", ErrorCode::SceneSchema,
                "/buses/0/parent");
    expectError(R"({"segue_scene": 1, "buses": [{"id": "a", "sends": [{"to": "nowhere"}]}]})",
                ErrorCode::SceneSchema, "/buses/0/sends/0/to");
    expectError(R"({"segue_scene": 1, "buses": [{"id": "a", "sends": [{"to": "a"}]}]})",
                ErrorCode::SceneSchema, "/buses/0/sends/0/to");
    SECTION("a voice used before the play that names it") {
        const std::string message = expectError(
            withEvents(R"([{"time_s": 1, "stop": "k"}, {"time_s": 2, "play": "kick", "voice": "k"}])"),
            ErrorCode::SceneSchema, "/events/0/stop");
        CHECK_THAT(message, Contains("its play at /events/1 comes later, at frame 96000"));
    }
    SECTION("same frame: file order decides") {
        expectError(
            withEvents(
                R"([{"frame": 5, "set": "pan", "voice": "k", "value": 0}, {"frame": 5, "play": "kick", "voice": "k"}])"),
            ErrorCode::SceneSchema, "/events/0/voice");
        CHECK(
            parseScene(
                withEvents(
                    R"([{"frame": 5, "play": "kick", "voice": "k"}, {"frame": 5, "set": "pan", "voice": "k", "value": 0}])"),
                kFile)
                .ok());
    }
    SECTION("a voice no play names") {
        CHECK_THAT(
            expectError(withEvents(R"([{"time_s": 1, "set": "gain_db", "voice": "ghost", "value": 0}])"),
                        ErrorCode::SceneSchema, "/events/0/voice"),
            Contains("no play names this voice"));
    }
    SECTION("parameters of inserts") {
        expectError(
            withEvents(
                R"([{"time_s": 0, "set": "param", "bus": "fx", "insert": 1, "param": "q", "value": 1}])"),
            ErrorCode::SceneSchema, "/events/0/insert");
        CHECK_THAT(
            expectError(
                withEvents(
                    R"([{"time_s": 0, "set": "param", "bus": "fx", "insert": 0, "param": "cutof", "value": 1}])"),
                ErrorCode::SceneSchema, "/events/0/param"),
            Contains("expected one of mode, cutoff_hz, q"));
        CHECK_THAT(
            expectError(
                withEvents(
                    R"([{"time_s": 0, "set": "param", "bus": "fx", "insert": 0, "param": "q", "value": 50}])"),
                ErrorCode::SceneSchema, "/events/0/value"),
            Contains("expected number from 0.5 to 20"));
        expectError(
            withEvents(
                R"([{"time_s": 0, "set": "param", "bus": "master", "insert": 0, "param": "q", "value": 1}])"),
            ErrorCode::SceneSchema, "/events/0/insert");
    }
}

TEST_CASE("scene errors: duplicate ids and the reserved master id", "[scene]") {
    CHECK(expectError(
              R"({"segue_scene": 1, "sounds": [{"id": "a", "file": "a.wav"}, {"id": "a", "file": "b.wav"}]})",
              ErrorCode::SceneSchema, "/sounds/1/id") ==
          kFile +
              ": /sounds/1/id: expected a unique sound id, found string \"a\" again (first at /sounds/0/id)");
    expectError(R"({"segue_scene": 1, "buses": [{"id": "a"}, {"id": "b"}, {"id": "a"}]})",
                ErrorCode::SceneSchema, "/buses/2/id");
    expectError(R"({"segue_scene": 1, "buses": [{"id": "master"}]})", ErrorCode::SceneSchema, "/buses/0/id");
    expectError(
        R"({"segue_scene": 1, "buses": [{"id": "a", "sends": [{"to": "master"}, {"to": "master"}]}]})",
        ErrorCode::SceneSchema, "/buses/0/sends/1/to");
}

TEST_CASE("scene errors: routing cycles", "[scene]") {
    SECTION("parents") {
        CHECK(
            expectError(
                R"({"segue_scene": 1, "buses": [{"id": "x"}, {"id": "a", "parent": "b"}, {"id": "b", "parent": "c"}, {"id": "c", "parent": "a"}]})",
                ErrorCode::SceneSchema,
                "/buses/1/parent") == kFile + ": /buses/1/parent: expected a parent that does not lead back "
                                              "to 'a', found the cycle a -> b -> c -> a");
    }
    SECTION("a bus as its own parent") {
        expectError(R"({"segue_scene": 1, "buses": [{"id": "a", "parent": "a"}]})", ErrorCode::SceneSchema,
                    "/buses/0/parent");
    }
    SECTION("through a send") {
        CHECK(
            expectError(
                R"({"segue_scene": 1, "buses": [{"id": "a", "sends": [{"to": "b"}]}, {"id": "b", "parent": "a"}]})",
                ErrorCode::SceneSchema, "/buses/1/parent") ==
            kFile + ": /buses/1/parent: expected routing without a cycle, found the cycle a -> b -> a");
    }
    SECTION("sends without a cycle are fine") {
        CHECK(
            parseScene(
                R"({"segue_scene": 1, "buses": [{"id": "a", "sends": [{"to": "b"}]}, {"id": "b", "sends": [{"to": "c"}]}, {"id": "c"}]})",
                kFile)
                .ok());
    }
}

TEST_CASE("scene errors: paths that do not name a file", "[scene]") {
    CHECK(expectError(R"({"segue_scene": 1, "sounds": [{"id": "a", "file": "sounds/"}]})",
                      ErrorCode::SceneSchema,
                      "/sounds/0/file") == kFile + ": /sounds/0/file: expected a path to an audio file, "
                                                   "relative to the scene's folder, found string "
                                                   "\"sounds/\" (a folder)");
    expectError(R"({"segue_scene": 1, "sounds": [{"id": "a", "file": "sounds/.."}]})", ErrorCode::SceneSchema,
                "/sounds/0/file");
    expectError(R"({"segue_scene": 1, "sounds": [{"id": "a", "file": "https://example.com/a.wav"}]})",
                ErrorCode::SceneSchema, "/sounds/0/file");
    expectError(R"({"segue_scene": 1, "sounds": [{"id": "a", "file": ""}]})", ErrorCode::SceneSchema,
                "/sounds/0/file");
    expectError(R"({"segue_scene": 1, "sounds": [{"id": "a", "file": 3}]})", ErrorCode::SceneSchema,
                "/sounds/0/file");
}

TEST_CASE("scene errors: inserts are checked at parse time", "[scene]") {
    CHECK_THAT(expectError(R"({"segue_scene": 1, "master": {"inserts": [{"type": "reverb"}]}})",
                           ErrorCode::SceneSchema, "/master/inserts/0/type"),
               Contains("expected one of gain, filter, delay"));
    CHECK(
        expectError(
            R"({"segue_scene": 1, "buses": [{"id": "a", "inserts": [{"type": "filter", "params": {"cutoff_hz": 10}}]}]})",
            ErrorCode::SceneSchema, "/buses/0/inserts/0/params/cutoff_hz") ==
        kFile +
            ": /buses/0/inserts/0/params/cutoff_hz: expected number from 20 to 20000 (Hz) for 'cutoff_hz' of "
            "'filter', found number 10");
    expectError(
        R"({"segue_scene": 1, "buses": [{"id": "a", "inserts": [{"type": "filter", "params": {"mode": "lowpass"}}]}]})",
        ErrorCode::SceneSchema, "/buses/0/inserts/0/params/mode");
}

TEST_CASE("scene errors: sample-rate override out of range", "[scene]") {
    auto parsed = parseScene(R"({"segue_scene": 1})", kFile, 1000);
    REQUIRE_FALSE(parsed.ok());
    CHECK(parsed.error().code == ErrorCode::InvalidArgument);
    CHECK_THAT(parsed.error().message, StartsWith(kFile + ": "));
}

TEST_CASE("scene files: loading from disk", "[scene]") {
    const std::string dir = test::makeTempDir("scene-load");
    SECTION("a file that does not exist") {
        auto loaded = loadSceneFile(dir + "/missing.json");
        REQUIRE_FALSE(loaded.ok());
        CHECK(loaded.error().code == ErrorCode::FileNotFound);
        CHECK_THAT(loaded.error().message, Contains(dir + "/missing.json"));
    }
    SECTION("a folder") {
        auto loaded = loadSceneFile(dir);
        REQUIRE_FALSE(loaded.ok());
        CHECK(loaded.error().code == ErrorCode::FileUnreadable);
    }
    SECTION("a real file: paths resolve against its folder, errors name it") {
        std::filesystem::create_directories(dir + "/scenes");
        std::ofstream(dir + "/scenes/ok.json")
            << R"({"segue_scene": 1, "sounds": [{"id": "a", "file": "../audio/a.wav"}]})";
        auto loaded = loadSceneFile(dir + "/scenes/ok.json");
        REQUIRE(loaded.ok());
        CHECK(loaded->path == dir + "/scenes/ok.json");
        CHECK(loaded->sounds[0].path == dir + "/audio/a.wav");
        std::ofstream(dir + "/scenes/bad.json") << "{\"segue_scene\": 1,\n\"seed\": tru}";
        auto bad = loadSceneFile(dir + "/scenes/bad.json");
        REQUIRE_FALSE(bad.ok());
        CHECK(bad.error().code == ErrorCode::SceneSyntax);
        CHECK_THAT(bad.error().message, StartsWith(dir + "/scenes/bad.json:2:"));
    }
}

TEST_CASE("scene errors: values and names in any script are shown whole or cut on a character boundary",
          "[scene][messages]") {
    const std::string e = "\xC3\xA9"; // é
    std::string accents;
    for (int i = 0; i < 40; ++i)
        accents += e;
    SECTION("a long accented value (a byte cut at 57 used to split an é and end in type_error.316)") {
        const std::string text =
            R"({"segue_scene": 1, "sounds": [{"id": "kick", "file": "kick.wav", "stream": "musique-)" +
            accents + "\"}]}";
        CHECK(expectError(text, ErrorCode::SceneSchema, "/sounds/0/stream") ==
              kFile + ": /sounds/0/stream: expected one of auto|memory|stream, found string \"musique-" +
                  accents + "\"");
        const std::string longer =
            R"({"segue_scene": 1, "sounds": [{"id": "kick", "file": "kick.wav", "stream": "musique-)" +
            accents + accents + "\"}]}";
        CHECK(expectError(longer, ErrorCode::SceneSchema, "/sounds/0/stream") ==
              kFile + ": /sounds/0/stream: expected one of auto|memory|stream, found string \"musique-" +
                  (accents + accents).substr(0, 49 * 2) + "...\"");
    }
    SECTION("ids in CJK, Hebrew and emoji, with a did-you-mean") {
        const std::string text = R"({"segue_scene": 1, "sounds": [{"id": "鼓", "file": "鼓.wav"}],
            "buses": [{"id": "שלום"}, {"id": "🎵-musique", "parent": "שלוס"}]})";
        CHECK(expectError(text, ErrorCode::SceneSchema, "/buses/1/parent") ==
              kFile + ": /buses/1/parent: expected the id of a bus in /buses or \"master\", found string "
                      "\"שלוס\" (did you mean 'שלום'?)");
        // One character apart, three bytes apart: the suggestion counts characters.
        const std::string cjk =
            R"({"segue_scene": 1, "buses": [{"id": "歌手"}, {"id": "x", "parent": "鼓手"}]})";
        CHECK(expectError(cjk, ErrorCode::SceneSchema, "/buses/1/parent") ==
              kFile + ": /buses/1/parent: expected the id of a bus in /buses or \"master\", found string "
                      "\"鼓手\" (did you mean '歌手'?)");
    }
    SECTION("bytes that are not UTF-8 in the file and its name are shown as \\xNN") {
        auto parsed =
            parseScene("{\"segue_scene\": 1, \"sounds\": [{\"id\": \"caf\xE9\"}]}", "sc\xE8nes/a.json");
        REQUIRE_FALSE(parsed.ok());
        CHECK(parsed.error().code == ErrorCode::SceneSyntax);
        CHECK_THAT(parsed.error().message, StartsWith("sc\\xE8nes/a.json:1:43: malformed JSON: "));
        CHECK_THAT(parsed.error().message, Contains("caf\\xE9"));
    }
}
