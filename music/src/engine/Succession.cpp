// Succession and container picks: the next cue of the category, and when it is chosen.
//
// Threads: [control] only.
#include "engine/Succession.h"

#include <algorithm>

namespace segue::music::engine {

namespace {
constexpr uint32_t kContainerKeyBit = 0x80000000u;
} // namespace

Succession::Succession(const MusicSetup& setup, const StemIntensity& intensity, CueTimeline& cues,
                       uint64_t seed)
    : m_setup(setup), m_intensity(intensity), m_cues(cues), m_random(seed) {
    const Score& score = *setup.score;
    m_selectors.reserve(score.containers.size());
    for (const Container& c : score.containers) {
        std::vector<SelectorItem> items;
        for (const ContainerChild& ch : c.children)
            items.push_back(
                {ch.isContainer ? (kContainerKeyBit | uint32_t(ch.index)) : uint32_t(ch.index), ch.weight});
        m_selectors.emplace_back(c.selector, items,
                                 c.scope == RepetitionScope::Global ? &m_globalHistory : nullptr);
    }
}

bool Succession::setCategory(const std::string& name, bool playing) {
    if (name == m_category && playing) return false;
    m_category = name;
    m_categoryRoot = m_setup.score->findCategory(name);
    m_stack.clear();
    return true;
}

void Succession::clearCategory() {
    m_categoryRoot = -1;
    m_category.clear();
    m_stack.clear();
}

// The innermost container of the category that holds the forced cue hears of it, as if it had picked it
// (avoid-last, shuffle bag); a cue of no such container enters the global history.
int Succession::pickForced(int64_t at) {
    const int cue = m_forcedCue;
    m_forcedCue = -1;
    std::vector<int> levels; // innermost first; the root when nothing is pushed yet
    for (size_t level = m_stack.size(); level-- > 0;)
        levels.push_back(m_stack[level].container);
    if (levels.empty() && m_categoryRoot >= 0) levels.push_back(m_categoryRoot);
    for (const int c : levels) {
        const Container& container = m_setup.score->containers[size_t(c)];
        for (size_t i = 0; i < container.children.size(); ++i)
            if (!container.children[i].isContainer && container.children[i].index == cue) {
                m_selectors[size_t(c)].noteExternal(int(i), at);
                return cue;
            }
    }
    m_globalHistory.push(uint32_t(cue));
    return cue;
}

int Succession::pickNext(int64_t at) {
    if (m_forcedCue >= 0) return pickForced(at);
    if (m_categoryRoot < 0) return -1;
    const Score& score = *m_setup.score;
    const double intensity = m_intensity.intensityAt(at);
    std::vector<uint8_t> mask;
    for (int guard = 0; guard < 64; ++guard) {
        if (m_stack.empty()) m_stack.push_back({m_categoryRoot, -1});
        PlaylistFrame& top = m_stack.back();
        if (top.remaining == 0) {
            m_stack.pop_back();
            continue;
        }
        const Container& container = score.containers[size_t(top.container)];
        mask.assign(container.children.size(), 1);
        for (size_t i = 0; i < container.children.size(); ++i) {
            const ContainerChild& ch = container.children[i];
            if (ch.isContainer) continue;
            const Cue& cue = m_setup.cueAt(ch.index);
            mask[i] = intensity >= cue.intensityMin - 1e-12 && intensity <= cue.intensityMax + 1e-12;
        }
        const int child = m_selectors[size_t(top.container)].pick(m_random, at, &mask);
        if (child < 0) return -1;
        if (m_recordingPicks) m_picks.push_back({top.container, child, at});
        if (top.remaining > 0) --top.remaining;
        const ContainerChild& ch = container.children[size_t(child)];
        if (!ch.isContainer) return ch.index;
        const Container& inner = score.containers[size_t(ch.index)];
        const int count = inner.loopCount == 0 ? -1
                          : inner.selector.mode == SelectionMode::Sequence
                              ? inner.loopCount * int(inner.children.size())
                              : inner.loopCount;
        m_stack.push_back({ch.index, count});
    }
    return -1;
}

int64_t Succession::commitFrame() const {
    const CueInstance& current = m_cues.current();
    if (!m_cues.hasCurrent() || !m_cues.upcoming().empty() || current.cutFrame >= 0) return kNever;
    return std::max(current.syncFrame, current.exitFrame - m_setup.lookaheadFrames - m_setup.maxPickupFrames);
}

void Succession::commit(int64_t at) {
    const CueInstance& current = m_cues.current();
    int next = -1;
    int repeats = 0;
    if (current.repeatsLeft == -1 || current.repeatsLeft > 1) {
        next = current.cue;
        repeats = current.repeatsLeft == -1 ? -1 : current.repeatsLeft - 1;
    } else {
        next = pickNext(at);
    }
    if (next < 0) {
        m_cues.upcoming().push_back(CueTimeline::silence(current.exitFrame));
        return;
    }
    CueInstance inst = m_cues.makeInstance(
        CueStart{.cue = next, .syncFrame = current.exitFrame, .pickup = true, .earliest = at});
    if (next == current.cue && repeats != 0) inst.repeatsLeft = repeats;
    m_cues.upcoming().push_back(std::move(inst));
}

} // namespace segue::music::engine
