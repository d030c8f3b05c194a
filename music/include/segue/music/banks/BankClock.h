#pragma once
// BankClock: where banks read musical time (beats, bars, grid lines) and the current key.
//
//   FixedBankClock       a MusicClock built from the "banks" section's "clock" object (a constant tempo
//                        and meter anchored at a frame) and its key.
//   MusicEngineBankClock an adapter over the music engine: its current cue's clock and key. Inline, so
//                        nothing links against the music engine unless the game uses it.
//
// Threads: [control] (clocks are read by the BankPlayer on the control thread).

#include "segue/music/MusicClock.h"
#include "segue/music/MusicEngine.h"
#include "segue/music/banks/Bank.h"

#include <string>

namespace segue::music {

class BankClock {
public:
    virtual ~BankClock() = default;
    // [control] The first frame >= `frame` on a beat / bar line / grid line.
    virtual int64_t nextBeatFrame(int64_t frame) const = 0;
    virtual int64_t nextBarFrame(int64_t frame) const = 0;
    virtual int64_t nextGridFrame(int64_t frame) const = 0;
    // [control] The musical key in effect ("A minor"); empty = none.
    virtual std::string currentKey() const = 0;
};

class FixedBankClock final : public BankClock {
public:
    FixedBankClock(const BankClockDesc& desc, int sampleRate);
    int64_t nextBeatFrame(int64_t frame) const override { return m_clock.nextBeatFrame(frame); }
    int64_t nextBarFrame(int64_t frame) const override { return m_clock.nextBarFrame(frame); }
    int64_t nextGridFrame(int64_t frame) const override { return m_clock.nextGridFrame(frame, m_gridBeats); }
    std::string currentKey() const override { return m_key; }
    const MusicClock& clock() const noexcept { return m_clock; }

private:
    MusicClock m_clock;
    double m_gridBeats = 1.0;
    std::string m_key;
};

// The music engine must outlive the adapter.
class MusicEngineBankClock final : public BankClock {
public:
    explicit MusicEngineBankClock(const MusicEngine& music) : m_music(music) {}
    int64_t nextBeatFrame(int64_t frame) const override { return m_music.nextBeatFrame(frame); }
    int64_t nextBarFrame(int64_t frame) const override { return m_music.nextBarFrame(frame); }
    int64_t nextGridFrame(int64_t frame) const override { return m_music.nextGridFrame(frame); }
    std::string currentKey() const override { return m_music.currentKey(); }

private:
    const MusicEngine& m_music;
};

} // namespace segue::music
