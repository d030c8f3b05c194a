#pragma once
// Succession: which cue comes next. The category's root container and the playlist stack below it pick
// through their selectors (weights, avoid-last, shuffle bags; cues outside the intensity range left
// out), a `pick` override forces the next one, and commit() queues it `lookahead + longest pickup`
// before the current cue's exit marker (or repeats the cue while it has loops left).
//
// Threads: [control] only.
#include "engine/CueTimeline.h"

namespace segue::music::engine {

class Succession {
public:
    Succession(const MusicSetup& setup, const StemIntensity& intensity, CueTimeline& cues, uint64_t seed);
    Succession(const Succession&) = delete; // the selectors point at m_globalHistory
    Succession& operator=(const Succession&) = delete;

    // The next cue of the category at `at` (-1: none).
    int pickNext(int64_t at);
    // The frame the cue after the current one is chosen (kNever when it already is), and the choice.
    int64_t commitFrame() const;
    void commit(int64_t at);

    // False when `name` is already the category and music plays (nothing changes).
    bool setCategory(const std::string& name, bool playing);
    void overridePick(int cue) { m_forcedCue = cue; }
    void clearCategory();
    const std::string& category() const { return m_category; }

    void recordPicks(bool enabled) { m_recordingPicks = enabled; }
    const std::vector<PickRecord>& picks() const { return m_picks; }

private:
    struct PlaylistFrame {
        int container;
        int remaining; // -1 = forever
    };
    int pickForced(int64_t at);

    const MusicSetup& m_setup;
    const StemIntensity& m_intensity;
    CueTimeline& m_cues;
    SeededRandom m_random;
    RepetitionHistory m_globalHistory;
    std::vector<Selector> m_selectors;
    std::string m_category;
    int m_categoryRoot = -1;
    std::vector<PlaylistFrame> m_stack;
    int m_forcedCue = -1;
    bool m_recordingPicks = false;
    std::vector<PickRecord> m_picks;
};

} // namespace segue::music::engine
