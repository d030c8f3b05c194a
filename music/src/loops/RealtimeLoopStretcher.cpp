// RealtimeLoopStretcher: Rubber Band's real-time mode, primed with real audio, with drift feedback.
#include "segue/music/loops/RealtimeLoopStretcher.h"

#include "RubberBandOffline.h"

#include <rubberband/RubberBandStretcher.h>

#include <algorithm>
#include <cmath>

namespace segue::music {

using RubberBand::RubberBandStretcher;

struct RealtimeLoopStretcher::Impl {
    // ---- immutable after create ----
    std::shared_ptr<const std::vector<float>> audio;
    int64_t loopFrames = 0;
    RealtimeStretchConfig config;
    double horizonFrames = 0.0; // drift that earns a 1 % nudge x 100

    // ---- stretch worker only ----
    std::unique_ptr<RubberBandStretcher> stretcher;
    std::vector<std::vector<float>> planarIn, planarOut;
    std::vector<float*> inPointers, outPointers;
    int64_t readFrame = 0; // next source frame to feed, inside the loop
    int64_t toDrop = 0;    // start-delay frames still to discard
    double lastRatioSet = 0.0;
    double leadFrames = 0.0; // input buffered inside Rubber Band at the start (baseline of the drift)
    bool leadKnown = false;
    double leadSum = 0.0;
    int64_t leadSamples = 0;
};

RealtimeLoopStretcher::RealtimeLoopStretcher(std::unique_ptr<Impl> impl) : m_impl(std::move(impl)) {}
RealtimeLoopStretcher::~RealtimeLoopStretcher() = default;

Result<std::unique_ptr<RealtimeLoopStretcher>>
RealtimeLoopStretcher::create(std::shared_ptr<const std::vector<float>> audio, int64_t loopFrames,
                              const RealtimeStretchConfig& config) {
    if (!audio || loopFrames <= 0 || config.channels < 1 || config.channels > 2 ||
        int64_t(audio->size()) < loopFrames * config.channels)
        return makeError(ErrorCode::InvalidArgument, "real-time stretcher: expected a loop of at least one frame");
    if (!(config.initialTimeRatio >= 0.25 && config.initialTimeRatio <= 4.0) ||
        !(config.pitchScale >= 0.25 && config.pitchScale <= 4.0))
        return makeError(ErrorCode::InvalidArgument, "real-time stretcher: ratio and pitch scale must be 0.25..4");
    auto impl = std::make_unique<Impl>();
    impl->audio = std::move(audio);
    impl->loopFrames = loopFrames;
    impl->config = config;
    impl->config.maxProcessFrames = std::clamp(config.maxProcessFrames, 16, 16384);
    impl->horizonFrames = 2.0 * config.sampleRate;
    impl->stretcher = std::make_unique<RubberBandStretcher>(
        size_t(config.sampleRate), size_t(config.channels),
        detail::rubberBandOptions(config.quality, config.channels, true) &
            ~(config.pitchHighConsistency ? 0 : int(RubberBandStretcher::OptionPitchHighConsistency)),
        config.initialTimeRatio, config.pitchScale);
    impl->stretcher->setMaxProcessSize(size_t(impl->config.maxProcessFrames));
    impl->lastRatioSet = config.initialTimeRatio;
    const size_t block = size_t(impl->config.maxProcessFrames);
    impl->planarIn.assign(size_t(config.channels), std::vector<float>(block));
    impl->planarOut.assign(size_t(config.channels), std::vector<float>(block));
    for (int c = 0; c < config.channels; ++c) {
        impl->inPointers.push_back(impl->planarIn[size_t(c)].data());
        impl->outPointers.push_back(impl->planarOut[size_t(c)].data());
    }
    int64_t start = config.startFrame % loopFrames;
    if (start < 0) start += loopFrames;

    auto self = std::unique_ptr<RealtimeLoopStretcher>(new RealtimeLoopStretcher(std::move(impl)));
    Impl& m = *self->m_impl;
    // Prime with the real audio that precedes the start (wrapped), not silence.
    self->m_startPadFrames = int64_t(m.stretcher->getPreferredStartPad());
    self->m_startDelayFrames = int64_t(m.stretcher->getStartDelay());
    m.readFrame = ((start - self->m_startPadFrames) % loopFrames + loopFrames) % loopFrames;
    self->feed(self->m_startPadFrames);
    self->m_inputFrames = 0; // the pad is not part of the loop's timeline
    m.toDrop = self->m_startDelayFrames;
    return self;
}

void RealtimeLoopStretcher::feed(int64_t frames) {
    Impl& m = *m_impl;
    const int channels = m.config.channels;
    const float* source = m.audio->data();
    while (frames > 0) {
        const int64_t count = std::min<int64_t>(frames, m.config.maxProcessFrames);
        for (int64_t i = 0; i < count; ++i) {
            for (int c = 0; c < channels; ++c)
                m.planarIn[size_t(c)][size_t(i)] = source[size_t(m.readFrame * channels + c)];
            if (++m.readFrame == m.loopFrames) m.readFrame = 0;
        }
        m.stretcher->process(m.inPointers.data(), size_t(count), false);
        m_inputFrames += count;
        frames -= count;
    }
}

double RealtimeLoopStretcher::driftFrames() const noexcept {
    const Impl& m = *m_impl;
    return double(m_inputFrames) - m_idealInputFrames - (m.leadKnown ? m.leadFrames : 0.0);
}

double RealtimeLoopStretcher::sourcePositionFrames() const noexcept {
    const Impl& m = *m_impl;
    const double position = double(m.config.startFrame) + m_idealInputFrames;
    return position - std::floor(position / double(m.loopFrames)) * double(m.loopFrames);
}

int64_t RealtimeLoopStretcher::latencyFrames() const noexcept {
    return int64_t(m_impl->stretcher->getStartDelay());
}

void RealtimeLoopStretcher::render(float* out, int64_t frames, double timeRatio) {
    Impl& m = *m_impl;
    const int channels = m.config.channels;
    if (!(timeRatio >= 0.25 && timeRatio <= 4.0)) timeRatio = std::clamp(std::isfinite(timeRatio) ? timeRatio : 1.0, 0.25, 4.0);

    // Baseline: the lead Rubber Band keeps over the ideal, averaged over the first second of output.
    const double sampleRate = double(m.config.sampleRate);
    if (!m.leadKnown && m_outputFrames >= int64_t(sampleRate / 4)) {
        m.leadSum += double(m_inputFrames) - m_idealInputFrames;
        ++m.leadSamples;
        if (m_outputFrames >= int64_t(sampleRate)) {
            m.leadFrames = m.leadSum / double(m.leadSamples);
            m.leadKnown = true;
        }
    }
    double ratio = timeRatio;
    if (m.config.correctDrift && m.leadKnown) {
        const double nudge = std::clamp(driftFrames() / m.horizonFrames, -kMaxCorrection, kMaxCorrection);
        ratio = timeRatio * (1.0 + nudge);
    }
    if (ratio != m.lastRatioSet) {
        m.stretcher->setTimeRatio(ratio);
        m.lastRatioSet = ratio;
    }

    int64_t written = 0;
    while (written < frames) {
        const int available = m.stretcher->available();
        if (available > 0) {
            const int64_t wanted = m.toDrop > 0 ? m.toDrop : frames - written;
            const size_t count = size_t(std::min<int64_t>({int64_t(available), wanted, m.config.maxProcessFrames}));
            const size_t got = m.stretcher->retrieve(m.outPointers.data(), count);
            if (m.toDrop > 0) {
                m.toDrop -= int64_t(got);
                continue;
            }
            for (size_t i = 0; i < got; ++i)
                for (int c = 0; c < channels; ++c)
                    out[size_t((written + int64_t(i)) * channels + c)] = m.planarOut[size_t(c)][i];
            written += int64_t(got);
            continue;
        }
        const size_t required = m.stretcher->getSamplesRequired();
        feed(std::max<int64_t>(1, std::min<int64_t>(int64_t(required), m.config.maxProcessFrames)));
    }
    m_outputFrames += frames;
    m_idealInputFrames += double(frames) / timeRatio;
}

} // namespace segue::music
