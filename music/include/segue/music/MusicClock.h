#pragma once
// MusicClock: beats, bars and grid lines of music as a function of an int64 engine frame.
//
// Aims:
//   - A tempo map (constant tempi and linear ramps) and a meter map describe musical time in beats.
//     Positions are computed in closed form from the frame count and the maps, never accumulated, so
//     nothing drifts however long the music plays.
//   - One rounding rule everywhere. The exact position of beat b is a real frame x(b); "the frame of
//     beat b" is the first integer frame at or after it, with a tolerance for exact landings:
//         frameOfBeat(b) = ceil(x(b) - kLandingToleranceFrames)
//     A beat that lands exactly on a frame (to within 1e-6 frame) is on that frame; otherwise it sounds
//     on the next one. "0 frames of error" means the frame given by this rule.
//   - A clock is anchored: `anchorFrame` is the integer engine frame at which beat `anchorBeat` sounds.
//     The music engine anchors a new clock at every cue start, so the int64 anchor carries the hours and
//     the closed form only ever spans one cue.
//
// Units: beats are the meter's counted beat (the denominator note); tempo is in those beats per minute.
// Beat 0 is the cue's entry marker; negative beats (a pickup) extend the first tempo backwards.
//
// Threads: value types, [any] (no shared state).

#include "segue/core/Error.h"

#include <cstdint>
#include <vector>

namespace segue::music {

// A tempo change at `beat`. With rampBeats > 0 the tempo moves linearly in time from `bpm` to
// `rampToBpm` over the next `rampBeats` beats and then holds `rampToBpm` until the next change.
struct TempoPoint {
    double beat = 0.0;
    double bpm = 120.0;
    double rampToBpm = 0.0; // used when rampBeats > 0
    double rampBeats = 0.0;
};

class TempoMap {
public:
    TempoMap() : m_points{TempoPoint{}}, m_segments{Segment{0.0L, 0.0L, 120.0L, 120.0L, 0.0L, 0.0L}} {} // 120 bpm
    // [any] Points sorted by beat, the first at beat 0, tempi in 1..1000 bpm, ramps ending before the next
    // point. The message says which point is wrong.
    static Result<TempoMap> create(const std::vector<TempoPoint>& points);
    static TempoMap constant(double bpm);

    // [any] Seconds from beat 0 to `beat` (negative before it), closed form per segment.
    long double secondsAtBeat(long double beat) const noexcept;
    // [any] Inverse of secondsAtBeat.
    long double beatAtSeconds(long double seconds) const noexcept;
    double bpmAtBeat(double beat) const noexcept;
    const std::vector<TempoPoint>& points() const noexcept { return m_points; }

private:
    struct Segment {
        long double startBeat, startSeconds, bpm0, bpm1, lengthBeats, lengthSeconds; // length 0 = open
    };
    std::vector<TempoPoint> m_points;
    std::vector<Segment> m_segments; // ramps and holds in order; the last one is open-ended
    const Segment& segmentAtBeat(long double beat) const noexcept;
    const Segment& segmentAtSeconds(long double seconds) const noexcept;
};

// A meter change at bar `bar` (0-based bars from beat 0).
struct MeterPoint {
    int64_t bar = 0;
    int beatsPerBar = 4;
    int beatUnit = 4;
};

struct BarPosition {
    int64_t bar = 0;        // 0-based; negative in a pickup
    double beatInBar = 0.0; // 0-based, fractional
    int beatsPerBar = 4;
};

class MeterMap {
public:
    MeterMap() : m_points{MeterPoint{}}, m_startBeats{0.0} {}
    // [any] Points sorted by bar, the first at bar 0, 1..64 beats per bar, unit 1..64.
    static Result<MeterMap> create(const std::vector<MeterPoint>& points);
    static MeterMap simple(int beatsPerBar, int beatUnit);

    double beatOfBar(int64_t bar) const noexcept;
    BarPosition positionAtBeat(double beat) const noexcept;
    const std::vector<MeterPoint>& points() const noexcept { return m_points; }

private:
    std::vector<MeterPoint> m_points;
    std::vector<double> m_startBeats;
};

class MusicClock {
public:
    static constexpr long double kLandingToleranceFrames = 1e-6L;

    MusicClock() = default;
    MusicClock(TempoMap tempo, MeterMap meter, int sampleRate, int64_t anchorFrame = 0, double anchorBeat = 0.0);

    // [any] The rounding rule: the first integer frame at or after `exactFrame` (tolerance for exact landings).
    static int64_t roundFrame(long double exactFrame) noexcept;

    // [any] Exact beat position at the start of `frame`.
    double beatAt(int64_t frame) const noexcept;
    // [any] The frame of a beat position, by the rounding rule.
    int64_t frameOfBeat(double beat) const noexcept;
    int64_t frameOfBar(int64_t bar) const noexcept { return frameOfBeat(m_meter.beatOfBar(bar)); }
    BarPosition positionAt(int64_t frame) const noexcept { return m_meter.positionAtBeat(beatAt(frame)); }

    // [any] The first frame >= `frame` that is the frame of a whole beat / of a bar line (of a bar whose
    // index is a multiple of `everyBars`) / of a grid line (originBeat + k * gridBeats).
    int64_t nextBeatFrame(int64_t frame) const noexcept;
    int64_t nextBarFrame(int64_t frame, int everyBars = 1) const noexcept;
    int64_t nextGridFrame(int64_t frame, double gridBeats, double originBeat = 0.0) const noexcept;
    // [any] Frames from `frame` until `beats` beats later (for fades given in beats).
    int64_t framesForBeats(int64_t frame, double beats) const noexcept;

    const TempoMap& tempo() const noexcept { return m_tempo; }
    const MeterMap& meter() const noexcept { return m_meter; }
    int sampleRate() const noexcept { return m_sampleRate; }
    int64_t anchorFrame() const noexcept { return m_anchorFrame; }
    double anchorBeat() const noexcept { return m_anchorBeat; }

private:
    TempoMap m_tempo;
    MeterMap m_meter;
    int m_sampleRate = 48000;
    int64_t m_anchorFrame = 0;
    double m_anchorBeat = 0.0;
    long double m_anchorSeconds = 0.0L;
};

} // namespace segue::music
