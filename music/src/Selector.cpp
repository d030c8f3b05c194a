// Selector, SeededRandom and RepetitionHistory.
#include "segue/music/Selector.h"

#include <algorithm>
#include <cmath>

namespace segue::music {

namespace {

uint64_t splitmix64(uint64_t& state) noexcept {
    state += 0x9E3779B97F4A7C15ull;
    uint64_t z = state;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

uint64_t rotl(uint64_t x, int k) noexcept {
    return (x << k) | (x >> (64 - k));
}

} // namespace

SeededRandom::SeededRandom(uint64_t seed) noexcept {
    uint64_t s = seed;
    for (auto& word : m_state)
        word = splitmix64(s);
}

uint64_t SeededRandom::nextBits() noexcept {
    const uint64_t result = rotl(m_state[1] * 5, 7) * 9;
    const uint64_t t = m_state[1] << 17;
    m_state[2] ^= m_state[0];
    m_state[3] ^= m_state[1];
    m_state[1] ^= m_state[2];
    m_state[0] ^= m_state[3];
    m_state[2] ^= t;
    m_state[3] = rotl(m_state[3], 45);
    return result;
}

uint32_t SeededRandom::below(uint32_t n) noexcept {
    if (n <= 1) return 0;
    const uint32_t limit = uint32_t(-n) % n; // reject the low values that would bias the modulo
    for (;;) {
        const uint32_t x = uint32_t(nextBits() >> 32);
        if (x >= limit) return x % n;
    }
}

int RepetitionHistory::picksSince(uint32_t key, int window) const noexcept {
    const int64_t n = std::min<int64_t>({int64_t(window), m_count, int64_t(kCapacity)});
    for (int64_t ago = 0; ago < n; ++ago)
        if (m_keys[size_t((m_count - 1 - ago) % kCapacity)] == key) return int(ago);
    return -1;
}

void RepetitionHistory::push(uint32_t key) noexcept {
    m_keys[size_t(m_count % kCapacity)] = key;
    ++m_count;
}

Selector::Selector(SelectorConfig config, std::vector<SelectorItem> items, RepetitionHistory* shared)
    : m_config(config), m_items(std::move(items)), m_history(shared ? shared : &m_own) {
    m_config.avoidLastN = std::clamp(m_config.avoidLastN, 0, 999);
    for (const auto& item : m_items)
        m_copies.push_back(std::max(1, int(std::lround(item.weight))));
    m_remaining = m_copies;
    m_scratch.resize(m_items.size());
}

void Selector::overrideNext(int index) noexcept {
    if (index >= 0 && index < size()) m_forced = index;
}

void Selector::noteExternal(int index, int64_t nowFrame) noexcept {
    if (index < 0 || index >= size()) return;
    if (m_config.mode == SelectionMode::Shuffle && m_remaining[size_t(index)] > 0)
        --m_remaining[size_t(index)];
    m_history->push(m_items[size_t(index)].key);
    m_lastPickFrame = nowFrame;
}

void Selector::reset() noexcept {
    m_remaining = m_copies;
    m_cursor = 0;
    m_own.clear();
}

void Selector::refill() noexcept {
    for (size_t i = 0; i < m_items.size(); ++i)
        m_remaining[i] += m_copies[i];
}

void Selector::commit(int index, int64_t nowFrame) {
    if (m_config.mode == SelectionMode::Shuffle && m_remaining[size_t(index)] > 0)
        --m_remaining[size_t(index)];
    m_history->push(m_items[size_t(index)].key);
    m_lastPickFrame = nowFrame;
    ++m_picks;
}

int Selector::leastRecent(const std::vector<uint8_t>& ok) const {
    int best = -1;
    int bestAgo = -2;
    for (int i = 0; i < size(); ++i) {
        if (!ok[size_t(i)]) continue;
        int ago = m_history->picksSince(m_items[size_t(i)].key, RepetitionHistory::kCapacity);
        if (ago < 0) ago = RepetitionHistory::kCapacity; // never picked: the best
        if (ago > bestAgo) best = i, bestAgo = ago;
    }
    return best;
}

int Selector::chooseRandom(SeededRandom& random, const std::vector<uint8_t>& ok) {
    double total = 0.0;
    for (int i = 0; i < size(); ++i)
        if (ok[size_t(i)]) total += std::max(0.0, m_items[size_t(i)].weight);
    if (total <= 0.0) return -1;
    double x = random.nextUnit() * total;
    int last = -1;
    for (int i = 0; i < size(); ++i) {
        if (!ok[size_t(i)] || m_items[size_t(i)].weight <= 0.0) continue;
        last = i;
        x -= m_items[size_t(i)].weight;
        if (x < 0.0) return i;
    }
    return last;
}

int Selector::chooseShuffle(SeededRandom& random, const std::vector<uint8_t>& ok) {
    int64_t total = 0;
    for (int i = 0; i < size(); ++i)
        if (ok[size_t(i)]) total += m_remaining[size_t(i)];
    if (total <= 0) return -1;
    int64_t x = int64_t(random.below(uint32_t(total)));
    for (int i = 0; i < size(); ++i) {
        if (!ok[size_t(i)]) continue;
        x -= m_remaining[size_t(i)];
        if (x < 0) return i;
    }
    return -1;
}

int Selector::pick(SeededRandom& random, int64_t nowFrame, const std::vector<uint8_t>* eligible) {
    if (m_items.empty()) return -1;
    if (m_config.resetTimeoutFrames >= 0 && m_lastPickFrame >= 0 &&
        nowFrame - m_lastPickFrame > m_config.resetTimeoutFrames)
        reset();
    std::vector<uint8_t>& ok = m_scratch;
    int eligibleCount = 0;
    for (int i = 0; i < size(); ++i) {
        ok[size_t(i)] = eligible == nullptr || (*eligible)[size_t(i)] ? 1 : 0;
        eligibleCount += ok[size_t(i)];
    }
    if (eligibleCount == 0) {
        std::fill(ok.begin(), ok.end(), uint8_t(1));
        eligibleCount = size();
    }
    if (m_forced >= 0) {
        const int index = m_forced;
        m_forced = -1;
        commit(index, nowFrame);
        return index;
    }
    if (m_config.mode == SelectionMode::Sequence) {
        for (int step = 0; step < size(); ++step) {
            const int index = (m_cursor + step) % size();
            if (!ok[size_t(index)]) continue;
            m_cursor = (index + 1) % size();
            commit(index, nowFrame);
            return index;
        }
        return -1; // unreachable: something is eligible
    }
    // Candidates: eligible and not among the last N picks of the history.
    const int window = std::min(m_config.avoidLastN, eligibleCount - 1);
    const std::vector<uint8_t> eligibleFlags = ok;
    int candidates = 0;
    for (int i = 0; i < size(); ++i) {
        if (ok[size_t(i)] && window > 0 && m_history->picksSince(m_items[size_t(i)].key, window) >= 0)
            ok[size_t(i)] = 0;
        candidates += ok[size_t(i)];
    }
    int index = -1;
    if (candidates > 0) {
        if (m_config.mode == SelectionMode::Random) {
            index = chooseRandom(random, ok);
        } else {
            bool bagEmpty = true;
            for (int r : m_remaining)
                bagEmpty = bagEmpty && r == 0;
            if (bagEmpty) refill();
            index = chooseShuffle(random, ok);
            if (index < 0) { // nothing pickable left in the bag: add a fresh set and draw again
                refill();
                index = chooseShuffle(random, ok);
            }
        }
    }
    if (index < 0) index = leastRecent(eligibleFlags);
    commit(index, nowFrame);
    return index;
}

} // namespace segue::music
