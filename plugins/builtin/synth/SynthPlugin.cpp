// org.segue.synth: a polyphonic subtractive synthesizer.
//
// Per voice: two band-limited oscillators (polyBLEP saw and square, a triangle integrated from the
// band-limited square, a sine), a 12 dB/oct state-variable lowpass (segue/core/dsp/Svf.h) whose cutoff
// follows a filter envelope and the LFO, and an amplitude envelope (ADSR: linear attack, exponential
// decay and release). One LFO per instance (free-running, so voices stay in phase). Up to 16 voices
// ("polyphony"); when all sound, the quietest released voice is stolen, else the oldest; a stolen voice
// re-attacks from its current level, so stealing does not click. Pitch bend +-2 semitones; the mod wheel
// adds up to 50 cents of LFO vibrato.
#include "common/Builtin.h"
#include "segue/core/dsp/Svf.h"
#include "segue_plugin/cpp/Voices.h"

#include <algorithm>
#include <array>

namespace segue::builtin {

namespace {

using sdk::AudioBlock;
using sdk::MidiMessage;

enum : uint32_t {
    kWaveform,
    kOsc2Waveform,
    kOsc2DetuneCents,
    kOscMix,
    kCutoffHz,
    kResonance,
    kFilterEnvOctaves,
    kFilterAttackS,
    kFilterDecayS,
    kFilterSustain,
    kFilterReleaseS,
    kAmpAttackS,
    kAmpDecayS,
    kAmpSustain,
    kAmpReleaseS,
    kLfoRateHz,
    kLfoToPitchCents,
    kLfoToCutoffOctaves,
    kVelocityToAmp,
    kGainDb,
    kPolyphony,
};

const char* const kFeatures[] = {SEGUE_FEATURE_SYNTHESIZER, SEGUE_FEATURE_STEREO, nullptr};
constexpr int kMaxVoices = 16;

// The polyBLEP residual for a phase t in [0, 1) advancing dt per sample.
inline double polyBlep(double t, double dt) noexcept {
    if (t < dt) {
        t /= dt;
        return t + t - t * t - 1.0;
    }
    if (t > 1.0 - dt) {
        t = (t - 1.0) / dt;
        return t * t + t + t + 1.0;
    }
    return 0.0;
}

struct Oscillator {
    double phase = 0.0;
    double triangle =
        -1.0; // integrator state of the triangle (starts at its trough, in phase with the square)

    double next(int waveform, double dt) noexcept {
        double y;
        switch (waveform) {
        case 0:
            y = 2.0 * phase - 1.0 - polyBlep(phase, dt);
            break; // saw
        case 1:
        case 2: {
            double t2 = phase + 0.5;
            if (t2 >= 1.0) t2 -= 1.0;
            y = (phase < 0.5 ? 1.0 : -1.0) + polyBlep(phase, dt) - polyBlep(t2, dt); // square
            if (waveform == 2) { // triangle: leaky integral of the band-limited square
                triangle = dsp::flushTiny(triangle * (1.0 - 0.5 * dt) + 4.0 * dt * y);
                y = triangle;
            }
            break;
        }
        default:
            y = std::sin(2.0 * std::numbers::pi * phase);
            break;
        }
        phase += dt;
        if (phase >= 1.0) phase -= 1.0;
        return y;
    }
};

// Linear attack, exponential decay to sustain and release to silence (-80 dB ends the voice).
struct Envelope {
    enum class Stage : uint8_t { Idle, Attack, Decay, Sustain, Release };
    Stage stage = Stage::Idle;
    double level = 0.0;
    double attackStep = 1.0, decayCoefficient = 0.0, releaseCoefficient = 0.0, sustain = 1.0;

    void set(double sampleRate, double attackS, double decayS, double sustainLevel,
             double releaseS) noexcept {
        attackStep = 1.0 / std::max(1.0, attackS * sampleRate);
        decayCoefficient = std::exp(-1.0 / std::max(1.0, decayS * sampleRate / 4.6)); // -40 dB in decayS
        releaseCoefficient =
            std::exp(-1.0 / std::max(1.0, releaseS * sampleRate / 9.2)); // -80 dB in releaseS
        sustain = sustainLevel;
    }
    void start() noexcept { stage = Stage::Attack; }
    void release() noexcept {
        if (stage != Stage::Idle) stage = Stage::Release;
    }
    double next() noexcept {
        switch (stage) {
        case Stage::Idle:
            return 0.0;
        case Stage::Attack:
            level += attackStep;
            if (level >= 1.0) level = 1.0, stage = Stage::Decay;
            break;
        case Stage::Decay:
            level = sustain + (level - sustain) * decayCoefficient;
            if (level - sustain < 1e-5) level = sustain, stage = Stage::Sustain;
            break;
        case Stage::Sustain:
            level = sustain;
            break;
        case Stage::Release:
            level *= releaseCoefficient;
            if (level < 1e-4) level = 0.0, stage = Stage::Idle;
            break;
        }
        return level;
    }
};

struct SynthShared; // the instance's parameters, read by voices

struct Voice {
    const SynthShared* shared = nullptr;
    Oscillator osc1, osc2;
    Envelope amp, filter;
    dsp::SvfState svf;
    int note = 60;
    double velocity = 1.0;

    void start(int n, int v, int) noexcept;
    void release() noexcept {
        amp.release();
        filter.release();
    }
    void kill() noexcept {
        amp = Envelope{};
        filter = Envelope{};
        svf = {};
        osc1 = osc2 = Oscillator{};
        amp.stage = Envelope::Stage::Idle;
    }
    bool active() const noexcept { return amp.stage != Envelope::Stage::Idle; }
    float level() const noexcept { return float(amp.level); }
};

struct SynthShared {
    double sampleRate = 48000.0;
    double values[kPolyphony + 1] = {};
};

void Voice::start(int n, int v, int) noexcept {
    if (!active()) { // a fresh voice starts clean; a stolen or retriggered one keeps its level (no click)
        svf = {};
        osc1 = osc2 = Oscillator{};
        amp.level = filter.level = 0.0;
    }
    note = n;
    velocity = double(v) / 127.0;
    const double* p = shared->values;
    amp.set(shared->sampleRate, p[kAmpAttackS], p[kAmpDecayS], p[kAmpSustain], p[kAmpReleaseS]);
    filter.set(shared->sampleRate, p[kFilterAttackS], p[kFilterDecayS], p[kFilterSustain],
               p[kFilterReleaseS]);
    amp.start();
    filter.start();
}

class SynthPlugin final : public sdk::Plugin {
public:
    static const segue_plugin_descriptor descriptor;

    explicit SynthPlugin(const segue_host* host) : Plugin(host, &descriptor) {
        const std::vector<const char*> waves{"saw", "square", "triangle", "sine"};
        addParam(sdk::enumParam(kWaveform, "waveform", waves, 0));
        addParam(sdk::enumParam(kOsc2Waveform, "osc2_waveform", waves, 1));
        addParam(sdk::numberParam(kOsc2DetuneCents, "osc2_detune_cents", "cents", -1200.0, 1200.0, 7.0));
        addParam(sdk::numberParam(kOscMix, "osc_mix", "", 0.0, 1.0, 0.5));
        addParam(sdk::numberParam(kCutoffHz, "cutoff_hz", "Hz", 20.0, 20000.0, 2000.0));
        addParam(sdk::numberParam(kResonance, "resonance", "", 0.5, 20.0, 1.0));
        addParam(sdk::numberParam(kFilterEnvOctaves, "filter_env_octaves", "oct", -8.0, 8.0, 3.0));
        addParam(sdk::numberParam(kFilterAttackS, "filter_attack_s", "s", 0.0005, 10.0, 0.005));
        addParam(sdk::numberParam(kFilterDecayS, "filter_decay_s", "s", 0.001, 10.0, 0.3));
        addParam(sdk::numberParam(kFilterSustain, "filter_sustain", "", 0.0, 1.0, 0.2));
        addParam(sdk::numberParam(kFilterReleaseS, "filter_release_s", "s", 0.001, 10.0, 0.3));
        addParam(sdk::numberParam(kAmpAttackS, "amp_attack_s", "s", 0.0005, 10.0, 0.005));
        addParam(sdk::numberParam(kAmpDecayS, "amp_decay_s", "s", 0.001, 10.0, 0.2));
        addParam(sdk::numberParam(kAmpSustain, "amp_sustain", "", 0.0, 1.0, 0.7));
        addParam(sdk::numberParam(kAmpReleaseS, "amp_release_s", "s", 0.001, 10.0, 0.3));
        addParam(sdk::numberParam(kLfoRateHz, "lfo_rate_hz", "Hz", 0.01, 40.0, 5.0));
        addParam(sdk::numberParam(kLfoToPitchCents, "lfo_to_pitch_cents", "cents", 0.0, 1200.0, 0.0));
        addParam(sdk::numberParam(kLfoToCutoffOctaves, "lfo_to_cutoff_octaves", "oct", 0.0, 4.0, 0.0));
        addParam(sdk::numberParam(kVelocityToAmp, "velocity_to_amp", "", 0.0, 1.0, 0.7));
        addParam(sdk::numberParam(kGainDb, "gain_db", "dB", -60.0, 12.0, -12.0));
        addParam(sdk::steppedParam(kPolyphony, "polyphony", "voices", 1, kMaxVoices, kMaxVoices));
        setAudioPorts(0, 2, false);
        for (int i = 0; i < kMaxVoices; ++i)
            m_voices.voice(i).shared = &m_shared;
    }

private:
    bool activate(double sampleRate, uint32_t, uint32_t) override {
        m_shared.sampleRate = sampleRate;
        m_gain.setLength(sampleRate, 0.005);
        m_cutoff.setLength(sampleRate, 0.005);
        return true;
    }
    void reset() noexcept override {
        m_voices.reset();
        m_lfoPhase = 0.0;
        m_lfoRunning = false;
        m_bendSemitones = 0.0;
        m_modWheel = 0.0;
        m_gain.snap();
        m_cutoff.snap();
    }
    void paramChanged(uint32_t id, double value) noexcept override {
        if (id <= kPolyphony) m_shared.values[id] = value;
        if (id == kGainDb) m_gain.setTarget(dbToGain(value));
        if (id == kCutoffHz) m_cutoff.setTarget(std::log2(value));
    }
    void midi(const MidiMessage& m, uint32_t) noexcept override {
        if (m.kind == MidiMessage::Kind::NoteOn) {
            m_lfoRunning = true; // from the first note after a reset (not from the block a wake-up began)
            // Polyphony below the pool's size: steal before the pool is full.
            const int limit = int(m_shared.values[kPolyphony]);
            if (m_voices.activeCount() >= limit) stealOne();
        }
        if (m_voices.handle(m)) return;
        if (m.kind == MidiMessage::Kind::PitchBend)
            m_bendSemitones = 2.0 * double(m.pitchBend) / 8192.0;
        else if (m.kind == MidiMessage::Kind::ControlChange && m.data1 == sdk::kCcModWheel)
            m_modWheel = m.data2 / 127.0;
        else if (m.kind == MidiMessage::Kind::ControlChange && m.data1 == sdk::kCcResetControllers)
            m_bendSemitones = 0.0, m_modWheel = 0.0;
    }
    void stealOne() noexcept {
        // The quietest voice, released ones first (by level alone: released voices are quieter).
        Voice* victim = nullptr;
        m_voices.forEachActive([&](Voice& v) {
            const bool released = v.amp.stage == Envelope::Stage::Release;
            const bool victimReleased = victim && victim->amp.stage == Envelope::Stage::Release;
            if (!victim || (released && !victimReleased) ||
                (released == victimReleased && v.level() < victim->level()))
                victim = &v;
        });
        if (victim) victim->kill();
    }
    bool quiet() const noexcept override { return !m_voices.anyActive(); }

    void render(const AudioBlock& block) override {
        float* left = block.out(0);
        float* right = block.out(1);
        std::fill(left, left + block.frames, 0.0f);
        const double* p = m_shared.values;
        const double rate = m_shared.sampleRate;
        const double lfoStep = p[kLfoRateHz] / rate;
        const double detune = std::exp2(p[kOsc2DetuneCents] / 1200.0);
        const int wave1 = int(p[kWaveform]), wave2 = int(p[kOsc2Waveform]);
        const double mix = p[kOscMix];
        const double k = 1.0 / p[kResonance];
        const double velocityAmount = p[kVelocityToAmp];
        for (uint32_t i = 0; i < block.frames; ++i) {
            const double lfo = std::sin(2.0 * std::numbers::pi * m_lfoPhase);
            if (m_lfoRunning) m_lfoPhase += lfoStep;
            if (m_lfoPhase >= 1.0) m_lfoPhase -= 1.0;
            const double pitchCents = lfo * (p[kLfoToPitchCents] + 50.0 * m_modWheel);
            const double log2Cutoff = m_cutoff.next() + lfo * p[kLfoToCutoffOctaves];
            const double gain = m_gain.next();
            double sum = 0.0;
            m_voices.forEachActive([&](Voice& v) {
                const double semis = double(v.note - 69) + m_bendSemitones + pitchCents / 100.0;
                const double f = 440.0 * std::exp2(semis / 12.0);
                const double dt1 = std::min(f / rate, 0.45);
                const double dt2 = std::min(f * detune / rate, 0.45);
                const double osc = (1.0 - mix) * v.osc1.next(wave1, dt1) + mix * v.osc2.next(wave2, dt2);
                const double fenv = v.filter.next();
                const double cutoff =
                    std::clamp(std::exp2(log2Cutoff + fenv * p[kFilterEnvOctaves]), 20.0, 0.45 * rate);
                const double g = std::tan(std::numbers::pi * cutoff / rate);
                const dsp::SvfState::Outputs y = v.svf.step(dsp::SvfCoefficients::make(g, k), osc);
                const double a = v.amp.next() * (1.0 - velocityAmount + velocityAmount * v.velocity);
                sum += y.low * a;
            });
            left[i] = float(sum * gain);
        }
        std::copy(left, left + block.frames, right);
    }

    SynthShared m_shared;
    sdk::VoiceAllocator<Voice, kMaxVoices> m_voices;
    sdk::LinearSmoother m_gain, m_cutoff;
    double m_lfoPhase = 0.0;
    bool m_lfoRunning = false; // since the last reset, a note came
    double m_bendSemitones = 0.0;
    double m_modWheel = 0.0;
};

const segue_plugin_descriptor SynthPlugin::descriptor = {SEGUE_PLUGIN_VERSION_INIT,
                                                         "org.segue.synth",
                                                         "Segue Synth",
                                                         kVendor,
                                                         kVersion,
                                                         "Polyphonic subtractive synthesizer",
                                                         SEGUE_PLUGIN_INSTRUMENT,
                                                         kFeatures};

} // namespace

const segue_plugin_factory* synthFactory() {
    return sdk::factoryOf<SynthPlugin>();
}

} // namespace segue::builtin
