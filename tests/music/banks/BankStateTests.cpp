// Banks: the repetition memory lasts across sessions through the state file (global and per emitter,
// the avoid-last-N window and the shuffle bag), and a corrupt state file gives a clear error that names
// the file and the place, changing nothing.
#include "BankTestUtil.h"
#include "TestSupport.h"

using namespace segue;
using namespace segue::music;
using namespace segue::music::test;

namespace {

std::vector<int> triggerMany(BankPlayer& player, int count, uint32_t emitter = 0, int bank = 0) {
    const size_t before = player.plays().size();
    const int64_t start = player.now();
    for (int i = 0; i < count; ++i)
        player.trigger(bank, emitter, start + int64_t(i) * 100);
    player.dispatch(start + int64_t(count) * 100);
    std::vector<int> picks;
    for (size_t i = before; i < player.plays().size(); ++i)
        picks.push_back(player.plays()[i].variation);
    return picks;
}

} // namespace

TEST_CASE("banks: saved and restored memory keeps the minimum gap across sessions", "[music][banks][state]") {
    const std::string dir = segue::test::makeTempDir("bank-state");
    for (SelectionMode mode : {SelectionMode::Random, SelectionMode::Shuffle}) {
        INFO("mode " << int(mode));
        BankDesc bank = oneShotBank("coin", 5, 16);
        bank.selection = mode;
        bank.avoidLastN = 3;
        // Fifty sessions of 37 triggers each, every one a fresh player with another seed that restores the
        // previous session's file: over all of them, the gap never drops below N + 1.
        std::vector<int> all;
        for (int session = 0; session < 50; ++session) {
            NullBankOutput output;
            auto player = makePlayer(makeSet({bank}, uint64_t(1000 + session)), output);
            const std::string path = dir + "/state.json";
            if (session > 0) REQUIRE(player->loadState(path).ok());
            const auto picks = triggerMany(*player, 37);
            all.insert(all.end(), picks.begin(), picks.end());
            REQUIRE(player->saveState(path).ok());
        }
        CHECK(all.size() == 50 * 37);
        CHECK(immediateRepeats(all) == 0);
        CHECK(minimumGap(all) == 4);
    }
}

TEST_CASE("banks: a restored session continues the shuffle bag and the avoid window exactly",
          "[music][banks][state]") {
    // Random, 3 variations, N = 2: after a restore, the first pick must be the one variation that is not
    // among the last two of the previous session.
    BankDesc random = oneShotBank("r", 3, 16);
    random.avoidLastN = 2;
    // Shuffle bag of 6 without avoidance: a session that stops 4 picks into a bag is followed by the
    // remaining 2 (a fresh bag would allow any).
    BankDesc bag = oneShotBank("b", 6, 16, 10);
    bag.selection = SelectionMode::Shuffle;
    bag.avoidLastN = 0;
    for (uint64_t seed = 1; seed <= 20; ++seed) {
        NullBankOutput output;
        auto first = makePlayer(makeSet({random, bag}, seed), output);
        const auto r1 = triggerMany(*first, 10, 0, 0);
        const auto b1 = triggerMany(*first, 6 + 4, 0, 1);
        const std::string text = first->saveStateText();
        auto second = makePlayer(makeSet({random, bag}, seed * 7919), output);
        REQUIRE(second->restoreStateText(text, "state.json").ok());
        CHECK(second->saveStateText() == text); // restoring and saving again changes nothing
        const auto r2 = triggerMany(*second, 1, 0, 0);
        REQUIRE(r2.size() == 1);
        CHECK(r2[0] == 3 - r1[8] - r1[9]); // the third variation
        const auto b2 = triggerMany(*second, 2, 0, 1);
        std::vector<int> bagRound(b1.begin() + 6, b1.end());
        bagRound.insert(bagRound.end(), b2.begin(), b2.end());
        std::sort(bagRound.begin(), bagRound.end());
        CHECK(bagRound == std::vector<int>{0, 1, 2, 3, 4, 5});
    }
}

TEST_CASE("banks: per-emitter memory is saved and restored per emitter", "[music][banks][state]") {
    BankDesc bank = oneShotBank("reel_stop", 4, 16);
    bank.memory = BankMemory::PerEmitter;
    bank.avoidLastN = 3; // 4 variations, N = 3: each emitter cycles through a fixed order
    NullBankOutput output;
    auto first = makePlayer(makeSet({bank}, 3), output);
    const uint32_t a = first->emitter("reel1"), b = first->emitter("reel2");
    const auto a1 = triggerMany(*first, 9, a), b1 = triggerMany(*first, 6, b);
    const std::string dir = segue::test::makeTempDir("bank-state-emitters");
    REQUIRE(first->saveState(dir + "/s.json").ok());
    auto second = makePlayer(makeSet({bank}, 4), output);
    REQUIRE(second->loadState(dir + "/s.json").ok());
    // Emitter ids come from names: the restored player knows them by name.
    const uint32_t a2id = second->emitter("reel1"), b2id = second->emitter("reel2");
    const auto a2 = triggerMany(*second, 8, a2id), b2 = triggerMany(*second, 8, b2id);
    std::vector<int> aAll = a1, bAll = b1;
    aAll.insert(aAll.end(), a2.begin(), a2.end());
    bAll.insert(bAll.end(), b2.begin(), b2.end());
    CHECK(minimumGap(aAll) == 4);
    CHECK(minimumGap(bAll) == 4);
    // N = items - 1 fixes the cycle: the restored emitter continues it.
    for (size_t i = 4; i < aAll.size(); ++i)
        CHECK(aAll[i] == aAll[i - 4]);
    for (size_t i = 4; i < bAll.size(); ++i)
        CHECK(bAll[i] == bAll[i - 4]);
}

TEST_CASE("banks: a corrupt or missing state file gives a clear error and changes nothing",
          "[music][banks][state]") {
    BankDesc bank = oneShotBank("coin", 4, 16);
    bank.avoidLastN = 2;
    const std::string dir = segue::test::makeTempDir("bank-state-bad");
    struct Bad {
        std::string text, message;
    };
    const Bad cases[] = {
        {"{\"segue_bank_state\": 1, \"banks\": [", ": malformed JSON"},
        {"[1, 2]", ": (root): expected a bank state object"},
        {"{\"segue_bank_state\": 7, \"banks\": []}",
         ": /segue_bank_state: expected bank state format version 1"},
        {"{\"segue_bank_state\": 1}", ": /banks: expected an array of banks"},
        {"{\"segue_bank_state\": 1, \"banks\": [{\"variations\": []}]}",
         ": /banks/0: expected a bank with an id"},
        {"{\"segue_bank_state\": 1, \"banks\": [{\"id\": \"coin\", \"variations\": [\"s1\", \"s2\", \"s3\", "
         "\"s4\"], "
         "\"global\": [0, 1, 9]}]}",
         ": /banks/0/global/2: expected a variation index 0..3"},
        {"{\"segue_bank_state\": 1, \"banks\": [{\"id\": \"coin\", \"variations\": [\"s1\", \"s2\", \"s3\", "
         "\"s4\"], "
         "\"global\": [0, 1], \"emitters\": {\"r\": \"x\"}}]}",
         ": /banks/0/emitters/r: expected an array of variation indices"},
    };
    // The picks of a player that never saw a state file.
    NullBankOutput output;
    auto reference = makePlayer(makeSet({bank}, 5), output);
    const auto expected = triggerMany(*reference, 50);
    for (const Bad& bad : cases) {
        INFO(bad.text);
        const std::string path = dir + "/state.json";
        segue::test::writeBytes(path, bad.text);
        auto player = makePlayer(makeSet({bank}, 5), output);
        auto loaded = player->loadState(path);
        REQUIRE_FALSE(loaded.ok());
        CHECK(loaded.error().code == ErrorCode::CorruptFile);
        INFO(loaded.error().message);
        CHECK(loaded.error().message.rfind(path + bad.message, 0) == 0);
        // Nothing changed: the player picks as if no file had been read.
        CHECK(triggerMany(*player, 50) == expected);
    }
    auto player = makePlayer(makeSet({bank}, 5), output);
    auto missing = player->loadState(dir + "/nothing-here.json");
    REQUIRE_FALSE(missing.ok());
    CHECK(missing.error().code == ErrorCode::FileNotFound);
    CHECK(missing.error().message.rfind(dir + "/nothing-here.json: ", 0) == 0);
    auto unwritable = player->saveState(dir + "/no-such-folder/state.json");
    REQUIRE_FALSE(unwritable.ok());
    CHECK(unwritable.error().code == ErrorCode::WriteFailed);
    // A file from an older content (the variations changed) is skipped, not an error.
    segue::test::writeBytes(dir + "/old.json", "{\"segue_bank_state\": 1, \"banks\": [{\"id\": \"coin\", "
                                               "\"variations\": [\"s1\", \"s2\"], \"global\": [0, 1]}]}");
    REQUIRE(player->loadState(dir + "/old.json").ok());
    CHECK(triggerMany(*player, 50) == expected);
}
