// Stems and intensity: the intensity ramp and the stem gains it drives.
//
// Threads: [control] only.
#include "engine/Stems.h"

#include <algorithm>
#include <cmath>

namespace segue::music::engine {

StemIntensity::StemIntensity(const MusicSetup& setup, MusicStats& stats)
    : m_setup(setup), m_stats(stats), m_from(setup.score->initialIntensity),
      m_to(setup.score->initialIntensity) {}

double StemIntensity::intensityAt(int64_t frame) const {
    if (m_length <= 0 || frame >= m_start + m_length) return frame < m_start ? m_from : m_to;
    if (frame <= m_start) return m_from;
    return m_from + (m_to - m_from) * double(frame - m_start) / double(m_length);
}

void StemIntensity::set(double intensity, int64_t rampFrames, int64_t frame) {
    m_from = intensityAt(frame);
    m_to = std::clamp(intensity, 0.0, 1.0);
    m_start = frame;
    m_length = std::max<int64_t>(0, rampFrames);
    m_nextTick = frame;
    m_ticksUntil = frame + m_length;
}

int64_t StemIntensity::tickAfter(int64_t frame) const {
    return (frame / m_setup.tickFrames + 1) * m_setup.tickFrames;
}

void StemIntensity::ticked(int64_t frame) {
    m_nextTick = frame >= m_ticksUntil ? kNever : tickAfter(frame);
}

double StemIntensity::curveDb(const Stem& stem, double intensity) {
    if (stem.curve.empty()) return stem.gainDb;
    double db = stem.curve.front().gainDb;
    if (intensity >= stem.curve.back().intensity) {
        db = stem.curve.back().gainDb;
    } else {
        for (size_t i = 1; i < stem.curve.size(); ++i) {
            const CurvePoint& a = stem.curve[i - 1];
            const CurvePoint& b = stem.curve[i];
            if (intensity < a.intensity) break;
            if (intensity <= b.intensity) {
                db = a.gainDb +
                     (b.gainDb - a.gainDb) * (intensity - a.intensity) / (b.intensity - a.intensity);
                break;
            }
        }
    }
    if (db <= -143.9) return -300.0; // silence
    return db + stem.gainDb;
}

void StemIntensity::setStemGain(StemVoice& sv, double targetDb, int64_t at, int64_t ramp) {
    if (std::fabs(targetDb - sv.targetDb) < 1e-9) return;
    sv.targetDb = targetDb;
    m_setup.out->setVoiceGain(sv.voice, targetDb, std::max(at, sv.startFrame), ramp);
    ++m_stats.commands;
}

void StemIntensity::updateStems(CueInstance& inst, StemChange kind, int64_t at, int64_t nextAt) {
    if (inst.cue < 0) return;
    const Cue& cue = m_setup.cueAt(inst.cue);
    for (StemVoice& sv : inst.stems) {
        const Stem& stem = cue.stems[size_t(sv.stem)];
        if (stem.changeAt != kind || stem.curve.empty()) continue;
        const int64_t stemRamp = std::max<int64_t>(1, m_setup.lengthFrames(inst.clock, at, stem.ramp));
        const double target =
            curveDb(stem, intensityAt(kind == StemChange::Immediate ? nextAt : at)) + cue.gainDb;
        const int64_t ramp = kind == StemChange::Immediate ? std::max(stemRamp, nextAt - at) : stemRamp;
        setStemGain(sv, target, at, ramp);
    }
}

} // namespace segue::music::engine
