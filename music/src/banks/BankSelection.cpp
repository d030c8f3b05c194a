// BankPlayer: selection streams (a bank's, or a bank's on one emitter) and their picks.
//
// Threads: [control] only.
#include "banks/BankPlayerImpl.h"

#include <algorithm>
#include <cmath>

namespace segue::music {

namespace {

SelectorConfig selectorConfig(const BankDesc& desc) {
    return SelectorConfig{
        .mode = desc.selection, .avoidLastN = desc.avoidLastN, .resetTimeoutFrames = desc.resetTimeoutFrames};
}

std::vector<SelectorItem> selectorItems(const BankDesc& desc) {
    std::vector<SelectorItem> items;
    for (size_t i = 0; i < desc.variations.size(); ++i)
        items.push_back({uint32_t(i), desc.variations[i].weight});
    return items;
}

size_t recentCapacityOf(const BankDesc& desc) {
    // Enough to rebuild the avoid-last-N window and one full bag.
    int64_t copies = 0;
    for (const auto& v : desc.variations)
        copies += std::max<int64_t>(1, std::llround(v.weight));
    return size_t(std::min<int64_t>(RepetitionHistory::kCapacity, desc.avoidLastN + copies + 1));
}

} // namespace

SelectionStream::SelectionStream(const BankDesc& desc)
    : selector(selectorConfig(desc), selectorItems(desc), &history),
      lastPickNumber(desc.variations.size(), -1), recentCapacity(recentCapacityOf(desc)) {
    for (const auto& v : desc.variations)
        copies.push_back(std::max(1, int(std::lround(v.weight))));
    bag = copies;
}

SelectionStream& BankPlayer::Impl::streamFor(int bank, uint32_t emitter) {
    BankRuntime& runtime = banks[size_t(bank)];
    if (runtime.desc->memory == BankMemory::Global) return *runtime.stream;
    auto& state = runtime.emitters[emitter];
    if (!state.stream) state.stream = std::make_unique<SelectionStream>(*runtime.desc);
    return *state.stream;
}

void BankPlayer::Impl::notePick(BankRuntime& runtime, SelectionStream& stream, int index, bool counted) {
    ++stream.picks;
    if (stream.previous == index) ++runtime.stats.immediateRepeats;
    const int64_t last = stream.lastPickNumber[size_t(index)];
    if (last >= 0) {
        const int64_t gap = stream.picks - last;
        if (runtime.stats.minGap < 0 || gap < runtime.stats.minGap) runtime.stats.minGap = gap;
    }
    stream.lastPickNumber[size_t(index)] = stream.picks;
    stream.previous = index;
    if (stream.selector.config().mode == SelectionMode::Shuffle) {
        // The selector refills (adds a full set) when the picked variation had no copy left.
        if (stream.bag[size_t(index)] <= 0)
            for (size_t i = 0; i < stream.bag.size(); ++i)
                stream.bag[i] += stream.copies[i];
        --stream.bag[size_t(index)];
    }
    stream.recent.push_back(index);
    while (stream.recent.size() > stream.recentCapacity)
        stream.recent.pop_front();
    if (counted) {
        ++runtime.stats.picks;
        ++runtime.stats.playsPerVariation[size_t(index)];
    }
}

void BankPlayer::Impl::rebuildRestored(SelectionStream& stream, int64_t frame) {
    // Restored memory: draw from a full bag the copies that the saved bag lacks, and the sequence's last
    // pick (each the only eligible item, from a generator that is not the player's), then set the history
    // to the saved picks.
    stream.restorePending = false;
    SeededRandom scratch(0);
    std::vector<uint8_t>& only = scratchFlags;
    only.assign(size_t(stream.selector.size()), 0);
    bool drew = false;
    auto drawOnly = [&](int index) {
        only[size_t(index)] = 1;
        stream.selector.pick(scratch, frame, &only);
        only[size_t(index)] = 0;
        drew = true;
    };
    const SelectionMode mode = stream.selector.config().mode;
    if (mode == SelectionMode::Shuffle) {
        for (size_t i = 0; i < stream.copies.size(); ++i)
            for (int n = stream.copies[i] - std::clamp(stream.bag[i], 0, stream.copies[i]); n > 0; --n)
                drawOnly(int(i));
        for (size_t i = 0; i < stream.copies.size(); ++i)
            stream.bag[i] = std::clamp(stream.bag[i], 0, stream.copies[i]);
    } else if (mode == SelectionMode::Sequence && !stream.recent.empty()) {
        drawOnly(stream.recent.back());
    }
    stream.history.clear();
    for (int index : stream.recent)
        stream.history.push(uint32_t(index));
    stream.lastPickFrame = drew ? frame : -1;
}

int BankPlayer::Impl::pick(SelectionStream& stream, int64_t frame) {
    if (stream.restorePending) rebuildRestored(stream, frame);
    // A pick after the reset timeout starts afresh: the selector refills its bag and restarts its
    // sequence; the history is the stream's, cleared here.
    const int64_t timeout = stream.selector.config().resetTimeoutFrames;
    if (timeout >= 0 && stream.lastPickFrame >= 0 && frame - stream.lastPickFrame > timeout) {
        stream.history.clear();
        stream.bag = stream.copies;
    }
    stream.lastPickFrame = frame;
    return stream.selector.pick(random, frame);
}

} // namespace segue::music
