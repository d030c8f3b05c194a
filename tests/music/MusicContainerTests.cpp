// Containers inside the music engine: avoid-last-N gives a minimum gap of exactly N+1 over 100,000 picks,
// across bag refills and with weights, for a shuffle and a weighted random container playing cue after
// cue (the engine's own picks, recorded).
#include "MusicTestScene.h"

using namespace segue;
using namespace segue::music;
using namespace segue::music::test;

namespace {

int64_t minimumGap(const std::vector<int>& picks) {
    std::map<int, size_t> last;
    int64_t gap = int64_t(1) << 40;
    for (size_t i = 0; i < picks.size(); ++i) {
        const auto it = last.find(picks[i]);
        if (it != last.end()) gap = std::min(gap, int64_t(i - it->second));
        last[picks[i]] = i;
    }
    return gap;
}

} // namespace

TEST_CASE("music containers: avoid-last-N gives a minimum gap of N+1 over 100,000 picks",
          "[music][containers]") {
    struct Case {
        const char* mode;
        int avoid;
    };
    for (const Case c : {Case{"shuffle", 2}, Case{"shuffle", 4}, Case{"random", 1}, Case{"random", 3}}) {
        INFO(c.mode << ", avoid " << c.avoid);
        // Six cues of one beat at 600 bpm (4800 frames), weights 1..6 (a weighted bag holds 21 copies).
        std::string sounds, cues, items;
        for (int i = 0; i < 6; ++i) {
            const std::string n = std::to_string(i);
            sounds += std::string(i ? ", " : "") + R"({"id": "s)" + n + R"(", "file": ")" + n + R"(.wav"})";
            cues += std::string(i ? ", " : "") + R"({"id": "c)" + n + R"(", "sound": "s)" + n +
                    R"(", "tempo_bpm": 600, "length_beats": 1, "tail_beats": 0})";
            items += std::string(i ? ", " : "") + R"({"cue": "c)" + n + R"(", "weight": )" +
                     std::to_string(i + 1) + "}";
        }
        const std::string music = R"({"cues": [)" + cues + R"(], "containers": [{"id": "main", "mode": ")" +
                                  c.mode + R"(", "avoid_last": )" + std::to_string(c.avoid) +
                                  R"(, "loop_count": 0, "items": [)" + items +
                                  R"(]}], "categories": {"x": "main"}, "initial": {"category": "x"}})";
        const auto score = scoreFrom(sounds, music, 48000);
        auto sim = simulate(score, {"s0", "s1", "s2", "s3", "s4", "s5"}, 4800, 7, false, false);
        sim->engine->recordPicks(true);
        sim->engine->advance(int64_t(4800) * 100010);
        std::vector<int> picks;
        std::vector<int64_t> counts(6);
        for (const PickRecord& p : sim->engine->picks()) {
            picks.push_back(p.child);
            ++counts[size_t(p.child)];
        }
        REQUIRE(picks.size() >= 100000);
        CHECK(minimumGap(picks) == c.avoid + 1);
        for (size_t i = 1; i < picks.size(); ++i)
            REQUIRE(picks[i] != picks[i - 1]);
        for (int64_t n : counts)
            CHECK(n > 1000); // every cue is heard
        // The heaviest cue is picked most, the lightest least (the weights still count under avoidance).
        CHECK(counts[5] > counts[0]);
    }
}
