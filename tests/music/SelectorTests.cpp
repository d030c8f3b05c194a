// Selector: avoid-last-N across bag refills and under weights, weight fidelity, determinism, resets.
#include "segue/music/Selector.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <map>

using namespace segue::music;

namespace {
std::vector<SelectorItem> weighted(const std::vector<double>& weights) {
    std::vector<SelectorItem> items;
    for (size_t i = 0; i < weights.size(); ++i) items.push_back({uint32_t(i), weights[i]});
    return items;
}
// Smallest distance (in picks) between two picks of the same item.
int minimumGap(const std::vector<int>& picks) {
    std::map<int, size_t> last;
    int gap = 1 << 30;
    for (size_t i = 0; i < picks.size(); ++i) {
        const auto it = last.find(picks[i]);
        if (it != last.end()) gap = std::min(gap, int(i - it->second));
        last[picks[i]] = i;
    }
    return gap;
}
} // namespace

TEST_CASE("avoid-last-N gives a minimum gap of N+1 over 100,000 draws", "[music][selector]") {
    struct Case {
        SelectionMode mode;
        std::vector<double> weights;
        int avoid;
    };
    const Case cases[] = {
        {SelectionMode::Shuffle, {1, 1, 1, 1, 1, 1}, 4},         // across bag refills
        {SelectionMode::Shuffle, {1, 1, 1, 1, 1, 1}, 5},         // N = items - 1: a fixed cycle
        {SelectionMode::Shuffle, {1, 2, 1, 3, 1}, 2},            // weighted bag (copies)
        {SelectionMode::Shuffle, {3, 1}, 1},                     // a bag that cannot alternate on its own
        {SelectionMode::Random, {1, 2, 5, 0.5, 3, 1}, 3},        // weights
        {SelectionMode::Random, {10, 1, 1, 1}, 2},
    };
    for (const Case& c : cases) {
        SeededRandom random(42);
        Selector selector(SelectorConfig{.mode = c.mode, .avoidLastN = c.avoid}, weighted(c.weights));
        std::vector<int> picks;
        for (int i = 0; i < 100000; ++i) picks.push_back(selector.pick(random, i));
        INFO("mode " << int(c.mode) << " avoid " << c.avoid);
        CHECK(minimumGap(picks) == c.avoid + 1);
    }
}

TEST_CASE("a global history holds across selectors that share items", "[music][selector]") {
    RepetitionHistory shared;
    Selector a(SelectorConfig{.mode = SelectionMode::Shuffle, .avoidLastN = 3}, weighted({1, 1, 1, 1, 1}), &shared);
    // b shares keys 0..4 with a plus key 7.
    Selector b(SelectorConfig{.mode = SelectionMode::Random, .avoidLastN = 3},
               {{0, 1}, {1, 1}, {2, 1}, {3, 1}, {4, 1}, {7, 1}}, &shared);
    SeededRandom random(9);
    std::vector<int> keys;
    for (int i = 0; i < 100000; ++i) {
        Selector& s = (random.nextBits() & 1) ? a : b;
        keys.push_back(int(s.item(s.pick(random, i)).key));
    }
    CHECK(minimumGap(keys) >= 4);
}

TEST_CASE("weighted random without avoidance matches its weights", "[music][selector]") {
    const std::vector<double> w = {1, 2, 5, 0.5, 3, 1};
    double total = 0;
    for (double x : w) total += x;
    SeededRandom random(1);
    Selector selector(SelectorConfig{.mode = SelectionMode::Random}, weighted(w));
    std::vector<int> counts(w.size());
    const int n = 200000;
    for (int i = 0; i < n; ++i) ++counts[size_t(selector.pick(random, i))];
    double kl = 0;
    for (size_t i = 0; i < w.size(); ++i) {
        const double p = double(counts[i]) / n, q = w[i] / total;
        CHECK(p == Approx(q).margin(0.005));
        kl += p * std::log2(p / q);
    }
    CHECK(kl < 1e-4);
}

TEST_CASE("sequence, override, eligibility and the reset timeout", "[music][selector]") {
    SeededRandom random(3);
    Selector seq(SelectorConfig{.mode = SelectionMode::Sequence}, weighted({1, 1, 1}));
    CHECK(seq.pick(random, 0) == 0);
    CHECK(seq.pick(random, 1) == 1);
    seq.overrideNext(0);
    CHECK(seq.pick(random, 2) == 0);
    CHECK(seq.pick(random, 3) == 2);
    const std::vector<uint8_t> onlyOne = {0, 1, 0};
    CHECK(seq.pick(random, 4, &onlyOne) == 1);
    Selector timed(SelectorConfig{.mode = SelectionMode::Sequence, .resetTimeoutFrames = 100}, weighted({1, 1, 1}));
    CHECK(timed.pick(random, 0) == 0);
    CHECK(timed.pick(random, 50) == 1);
    CHECK(timed.pick(random, 151) == 0); // more than 100 frames later: starts afresh
}

TEST_CASE("the seeded generator is reproducible and unbiased", "[music][selector]") {
    SeededRandom a(123), b(123), c(124);
    bool differs = false;
    for (int i = 0; i < 1000; ++i) {
        const uint64_t x = a.nextBits();
        REQUIRE(x == b.nextBits());
        differs = differs || x != c.nextBits();
    }
    CHECK(differs);
    std::vector<int> counts(7);
    for (int i = 0; i < 70000; ++i) ++counts[a.below(7)];
    for (int n : counts) CHECK(n == Approx(10000).margin(400));
}
