// Transitions and bridges: rules, exit sync points, fades, entries, bridge cues, and the stop.
//
// Threads: [control] only.
#include "engine/Transitions.h"

#include <algorithm>
#include <cmath>

namespace segue::music::engine {

Transitions::Transitions(const MusicSetup& setup, CueTimeline& cues, MidiPlayer& midi, MusicEventLog& log)
    : m_setup(setup), m_cues(cues), m_midi(midi), m_log(log), m_lastExitBeat(setup.score->cues.size(), -1.0) {
}

const TransitionRule* Transitions::findRule(int fromCue, int toCue) const {
    auto score1 = [&](const RuleMatch& m, int cue) -> int {
        switch (m.kind) {
        case RuleMatch::Kind::Any:
            return 0;
        case RuleMatch::Kind::Category: {
            const auto& cats = m_setup.cueAt(cue).categories;
            return std::find(cats.begin(), cats.end(), m.name) != cats.end() ? 1 : -1;
        }
        case RuleMatch::Kind::Cue:
            return m_setup.cueAt(cue).id == m.name ? 2 : -1;
        }
        return -1;
    };
    const TransitionRule* best = nullptr;
    int bestScore = -1;
    for (const TransitionRule& rule : m_setup.score->transitions) {
        const int f = score1(rule.from, fromCue), t = score1(rule.to, toCue);
        if (f < 0 || t < 0) continue;
        const int s = f * 3 + t; // the source is more specific than the destination: cue>category>any
        if (s > bestScore) bestScore = s, best = &rule;
    }
    return best;
}

void Transitions::startFresh(int cue, int64_t at) {
    const int64_t sync = at + m_setup.pickupFrames[size_t(cue)];
    m_cues.upcoming().push_back(
        m_cues.makeInstance(CueStart{.cue = cue, .syncFrame = sync, .pickup = true, .earliest = at}));
}

double Transitions::entryBeat(const TransitionRule& rule, int destination) const {
    switch (rule.entry) {
    case EntryMode::EntryMarker:
    case EntryMode::SameBeat:
        return 0.0;
    case EntryMode::NamedMarker:
        for (const CueMarker& m : m_setup.cueAt(destination).markers)
            if (m.name == rule.entryMarker) return m.beat;
        return 0.0;
    case EntryMode::LastExit:
        return std::max(0.0, m_lastExitBeat[size_t(destination)]);
    }
    return 0.0;
}

void Transitions::transition(int64_t at, int destination) {
    CueInstance* from = m_cues.governing(at, true);
    if (!from) {
        if (!m_cues.upcoming().empty() && m_cues.upcoming().back().cue < 0) m_cues.upcoming().pop_back();
        startFresh(destination, at);
        return;
    }
    const TransitionRule fallback{};
    const TransitionRule* found = findRule(from->cue, destination);
    const TransitionRule& rule = found ? *found : fallback;
    const int entering = rule.bridge >= 0 ? rule.bridge : destination;
    double startBeat = entryBeat(rule, destination);
    // A pickup plays only when entering at the entry marker (or a bridge), and not on immediate exits.
    const bool atEntry = rule.bridge >= 0 || rule.entry == EntryMode::EntryMarker ||
                         (rule.entry == EntryMode::LastExit && startBeat == 0.0);
    const bool withPickup = rule.exit != ExitSync::Immediate && atEntry;
    const int64_t lead = withPickup ? m_setup.pickupFrames[size_t(entering)] : 0;
    const CueInstance& current = m_cues.current();
    int64_t sync;
    const bool alreadyLeaving = from->cutFrame >= 0;
    if (alreadyLeaving) {
        sync = from->cutFrame;
    } else {
        int64_t earliest = at + lead;
        if (from != &current)
            earliest = std::max(earliest, from->syncFrame + (rule.exit == ExitSync::Immediate ? 0 : 1));
        sync = m_cues.syncFrame(*from, rule.exit, rule.everyBars, rule.exitMarker, earliest,
                                std::max(at, from != &current ? from->syncFrame : at));
    }
    if (rule.bridge < 0 && rule.entry == EntryMode::SameBeat) {
        const double length = m_setup.cueAt(destination).exitBeats;
        const double phase = from->clock.beatAt(sync) - 0.0;
        startBeat = std::fmod(std::max(0.0, phase), length);
        if (startBeat > length - 1e-9) startBeat = 0.0;
    }
    if (!alreadyLeaving) leave(*from, rule, sync, at);
    const int64_t fadeInStart =
        std::max(at, sync + m_setup.offsetFrames(from->clock, sync, rule.fadeIn.offset));
    const int64_t fadeInLength = m_setup.lengthFrames(from->clock, fadeInStart, rule.fadeIn.length);
    CueInstance next = m_cues.makeInstance(CueStart{.cue = entering,
                                                    .syncFrame = sync,
                                                    .startBeat = rule.bridge >= 0 ? 0.0 : startBeat,
                                                    .pickup = withPickup,
                                                    .earliest = at,
                                                    .fadeStart = fadeInStart,
                                                    .fade = Fade{fadeInLength, rule.fadeIn.curve}});
    next.transitionFrom = m_setup.cueAt(from->cue).id;
    MusicEvent e{MusicEventType::TransitionScheduled, sync,        at, m_setup.cueAt(destination).id,
                 m_setup.cueAt(from->cue).id,         rule.pointer};
    m_log.emit(e);
    ++m_log.stats.transitions;
    enqueue(std::move(next), rule, entering, destination, at);
}

// Leave `from`: fade it (or cut it) at the sync point; at the exit marker or the end its tail plays.
void Transitions::leave(CueInstance& from, const TransitionRule& rule, int64_t sync, int64_t at) {
    from.cutFrame = sync;
    const int64_t fadeStart =
        std::max(at, sync + m_setup.offsetFrames(from.clock, sync, rule.fadeOut.offset));
    const int64_t fadeLength = m_setup.lengthFrames(from.clock, fadeStart, rule.fadeOut.length);
    const bool natural = rule.exit == ExitSync::ExitMarker || rule.exit == ExitSync::CueEnd;
    for (const StemVoice& sv : from.stems) {
        if (fadeLength > 0)
            m_setup.out->stop(sv.voice, Fade{fadeLength, rule.fadeOut.curve}, fadeStart);
        else if (!natural)
            m_setup.out->stop(sv.voice, {}, sync);
        else
            continue;
        ++m_log.stats.commands;
    }
    for (uint32_t id : from.midi) {
        if (fadeLength > 0)
            m_midi.stop(id, fadeStart + fadeLength, at);
        else if (!natural)
            m_midi.stop(id, sync, at);
    }
    // Where it was left, for a later "last_exit" entry (none when left at or after its exit).
    const double pos = from.clock.beatAt(sync);
    const double len = m_setup.cueAt(from.cue).exitBeats;
    m_lastExitBeat[size_t(from.cue)] = pos < len - 1e-9 ? std::max(0.0, pos) : -1.0;
}

// Queues `next`; with a bridge, the destination follows the bridge at the bridge's exit marker.
void Transitions::enqueue(CueInstance next, const TransitionRule& rule, int entering, int destination,
                          int64_t at) {
    if (rule.bridge < 0) {
        m_cues.upcoming().push_back(std::move(next));
        return;
    }
    const int64_t bridgeExit = next.exitFrame;
    m_cues.upcoming().push_back(std::move(next));
    CueInstance& bridge = m_cues.upcoming().back();
    bridge.repeatsLeft = 1;
    bridge.cutFrame = bridgeExit;
    CueInstance after = m_cues.makeInstance(
        CueStart{.cue = destination, .syncFrame = bridgeExit, .pickup = true, .earliest = at});
    after.transitionFrom = m_setup.cueAt(entering).id;
    m_cues.upcoming().push_back(std::move(after));
}

int64_t Transitions::stop(const MusicFade& fade, ExitSync sync, int64_t at) {
    CueInstance* from = m_cues.governing(at, true);
    int64_t syncAt = at;
    if (from && from->cutFrame >= 0)
        syncAt = from->cutFrame;
    else if (from)
        syncAt = m_cues.syncFrame(*from, sync, 1, "", at, at);
    const MusicClock clock =
        from ? from->clock : MusicClock(TempoMap::constant(120.0), MeterMap{}, m_setup.rate(), at, 0.0);
    const int64_t fadeStart = std::max(at, syncAt + m_setup.offsetFrames(clock, syncAt, fade.offset));
    const int64_t fadeLength = m_setup.lengthFrames(clock, fadeStart, fade.length);
    m_cues.fadeOutLive(fadeStart, Fade{fadeLength, fade.curve});
    m_midi.stopAll(fadeStart + fadeLength, at);
    if (from) from->cutFrame = syncAt;
    m_cues.upcoming().push_back(CueTimeline::silence(syncAt));
    return fadeStart + fadeLength;
}

} // namespace segue::music::engine
