// Stingers: their sync points, the boundary policy and the cooldown.
//
// Threads: [control] only.
#include "engine/Stingers.h"

#include <algorithm>
#include <cmath>

namespace segue::music::engine {

Stingers::Stingers(const MusicSetup& setup, CueTimeline& cues, MusicEventLog& log)
    : m_setup(setup), m_cues(cues), m_log(log), m_lastSync(setup.score->stingers.size(), -1) {}

int64_t Stingers::syncFrame(const Stinger& s, int64_t at) const {
    const CueInstance* inst = m_cues.governing(at, false);
    const int64_t lead = m_setup.pickupFrames[size_t(s.cue)];
    int64_t sync = at + lead;
    if (inst && inst->cue >= 0 && s.sync != StingerSync::Immediate) {
        const ExitSync kind = s.sync == StingerSync::NextGrid   ? ExitSync::NextGrid
                              : s.sync == StingerSync::NextBeat ? ExitSync::NextBeat
                              : s.sync == StingerSync::NextBar  ? ExitSync::NextBar
                                                                : ExitSync::NextMarker;
        sync = m_cues.syncFrame(*inst, kind, 1, "", at + lead, at);
        // Policy: never past the point where the next cue takes over; it moves to that boundary.
        int64_t boundary = inst->cutFrame >= 0 ? inst->cutFrame : inst->exitFrame;
        for (const CueInstance& u : m_cues.upcoming())
            if (u.syncFrame > at) {
                boundary = std::min(boundary, u.syncFrame);
                break;
            }
        if (boundary >= at) sync = std::min(sync, boundary);
    } else if (s.sync == StingerSync::Immediate) {
        sync = at;
    }
    return sync;
}

void Stingers::play(int index, int64_t at) {
    if (index < 0) return;
    const Stinger& s = m_setup.score->stingers[size_t(index)];
    const int64_t cooldown = int64_t(std::llround(s.cooldownSeconds * m_setup.rate()));
    const int64_t sync = syncFrame(s, at);
    // A trigger that lands on the sync frame of a play of this stinger still pending would double it: the
    // pending play takes it. Else the cooldown separates the sync points of two plays (what is heard).
    const char* reason = nullptr;
    for (const Pending& p : m_pending)
        if (p.stinger == index && p.frame == sync) reason = kStingerPending;
    const int64_t last = m_lastSync[size_t(index)];
    if (!reason && last >= 0 && std::llabs(sync - last) < cooldown) reason = kStingerCooldown;
    if (reason) {
        m_log.emit(MusicEvent{MusicEventType::StingerRejected, at, at, s.id, "", reason});
        ++m_log.stats.stingersRejected;
        return;
    }
    // Its voices and MIDI playbacks run on their own: the instance itself is not kept.
    m_cues.makeInstance(CueStart{.cue = s.cue,
                                 .syncFrame = sync,
                                 .pickup = s.sync != StingerSync::Immediate,
                                 .earliest = at,
                                 .busOverride = m_setup.stingerBuses[size_t(index)],
                                 .extraGainDb = s.gainDb,
                                 .isStinger = true});
    m_lastSync[size_t(index)] = sync;
    m_log.emit(MusicEvent{MusicEventType::StingerScheduled, sync, at, s.id});
    m_pending.push_back({sync, index});
    ++m_log.stats.stingersPlayed;
}

int64_t Stingers::nextFrame() const {
    int64_t next = kNever;
    for (const Pending& p : m_pending)
        next = std::min(next, p.frame);
    return next;
}

void Stingers::played(int64_t frame) {
    for (size_t i = 0; i < m_pending.size(); ++i)
        if (m_pending[i].frame == frame) {
            m_log.emit(MusicEvent{MusicEventType::StingerPlayed, frame, frame,
                                  m_setup.score->stingers[size_t(m_pending[i].stinger)].id});
            m_pending.erase(m_pending.begin() + long(i));
            break;
        }
}

} // namespace segue::music::engine
