#pragma once
// Voice management for instruments: a fixed pool of voices (no allocation after construction), note
// on/off with the sustain pedal, all-notes-off / all-sound-off, and a stealing policy. Header-only, [audio].
//
// Voice is the instrument's own type; it must provide
//   void start(int note, int velocity, int channel) noexcept;  // (re)starts, also on a stolen voice
//   void release() noexcept;                                   // note off: enter the release
//   void kill() noexcept;                                      // silence at once (all sound off)
//   bool active() const noexcept;                              // still sounding
//   float level() const noexcept;                              // rough loudness, for stealing
// and is rendered by the instrument (forEachActive).
//
// Stealing, when every voice sounds: the quietest released voice, else the oldest held one. A stolen
// voice is restarted by start(); making that click-free (a short fade) is the Voice's business.

#include "segue_plugin/cpp/Midi.h"

#include <array>
#include <cstdint>

namespace segue::sdk {

template <class Voice, int kVoices> class VoiceAllocator {
public:
    static_assert(kVoices > 0, "at least one voice");

    // [audio] Handles note on/off, sustain (CC 64), all notes off (123), all sound off (120), reset
    // controllers (121). Returns true when the message was a voice message it handled.
    bool handle(const MidiMessage& m) noexcept {
        switch (m.kind) {
        case MidiMessage::Kind::NoteOn: noteOn(m.data1, m.data2, m.channel); return true;
        case MidiMessage::Kind::NoteOff: noteOff(m.data1, m.channel); return true;
        case MidiMessage::Kind::ControlChange:
            if (m.data1 == kCcSustain) {
                setSustain(m.channel, m.data2 >= 64);
                return true;
            }
            if (m.data1 == kCcAllNotesOff) {
                releaseAll();
                return true;
            }
            if (m.data1 == kCcAllSoundOff) {
                killAll();
                return true;
            }
            if (m.data1 == kCcResetControllers) {
                for (auto& s : m_sustain) s = false;
                releaseSustained(-1);
                return true;
            }
            return false;
        default: return false;
        }
    }

    void noteOn(int note, int velocity, int channel) noexcept {
        // A second note-on of a held key retriggers that voice instead of stacking another one.
        int index = -1;
        for (int i = 0; i < kVoices; ++i)
            if (m_slots[i].held && m_slots[i].note == note && m_slots[i].channel == channel && m_voices[i].active()) {
                index = i;
                break;
            }
        if (index < 0) index = freeVoice();
        if (index < 0) {
            index = victim();
            ++m_stolen;
        }
        Slot& s = m_slots[size_t(index)];
        s.note = note, s.channel = channel, s.held = true, s.sustained = false, s.age = ++m_clock;
        m_voices[size_t(index)].start(note, velocity, channel);
    }
    void noteOff(int note, int channel) noexcept {
        for (int i = 0; i < kVoices; ++i) {
            Slot& s = m_slots[size_t(i)];
            if (!s.held || s.note != note || s.channel != channel) continue;
            s.held = false;
            if (m_sustain[size_t(channel & 15)]) s.sustained = true;
            else m_voices[size_t(i)].release();
        }
    }
    void setSustain(int channel, bool on) noexcept {
        m_sustain[size_t(channel & 15)] = on;
        if (!on) releaseSustained(channel);
    }
    void releaseAll() noexcept {
        for (int i = 0; i < kVoices; ++i) {
            if (m_slots[size_t(i)].held || m_slots[size_t(i)].sustained) m_voices[size_t(i)].release();
            m_slots[size_t(i)].held = m_slots[size_t(i)].sustained = false;
        }
    }
    void killAll() noexcept {
        for (int i = 0; i < kVoices; ++i) {
            m_voices[size_t(i)].kill();
            m_slots[size_t(i)] = Slot{};
        }
    }
    // [audio] Clears everything (plug-in reset).
    void reset() noexcept {
        killAll();
        for (auto& s : m_sustain) s = false;
        m_clock = 0;
    }

    template <class F> void forEachActive(F&& f) noexcept {
        for (int i = 0; i < kVoices; ++i)
            if (m_voices[size_t(i)].active()) f(m_voices[size_t(i)]);
    }
    bool anyActive() const noexcept {
        for (const Voice& v : m_voices)
            if (v.active()) return true;
        return false;
    }
    int activeCount() const noexcept {
        int n = 0;
        for (const Voice& v : m_voices) n += v.active() ? 1 : 0;
        return n;
    }
    uint64_t stolen() const noexcept { return m_stolen; }
    Voice& voice(int index) noexcept { return m_voices[size_t(index)]; }
    static constexpr int capacity() noexcept { return kVoices; }

private:
    struct Slot {
        int note = -1;
        int channel = 0;
        bool held = false;      // key down
        bool sustained = false; // key up while the pedal holds it
        uint64_t age = 0;       // start order
    };

    int freeVoice() const noexcept {
        for (int i = 0; i < kVoices; ++i)
            if (!m_voices[size_t(i)].active()) return i;
        return -1;
    }
    int victim() const noexcept {
        int best = -1;
        float bestLevel = 0.0f;
        for (int i = 0; i < kVoices; ++i) { // quietest released voice
            const Slot& s = m_slots[size_t(i)];
            if (s.held || s.sustained) continue;
            const float level = m_voices[size_t(i)].level();
            if (best < 0 || level < bestLevel) best = i, bestLevel = level;
        }
        if (best >= 0) return best;
        best = 0;
        for (int i = 1; i < kVoices; ++i) // oldest
            if (m_slots[size_t(i)].age < m_slots[size_t(best)].age) best = i;
        return best;
    }
    void releaseSustained(int channel) noexcept {
        for (int i = 0; i < kVoices; ++i) {
            Slot& s = m_slots[size_t(i)];
            if (!s.sustained || (channel >= 0 && s.channel != channel)) continue;
            s.sustained = false;
            m_voices[size_t(i)].release();
        }
    }

    std::array<Voice, kVoices> m_voices{};
    std::array<Slot, kVoices> m_slots{};
    std::array<bool, 16> m_sustain{};
    uint64_t m_clock = 0;
    uint64_t m_stolen = 0;
};

} // namespace segue::sdk
