// EBU R128 / ITU-R BS.1770 loudness through libebur128, and the signal statistics built on it.
//
// Conventions: dBFS is relative to a full-scale sample (1.0), so a full-scale sine has an RMS of
// -3.01 dBFS (no AES17 +3 dB offset). LUFS follows BS.1770: a 1 kHz sine of amplitude A in both channels of
// a stereo signal reads 20 log10(A) LUFS (EBU Tech 3341 case 1: -23 dBFS stereo reads -23.0 LUFS); the
// same sine in a mono signal reads 3.01 LU less.
//
// True peak: io/TruePeak.h, the interpolator libebur128 uses in vectors (libebur128 itself measures only
// the loudness: its true-peak mode cost 4x its loudness mode).
//
// Threads: [control][loader]; a meter is used by one thread at a time.

#include "segue/core/AudioFile.h"

#include "io/TruePeak.h"

#include <ebur128.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace segue {

namespace {

constexpr double silenceDb = -300.0;

double linearToDb(double linear) {
    return linear > 0.0 ? 20.0 * std::log10(linear) : silenceDb;
}

// The libebur128 channel of a speaker, by the BS.1770-4 weights: 1 within 60 degrees of the front
// (L, R, C, quad's front pair), 1.41 (+1.5 dB) from 60 to 120 degrees (Ls and Rs of 5.1 and 7.1), 1 behind
// (the back pairs of quad and 7.1); the LFE is left out.
int bs1770Channel(const spatial::SpeakerLayout& layout, int channel) {
    if (channel == layout.lfeChannel) return EBUR128_UNUSED;
    const double azimuth = layout.azimuthsDeg[size_t(channel)];
    const bool left = azimuth > 0.0;
    if (azimuth == 0.0) return EBUR128_CENTER;
    if (std::fabs(azimuth) < 60.0) return left ? EBUR128_LEFT : EBUR128_RIGHT;
    if (std::fabs(azimuth) <= 120.0) return left ? EBUR128_LEFT_SURROUND : EBUR128_RIGHT_SURROUND;
    return left ? EBUR128_Mp135 : EBUR128_Mm135;
}

} // namespace

struct LoudnessMeter::Impl {
    ebur128_state* state = nullptr;
    int channels = 0;
    std::unique_ptr<io::TruePeakMeter> truePeak;
    std::vector<float> sanitized; // non-finite samples replaced by zero, allocated on first need

    ~Impl() {
        if (state != nullptr) ebur128_destroy(&state);
    }
};

LoudnessMeter::LoudnessMeter(int channels, int sampleRate, std::optional<spatial::Layout> layout)
    : m_impl(std::make_unique<Impl>()) {
    if (channels < 1 || sampleRate < 1) return; // an unusable meter measures nothing: -300
    m_impl->channels = channels;
    m_impl->state = ebur128_init(unsigned(channels), static_cast<unsigned long>(sampleRate), EBUR128_MODE_I);
    if (m_impl->state != nullptr && layout && spatial::speakerLayout(*layout).channels == channels &&
        channels > 2)
        for (int c = 0; c < channels; ++c)
            ebur128_set_channel(m_impl->state, unsigned(c),
                                bs1770Channel(spatial::speakerLayout(*layout), c));
    m_impl->truePeak = std::make_unique<io::TruePeakMeter>(channels, sampleRate);
}

LoudnessMeter::~LoudnessMeter() = default;

void LoudnessMeter::add(const float* interleaved, int64_t frames) {
    if (m_impl->state == nullptr || interleaved == nullptr || frames <= 0) return;
    const int channels = m_impl->channels;
    const int64_t sampleCount = frames * channels;
    const bool allFinite =
        std::all_of(interleaved, interleaved + sampleCount, [](float s) { return std::isfinite(s); });
    if (allFinite) {
        ebur128_add_frames_float(m_impl->state, interleaved, size_t(frames));
        m_impl->truePeak->add(interleaved, frames);
        return;
    }
    // A NaN would poison every later block; measure it as silence instead.
    constexpr int64_t chunkFrames = 4096;
    m_impl->sanitized.resize(size_t(chunkFrames) * size_t(channels));
    for (int64_t done = 0; done < frames; done += chunkFrames) {
        const int64_t count = std::min(chunkFrames, frames - done);
        const float* source = interleaved + done * channels;
        std::transform(source, source + count * channels, m_impl->sanitized.begin(),
                       [](float s) { return std::isfinite(s) ? s : 0.0f; });
        ebur128_add_frames_float(m_impl->state, m_impl->sanitized.data(), size_t(count));
        m_impl->truePeak->add(m_impl->sanitized.data(), count);
    }
}

double LoudnessMeter::integratedLufs() const {
    if (m_impl->state == nullptr) return silenceDb;
    double lufs = 0.0;
    if (ebur128_loudness_global(m_impl->state, &lufs) != EBUR128_SUCCESS || !std::isfinite(lufs))
        return silenceDb;
    return lufs;
}

double LoudnessMeter::truePeakDbtp() const {
    if (m_impl->state == nullptr) return silenceDb;
    double peak = 0.0;
    for (int channel = 0; channel < m_impl->channels; ++channel)
        peak = std::max(peak, m_impl->truePeak->peak(channel));
    return linearToDb(peak);
}

SignalStats measureSignal(const float* interleaved, int64_t frames, int channels, int sampleRate) {
    SignalStats stats;
    stats.frames = std::max<int64_t>(frames, 0);
    stats.channels = std::max(channels, 0);
    if (interleaved == nullptr || frames <= 0 || channels < 1) return stats;

    const int64_t sampleCount = frames * channels;
    double sumSquares = 0.0;
    int64_t finiteCount = 0;
    float peak = 0.0f;
    for (int64_t i = 0; i < sampleCount; ++i) {
        const float sample = interleaved[i];
        if (!std::isfinite(sample)) {
            ++stats.nonFiniteSamples;
            continue;
        }
        peak = std::max(peak, std::fabs(sample));
        sumSquares += double(sample) * double(sample);
        ++finiteCount;
    }
    stats.peak = peak;
    stats.peakDbfs = linearToDb(peak);
    stats.rmsDbfs = finiteCount > 0 ? linearToDb(std::sqrt(sumSquares / double(finiteCount))) : silenceDb;

    LoudnessMeter meter(channels, sampleRate);
    meter.add(interleaved, frames);
    stats.integratedLufs = meter.integratedLufs();
    return stats;
}

} // namespace segue
