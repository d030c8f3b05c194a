// Banks: voice management. The polyphony limit (per bank and per group) is never exceeded; each
// stealing policy takes the voice it documents; cooldowns hold to the frame; the rate limit drops or
// queues.
#include "BankTestUtil.h"

using namespace segue;
using namespace segue::music;
using namespace segue::music::test;

namespace {

// Voices sounding at once, from the commands: a voice sounds from its start frame until its natural
// end (from the play log) or the frame it was stopped, whichever comes first.
struct Interval {
    int bank;
    int group;
    int64_t start, end;
};

std::vector<Interval> intervals(const BankPlayer& player, const RecordingBankOutput& output) {
    std::vector<Interval> out;
    for (const BankPlay& p : player.plays()) {
        int64_t end = p.endFrame;
        if (const auto* stop = output.stopOf(p.voice)) end = std::min(end, stop->frame);
        out.push_back({p.bank, player.set().banks[size_t(p.bank)].group, p.startFrame, end});
    }
    return out;
}

// The most intervals matching `match` that overlap at one frame.
template <class Match> int peakOverlap(const std::vector<Interval>& all, Match match) {
    std::vector<std::pair<int64_t, int>> edges;
    for (const auto& i : all)
        if (match(i) && i.end > i.start) edges.push_back({i.start, +1}), edges.push_back({i.end, -1});
    std::sort(edges.begin(), edges.end()); // ends (-1) sort before starts (+1) on the same frame
    int now = 0, peak = 0;
    for (const auto& e : edges)
        peak = std::max(peak, now += e.second);
    return peak;
}

} // namespace

TEST_CASE("banks: the polyphony limit per bank and per group is never exceeded", "[music][banks][voices]") {
    for (StealPolicy policy :
         {StealPolicy::Oldest, StealPolicy::Quietest, StealPolicy::LowestPriority, StealPolicy::Reject}) {
        INFO("policy " << int(policy));
        // Three banks in a group of 10 voices; bank limits 4, 6 and none. Sounds of 0.1 .. 0.5 s,
        // triggers about every 4 ms: far more than the limits allow.
        BankDesc a = oneShotBank("a", 3, 4800), b = oneShotBank("b", 3, 24000, 10),
                 c = oneShotBank("c", 2, 12000, 20);
        a.maxVoices = 4, b.maxVoices = 6, c.maxVoices = 0;
        a.steal = b.steal = c.steal = policy;
        a.priority = 2, b.priority = 1, c.priority = 0;
        a.gainDb = b.gainDb = c.gainDb = {-12.0, 0.0};
        a.group = b.group = c.group = 0;
        a.stealFadeFrames = b.stealFadeFrames = c.stealFadeFrames = 240;
        RecordingBankOutput output;
        auto player = makePlayer(
            makeSet({a, b, c}, 3, {BankGroup{.id = "reels", .maxVoices = 10, .steal = policy}}), output);
        SeededRandom script(17);
        int64_t frame = 0;
        int worstBank[3] = {0, 0, 0}, worstGroup = 0;
        for (int i = 0; i < 20000; ++i) {
            frame += 1 + int64_t(script.below(400));
            player->trigger(int(script.below(3)), script.below(4), frame);
            player->dispatch(frame + 1);
            for (int bank = 0; bank < 3; ++bank)
                worstBank[bank] = std::max(worstBank[bank], player->activeVoices(bank, frame));
            worstGroup = std::max(worstGroup, player->activeGroupVoices(0, frame));
        }
        player->dispatch(frame + 48000);
        // By the player's count, sampled at every trigger frame...
        CHECK(worstBank[0] <= 4);
        CHECK(worstBank[1] <= 6);
        CHECK(worstGroup <= 10);
        // ...and by the commands it sent, on every frame.
        const auto all = intervals(*player, output);
        const int peakA = peakOverlap(all, [](const Interval& i) { return i.bank == 0; });
        const int peakB = peakOverlap(all, [](const Interval& i) { return i.bank == 1; });
        const int peakGroup = peakOverlap(all, [](const Interval& i) { return i.group == 0; });
        CHECK(peakA <= 4);
        CHECK(peakB <= 6);
        CHECK(peakGroup == 10); // the limit is reached (the load is heavy enough to test it)
        CHECK(player->stats(0).peakVoices <= 4);
        CHECK(player->stats(1).peakVoices <= 6);
        int64_t rejected = 0, stolen = 0, plays = 0, triggers = 0;
        for (int bank = 0; bank < 3; ++bank) {
            const BankStats& s = player->stats(bank);
            rejected += s.rejected, stolen += s.stolen, plays += s.plays, triggers += s.triggers;
            CHECK(s.triggers == s.plays + s.rejected + s.droppedCooldown + s.droppedRate);
        }
        CHECK(triggers == 20000);
        CHECK(plays == int64_t(player->plays().size()));
        if (policy == StealPolicy::Reject) {
            CHECK(stolen == 0);
            CHECK(rejected > 1000);
            CHECK(output.stops.empty());
        } else {
            CHECK(stolen > 1000);
            CHECK(int64_t(output.stops.size()) == stolen);
            for (const auto& s : output.stops)
                CHECK(s.fade.frames == 240);
        }
    }
}

TEST_CASE("banks: stealing takes the oldest voice", "[music][banks][voices]") {
    BankDesc bank = oneShotBank("b", 2, 48000);
    bank.maxVoices = 2;
    bank.steal = StealPolicy::Oldest;
    bank.stealFadeFrames = 144;
    RecordingBankOutput output;
    auto player = makePlayer(makeSet({bank}), output);
    for (int64_t f : {0, 100, 200, 300})
        player->trigger(0, 0, f);
    player->dispatch(400);
    REQUIRE(output.playsMade.size() == 4);
    REQUIRE(output.stops.size() == 2);
    CHECK(output.stops[0].voice == VoiceHandle{1});
    CHECK(output.stops[0].frame == 200);
    CHECK(output.stops[0].fade.frames == 144);
    CHECK(output.stops[1].voice == VoiceHandle{2});
    CHECK(output.stops[1].frame == 300);
    CHECK(player->activeVoices(0, 300) == 2);
    CHECK(player->stats(0).stolen == 2);
}

TEST_CASE("banks: stealing takes the quietest voice", "[music][banks][voices]") {
    BankDesc bank = oneShotBank("b", 4, 480000);
    bank.selection = SelectionMode::Sequence;
    bank.variations[0].gainDb = 0.0;
    bank.variations[1].gainDb = -20.0; // the quietest
    bank.variations[2].gainDb = -5.0;
    bank.variations[3].gainDb = -1.0;
    bank.maxVoices = 3;
    bank.steal = StealPolicy::Quietest;
    RecordingBankOutput output;
    auto player = makePlayer(makeSet({bank}), output);
    for (int64_t f : {0, 10, 20, 30})
        player->trigger(0, 0, f);
    player->dispatch(40);
    REQUIRE(output.stops.size() == 1);
    CHECK(output.stops[0].voice == VoiceHandle{2});
    CHECK(output.stops[0].frame == 30);
    // Next: the quietest left is the -5 dB voice (3).
    player->trigger(0, 0, 50);
    player->dispatch(60);
    REQUIRE(output.stops.size() == 2);
    CHECK(output.stops[1].voice == VoiceHandle{3});
}

TEST_CASE("banks: stealing takes the lowest priority voice of a group, and higher priorities are never taken",
          "[music][banks][voices]") {
    BankDesc high = oneShotBank("win", 2, 48000), low = oneShotBank("coin", 2, 48000, 10),
             lowest = oneShotBank("tick", 2, 48000, 20);
    high.priority = 5, low.priority = 1, lowest.priority = -3;
    high.group = low.group = lowest.group = 0;
    RecordingBankOutput output;
    auto player =
        makePlayer(makeSet({high, low, lowest}, 1,
                           {BankGroup{.id = "g", .maxVoices = 3, .steal = StealPolicy::LowestPriority}}),
                   output);
    player->trigger(0, 0, 0);  // voice 1: win (5)
    player->trigger(1, 0, 10); // voice 2: coin (1)
    player->trigger(2, 0, 20); // voice 3: tick (-3)
    player->trigger(0, 0, 30); // voice 4: win: steals the tick (lowest), not the older coin
    player->dispatch(40);
    REQUIRE(output.stops.size() == 1);
    CHECK(output.stops[0].voice == VoiceHandle{3});
    CHECK(output.stops[0].frame == 30);
    player->trigger(0, 0, 50); // voice 5: win: steals the coin
    player->dispatch(60);
    REQUIRE(output.stops.size() == 2);
    CHECK(output.stops[1].voice == VoiceHandle{2});
    // The group holds three wins (priority 5): a coin (1) cannot take any of them.
    player->trigger(1, 0, 70);
    player->dispatch(80);
    CHECK(output.stops.size() == 2);
    CHECK(output.playsMade.size() == 5);
    CHECK(player->stats(1).rejected == 1);
    CHECK(player->activeGroupVoices(0, 79) == 3);
}

TEST_CASE("banks: the reject policy refuses triggers while the bank is full", "[music][banks][voices]") {
    BankDesc bank = oneShotBank("b", 2, 1000);
    bank.maxVoices = 2;
    bank.steal = StealPolicy::Reject;
    RecordingBankOutput output;
    auto player = makePlayer(makeSet({bank}), output);
    for (int64_t f : {0, 10, 20, 999, 1000, 1001, 1010})
        player->trigger(0, 0, f);
    player->dispatch(3000);
    // 20 and 999 find two voices; at 1000 the first voice has ended (it is 1000 frames long), at 1001 the
    // bank is full again, at 1010 the second has ended.
    CHECK(player->stats(0).rejected == 3);
    CHECK(player->stats(0).plays == 4);
    CHECK(output.stops.empty());
    std::vector<int64_t> starts;
    for (const auto& p : player->plays())
        starts.push_back(p.startFrame);
    CHECK(starts == std::vector<int64_t>{0, 10, 1000, 1010});
}

TEST_CASE("banks: cooldowns hold to the frame, per bank and per emitter", "[music][banks][voices]") {
    BankDesc bank = oneShotBank("b", 3, 100);
    bank.cooldownFrames = 4800;
    NullBankOutput output;
    auto player = makePlayer(makeSet({bank}), output);
    for (int64_t f : {0, 4799, 4800, 9599, 9600})
        player->trigger(0, 0, f);
    player->dispatch(20000);
    std::vector<int64_t> starts;
    for (const auto& p : player->plays())
        starts.push_back(p.startFrame);
    CHECK(starts == std::vector<int64_t>{0, 4800, 9600});
    CHECK(player->stats(0).droppedCooldown == 2);

    // Per emitter: another emitter is not held back; the same emitter is, to the frame.
    BankDesc perEmitter = oneShotBank("e", 3, 100);
    perEmitter.emitterCooldownFrames = 2000;
    auto second = makePlayer(makeSet({perEmitter}), output);
    const uint32_t a = second->emitter("a"), b = second->emitter("b");
    second->trigger(0, a, 0);
    second->trigger(0, b, 1);    // plays: another emitter
    second->trigger(0, a, 1999); // dropped: 1 frame early
    second->trigger(0, b, 2000); // dropped: 1999 after b's last
    second->trigger(0, a, 2000); // plays: exactly 2000 after
    second->trigger(0, b, 2001); // plays
    second->dispatch(5000);
    std::vector<std::pair<uint32_t, int64_t>> got;
    for (const auto& p : second->plays())
        got.push_back({p.emitter, p.startFrame});
    CHECK(got == std::vector<std::pair<uint32_t, int64_t>>{{a, 0}, {b, 1}, {a, 2000}, {b, 2001}});
    CHECK(second->stats(0).droppedCooldown == 2);
}

TEST_CASE("banks: the rate limit drops, or queues until the window allows", "[music][banks][voices]") {
    BankDesc bank = oneShotBank("b", 3, 100);
    bank.rateLimit = RateLimit{.maxTriggers = 3, .windowFrames = 1000, .overflow = RateOverflow::Drop};
    NullBankOutput output;
    auto drop = makePlayer(makeSet({bank}), output);
    for (int64_t f : {0, 1, 2, 3, 4, 999, 1000, 1001, 1002, 1003})
        drop->trigger(0, 0, f);
    drop->dispatch(5000);
    std::vector<int64_t> starts;
    for (const auto& p : drop->plays())
        starts.push_back(p.startFrame);
    // 999 is still within 1000 frames of 0; 1000 is not.
    CHECK(starts == std::vector<int64_t>{0, 1, 2, 1000, 1001, 1002});
    CHECK(drop->stats(0).droppedRate == 4);

    bank.rateLimit.overflow = RateOverflow::Queue;
    bank.rateLimit.queueCapacity = 2;
    auto queue = makePlayer(makeSet({bank}), output);
    for (int64_t f : {0, 1, 2, 3, 4, 5})
        queue->trigger(0, 0, f);
    queue->dispatch(5000);
    starts.clear();
    for (const auto& p : queue->plays())
        starts.push_back(p.startFrame);
    // Two wait (the queue holds 2; the third is dropped) and play as the first two leave the window.
    CHECK(starts == std::vector<int64_t>{0, 1, 2, 1000, 1001});
    CHECK(queue->stats(0).queued == 2);
    CHECK(queue->stats(0).droppedRate == 1);
    // In any window of 1000 frames, at most 3 start.
    for (size_t i = 3; i < starts.size(); ++i)
        CHECK(starts[i] - starts[i - 3] >= 1000);
}
