#pragma once
// Selector: chooses the next item of a container (music containers here, short-cue banks later).
//
// Aims:
//   - Three modes: Sequence (in order, wrapping), Random (weighted, with replacement) and Shuffle (a bag:
//     each item `copies` times, where copies = max(1, round(weight)), drawn without replacement, refilled
//     when empty).
//   - Avoid repeating the last N picks, in every mode except Sequence, and across bag refills: an item
//     among the last N picks of its history is never chosen while another eligible item is not. So the
//     gap between two plays of one item is at least N + 1 picks. N is clamped to (eligible items - 1).
//     When the bag holds nothing pickable (e.g. weights 3:1 with N = 1), a fresh set is added to the bag
//     first; when the history still excludes everything (a global history shared with other selectors),
//     the least recently picked eligible item is taken.
//   - The history is per selector (RepetitionScope::Container) or a RepetitionHistory shared by several
//     selectors (RepetitionScope::Global): items are keys, so one cue in two containers is one item.
//   - A reset timeout: a pick more than `resetTimeoutFrames` after the previous one starts afresh (bag
//     full, sequence at its start, own history cleared; a shared history is left alone).
//   - The caller may override the next pick (overrideNext); it enters the history like any pick.
//   - Deterministic: every draw comes from a SeededRandom the caller owns (one per music engine), never
//     from a global generator or the wall clock.
//
// Threads: [control] (a Selector is owned by one engine; nothing is shared between threads).

#include <cstddef>
#include <cstdint>
#include <vector>

namespace segue::music {

// xoshiro256** seeded through splitmix64: small, fast and the same on every platform (the standard
// library's distributions are not).
class SeededRandom {
public:
    explicit SeededRandom(uint64_t seed = 0) noexcept;
    uint64_t nextBits() noexcept;
    // Uniform in [0, 1), 53 bits.
    double nextUnit() noexcept { return double(nextBits() >> 11) * (1.0 / 9007199254740992.0); }
    // Uniform integer in [0, n), unbiased (rejection). n > 0.
    uint32_t below(uint32_t n) noexcept;

private:
    uint64_t m_state[4];
};

enum class SelectionMode : uint8_t { Sequence, Random, Shuffle };
enum class RepetitionScope : uint8_t { Container, Global };

// The last picks (keys), newest last, up to a fixed capacity.
class RepetitionHistory {
public:
    static constexpr int kCapacity = 1024; // avoid-last-N is clamped to 999, like the peers' upper bound

    // Picks ago of the newest entry for `key` (0 = the last pick), or -1 if not among the last `window`.
    int picksSince(uint32_t key, int window) const noexcept;
    void push(uint32_t key) noexcept;
    void clear() noexcept { m_count = 0; }
    int64_t size() const noexcept { return m_count; }

private:
    uint32_t m_keys[kCapacity] = {};
    int64_t m_count = 0; // total pushes; the ring holds the last kCapacity
};

struct SelectorConfig {
    SelectionMode mode = SelectionMode::Shuffle;
    int avoidLastN = 0;              // 0..999
    int64_t resetTimeoutFrames = -1; // -1 = never
};

struct SelectorItem {
    uint32_t key = 0;    // identity in the history (e.g. a cue index)
    double weight = 1.0; // Random: relative weight; Shuffle: copies in the bag (rounded, at least 1)
};

class Selector {
public:
    // `shared` (may be null) is the history for RepetitionScope::Global; it must outlive the selector.
    Selector(SelectorConfig config, std::vector<SelectorItem> items, RepetitionHistory* shared = nullptr);

    // [control] The index of the next item. `eligible` (optional, one flag per item) restricts the choice;
    // when it allows nothing it is ignored. Returns -1 only for a selector without items.
    int pick(SeededRandom& random, int64_t nowFrame, const std::vector<uint8_t>* eligible = nullptr);
    // [control] The next pick() returns `index` (ignored when out of range).
    void overrideNext(int index) noexcept;
    // [control] Item `index` played although this selector did not pick it (a `pick` override): it
    // enters the history (avoid-last sees it) and leaves a shuffle bag; picks() does not count it.
    void noteExternal(int index, int64_t nowFrame) noexcept;
    // [control] Full bag, sequence at the start, own history cleared.
    void reset() noexcept;

    int size() const noexcept { return int(m_items.size()); }
    const SelectorItem& item(int index) const { return m_items[size_t(index)]; }
    const SelectorConfig& config() const noexcept { return m_config; }
    int64_t picks() const noexcept { return m_picks; }

private:
    int chooseRandom(SeededRandom& random, const std::vector<uint8_t>& ok);
    int chooseShuffle(SeededRandom& random, const std::vector<uint8_t>& ok);
    int leastRecent(const std::vector<uint8_t>& ok) const;
    void refill() noexcept;
    void commit(int index, int64_t nowFrame);

    SelectorConfig m_config;
    std::vector<SelectorItem> m_items;
    std::vector<int> m_copies;    // bag copies per item
    std::vector<int> m_remaining; // bag contents
    RepetitionHistory m_own;
    RepetitionHistory* m_history; // &m_own or the shared one
    int m_cursor = 0;             // Sequence
    int m_forced = -1;
    int64_t m_lastPickFrame = -1;
    int64_t m_picks = 0;
    std::vector<uint8_t> m_scratch; // candidate flags, reused
};

} // namespace segue::music
