// Every writer of messages in the music module (score, event script, banks, bank state, MIDI files, loop
// metadata) with text in any script: long values are cut on a character boundary, bytes that are not
// UTF-8 are shown as \xNN, and no error path throws (the event script used to terminate the process with
// nlohmann's type_error.316 when a cut split an "é").
#include "MusicTestScene.h"
#include "TestSupport.h"
#include "banks/BankTestUtil.h"

#include "segue/core/Engine.h"
#include "segue/core/MessageText.h"
#include "segue/music/banks/BankScene.h"
#include "segue/music/loops/LoopMetadata.h"
#include "segue/music/midi/MidiFile.h"

#include <string>

using namespace segue;
using namespace segue::music;
using namespace segue::music::test;

namespace {

const std::string kE = "\xC3\xA9"; // é

std::string repeated(const std::string& s, int n) {
    std::string out;
    for (int i = 0; i < n; ++i)
        out += s;
    return out;
}

// "musique " and 40 é: 48 characters, 88 bytes. A byte cut at 57 used to fall inside an é.
const std::string kLong = "musique " + repeated(kE, 40);
// What messages show of it: cut to 60 characters ("musique " + 49 é + "...") when longer; it is not.
const std::string kLongQuoted = "\"" + kLong + "\"";
// 70 characters: shown as its first 57 and "...".
const std::string kLonger = "musique " + repeated(kE, 62);
const std::string kLongerQuoted = "\"musique " + repeated(kE, 49) + "...\"";

const char* kSounds = R"({"id": "sa", "file": "a.wav"})";

} // namespace

TEST_CASE("messages: the event script cuts a long accented value on a character boundary",
          "[music][messages]") {
    const auto score = scoreFrom(kSounds, R"({"cues": [{"id": "a", "sound": "sa", "tempo_bpm": 120,
        "length_bars": 1, "categories": ["x"]}], "initial": {"category": "x"}})",
                                 48000);
    for (const auto& [value, shown] : {std::pair{kLong, kLongQuoted}, std::pair{kLonger, kLongerQuoted}}) {
        const std::string script = R"({"segue_music_script": 1, "events": [{"time_s": ")" + value + "\"}]}";
        auto actions = parseEventScript(script, "scripts/événements.json", *score, 48000);
        REQUIRE_FALSE(actions.ok());
        CHECK(actions.error().code == ErrorCode::SceneSchema);
        CHECK(actions.error().message ==
              "scripts/événements.json: /events/0/time_s: expected number from 0 to "
              "1e+07 (seconds), found string " +
                  shown);
    }
    SECTION("bytes that are not UTF-8 are a syntax error, shown escaped") {
        auto actions =
            parseEventScript("{\"segue_music_script\": 1, \"events\": [{\"time_s\": \"caf\xE9\"}]}",
                             "scripts/caf\xE9.json", *score, 48000);
        REQUIRE_FALSE(actions.ok());
        CHECK(actions.error().code == ErrorCode::SceneSyntax);
        CHECK(isValidUtf8(actions.error().message));
        CHECK(actions.error().message.rfind("scripts/caf\\xE9.json: malformed JSON: ", 0) == 0);
        CHECK(actions.error().message.find("caf\\xE9") != std::string::npos); // nlohmann's "last read: '...'"
    }
}

TEST_CASE("messages: the score cuts a long accented value on a character boundary", "[music][messages]") {
    registerSceneExtensions();
    const std::string text =
        R"({"segue_scene": 1, "sounds": [{"id": "sa", "file": "a.wav"}], "music": {"cues": [
        {"id": "a", "sound": "sa", "tempo_bpm": ")" +
        kLonger + R"(", "length_bars": 1, "categories": ["x"]}]}})";
    auto scene = parseScene(text, "musique/partition.json");
    std::string message;
    if (!scene) {
        message = scene.error().message;
    } else {
        auto score = parseScore(*scene);
        REQUIRE_FALSE(score.ok());
        message = score.error().message;
    }
    CHECK(message == "musique/partition.json: /music/cues/0/tempo_bpm: expected number from 1 to 1000 (bpm), "
                     "found string " +
                         kLongerQuoted);
}

TEST_CASE("messages: the banks section cuts a long accented value on a character boundary",
          "[music][messages][banks]") {
    registerBankSceneExtension();
    const std::string dir = segue::test::makeTempDir("banques é 硬貨");
    segue::test::writeWav(dir + "/pièce 1.wav", std::vector<float>(480, 0.25f), 1, 48000);
    const std::string path = dir + "/machine à sous.json";
    segue::test::writeBytes(
        path, R"({"segue_scene": 1, "sounds": [{"id": "pièce", "file": "pièce 1.wav"}], "banks": {"banks": [
        {"id": "硬貨", "variations": ["pièce"], "selection": ")" +
                  kLonger + R"("}]}})");
    // Refused when the scene is read (the banks section's check: loading is all or nothing).
    auto scene = loadSceneFile(path);
    REQUIRE_FALSE(scene.ok());
    CHECK(scene.error().message == path +
                                       ": /banks/banks/0/selection: expected one of "
                                       "sequence|random|shuffle, found string " +
                                       kLongerQuoted);
}

TEST_CASE("messages: a bank state file with bytes that are not UTF-8 is refused with a printable message",
          "[music][messages][banks]") {
    NullBankOutput output;
    auto player = makePlayer(makeSet({oneShotBank("coin", 4, 16)}, 5), output);
    const std::string before = player->saveStateText();
    auto restored = player->restoreStateText("{\"segue_bank_state\": 1, \"banks\": [{\"id\": \"\xFF\xFE\"}]}",
                                             "sauvegardes/\xE9tat.json");
    REQUIRE_FALSE(restored.ok());
    CHECK(isValidUtf8(restored.error().message));
    CHECK(restored.error().message.rfind("sauvegardes/\\xE9tat.json: malformed JSON: ", 0) == 0);
    CHECK(player->saveStateText() == before);
    // A state whose emitter name is not UTF-8 (a game's own bytes) saves without throwing.
    player->trigger("coin", "\xE9metteur");
    const std::string saved = player->saveStateText();
    CHECK(isValidUtf8(saved));
}

TEST_CASE("messages: MIDI files and loop metadata name a file in any script", "[music][messages]") {
    const std::string name = "キュー/" + kE + "\xFF.mid";
    const uint8_t garbage[] = {'M', 'T', 'h', 'x', 0, 0, 0, 6};
    auto midi = midi::parseMidiFile(garbage, sizeof garbage, name);
    REQUIRE_FALSE(midi.ok());
    CHECK(midi.error().message.rfind("キュー/" + kE + "\\xFF.mid: byte 0: ", 0) == 0);
    CHECK(isValidUtf8(midi.error().message));

    const std::string dir = segue::test::makeTempDir("boucles é");
    auto loop = readLoopMetadata(dir + "/ループ \xE9.wav");
    REQUIRE_FALSE(loop.ok());
    CHECK(loop.error().message == dir + "/ループ \\xE9.wav: no such file");
}
