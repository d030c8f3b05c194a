// Banks: repetition. No immediate repeat across 100,000 triggers whenever N >= 1 and a bank has two or
// more variations; the minimum gap is exactly N + 1, for weighted random and the shuffle bag, with the
// memory shared by the bank (global) or kept per emitter. Same seed and script: the same picks.
#include "BankTestUtil.h"

using namespace segue;
using namespace segue::music;
using namespace segue::music::test;

namespace {

struct SelectionCase {
    SelectionMode mode;
    std::vector<double> weights;
    int avoid;
};

BankDesc bankFor(const SelectionCase& c) {
    BankDesc bank = oneShotBank("b", int(c.weights.size()), 16);
    for (size_t i = 0; i < c.weights.size(); ++i)
        bank.variations[i].weight = c.weights[i];
    bank.selection = c.mode;
    bank.avoidLastN = c.avoid;
    return bank;
}

const SelectionCase kCases[] = {
    {SelectionMode::Random, {1, 1}, 1},               // two variations: strict alternation
    {SelectionMode::Random, {1, 2, 5, 0.5, 3, 1}, 1}, // weighted, N = 1
    {SelectionMode::Random, {1, 2, 5, 0.5, 3, 1}, 3}, // weighted, N = 3
    {SelectionMode::Random, {10, 1, 1, 1}, 2},        // one heavy variation
    {SelectionMode::Shuffle, {1, 1, 1, 1, 1}, 1},     // bag, across refills
    {SelectionMode::Shuffle, {1, 1, 1, 1, 1, 1}, 4},  // bag, N = 4
    {SelectionMode::Shuffle, {1, 3, 1, 2}, 2},        // weighted bag (copies)
    {SelectionMode::Shuffle, {3, 1}, 1},              // a bag that cannot alternate on its own
};

} // namespace

TEST_CASE("banks: no immediate repeat over 100,000 triggers, and the minimum gap is N+1 (global memory)",
          "[music][banks][selection]") {
    for (const SelectionCase& c : kCases) {
        INFO("mode " << int(c.mode) << ", " << c.weights.size() << " variations, avoid " << c.avoid);
        NullBankOutput output;
        auto player = makePlayer(makeSet({bankFor(c)}, 7), output);
        // Triggers from two emitters share the bank's memory; 100 frames apart, voices of 16 frames.
        const uint32_t a = player->emitter("reel1"), b = player->emitter("reel2");
        for (int i = 0; i < 100000; ++i)
            player->trigger(0, (i % 3) ? a : b, int64_t(i) * 100);
        player->dispatch(int64_t(100000) * 100);
        const std::vector<int> picks = pickedVariations(*player, 0);
        REQUIRE(picks.size() == 100000);
        CHECK(immediateRepeats(picks) == 0);
        CHECK(minimumGap(picks) == c.avoid + 1);
        const BankStats& stats = player->stats(0);
        CHECK(stats.plays == 100000);
        CHECK(stats.picks == 100000);
        CHECK(stats.immediateRepeats == 0);
        CHECK(stats.minGap == c.avoid + 1);
        // Every variation is heard.
        for (int64_t n : stats.playsPerVariation)
            CHECK(n > 0);
    }
}

TEST_CASE("banks: per-emitter memory gives each emitter a minimum gap of N+1", "[music][banks][selection]") {
    for (const SelectionCase& c : kCases) {
        INFO("mode " << int(c.mode) << ", " << c.weights.size() << " variations, avoid " << c.avoid);
        BankDesc bank = bankFor(c);
        bank.memory = BankMemory::PerEmitter;
        NullBankOutput output;
        auto player = makePlayer(makeSet({bank}, 11), output);
        const uint32_t emitters[3] = {player->emitter("reel1"), player->emitter("reel2"),
                                      player->emitter("reel3")};
        SeededRandom order(5);
        for (int i = 0; i < 100000; ++i)
            player->trigger(0, emitters[order.below(3)], int64_t(i) * 100);
        player->dispatch(int64_t(100000) * 100);
        int64_t total = 0;
        for (uint32_t e : emitters) {
            const std::vector<int> picks = pickedVariations(*player, 0, e);
            total += int64_t(picks.size());
            REQUIRE(picks.size() > 30000);
            CHECK(immediateRepeats(picks) == 0);
            CHECK(minimumGap(picks) == c.avoid + 1);
        }
        CHECK(total == 100000);
        CHECK(player->stats(0).immediateRepeats == 0);
        CHECK(player->stats(0).minGap == c.avoid + 1);
    }
}

TEST_CASE("banks: per-emitter memory is per emitter (the streams are independent)",
          "[music][banks][selection]") {
    // Two variations, N = 1, a sequence per emitter: two emitters triggered in turn each alternate on
    // their own, so the bank as a whole plays 0 0 1 1 0 0 ... (a global memory would give 0 1 0 1).
    BankDesc bank = oneShotBank("b", 2, 16);
    bank.selection = SelectionMode::Sequence;
    bank.memory = BankMemory::PerEmitter;
    NullBankOutput output;
    auto player = makePlayer(makeSet({bank}), output);
    const uint32_t a = player->emitter("a"), b = player->emitter("b");
    for (int i = 0; i < 8; ++i)
        player->trigger(0, (i % 2) ? b : a, i * 100);
    player->dispatch(1000);
    CHECK(pickedVariations(*player, 0) == std::vector<int>{0, 0, 1, 1, 0, 0, 1, 1});
    bank.memory = BankMemory::Global;
    auto global = makePlayer(makeSet({bank}), output);
    for (int i = 0; i < 8; ++i)
        global->trigger(0, (i % 2) ? b : a, i * 100);
    global->dispatch(1000);
    CHECK(pickedVariations(*global, 0) == std::vector<int>{0, 1, 0, 1, 0, 1, 0, 1});
}

TEST_CASE("banks: a sequence restarts after its reset timeout", "[music][banks][selection]") {
    BankDesc bank = oneShotBank("b", 3, 16);
    bank.selection = SelectionMode::Sequence;
    bank.resetTimeoutFrames = 4800;
    NullBankOutput output;
    auto player = makePlayer(makeSet({bank}), output);
    for (int64_t f : {0, 1000, 5800, 10601, 11000})
        player->trigger(0, 0, f);
    player->dispatch(20000);
    // 5800 is exactly 4800 after 1000 (not more): it continues; 10601 is 4801 after: it restarts.
    CHECK(pickedVariations(*player, 0) == std::vector<int>{0, 1, 2, 0, 1});
}

TEST_CASE("banks: the same seed and script give the same picks and per-play variation",
          "[music][banks][determinism]") {
    auto run = [](uint64_t seed) {
        BankDesc bank = oneShotBank("b", 5, 4800);
        bank.avoidLastN = 2;
        bank.pitchSemitones = {-2.0, 2.0};
        bank.gainDb = {-6.0, 0.0};
        bank.pan = {-0.5, 0.5};
        bank.offsetSeconds = {0.0, 0.01};
        bank.maxVoices = 4;
        BankDesc shuffle = oneShotBank("c", 4, 2000, 10);
        shuffle.selection = SelectionMode::Shuffle;
        NullBankOutput output;
        auto player = makePlayer(makeSet({bank, shuffle}, seed), output);
        SeededRandom script(99); // the script itself is the same for every seed
        for (int i = 0; i < 5000; ++i)
            player->trigger(int(script.below(2)), script.below(4), int64_t(i) * 531);
        player->dispatch(int64_t(5000) * 531 + 48000);
        return std::vector<BankPlay>(player->plays());
    };
    const auto a = run(1234), b = run(1234), c = run(1235);
    REQUIRE(a.size() == b.size());
    REQUIRE(a.size() > 4000);
    for (size_t i = 0; i < a.size(); ++i) {
        REQUIRE(a[i].bank == b[i].bank);
        REQUIRE(a[i].variation == b[i].variation);
        REQUIRE(a[i].startFrame == b[i].startFrame);
        REQUIRE(a[i].endFrame == b[i].endFrame);
        REQUIRE(a[i].pitchSemitones == b[i].pitchSemitones);
        REQUIRE(a[i].gainDb == b[i].gainDb);
        REQUIRE(a[i].pan == b[i].pan);
        REQUIRE(a[i].offsetFrames == b[i].offsetFrames);
    }
    // Another seed: another sequence.
    size_t differing = 0;
    for (size_t i = 0; i < std::min(a.size(), c.size()); ++i)
        differing += a[i].variation != c[i].variation ? 1 : 0;
    CHECK(differing > a.size() / 4);
    // Per-play variation stays inside its ranges.
    for (const auto& p : a) {
        if (p.bank != 0) continue;
        REQUIRE(p.pitchSemitones >= -2.0);
        REQUIRE(p.pitchSemitones <= 2.0);
        REQUIRE(p.gainDb >= -6.0);
        REQUIRE(p.gainDb <= 0.0);
        REQUIRE(p.pan >= -0.5);
        REQUIRE(p.pan <= 0.5);
        REQUIRE(p.offsetFrames >= 0);
        REQUIRE(p.offsetFrames <= 480);
    }
}
