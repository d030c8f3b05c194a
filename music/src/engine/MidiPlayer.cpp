// MIDI playback: the MIDI stems' clips sent to their instruments, frame by frame.
//
// Threads: [control] only.
#include "engine/MidiPlayer.h"

#include <algorithm>
#include <cmath>

namespace segue::music::engine {

MidiPlayer::MidiPlayer(const MusicSetup& setup, const StemIntensity& intensity, MusicStats& stats)
    : m_setup(setup), m_intensity(intensity), m_stats(stats) {}

uint32_t MidiPlayer::start(const CueInstance& inst, const CueStart& how, int stem, int64_t startFrame,
                           int64_t* stopFrame) {
    const Cue& cue = m_setup.cueAt(how.cue);
    MidiPlayback pb;
    pb.id = m_nextId++;
    pb.cue = how.cue;
    pb.stem = stem;
    pb.clip = cue.stems[size_t(stem)].midi.get();
    pb.clock = inst.clock;
    pb.bus = m_setup.stemBuses[size_t(how.cue)][size_t(stem)];
    pb.insert = m_setup.stemInserts[size_t(how.cue)][size_t(stem)];
    pb.isStinger = how.isStinger;
    pb.extraGainDb = how.extraGainDb;
    pb.startFrame = startFrame;
    double endBeat = pb.clip->endBeat;
    if (!how.isStinger && cue.tailBeats >= 0.0) endBeat = std::min(endBeat, cue.exitBeats + cue.tailBeats);
    pb.stopFrame = std::max(startFrame, inst.clock.frameOfBeat(endBeat));
    schedule(pb);
    *stopFrame = pb.stopFrame;
    m_plays.push_back(pb);
    return pb.id;
}

int64_t MidiPlayer::eventFrame(const MidiPlayback& pb, size_t i) const {
    return pb.clock.frameOfBeat(pb.clip->events[i].beat);
}

// Skips what lies before the start and finds the next frame the playback has something to do.
void MidiPlayer::schedule(MidiPlayback& pb) const {
    while (pb.cursor < pb.clip->events.size() && eventFrame(pb, pb.cursor) < pb.startFrame)
        ++pb.cursor;
    const int64_t next = pb.cursor < pb.clip->events.size() ? eventFrame(pb, pb.cursor) : kNever;
    pb.nextFrame = std::min(next, pb.stopFrame);
}

void MidiPlayer::stop(uint32_t id, int64_t frame, int64_t now) {
    for (MidiPlayback& pb : m_plays)
        if (pb.id == id && frame < pb.stopFrame) {
            pb.stopFrame = std::max(frame, now);
            schedule(pb);
        }
}

void MidiPlayer::stopAll(int64_t frame, int64_t now) {
    std::vector<uint32_t> ids;
    for (const MidiPlayback& pb : m_plays)
        ids.push_back(pb.id);
    for (uint32_t id : ids)
        stop(id, frame, now);
}

int64_t MidiPlayer::nextFrame() const {
    int64_t next = kNever;
    for (const MidiPlayback& pb : m_plays)
        next = std::min(next, pb.nextFrame);
    return next;
}

// The gain (dB) a MIDI stem's note-on at `frame` plays with: the curve read at the last point the
// stem allows a change (the note's frame, its beat or its bar line), plus the stem's and cue's gains.
double MidiPlayer::gainDb(const MidiPlayback& pb, int64_t frame) const {
    const Cue& cue = m_setup.cueAt(pb.cue);
    const Stem& stem = cue.stems[size_t(pb.stem)];
    if (pb.isStinger) return stem.gainDb + cue.gainDb + pb.extraGainDb;
    int64_t at = frame;
    if (stem.changeAt != StemChange::Immediate) {
        const double beat = pb.clock.beatAt(frame);
        double from = std::floor(beat + 1e-9);
        if (stem.changeAt == StemChange::Bar) from = beat - pb.clock.meter().positionAtBeat(beat).beatInBar;
        at = std::min(frame, pb.clock.frameOfBeat(from));
    }
    return StemIntensity::curveDb(stem, m_intensity.intensityAt(at)) + cue.gainDb;
}

void MidiPlayer::send(const MidiPlayback& pb, uint8_t status, uint8_t data1, uint8_t data2, int64_t frame) {
    const uint8_t message[3] = {status, data1, data2};
    m_setup.out->sendMidi(pb.bus, pb.insert, message, frame);
    ++m_stats.midiMessages;
    ++m_stats.commands;
}

void MidiPlayer::event(MidiPlayback& pb, const midi::MidiClipEvent& e, int64_t frame) {
    const uint8_t status = e.bytes[0], type = status & 0xF0, channel = status & 0x0F;
    uint8_t& held = pb.held[size_t(channel) * 128 + (e.bytes[1] & 0x7F)];
    switch (type) {
    case 0x90: {
        const double db = gainDb(pb, frame);
        if (db <= -143.9 || held == 255) return;
        const long velocity = std::min(127L, std::lround(double(e.bytes[2]) * std::pow(10.0, db / 20.0)));
        if (velocity < 1) return; // too quiet to sound: the note (and its note-off) is left out
        send(pb, status, e.bytes[1], uint8_t(velocity), frame);
        ++held;
        return;
    }
    case 0x80:
        if (held == 0) return; // its note-on was left out
        send(pb, status, e.bytes[1], e.bytes[2], frame);
        --held;
        return;
    case 0xB0:
        if (e.bytes[1] == 64)
            pb.sustained = e.bytes[2] >= 64 ? uint16_t(pb.sustained | (1u << channel))
                                            : uint16_t(pb.sustained & ~(1u << channel));
        break;
    case 0xE0:
        pb.bent = (e.bytes[1] == 0 && e.bytes[2] == 64) ? uint16_t(pb.bent & ~(1u << channel))
                                                        : uint16_t(pb.bent | (1u << channel));
        break;
    default:
        break;
    }
    send(pb, status, e.bytes[1], e.bytes[2], frame);
}

// Releases everything the playback holds at its stop frame.
void MidiPlayer::release(MidiPlayback& pb) {
    const int64_t at = pb.stopFrame;
    for (size_t i = 0; i < pb.held.size(); ++i) {
        for (; pb.held[i] > 0; --pb.held[i]) {
            send(pb, uint8_t(0x80 | (i / 128)), uint8_t(i % 128), 0, at);
            ++m_stats.midiNotesCut;
        }
    }
    for (uint8_t ch = 0; ch < 16; ++ch) {
        if (pb.sustained & (1u << ch)) send(pb, uint8_t(0xB0 | ch), 64, 0, at);
        if (pb.bent & (1u << ch)) send(pb, uint8_t(0xE0 | ch), 0, 64, at);
    }
}

void MidiPlayer::step(int64_t frame) {
    for (MidiPlayback& pb : m_plays) {
        if (pb.nextFrame != frame) continue;
        while (pb.cursor < pb.clip->events.size() && frame < pb.stopFrame &&
               eventFrame(pb, pb.cursor) == frame)
            event(pb, pb.clip->events[pb.cursor++], frame);
        if (frame >= pb.stopFrame) {
            release(pb);
            pb.nextFrame = kNever;
            pb.clip = nullptr;
        } else {
            schedule(pb);
        }
    }
    m_plays.erase(std::remove_if(m_plays.begin(), m_plays.end(),
                                 [](const MidiPlayback& pb) { return pb.clip == nullptr; }),
                  m_plays.end());
}

} // namespace segue::music::engine
