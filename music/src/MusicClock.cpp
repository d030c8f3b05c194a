// MusicClock, TempoMap and MeterMap: closed-form conversions between frames, seconds, beats and bars.
#include "segue/music/MusicClock.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace segue::music {

namespace {

// Seconds to play `beats` beats of a ramp that moves linearly in time from bpm0 to bpm1 over
// `lengthSeconds` (or of a constant tempo when lengthSeconds is 0 or the tempi are equal).
long double rampSeconds(long double bpm0, long double bpm1, long double lengthSeconds, long double beats) {
    if (lengthSeconds <= 0.0L || bpm1 == bpm0) return beats * 60.0L / bpm0;
    // beats(t) = (bpm0 t + a t^2) / 60 with a = (bpm1 - bpm0) / (2 T); solved stably for t.
    const long double a = (bpm1 - bpm0) / (2.0L * lengthSeconds);
    const long double disc = std::max(0.0L, bpm0 * bpm0 + 240.0L * a * beats);
    return 120.0L * beats / (bpm0 + std::sqrt(disc));
}

long double rampBeats(long double bpm0, long double bpm1, long double lengthSeconds, long double seconds) {
    if (lengthSeconds <= 0.0L || bpm1 == bpm0) return seconds * bpm0 / 60.0L;
    const long double a = (bpm1 - bpm0) / (2.0L * lengthSeconds);
    return (bpm0 * seconds + a * seconds * seconds) / 60.0L;
}

} // namespace

Result<TempoMap> TempoMap::create(const std::vector<TempoPoint>& points) {
    if (points.empty()) return makeError(ErrorCode::InvalidArgument, "tempo map: expected at least one point");
    TempoMap map;
    map.m_points = points;
    map.m_segments.clear();
    long double seconds = 0.0L;
    for (size_t i = 0; i < points.size(); ++i) {
        const TempoPoint& p = points[i];
        const std::string where = "tempo point " + std::to_string(i);
        if (i == 0 && p.beat != 0.0)
            return makeError(ErrorCode::InvalidArgument, where + ": expected the first point at beat 0");
        if (!(p.bpm >= 1.0 && p.bpm <= 1000.0))
            return makeError(ErrorCode::InvalidArgument, where + ": expected a tempo of 1..1000 bpm");
        if (p.rampBeats > 0.0 && !(p.rampToBpm >= 1.0 && p.rampToBpm <= 1000.0))
            return makeError(ErrorCode::InvalidArgument, where + ": expected a ramp target of 1..1000 bpm");
        const double next = i + 1 < points.size() ? points[i + 1].beat : INFINITY;
        if (next <= p.beat)
            return makeError(ErrorCode::InvalidArgument, where + ": expected points in increasing beat order");
        if (p.rampBeats < 0.0 || p.beat + p.rampBeats > next)
            return makeError(ErrorCode::InvalidArgument, where + ": expected the ramp to end before the next point");
        long double beat = p.beat;
        if (p.rampBeats > 0.0) {
            const long double len = 120.0L * p.rampBeats / ((long double)p.bpm + p.rampToBpm);
            map.m_segments.push_back({beat, seconds, p.bpm, p.rampToBpm, p.rampBeats, len});
            seconds += len;
            beat += p.rampBeats;
        }
        const long double hold = p.rampBeats > 0.0 ? p.rampToBpm : p.bpm;
        const long double holdBeats = std::isinf(next) ? 0.0L : (long double)next - beat;
        map.m_segments.push_back({beat, seconds, hold, hold, holdBeats, holdBeats * 60.0L / hold});
        seconds += holdBeats * 60.0L / hold;
    }
    return map;
}

TempoMap TempoMap::constant(double bpm) {
    TempoMap map;
    map.m_points = {TempoPoint{0.0, bpm}};
    map.m_segments = {Segment{0.0L, 0.0L, bpm, bpm, 0.0L, 0.0L}};
    return map;
}

const TempoMap::Segment& TempoMap::segmentAtBeat(long double beat) const noexcept {
    size_t i = 0;
    while (i + 1 < m_segments.size() && beat >= m_segments[i + 1].startBeat) ++i;
    return m_segments[i];
}

const TempoMap::Segment& TempoMap::segmentAtSeconds(long double seconds) const noexcept {
    size_t i = 0;
    while (i + 1 < m_segments.size() && seconds >= m_segments[i + 1].startSeconds) ++i;
    return m_segments[i];
}

long double TempoMap::secondsAtBeat(long double beat) const noexcept {
    if (beat < 0.0L) return beat * 60.0L / m_segments.front().bpm0; // pickups: the first tempo, backwards
    const Segment& s = segmentAtBeat(beat);
    return s.startSeconds + rampSeconds(s.bpm0, s.bpm1, s.bpm0 == s.bpm1 ? 0.0L : s.lengthSeconds, beat - s.startBeat);
}

long double TempoMap::beatAtSeconds(long double seconds) const noexcept {
    if (seconds < 0.0L) return seconds * m_segments.front().bpm0 / 60.0L;
    const Segment& s = segmentAtSeconds(seconds);
    return s.startBeat + rampBeats(s.bpm0, s.bpm1, s.bpm0 == s.bpm1 ? 0.0L : s.lengthSeconds, seconds - s.startSeconds);
}

double TempoMap::bpmAtBeat(double beat) const noexcept {
    if (beat < 0.0) return double(m_segments.front().bpm0);
    const Segment& s = segmentAtBeat(beat);
    if (s.bpm0 == s.bpm1 || s.lengthSeconds <= 0.0L) return double(s.bpm0);
    const long double t = secondsAtBeat(beat) - s.startSeconds;
    return double(s.bpm0 + (s.bpm1 - s.bpm0) * t / s.lengthSeconds);
}

Result<MeterMap> MeterMap::create(const std::vector<MeterPoint>& points) {
    if (points.empty() || points.front().bar != 0)
        return makeError(ErrorCode::InvalidArgument, "meter map: expected the first point at bar 0");
    MeterMap map;
    map.m_points = points;
    map.m_startBeats.clear();
    double beat = 0.0;
    for (size_t i = 0; i < points.size(); ++i) {
        const MeterPoint& p = points[i];
        if (p.beatsPerBar < 1 || p.beatsPerBar > 64 || p.beatUnit < 1 || p.beatUnit > 64)
            return makeError(ErrorCode::InvalidArgument,
                             "meter point " + std::to_string(i) + ": expected 1..64 beats of unit 1..64");
        if (i > 0) {
            if (p.bar <= points[i - 1].bar)
                return makeError(ErrorCode::InvalidArgument,
                                 "meter point " + std::to_string(i) + ": expected bars in increasing order");
            beat += double(p.bar - points[i - 1].bar) * points[i - 1].beatsPerBar;
        }
        map.m_startBeats.push_back(beat);
    }
    return map;
}

MeterMap MeterMap::simple(int beatsPerBar, int beatUnit) {
    MeterMap map;
    map.m_points = {MeterPoint{0, beatsPerBar, beatUnit}};
    map.m_startBeats = {0.0};
    return map;
}

double MeterMap::beatOfBar(int64_t bar) const noexcept {
    size_t i = 0;
    while (i + 1 < m_points.size() && bar >= m_points[i + 1].bar) ++i;
    return m_startBeats[i] + double(bar - m_points[i].bar) * m_points[i].beatsPerBar;
}

BarPosition MeterMap::positionAtBeat(double beat) const noexcept {
    size_t i = 0;
    while (i + 1 < m_points.size() && beat >= m_startBeats[i + 1]) ++i;
    const int per = m_points[i].beatsPerBar;
    const double rel = beat - m_startBeats[i];
    // A tiny tolerance so that a beat computed from its own frame counts as that beat, not the one before.
    const double bars = std::floor((rel + 1e-9) / per);
    return BarPosition{m_points[i].bar + int64_t(bars), std::max(0.0, rel - bars * per), per};
}

MusicClock::MusicClock(TempoMap tempo, MeterMap meter, int sampleRate, int64_t anchorFrame, double anchorBeat)
    : m_tempo(std::move(tempo)), m_meter(std::move(meter)), m_sampleRate(sampleRate), m_anchorFrame(anchorFrame),
      m_anchorBeat(anchorBeat), m_anchorSeconds(m_tempo.secondsAtBeat(anchorBeat)) {}

int64_t MusicClock::roundFrame(long double exactFrame) noexcept {
    return int64_t(std::ceil(exactFrame - kLandingToleranceFrames));
}

double MusicClock::beatAt(int64_t frame) const noexcept {
    const long double seconds = m_anchorSeconds + (long double)(frame - m_anchorFrame) / m_sampleRate;
    return double(m_tempo.beatAtSeconds(seconds));
}

int64_t MusicClock::frameOfBeat(double beat) const noexcept {
    const long double rel = (m_tempo.secondsAtBeat(beat) - m_anchorSeconds) * m_sampleRate;
    return m_anchorFrame + roundFrame(rel);
}

int64_t MusicClock::nextBeatFrame(int64_t frame) const noexcept {
    return nextGridFrame(frame, 1.0, 0.0);
}

int64_t MusicClock::nextGridFrame(int64_t frame, double gridBeats, double originBeat) const noexcept {
    if (!(gridBeats > 0.0)) return frame;
    double k = std::floor((beatAt(frame) - originBeat) / gridBeats);
    while (frameOfBeat(originBeat + k * gridBeats) < frame) k += 1.0;
    while (frameOfBeat(originBeat + (k - 1.0) * gridBeats) >= frame) k -= 1.0;
    return frameOfBeat(originBeat + k * gridBeats);
}

int64_t MusicClock::nextBarFrame(int64_t frame, int everyBars) const noexcept {
    everyBars = std::max(1, everyBars);
    const BarPosition p = positionAt(frame);
    int64_t bar = p.bar - 1;
    // Round down to a multiple of everyBars (bars counted from bar 0 of the clock), then walk forward.
    bar -= ((bar % everyBars) + everyBars) % everyBars;
    while (frameOfBar(bar) < frame) bar += everyBars;
    return frameOfBar(bar);
}

int64_t MusicClock::framesForBeats(int64_t frame, double beats) const noexcept {
    return std::max<int64_t>(0, frameOfBeat(beatAt(frame) + beats) - frame);
}

} // namespace segue::music
