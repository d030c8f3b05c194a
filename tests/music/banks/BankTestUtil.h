#pragma once
// Helpers for the bank tests: bank sets built in code (no scene file), an output that records every
// command, and a render loop that drives a BankPlayer and an Engine block by block.
#include "segue/core/Engine.h"
#include "segue/music/banks/BankPlayer.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace segue::music::test {

// A sound of `frames` frames at `rate` with a made-up handle (simulations never touch an engine).
inline SoundRef fakeSound(uint32_t handle, int64_t frames, int rate = 48000) {
    return SoundRef{.id = std::string("s").append(std::to_string(handle)),
                    .handle = SoundHandle{handle},
                    .frames = frames,
                    .sampleRate = rate};
}

// A one-shot bank of `count` variations of `frames` frames each (handles first, first + 1, ...).
inline BankDesc oneShotBank(const std::string& id, int count, int64_t frames, uint32_t firstHandle = 1) {
    BankDesc bank;
    bank.id = id;
    for (int i = 0; i < count; ++i)
        bank.variations.push_back(BankVariation{.sound = fakeSound(firstHandle + uint32_t(i), frames)});
    return bank;
}

inline std::shared_ptr<const BankSet> makeSet(std::vector<BankDesc> banks, uint64_t seed = 1,
                                              std::vector<BankGroup> groups = {}, BankClockDesc clock = {},
                                              int rate = 48000) {
    auto set = std::make_shared<BankSet>();
    set->sampleRate = rate;
    set->seed = seed;
    set->clock = clock;
    set->groups = std::move(groups);
    set->banks = std::move(banks);
    return set;
}

// Records every command; voice handles are 1, 2, ... in play order.
class RecordingBankOutput final : public BankOutput {
public:
    struct Play {
        SoundHandle sound;
        PlayParams params;
        VoiceHandle voice;
    };
    struct Stop {
        VoiceHandle voice;
        Fade fade;
        int64_t frame;
    };
    VoiceHandle play(SoundHandle sound, const PlayParams& params) override {
        const VoiceHandle voice{uint32_t(playsMade.size() + 1)};
        playsMade.push_back({sound, params, voice});
        return voice;
    }
    void stop(VoiceHandle voice, const Fade& fade, int64_t atFrame) override {
        stops.push_back({voice, fade, atFrame});
    }
    // The first stop of a voice, or nullptr.
    const Stop* stopOf(VoiceHandle voice) const {
        for (const auto& s : stops)
            if (s.voice == voice) return &s;
        return nullptr;
    }
    std::vector<Play> playsMade;
    std::vector<Stop> stops;
};

inline std::unique_ptr<BankPlayer> makePlayer(std::shared_ptr<const BankSet> set, BankOutput& output,
                                              BankPlayerConfig config = {}) {
    auto player = BankPlayer::create(std::move(set), output, config);
    if (!player) FAIL(player.error().describe());
    return std::move(*player);
}

// Smallest distance (in picks) between two equal entries, or a large number when none repeat.
inline int64_t minimumGap(const std::vector<int>& picks) {
    std::map<int, size_t> last;
    int64_t gap = int64_t(1) << 40;
    for (size_t i = 0; i < picks.size(); ++i) {
        const auto it = last.find(picks[i]);
        if (it != last.end()) gap = std::min(gap, int64_t(i - it->second));
        last[picks[i]] = i;
    }
    return gap;
}

inline int64_t immediateRepeats(const std::vector<int>& picks) {
    int64_t n = 0;
    for (size_t i = 1; i < picks.size(); ++i)
        n += picks[i] == picks[i - 1] ? 1 : 0;
    return n;
}

// The variations a player picked, in order (one-shots only), optionally for one emitter.
inline std::vector<int> pickedVariations(const BankPlayer& player, int bank, int64_t emitter = -1) {
    std::vector<int> out;
    for (const auto& p : player.plays())
        if (p.bank == bank && p.part == BankPart::OneShot && (emitter < 0 || p.emitter == uint32_t(emitter)))
            out.push_back(p.variation);
    return out;
}

// Renders `frames` through `engine`, dispatching `player` (and `before`, called with each block's end
// frame first) before every block of `block` frames.
template <class Before>
std::vector<float> renderWithPlayer(Engine& engine, BankPlayer& player, int64_t frames, int block,
                                    Before before) {
    const int channels = engine.config().outputChannels;
    std::vector<float> out(size_t(frames) * size_t(channels));
    for (int64_t done = 0; done < frames;) {
        const int n = int(std::min<int64_t>(block, frames - done));
        before(done + n);
        player.dispatch(done + n);
        engine.render(out.data() + size_t(done) * size_t(channels), n);
        engine.update();
        done += n;
    }
    return out;
}

inline std::vector<float> renderWithPlayer(Engine& engine, BankPlayer& player, int64_t frames, int block) {
    return renderWithPlayer(engine, player, frames, block, [](int64_t) {});
}

} // namespace segue::music::test
