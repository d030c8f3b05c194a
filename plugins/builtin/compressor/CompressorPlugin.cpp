// org.segue.compressor: a feed-forward stereo-linked compressor / limiter with lookahead.
//
// Per frame: the detector takes the larger |x| of the two channels as it enters; the static curve gives
// the gain (dB) that level needs: above threshold_db the output rises 1/ratio dB per dB (the limiter mode:
// not at all), with a knee of knee_db centred on the threshold. The audio is delayed by the lookahead
// (lookahead_ms, rounded to frames: the declared latency), and the gain applied to a delayed frame is the
// lowest the curve asked for over the lookahead window (a running minimum), followed by the attack and
// release smoothing (one-pole, in dB). So the gain is already down when a peak leaves the delay. In the
// limiter mode the smoothed gain is also capped by the delayed frame's own need: no output peak exceeds
// the threshold (plus makeup).
//
// Sidechain (segue.sidechain/1, stereo): when the host connects one, the detector takes the larger |x| of
// the two sidechain channels instead of the input's; the gain still applies to the (delayed) input. The host
// aligns the sidechain with the input, and the sidechain's frame goes through the same lookahead window.
//
// The lookahead (and so the latency) is fixed at activate: a new lookahead_ms while active asks the host
// for a restart (host->request_restart) and applies after the next activate.
#include "common/Builtin.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <vector>

namespace segue::builtin {

namespace {

using sdk::AudioBlock;

enum : uint32_t {
    kMode,
    kThresholdDb,
    kRatio,
    kKneeDb,
    kAttackMs,
    kReleaseMs,
    kLookaheadMs,
    kMakeupDb,
    kBypass
};

const char* const kFeatures[] = {SEGUE_FEATURE_COMPRESSOR, SEGUE_FEATURE_LIMITER, SEGUE_FEATURE_STEREO,
                                 nullptr};
constexpr int kChannels = 2;
constexpr double kMaxLookaheadMs = 20.0;

// [any] The static curve: the gain in dB (<= 0) for an input level in dB.
inline double curveGainDb(double levelDb, double thresholdDb, double slope, double kneeDb) noexcept {
    const double over = levelDb - thresholdDb;
    if (kneeDb > 0.0 && 2.0 * std::fabs(over) <= kneeDb) {
        const double t = over + 0.5 * kneeDb;
        return -slope * t * t / (2.0 * kneeDb);
    }
    return over > 0.0 ? -slope * over : 0.0;
}

class CompressorPlugin final : public sdk::Plugin {
public:
    static const segue_plugin_descriptor descriptor;

    explicit CompressorPlugin(const segue_host* host) : Plugin(host, &descriptor) {
        addParam(sdk::enumParam(kMode, "mode", {"compressor", "limiter"}));
        addParam(sdk::numberParam(kThresholdDb, "threshold_db", "dB", -60.0, 0.0, -18.0));
        addParam(sdk::numberParam(kRatio, "ratio", "", 1.0, 50.0, 4.0));
        addParam(sdk::numberParam(kKneeDb, "knee_db", "dB", 0.0, 24.0, 6.0));
        addParam(sdk::numberParam(kAttackMs, "attack_ms", "ms", 0.05, 200.0, 5.0));
        addParam(sdk::numberParam(kReleaseMs, "release_ms", "ms", 5.0, 2000.0, 100.0));
        addParam(sdk::numberParam(kLookaheadMs, "lookahead_ms", "ms", 0.0, kMaxLookaheadMs, 5.0));
        addParam(sdk::numberParam(kMakeupDb, "makeup_db", "dB", 0.0, 24.0, 0.0));
        addParam(sdk::bypassParam(kBypass));
        setAudioPorts(kChannels, kChannels, false);
        setSidechain(kChannels);
    }

private:
    bool activate(double sampleRate, uint32_t, uint32_t) override {
        const size_t capacity = size_t(std::ceil(kMaxLookaheadMs * sampleRate / 1000.0)) + 2;
        for (auto& d : m_delay)
            d.assign(capacity, 0.0f);
        m_need.assign(capacity, 0.0);
        m_windowIndex.assign(capacity, 0);
        m_windowValue.assign(capacity, 0.0);
        m_makeup.setLength(sampleRate, 0.010);
        m_activating = true; // paramChanged(kLookaheadMs) of this activation sets the latency
        return true;
    }
    void reset() noexcept override {
        m_activating = false;
        for (auto& d : m_delay)
            std::fill(d.begin(), d.end(), 0.0f);
        std::fill(m_need.begin(), m_need.end(), 0.0);
        m_windowHead = m_windowTail = 0;
        m_frame = 0;
        m_gainDb = 0.0;
        m_makeup.snap();
    }
    void paramChanged(uint32_t id, double value) noexcept override {
        const double rate = sampleRate();
        switch (id) {
        case kAttackMs:
            m_attack = std::exp(-1000.0 / (value * rate));
            break;
        case kReleaseMs:
            m_release = std::exp(-1000.0 / (value * rate));
            // From the deepest reduction (100 dB: +40 dBFS into a -60 dB threshold) to the 1e-9 dB snap.
            m_restFrames.store(uint32_t(std::ceil(std::log(1e-9 / 100.0) / std::log(m_release))),
                               std::memory_order_relaxed);
            break;
        case kMakeupDb:
            m_makeup.setTarget(dbToGain(value));
            break;
        case kLookaheadMs: {
            const uint32_t frames = uint32_t(std::lround(value * rate / 1000.0));
            if (m_activating)
                m_lookahead = frames;
            else if (frames != m_lookahead)
                requestRestart();
            break;
        }
        default:
            break;
        }
        m_limiter = param(kMode) >= 0.5;
        m_slope = m_limiter ? 1.0 : 1.0 - 1.0 / param(kRatio);
    }
    uint32_t latencyFrames() const noexcept override { return m_lookahead; }
    // Silent input gives silent output after the lookahead, but the gain still releases: sleeping (which
    // resets) before it is back at 0 dB would change the next onset. So the tail runs until the gain is
    // at rest: the lookahead plus the release from the deepest reduction.
    uint32_t tailFrames() const noexcept override {
        return m_lookahead + 1 + m_restFrames.load(std::memory_order_relaxed);
    }

    void render(const AudioBlock& block) override {
        const size_t size = m_need.size();
        const double threshold = param(kThresholdDb), knee = m_limiter ? 0.0 : param(kKneeDb);
        const float* in[kChannels] = {block.in(0), block.in(1)};
        float* out[kChannels] = {block.out(0), block.out(1)};
        // The detector's input: the sidechain when one is connected, else the input itself.
        const float* key[kChannels] = {in[0], in[1]};
        if (block.sidechain)
            key[0] = block.sidechainIn(0),
            key[1] = block.sidechainIn(std::min<uint32_t>(1, block.sidechainChannels - 1));
        for (uint32_t i = 0; i < block.frames; ++i) {
            const float x0 = in[0][i], x1 = in[1][i];
            const double level = std::max(std::fabs(double(key[0][i])), std::fabs(double(key[1][i])));
            const double need =
                level > 1e-10 ? curveGainDb(20.0 * std::log10(level), threshold, m_slope, knee) : 0.0;
            // Running minimum of `need` over the last lookahead + 1 frames (monotonic queue on a ring).
            // Drop what left the window first, so it never holds more than lookahead + 1 < size entries.
            while (m_windowHead != m_windowTail &&
                   m_windowIndex[m_windowHead] + int64_t(m_lookahead) < m_frame)
                m_windowHead = (m_windowHead + 1) % size;
            while (m_windowTail != m_windowHead && m_windowValue[(m_windowTail + size - 1) % size] >= need)
                m_windowTail = (m_windowTail + size - 1) % size;
            m_windowIndex[m_windowTail] = m_frame;
            m_windowValue[m_windowTail] = need;
            m_windowTail = (m_windowTail + 1) % size;
            const double target = m_windowValue[m_windowHead];
            const double coefficient = target < m_gainDb ? m_attack : m_release;
            m_gainDb = target + (m_gainDb - target) * coefficient;
            if (std::fabs(m_gainDb) < 1e-9) m_gainDb = 0.0;
            // The delayed frame and what it needs.
            const size_t write = size_t(m_frame % int64_t(size));
            const size_t read = size_t((m_frame + int64_t(size) - int64_t(m_lookahead)) % int64_t(size));
            m_delay[0][write] = x0, m_delay[1][write] = x1;
            m_need[write] = need;
            double gainDb = m_gainDb;
            if (m_limiter) gainDb = std::min(gainDb, m_need[read]);
            const double gain = std::pow(10.0, gainDb / 20.0) * m_makeup.next();
            out[0][i] = float(m_delay[0][read] * gain);
            out[1][i] = float(m_delay[1][read] * gain);
            ++m_frame;
        }
    }

    // Allocated in activate; audio thread.
    std::array<std::vector<float>, kChannels> m_delay;
    std::vector<double> m_need;         // the curve's gain for each frame in the delay
    std::vector<int64_t> m_windowIndex; // the running minimum's queue: frame numbers ...
    std::vector<double> m_windowValue;  // ... and their needs, increasing from head to tail
    size_t m_windowHead = 0, m_windowTail = 0;
    int64_t m_frame = 0;
    double m_gainDb = 0.0;
    double m_attack = 0.0, m_release = 0.0, m_slope = 0.75;
    bool m_limiter = false;
    sdk::LinearSmoother m_makeup;
    // Set on [main] in activate.
    uint32_t m_lookahead = 0;
    std::atomic<uint32_t> m_restFrames{0}; // release to rest (paramChanged, read by tailFrames on any thread)
    bool m_activating = false;
};

const segue_plugin_descriptor CompressorPlugin::descriptor = {
    SEGUE_PLUGIN_VERSION_INIT,
    "org.segue.compressor",
    "Segue Compressor",
    kVendor,
    kVersion,
    "Compressor / limiter with lookahead (latency = lookahead)",
    SEGUE_PLUGIN_EFFECT,
    kFeatures};

} // namespace

const segue_plugin_factory* compressorFactory() {
    return sdk::factoryOf<CompressorPlugin>();
}

} // namespace segue::builtin
