// Cue instances: a cue's stems turned into frame-stamped voices, the queue of what plays next, sync points.
//
// Threads: [control] only.
#include "engine/CueTimeline.h"

#include <algorithm>
#include <cmath>

namespace segue::music::engine {

CueTimeline::CueTimeline(const MusicSetup& setup, const StemIntensity& intensity, MidiPlayer& midi,
                         MusicEventLog& log)
    : m_setup(setup), m_intensity(intensity), m_midi(midi), m_log(log) {}

CueInstance CueTimeline::makeInstance(const CueStart& how) {
    CueInstance inst;
    inst.cue = how.cue;
    inst.syncFrame = how.syncFrame;
    inst.startBeat = how.startBeat;
    const Cue& cue = m_setup.cueAt(how.cue);
    inst.clock = MusicClock(cue.tempo, cue.meter, m_setup.rate(), how.syncFrame, how.startBeat);
    inst.exitFrame = inst.clock.frameOfBeat(cue.exitBeats);
    inst.repeatsLeft = cue.loops == 0 ? -1 : cue.loops;
    inst.nextBeat = std::ceil(how.startBeat - 1e-9);
    while (inst.nextMarker < cue.markers.size() && cue.markers[inst.nextMarker].beat < how.startBeat - 1e-9)
        ++inst.nextMarker;
    // The pickup rule: the files start pickupFrames before the sync frame, from their first sample.
    const bool withPickup = how.pickup && how.startBeat == 0.0;
    const int64_t pickupStart = how.syncFrame - m_setup.pickupFrames[size_t(how.cue)];
    int64_t voiceStart = withPickup ? pickupStart : how.syncFrame;
    if (how.fade.frames > 0 && how.fadeStart > voiceStart)
        voiceStart = how.fadeStart; // a fade-in skips what is before it
    voiceStart = std::max(voiceStart, how.earliest);
    const StemStart from =
        withPickup && voiceStart == pickupStart ? StemStart::FirstSample : StemStart::AtClock;
    inst.firstVoiceFrame = kNever;
    inst.endFrame = how.syncFrame;
    const double intensity = m_intensity.intensityAt(how.syncFrame);
    for (size_t s = 0; s < cue.stems.size(); ++s) {
        if (cue.stems[s].midi) {
            int64_t stopFrame = 0;
            inst.midi.push_back(m_midi.start(inst, how, int(s), voiceStart, &stopFrame));
            inst.firstVoiceFrame = std::min(inst.firstVoiceFrame, voiceStart);
            inst.endFrame = std::max(inst.endFrame, stopFrame);
            continue;
        }
        startAudioStem(inst, how, s, voiceStart, from, intensity);
    }
    if (inst.firstVoiceFrame == kNever) inst.firstVoiceFrame = how.syncFrame;
    return inst;
}

// Plays audio stem `s` of `inst` from `voiceStart` (false when the file has nothing left to play there).
bool CueTimeline::startAudioStem(CueInstance& inst, const CueStart& how, size_t s, int64_t voiceStart,
                                 StemStart from, double intensity) {
    const Cue& cue = m_setup.cueAt(how.cue);
    const Stem& stem = cue.stems[s];
    const MusicSound& sound = m_setup.stemSounds[size_t(how.cue)][s];
    const double ratio = double(sound.sampleRate) / double(m_setup.rate());
    const MusicClock source(cue.tempo, cue.meter, sound.sampleRate, 0, -cue.pickupBeats);
    const int64_t sourceAtSync = source.frameOfBeat(how.startBeat);
    int64_t start = voiceStart;
    // A whole pickup plays from the file's first sample. At the engine's rate that puts the file's frame
    // sourceAtSync (= pickupFrames) on the sync frame exactly; at another rate within one frame of its own.
    int64_t offset = from == StemStart::FirstSample
                         ? 0
                         : sourceAtSync + int64_t(std::llround(double(start - how.syncFrame) * ratio));
    if (offset < 0) { // the file starts later than asked (a pickup longer than the file's)
        start += int64_t(std::ceil(double(-offset) / ratio));
        offset = 0;
    }
    if (offset >= sound.frames) return false;
    Fade fadeIn{};
    if (how.fade.frames > 0)
        fadeIn = Fade{std::max<int64_t>(0, how.fade.frames - std::max<int64_t>(0, start - how.fadeStart)),
                      how.fade.curve};
    PlayParams params;
    params.bus = how.busOverride.valid() ? how.busOverride : m_setup.stemBuses[size_t(how.cue)][s];
    const double gainDb = how.isStinger ? stem.gainDb + cue.gainDb + how.extraGainDb
                                        : StemIntensity::curveDb(stem, intensity) + cue.gainDb;
    params.gainDb = gainDb;
    params.offsetFrames = offset;
    params.startFrame = start;
    params.fadeIn = fadeIn;
    const VoiceHandle voice = m_setup.out->play(sound.handle, params);
    ++m_log.stats.commands;
    int64_t end = start + int64_t(std::ceil(double(sound.frames - offset) / ratio - 1e-9));
    if (!how.isStinger && cue.tailBeats >= 0.0) {
        const int64_t stopAt = std::max(start, inst.clock.frameOfBeat(cue.exitBeats + cue.tailBeats));
        if (stopAt < end) {
            m_setup.out->stop(voice, {}, stopAt);
            ++m_log.stats.commands;
            end = stopAt;
        }
    }
    m_live.push_back({voice, start, end});
    inst.stems.push_back({voice, int(s), gainDb, start});
    inst.firstVoiceFrame = std::min(inst.firstVoiceFrame, start);
    inst.endFrame = std::max(inst.endFrame, end);
    return true;
}

CueInstance CueTimeline::silence(int64_t frame) {
    CueInstance inst;
    inst.cue = -1;
    inst.syncFrame = inst.firstVoiceFrame = inst.exitFrame = inst.endFrame = frame;
    return inst;
}

void CueTimeline::cancel(CueInstance& inst, int64_t at) {
    for (uint32_t id : inst.midi)
        m_midi.stop(id, at, at);
    for (const StemVoice& sv : inst.stems) {
        for (LiveVoice& lv : m_live)
            if (lv.voice == sv.voice) {
                m_setup.out->stop(sv.voice, {}, std::max(at, lv.startFrame));
                ++m_log.stats.commands;
                lv.endFrame = std::max(at, lv.startFrame);
            }
    }
}

CueInstance* CueTimeline::governing(int64_t at, bool cancelUncommitted) {
    if (cancelUncommitted) {
        size_t keep = 0;
        while (keep < m_upcoming.size() && m_upcoming[keep].cue >= 0 && m_upcoming[keep].firstVoiceFrame < at)
            ++keep;
        for (size_t i = keep; i < m_upcoming.size(); ++i)
            cancel(m_upcoming[i], at);
        m_upcoming.erase(m_upcoming.begin() + long(keep), m_upcoming.end());
        if (keep > 0) return &m_upcoming.back();
    } else {
        for (auto it = m_upcoming.rbegin(); it != m_upcoming.rend(); ++it)
            if (it->syncFrame <= at) return it->cue >= 0 ? &*it : nullptr;
    }
    return m_hasCurrent ? &m_current : nullptr;
}

int64_t CueTimeline::syncFrame(const CueInstance& inst, ExitSync sync, int everyBars,
                               const std::string& marker, int64_t from, int64_t request) const {
    const Cue& cue = m_setup.cueAt(inst.cue);
    int64_t frame = from;
    switch (sync) {
    case ExitSync::Immediate:
        frame = request;
        break;
    case ExitSync::NextGrid:
        frame = inst.clock.nextGridFrame(from, cue.gridBeats, 0.0);
        break;
    case ExitSync::NextBeat:
        frame = inst.clock.nextBeatFrame(from);
        break;
    case ExitSync::NextBar:
        frame = inst.clock.nextBarFrame(from, 1);
        break;
    case ExitSync::NextBars:
        frame = inst.clock.nextBarFrame(from, everyBars);
        break;
    case ExitSync::NextMarker:
    case ExitSync::NamedMarker: {
        frame = kNever;
        for (const CueMarker& m : cue.markers) {
            if (sync == ExitSync::NamedMarker && m.name != marker) continue;
            const int64_t f = inst.clock.frameOfBeat(m.beat);
            if (f >= from) {
                frame = f;
                break;
            }
        }
        break;
    }
    case ExitSync::ExitMarker:
        frame = std::max(inst.exitFrame, request);
        break;
    case ExitSync::CueEnd:
        return std::max(inst.endFrame, request);
    }
    if (frame > inst.exitFrame && inst.exitFrame >= request) frame = inst.exitFrame;
    return std::max(frame, request);
}

void CueTimeline::becomeCurrent(int64_t at) {
    CueInstance next = std::move(m_upcoming.front());
    m_upcoming.pop_front();
    if (m_hasCurrent) {
        MusicEvent e{MusicEventType::CueEnd, at, at, m_setup.cueAt(m_current.cue).id};
        m_log.emit(e);
    }
    m_hasCurrent = next.cue >= 0;
    if (!m_hasCurrent) {
        m_log.emit(MusicEvent{MusicEventType::Stopped, at, at});
        m_current = CueInstance{};
        return;
    }
    m_current = std::move(next);
    ++m_log.stats.cuesStarted;
    MusicEvent e{MusicEventType::CueStart, at, at, m_setup.cueAt(m_current.cue).id, m_current.transitionFrom};
    m_log.emit(e);
    if (!m_current.transitionFrom.empty()) {
        e.type = MusicEventType::TransitionPerformed;
        m_log.emit(e);
    }
}

void CueTimeline::fadeOutLive(int64_t fadeStart, const Fade& fade) {
    for (LiveVoice& lv : m_live) {
        if (lv.endFrame <= fadeStart) continue;
        m_setup.out->stop(lv.voice, fade, std::max(fadeStart, lv.startFrame));
        ++m_log.stats.commands;
        lv.endFrame = std::max(fadeStart, lv.startFrame) + fade.frames;
    }
}

void CueTimeline::forgetEnded(int64_t now) {
    m_live.erase(
        std::remove_if(m_live.begin(), m_live.end(), [&](const LiveVoice& v) { return v.endFrame < now; }),
        m_live.end());
}

} // namespace segue::music::engine
