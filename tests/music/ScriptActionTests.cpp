// Script actions and overrides: bar:beat actions fire by position whatever their order in the file, a
// `pick` override enters the container's history, and the repetition report repeats bar:beat actions.
#include "MusicTestScene.h"
#include "TestSupport.h"

#include "segue/music/RepetitionReport.h"

#include <algorithm>

using namespace segue;
using namespace segue::music;
using namespace segue::music::test;

namespace {

// Three one-bar cues at 120 bpm, 4/4 (2 s = 96000 frames at 48 kHz), one category each.
const char* kSounds =
    R"({"id": "sa", "file": "a.wav"}, {"id": "sb", "file": "b.wav"}, {"id": "sc", "file": "c.wav"})";
std::string musicWith(const std::string& script) {
    return R"({"cues": [
      {"id": "a", "sound": "sa", "tempo_bpm": 120, "length_bars": 1, "loops": 0, "categories": ["x"], "tail_beats": 0},
      {"id": "b", "sound": "sb", "tempo_bpm": 120, "length_bars": 1, "loops": 0, "categories": ["y"], "tail_beats": 0},
      {"id": "c", "sound": "sc", "tempo_bpm": 120, "length_bars": 1, "loops": 0, "categories": ["z"], "tail_beats": 0}],
      "transitions": [{"from": "*", "to": "*", "exit": "next_bar"}],
      "initial": {"category": "x"}, "script": )" +
           script + "}";
}

// Frames at which each cue started, in order.
std::vector<std::pair<std::string, int64_t>> cueStarts(SimulatedMusic& sim, int64_t until) {
    sim.engine->advance(until);
    std::vector<std::pair<std::string, int64_t>> out;
    for (const MusicEvent& e : sim.engine->takeEvents())
        if (e.type == MusicEventType::CueStart) out.emplace_back(e.cue, e.frame);
    return out;
}

} // namespace

TEST_CASE("script: bar:beat actions fire by position, not in file order", "[music][script]") {
    // Written late-first: "5:1" before "3:1". Bar k (1-based) starts at frame (k - 1) x 96000.
    const auto score = scoreFrom(
        kSounds, musicWith(R"([{"at": "5:1", "category": "z"}, {"at": "3:1", "category": "y"}])"), 48000);
    auto sim = simulate(score, {"sa", "sb", "sc"}, 96000);
    const auto starts = cueStarts(*sim, 96000 * 8);
    std::string seen;
    for (const auto& st : starts)
        seen += st.first + "@" + std::to_string(st.second) + " ";
    INFO("cue starts: " << seen);
    // a from bar 1; a request on a bar line moves on that bar line: y from bar 3, z from bar 5.
    std::vector<std::pair<std::string, int64_t>> firstOf;
    for (const auto& s : starts)
        if (firstOf.empty() || firstOf.back().first != s.first) firstOf.push_back(s);
    REQUIRE(firstOf.size() == 3);
    CHECK(firstOf[0] == std::pair<std::string, int64_t>{"a", 0});
    CHECK(firstOf[1] == std::pair<std::string, int64_t>{"b", 96000 * 2});
    CHECK(firstOf[2] == std::pair<std::string, int64_t>{"c", 96000 * 4});
    CHECK(sim->engine->musicBars() == 8);
}

TEST_CASE("script: actions due on the same beat run in file order", "[music][script]") {
    // Both at bar 2: y then z; the last request wins, so z is what plays from bar 2's downbeat.
    const auto score = scoreFrom(
        kSounds, musicWith(R"([{"at": "2:1", "category": "y"}, {"at": "2:1", "category": "z"}])"), 48000);
    auto sim = simulate(score, {"sa", "sb", "sc"}, 96000);
    const auto starts = cueStarts(*sim, 96000 * 4);
    std::string seen;
    for (const auto& st : starts)
        seen += st.first + "@" + std::to_string(st.second) + " ";
    INFO("cue starts: " << seen);
    REQUIRE(starts.size() >= 3);
    CHECK(starts[1] == std::pair<std::string, int64_t>{"a", 96000});
    CHECK(starts[2] == std::pair<std::string, int64_t>{"c", 96000});
}

TEST_CASE("a pick override enters the container's history: avoid-last holds across it", "[music][script]") {
    // Two cues in a random container that avoids the last pick; the override plays b, so the next
    // pick cannot be b again: the picks alternate a, b, a, b ... through the override.
    const auto score = scoreFrom(R"({"id": "sa", "file": "a.wav"}, {"id": "sb", "file": "b.wav"})",
                                 R"({"cues": [
      {"id": "a", "sound": "sa", "tempo_bpm": 120, "length_bars": 1, "tail_beats": 0},
      {"id": "b", "sound": "sb", "tempo_bpm": 120, "length_bars": 1, "tail_beats": 0}],
      "containers": [{"id": "main", "mode": "random", "avoid_last": 1, "loop_count": 0, "items": ["a", "b"]}],
      "categories": {"x": "main"}, "initial": {"category": "x"}})",
                                 48000);
    for (uint64_t seed = 1; seed <= 20; ++seed) {
        INFO("seed " << seed);
        auto sim = simulate(score, {"sa", "sb"}, 96000, seed);
        sim->engine->advance(96000 / 2); // the first cue (a or b) plays
        const std::string first = sim->engine->currentCue();
        const std::string other = first == "a" ? "b" : "a";
        sim->engine->overrideNextPick(first); // plays `first` again at the next bar
        const auto starts = cueStarts(*sim, 96000 * 6);
        std::vector<std::string> order{first};
        for (const auto& s : starts)
            if (s.second > 0) order.push_back(s.first);
        REQUIRE(order.size() >= 4);
        CHECK(order[1] == first); // the override
        // The container heard it: with avoid_last 1 its next pick is the other cue, then alternation.
        CHECK(order[2] == other);
        CHECK(order[3] == first);
    }
}

TEST_CASE("the repetition report repeats bar:beat actions in every pass", "[music][script]") {
    // A 16-second script (8 bars): y from bar 3 and z from bar 5 (bar:beat), x again at 14 s.
    const std::string dir = segue::test::makeTempDir("script-report");
    for (const char* name : {"a", "b", "c"})
        segue::test::writeWav(dir + "/" + name + ".wav", std::vector<float>(96000, 0.0f), 1, 48000);
    std::string music = musicWith(R"([{"at": "3:1", "category": "y"}, {"at": "5:1", "category": "z"},
                                    {"time_s": 14, "category": "x"}])");
    music.insert(music.rfind('}'), R"(, "script_duration_s": 16)");
    const std::string text = std::string(R"({"segue_scene": 1, "sample_rate": 48000, "sounds": [)") +
                             kSounds + R"(], "music": )" + music + "}";
    registerSceneExtensions();
    auto scene = parseScene(text, dir + "/scene.json");
    REQUIRE(scene);
    // Three passes of 16 s: x -> y -> z -> x in each (the first starts in x without a transition).
    auto report = simulateRepetition(*scene, ReportOptions{.hours = 48.0 / 3600.0});
    if (!report) FAIL(report.error().describe());
    CHECK(report->transitions == 9);
}
