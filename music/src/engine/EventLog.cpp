// The music's event output: the event log, event names and the recording output used by tests and reports.
//
// Threads: [control] only.
#include "engine/EventLog.h"

#include <cmath>

namespace segue::music {

const char* toString(MusicEventType type) noexcept {
    switch (type) {
    case MusicEventType::Beat:
        return "beat";
    case MusicEventType::Bar:
        return "bar";
    case MusicEventType::CueStart:
        return "cue_start";
    case MusicEventType::CueEnd:
        return "cue_end";
    case MusicEventType::Marker:
        return "marker";
    case MusicEventType::TransitionScheduled:
        return "transition_scheduled";
    case MusicEventType::TransitionPerformed:
        return "transition_performed";
    case MusicEventType::StingerScheduled:
        return "stinger_scheduled";
    case MusicEventType::StingerPlayed:
        return "stinger_played";
    case MusicEventType::StingerRejected:
        return "stinger_rejected";
    case MusicEventType::CategoryChanged:
        return "category_changed";
    case MusicEventType::Stopped:
        return "stopped";
    }
    return "?";
}

VoiceHandle RecordingMusicOutput::play(SoundHandle sound, const PlayParams& p) {
    ++count;
    const VoiceHandle voice{m_next++};
    if (m_keep)
        commands.push_back(
            {Kind::Play, voice, sound, p.startFrame, p.offsetFrames, p.gainDb, p.fadeIn.curve});
    return voice;
}

void RecordingMusicOutput::stop(VoiceHandle voice, const Fade& fade, int64_t atFrame) {
    ++count;
    if (m_keep) commands.push_back({Kind::Stop, voice, {}, atFrame, fade.frames, 0.0, fade.curve});
}

void RecordingMusicOutput::setVoiceGain(VoiceHandle voice, double gainDb, int64_t atFrame,
                                        int64_t rampFrames) {
    ++count;
    if (m_keep) commands.push_back({Kind::Gain, voice, {}, atFrame, rampFrames, gainDb, FadeCurve::Linear});
}

void RecordingMusicOutput::sendMidi(BusHandle bus, int insert, const uint8_t (&message)[3], int64_t atFrame) {
    ++count;
    if (m_keep) midi.push_back({atFrame, bus, insert, {message[0], message[1], message[2]}});
}

namespace engine {

void MusicEventLog::emit(MusicEvent e) {
    if (m_events.size() >= m_capacity) {
        ++stats.eventsDropped;
        return;
    }
    e.bar = m_musicBar;
    e.beat = m_musicBeat;
    m_events.push_back(std::move(e));
}

std::vector<MusicEvent> MusicEventLog::take() {
    std::vector<MusicEvent> out;
    out.swap(m_events);
    return out;
}

bool MusicEventLog::countBeat(int64_t frame, bool downbeat, double beatInBar) {
    if (frame == m_lastBeatFrame) return false;
    m_lastBeatFrame = frame;
    if (downbeat) {
        ++m_musicBar;
        m_musicBeat = 1;
    } else {
        m_musicBeat = int(std::floor(beatInBar + 1e-9)) + 1;
    }
    return true;
}

} // namespace engine
} // namespace segue::music
