// segue-make-assets: synthesises the bundled demo content of Segue (content/sounds/) from code.
//
// Aims:
//   - Every sound is made here, from oscillators, noise and small filters written for this tool: no
//     recorded or downloaded material.
//   - Deterministic: fixed seeds, a private PRNG, oscillators evaluated from the integer frame index (no
//     phase accumulated in floating point), and the writer's seeded dither. Running the tool twice writes
//     identical files on the same platform.
//   - Small: a few hundred KB of WAV plus one FLAC stem.
//
// Loop design:
//   - pad-loop.wav is 4 s (2 bars at 120 bpm) at 22050 Hz = 88200 frames. Every partial is a multiple of
//     0.25 Hz and its phase is computed exactly in integers, so each one completes a whole number of
//     cycles in the file, and every amplitude LFO completes a whole number of periods: frame 88200 would
//     equal frame 0, and the loop is seamless by construction.
//   - ambience.flac is 20 s at 22050 Hz. Its drone is periodic in 20 s by the same rule; its noise layer is
//     rendered 1 s longer and the extra second is crossfaded (equal power) into the first second.
//
// Acid loops (content/loops/, 22.05 kHz mono, one bar of 4/4 each): every loop is rendered with its notes'
// tails running past the bar and folded back onto its start (sample i + N added to sample i), so the bar
// is periodic; the pad uses partials with whole cycles in the bar. Each file is tagged with an acid chunk
// by segue::music::tagLoopFile (the code behind `segue loop tag`): drums without a root note, bass and pad
// with one. Tempos are chosen so that one bar is a whole number of frames (22050 x 240 / bpm).
//
// Usage: segue-make-assets OUTDIR [LOOPDIR]   (LOOPDIR defaults to OUTDIR/../loops)
//
// Threads: a single-threaded command-line tool; everything runs on its [control] thread.

#include "segue/core/AudioFile.h"
#include "segue/music/loops/LoopMetadata.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;

// ---------------------------------------------------------------------------------------------------
// Building blocks

// splitmix64: a tiny, well-mixed, seedable generator (so the tool does not depend on the standard
// library's distribution implementations, which may differ between vendors).
class NoiseSource {
public:
    explicit NoiseSource(uint64_t seed) : m_state(seed) {}

    uint64_t nextBits() {
        m_state += 0x9E3779B97F4A7C15ull;
        uint64_t z = m_state;
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    // Uniform in [0, 1).
    double nextUnit() { return double(nextBits() >> 11) * (1.0 / 9007199254740992.0); }
    // Uniform in [-1, 1).
    double nextBipolar() { return 2.0 * nextUnit() - 1.0; }

private:
    uint64_t m_state;
};

// sin(2 pi cycles), with the argument reduced first so large frame indices keep their precision.
double sinCycles(double cycles) {
    return std::sin(kTwoPi * (cycles - std::floor(cycles)));
}

// A sine at `frequencyHz` evaluated at frame `frame` directly from the index.
double sineAt(double frequencyHz, int64_t frame, int sampleRate, double phaseCycles = 0.0) {
    return sinCycles(frequencyHz * double(frame) / double(sampleRate) + phaseCycles);
}

// Exact phase in cycles of a partial of `quarterHz` / 4 Hz times `harmonic` at `frame`: the product is
// reduced modulo one period in integers, so the phase is exactly periodic.
double quarterHzCycles(int64_t quarterHz, int64_t harmonic, int64_t frame, int sampleRate) {
    const int64_t period = int64_t{4} * sampleRate;
    const int64_t numerator = (quarterHz * harmonic % period) * (frame % period) % period;
    return double(numerator) / double(period);
}

// First-order lowpass: y += a (x - y), with a from the cutoff by the impulse-invariant rule.
class OnePoleLowpass {
public:
    void setCutoff(double cutoffHz, int sampleRate) {
        m_coefficient = 1.0 - std::exp(-kTwoPi * cutoffHz / double(sampleRate));
    }
    double process(double input) {
        m_state += m_coefficient * (input - m_state);
        return m_state;
    }

private:
    double m_coefficient = 1.0;
    double m_state = 0.0;
};

// First-order highpass: the input minus its one-pole lowpass.
class OnePoleHighpass {
public:
    void setCutoff(double cutoffHz, int sampleRate) { m_lowpass.setCutoff(cutoffHz, sampleRate); }
    double process(double input) { return input - m_lowpass.process(input); }

private:
    OnePoleLowpass m_lowpass;
};

// Two-integrator state-variable filter, discretised with the trapezoidal rule (stable at any cutoff
// below Nyquist). Gives lowpass, bandpass and highpass outputs of one state.
class StateVariableFilter {
public:
    struct Outputs {
        double lowpass;
        double bandpass;
        double highpass;
    };

    void setCutoff(double cutoffHz, double q, int sampleRate) {
        const double clampedHz = std::clamp(cutoffHz, 10.0, 0.49 * double(sampleRate));
        m_g = std::tan(kPi * clampedHz / double(sampleRate));
        m_damping = 1.0 / q;
    }

    Outputs process(double input) {
        // Solve the implicit trapezoidal step for the bandpass state, then update both integrators.
        const double highpass =
            (input - (m_damping + m_g) * m_band - m_low) / (1.0 + m_g * (m_damping + m_g));
        const double bandStep = m_g * highpass;
        const double bandpass = m_band + bandStep;
        m_band = bandpass + bandStep;
        const double lowStep = m_g * bandpass;
        const double lowpass = m_low + lowStep;
        m_low = lowpass + lowStep;
        return {lowpass, bandpass, highpass};
    }

private:
    double m_g = 0.1;
    double m_damping = 1.0;
    double m_band = 0.0;
    double m_low = 0.0;
};

// A mono or stereo sound, interleaved.
struct Asset {
    std::string fileName;
    segue::FileFormat format = segue::FileFormat::Wav;
    int sampleRate = 44100;
    int channels = 1;
    uint64_t ditherSeed = 1;
    std::vector<float> samples{};
};

int64_t framesOf(const Asset& asset) {
    return int64_t(asset.samples.size()) / asset.channels;
}

int64_t framesForSeconds(double seconds, int sampleRate) {
    return int64_t(std::llround(seconds * sampleRate));
}

// Scales so the largest |sample| is `peakDbfs`.
void normalizePeak(std::vector<float>& samples, double peakDbfs) {
    float peak = 0.0f;
    for (float sample : samples)
        peak = std::max(peak, std::fabs(sample));
    if (peak <= 0.0f) return;
    const double scale = std::pow(10.0, peakDbfs / 20.0) / double(peak);
    for (float& sample : samples)
        sample = float(double(sample) * scale);
}

// Raised-cosine fade-in over the first `fadeInFrames` and fade-out over the last `fadeOutFrames`, so a
// one-shot starts and ends at zero without a click.
void applyEdgeFades(std::vector<float>& samples, int channels, int64_t fadeInFrames, int64_t fadeOutFrames) {
    const int64_t frames = int64_t(samples.size()) / channels;
    for (int64_t frame = 0; frame < frames; ++frame) {
        double gain = 1.0;
        if (frame < fadeInFrames) gain *= 0.5 - 0.5 * std::cos(kPi * double(frame) / double(fadeInFrames));
        const int64_t fromEnd = frames - 1 - frame;
        if (fromEnd < fadeOutFrames)
            gain *= 0.5 - 0.5 * std::cos(kPi * double(fromEnd) / double(fadeOutFrames));
        for (int channel = 0; channel < channels; ++channel) {
            float& sample = samples[size_t(frame * channels + channel)];
            sample = float(double(sample) * gain);
        }
    }
}

// ---------------------------------------------------------------------------------------------------
// Drums

// Kick: a sine swept from about 460 Hz down to 48 Hz (fast click-like start, slower body drop), a short
// filtered noise click, soft saturation.
Asset makeKick() {
    Asset asset{.fileName = "kick.wav", .sampleRate = 44100, .channels = 1, .ditherSeed = 101};
    const int rate = asset.sampleRate;
    const int64_t frames = framesForSeconds(0.45, rate);
    asset.samples.resize(size_t(frames));
    NoiseSource noise(0x6B69636Bull);
    OnePoleHighpass clickFilter;
    clickFilter.setCutoff(2500.0, rate);
    const double bodyHz = 48.0, dropHz = 110.0, dropSeconds = 0.045, snapHz = 300.0, snapSeconds = 0.004;
    const double drive = 1.8;
    for (int64_t n = 0; n < frames; ++n) {
        const double t = double(n) / rate;
        // Phase is the closed-form integral of the swept frequency, so nothing accumulates.
        const double cycles = bodyHz * t + dropHz * dropSeconds * (1.0 - std::exp(-t / dropSeconds)) +
                              snapHz * snapSeconds * (1.0 - std::exp(-t / snapSeconds));
        const double bodyEnvelope = t < 0.025 ? 1.0 : std::exp(-(t - 0.025) / 0.13);
        const double body = sinCycles(cycles) * bodyEnvelope;
        const double click = clickFilter.process(noise.nextBipolar()) * std::exp(-t / 0.0025) * 0.4;
        const double mixed = body + click;
        asset.samples[size_t(n)] = float(std::tanh(drive * mixed) / std::tanh(drive));
    }
    applyEdgeFades(asset.samples, 1, framesForSeconds(0.0002, rate), framesForSeconds(0.04, rate));
    normalizePeak(asset.samples, -1.0);
    return asset;
}

// Closed hat: six detuned square waves (a metallic cluster) plus white noise, highpassed twice.
Asset makeHat() {
    Asset asset{.fileName = "hat.wav", .sampleRate = 44100, .channels = 1, .ditherSeed = 102};
    const int rate = asset.sampleRate;
    const int64_t frames = framesForSeconds(0.12, rate);
    asset.samples.resize(size_t(frames));
    NoiseSource noise(0x686174ull);
    const double squareHz[] = {317.0, 421.5, 563.0, 702.5, 871.0, 1043.0};
    OnePoleHighpass firstStage, secondStage;
    firstStage.setCutoff(6500.0, rate);
    secondStage.setCutoff(6500.0, rate);
    StateVariableFilter air;
    air.setCutoff(10500.0, 1.2, rate);
    for (int64_t n = 0; n < frames; ++n) {
        const double t = double(n) / rate;
        double metal = 0.0;
        for (double hz : squareHz)
            metal += sineAt(hz, n, rate) >= 0.0 ? 1.0 : -1.0;
        const double source = metal / 6.0 * 0.6 + noise.nextBipolar() * 0.7;
        const double highpassed = secondStage.process(firstStage.process(source));
        const double shaped = highpassed + 0.5 * air.process(highpassed).bandpass;
        asset.samples[size_t(n)] = float(shaped * std::exp(-t / 0.024));
    }
    applyEdgeFades(asset.samples, 1, framesForSeconds(0.0004, rate), framesForSeconds(0.02, rate));
    normalizePeak(asset.samples, -1.0);
    return asset;
}

// Snare: two drum-head modes with a small pitch drop, bandpassed noise for the wires, a click.
Asset makeSnare() {
    Asset asset{.fileName = "snare.wav", .sampleRate = 44100, .channels = 1, .ditherSeed = 103};
    const int rate = asset.sampleRate;
    const int64_t frames = framesForSeconds(0.32, rate);
    asset.samples.resize(size_t(frames));
    NoiseSource noise(0x736E617265ull);
    StateVariableFilter wires;
    wires.setCutoff(3200.0, 0.7, rate);
    OnePoleHighpass wireHighpass;
    wireHighpass.setCutoff(1200.0, rate);
    for (int64_t n = 0; n < frames; ++n) {
        const double t = double(n) / rate;
        const double dropSeconds = 0.012;
        const double lowCycles = 185.0 * t + 185.0 * 0.3 * dropSeconds * (1.0 - std::exp(-t / dropSeconds));
        const double highCycles = 334.0 * t + 334.0 * 0.2 * dropSeconds * (1.0 - std::exp(-t / dropSeconds));
        const double head =
            (0.65 * sinCycles(lowCycles) + 0.35 * sinCycles(highCycles)) * std::exp(-t / 0.045);
        const double white = noise.nextBipolar();
        const StateVariableFilter::Outputs wire = wires.process(white);
        const double wireSignal = wireHighpass.process(wire.bandpass * 1.6 + 0.2 * white);
        const double wireEnvelope = std::exp(-t / 0.075) * (0.9 + 0.1 * std::exp(-t / 0.01));
        const double click = white * std::exp(-t / 0.0015) * 0.5;
        asset.samples[size_t(n)] = float(0.8 * head + 0.75 * wireSignal * wireEnvelope + click);
    }
    applyEdgeFades(asset.samples, 1, framesForSeconds(0.0003, rate), framesForSeconds(0.05, rate));
    normalizePeak(asset.samples, -1.0);
    return asset;
}

// ---------------------------------------------------------------------------------------------------
// Pitched

// Bass pluck at A1 (55 Hz): a band-limited sawtooth (additive, every harmonic below 0.45 Nyquist) through
// two one-pole lowpasses whose cutoff falls after the pluck, plus a little sub sine. Pitch it by
// semitones from A1.
Asset makeBassPluck() {
    Asset asset{.fileName = "bass-pluck-a1.wav", .sampleRate = 44100, .channels = 1, .ditherSeed = 104};
    const int rate = asset.sampleRate;
    const int64_t frames = framesForSeconds(0.9, rate);
    asset.samples.resize(size_t(frames));
    const double rootHz = 55.0;
    const int harmonics = int(0.45 * rate / rootHz);
    OnePoleLowpass firstStage, secondStage;
    for (int64_t n = 0; n < frames; ++n) {
        const double t = double(n) / rate;
        const double baseCycles = rootHz * double(n) / rate;
        double saw = 0.0;
        for (int k = 1; k <= harmonics; ++k)
            saw += sinCycles(baseCycles * k) / k;
        saw *= 2.0 / kPi;
        const double cutoffHz = 110.0 + 3200.0 * std::exp(-t / 0.09) + 500.0 * std::exp(-t / 0.4);
        firstStage.setCutoff(cutoffHz, rate);
        secondStage.setCutoff(cutoffHz * 1.5, rate);
        const double filtered = secondStage.process(firstStage.process(saw));
        const double sub = sinCycles(baseCycles) * 0.35 * std::exp(-t / 0.6);
        const double envelope = std::exp(-t / 0.42);
        asset.samples[size_t(n)] = float(std::tanh(1.4 * (filtered * 1.3 + sub) * envelope));
    }
    applyEdgeFades(asset.samples, 1, framesForSeconds(0.002, rate), framesForSeconds(0.12, rate));
    normalizePeak(asset.samples, -1.0);
    return asset;
}

// Chime for stingers: nominal A5 (880 Hz) with bell-like inharmonic partials, each with its own decay
// (higher partials die faster), a slow-beating doublet on the nominal and a soft strike.
Asset makeChime() {
    Asset asset{.fileName = "chime-a5.wav", .sampleRate = 44100, .channels = 1, .ditherSeed = 105};
    const int rate = asset.sampleRate;
    const int64_t frames = framesForSeconds(1.25, rate);
    asset.samples.resize(size_t(frames));
    struct Partial {
        double ratio;
        double amplitude;
        double decaySeconds;
    };
    const Partial partials[] = {
        {0.5, 0.30, 0.80}, {1.0, 1.00, 0.65},  {1.0023, 0.35, 0.60}, {1.2, 0.40, 0.45},  {1.5, 0.28, 0.40},
        {2.0, 0.30, 0.30}, {2.76, 0.16, 0.20}, {3.41, 0.11, 0.14},   {4.53, 0.07, 0.09}, {5.87, 0.04, 0.06},
    };
    NoiseSource noise(0x6368696D65ull);
    NoiseSource phases(0x7068617365ull);
    double phaseCycles[std::size(partials)];
    for (double& phase : phaseCycles)
        phase = phases.nextUnit();
    OnePoleHighpass strikeFilter;
    strikeFilter.setCutoff(3000.0, rate);
    const double nominalHz = 880.0;
    for (int64_t n = 0; n < frames; ++n) {
        const double t = double(n) / rate;
        double ring = 0.0;
        for (size_t i = 0; i < std::size(partials); ++i) {
            const Partial& partial = partials[i];
            ring += partial.amplitude * std::exp(-t / partial.decaySeconds) *
                    sineAt(nominalHz * partial.ratio, n, rate, phaseCycles[i]);
        }
        const double strike = strikeFilter.process(noise.nextBipolar()) * std::exp(-t / 0.003) * 0.5;
        asset.samples[size_t(n)] = float(ring * 0.5 + strike);
    }
    applyEdgeFades(asset.samples, 1, framesForSeconds(0.001, rate), framesForSeconds(0.35, rate));
    normalizePeak(asset.samples, -1.0);
    return asset;
}

// ---------------------------------------------------------------------------------------------------
// Loops and stems

// Pad loop: an A minor 9 chord (A2 E3 B3 C4 E4 G4), each note three slightly detuned warm saws (additive,
// 1/k with a soft rolloff), each note breathing with its own LFO. All frequencies are multiples of 0.25 Hz
// and all LFOs complete whole periods in 4 s, so the 88200-frame file loops seamlessly.
Asset makePadLoop() {
    Asset asset{.fileName = "pad-loop.wav", .sampleRate = 22050, .channels = 1, .ditherSeed = 106};
    const int rate = asset.sampleRate;
    const int64_t frames = int64_t{4} * rate; // 2 bars at 120 bpm
    asset.samples.resize(size_t(frames));

    struct Note {
        int64_t quarterHz; // frequency * 4, rounded to the nearest 0.25 Hz (within 2.5 cents)
        double amplitude;
        int lfoCycles; // tremolo periods per loop
    };
    const Note notes[] = {
        {440, 0.85, 1},  // A2 110.00
        {659, 0.60, 2},  // E3 164.75
        {988, 0.50, 1},  // B3 247.00
        {1047, 0.55, 3}, // C4 261.75
        {1319, 0.45, 2}, // E4 329.75
        {1568, 0.40, 1}, // G4 392.00
    };
    const int64_t detuneQuarterHz[] = {-2, 0, 2}; // -0.5, 0, +0.5 Hz: beats of 0.5 Hz and 1 Hz per harmonic
    const double rolloffHz = 1100.0;
    const double topHz = 6000.0;

    struct Partial {
        int64_t quarterHz;
        int64_t harmonic;
        double amplitude;
        double phaseCycles;
        size_t note;
    };
    std::vector<Partial> bank;
    NoiseSource phases(0x7061646C6F6F70ull);
    for (size_t noteIndex = 0; noteIndex < std::size(notes); ++noteIndex) {
        for (int64_t detune : detuneQuarterHz) {
            const int64_t quarterHz = notes[noteIndex].quarterHz + detune;
            for (int64_t k = 1; double(quarterHz * k) / 4.0 < topHz; ++k) {
                const double hz = double(quarterHz * k) / 4.0;
                const double amplitude = notes[noteIndex].amplitude / double(k) /
                                         (1.0 + (hz / rolloffHz) * (hz / rolloffHz)) / 3.0;
                bank.push_back({quarterHz, k, amplitude, phases.nextUnit(), noteIndex});
            }
        }
    }
    double lfoPhase[std::size(notes)];
    for (double& phase : lfoPhase)
        phase = phases.nextUnit();

    for (int64_t n = 0; n < frames; ++n) {
        const double loopPosition = double(n) / double(frames); // 0..1 over the loop
        double noteGain[std::size(notes)];
        for (size_t i = 0; i < std::size(notes); ++i)
            noteGain[i] = 0.7 + 0.3 * sinCycles(notes[i].lfoCycles * loopPosition + lfoPhase[i]);
        double sum = 0.0;
        for (const Partial& partial : bank) {
            const double cycles = quarterHzCycles(partial.quarterHz, partial.harmonic, n, rate);
            sum += partial.amplitude * noteGain[partial.note] * sinCycles(cycles + partial.phaseCycles);
        }
        asset.samples[size_t(n)] = float(sum * (1.0 + 0.12 * sinCycles(loopPosition)));
    }
    // No edge fades: the file is a loop; the scene fades it in.
    normalizePeak(asset.samples, -1.0);
    return asset;
}

// Ambience stem (streamed): 20 s of slowly moving wind (noise through a swept bandpass) over a quiet
// A drone with slow beating. Loops seamlessly (see the design note at the top).
Asset makeAmbience() {
    Asset asset{.fileName = "ambience.flac",
                .format = segue::FileFormat::Flac,
                .sampleRate = 22050,
                .channels = 1,
                .ditherSeed = 107};
    const int rate = asset.sampleRate;
    const int64_t frames = int64_t{20} * rate;
    const int64_t crossfadeFrames = int64_t{1} * rate;

    // Wind, rendered one crossfade longer than the loop.
    std::vector<double> wind(size_t(frames + crossfadeFrames));
    NoiseSource noise(0x616D6269656E6365ull);
    StateVariableFilter gust;
    // Three more poles above the band keep the top octaves empty, which is what lets FLAC's predictor
    // compress the stem well.
    OnePoleLowpass soften[3];
    for (OnePoleLowpass& stage : soften)
        stage.setCutoff(900.0, rate);
    for (int64_t n = 0; n < frames + crossfadeFrames; ++n) {
        const double position = double(n) / double(frames); // LFOs periodic in the loop length
        const double sweepOctaves =
            1.1 * sinCycles(2.0 * position + 0.1) + 0.45 * sinCycles(5.0 * position + 0.6);
        gust.setCutoff(380.0 * std::exp2(sweepOctaves), 1.6, rate);
        const double band = gust.process(noise.nextBipolar()).bandpass;
        const double swell = 0.65 + 0.35 * sinCycles(3.0 * position + 0.25);
        double softened = band;
        for (OnePoleLowpass& stage : soften)
            softened = stage.process(softened);
        wind[size_t(n)] = softened * swell;
    }

    // Drone partials: multiples of 1/20 Hz, so periodic in the loop.
    struct DronePartial {
        double hz;
        double amplitude;
        int lfoCycles;
        double lfoPhase;
    };
    const DronePartial drone[] = {
        {55.0, 0.30, 1, 0.00}, {110.0, 0.22, 2, 0.30}, {110.15, 0.18, 3, 0.55},
        {82.4, 0.14, 2, 0.80}, {164.8, 0.08, 5, 0.15}, {220.05, 0.05, 4, 0.40},
    };

    asset.samples.resize(size_t(frames));
    for (int64_t n = 0; n < frames; ++n) {
        double windSample = wind[size_t(n)];
        if (n < crossfadeFrames) {
            // Equal-power crossfade (uncorrelated noise) from the tail past the loop end into the start.
            const double x = double(n) / double(crossfadeFrames);
            windSample = wind[size_t(n)] * std::sin(0.5 * kPi * x) +
                         wind[size_t(frames + n)] * std::cos(0.5 * kPi * x);
        }
        const double position = double(n) / double(frames);
        double droneSample = 0.0;
        for (const DronePartial& partial : drone) {
            const double gain = 0.6 + 0.4 * sinCycles(partial.lfoCycles * position + partial.lfoPhase);
            droneSample += partial.amplitude * gain * sinCycles(partial.hz * double(n) / rate);
        }
        asset.samples[size_t(n)] = float(windSample * 1.5 + droneSample);
    }
    normalizePeak(asset.samples, -10.0);
    return asset;
}

// ---------------------------------------------------------------------------------------------------
// Slot machine (content/slots/, for the short-cue bank demo content/slots.json). 22.05 kHz mono.

constexpr int kSlotRate = 22050;

// Reel stop: a mechanical clunk. A low body thump (a sine dropping in pitch), a bandpassed latch click and
// a short metallic ring; `variant` changes the pitches, the click's colour and the noise seed.
Asset makeReelStop(int variant) {
    Asset asset{.fileName = "reel-stop-" + std::to_string(variant + 1) + ".wav",
                .sampleRate = kSlotRate,
                .channels = 1,
                .ditherSeed = uint64_t(201 + variant)};
    const int rate = asset.sampleRate;
    const int64_t frames = framesForSeconds(0.2, rate);
    asset.samples.resize(size_t(frames));
    NoiseSource noise(0x7265656Cull + uint64_t(variant) * 7919);
    const double bodyHz[] = {150.0, 132.0, 168.0, 141.0};
    const double clickHz[] = {2400.0, 3100.0, 2750.0, 1900.0};
    const double ringHz[] = {1250.0, 1410.0, 1130.0, 1590.0};
    StateVariableFilter click;
    click.setCutoff(clickHz[variant], 2.5, rate);
    double bodyPhase = 0.0; // the body's pitch falls: its phase is summed per frame (a tool, not a loop)
    for (int64_t n = 0; n < frames; ++n) {
        const double t = double(n) / rate;
        const double hz = bodyHz[variant] * (1.0 + 0.8 * std::exp(-t / 0.012));
        bodyPhase += hz / rate;
        const double body = std::exp(-t / 0.045) * sinCycles(bodyPhase);
        const double latch = click.process(noise.nextBipolar()).bandpass * std::exp(-t / 0.006) * 2.5;
        const double ring = 0.18 * std::exp(-t / 0.05) * sineAt(ringHz[variant], n, rate);
        asset.samples[size_t(n)] = float(std::tanh(1.4 * (body + latch + ring)));
    }
    applyEdgeFades(asset.samples, 1, framesForSeconds(0.0005, rate), framesForSeconds(0.04, rate));
    normalizePeak(asset.samples, -1.0);
    return asset;
}

// Coin: a small bright bell, inharmonic partials over a fundamental near 2 kHz, with a tiny strike.
Asset makeCoin(int variant) {
    Asset asset{.fileName = "coin-" + std::to_string(variant + 1) + ".wav",
                .sampleRate = kSlotRate,
                .channels = 1,
                .ditherSeed = uint64_t(211 + variant)};
    const int rate = asset.sampleRate;
    const int64_t frames = framesForSeconds(0.35, rate);
    asset.samples.resize(size_t(frames));
    const double baseHz[] = {1975.0, 2210.0, 2093.0};
    const double ratios[] = {1.0, 1.503, 2.41, 2.98, 3.66};
    const double amplitudes[] = {1.0, 0.55, 0.35, 0.22, 0.12};
    NoiseSource noise(0x636F696Eull + uint64_t(variant) * 104729);
    OnePoleHighpass strikeFilter;
    strikeFilter.setCutoff(5000.0, rate);
    for (int64_t n = 0; n < frames; ++n) {
        const double t = double(n) / rate;
        double ring = 0.0;
        for (size_t i = 0; i < std::size(ratios); ++i) {
            const double hz = baseHz[variant] * ratios[i];
            if (hz > 0.45 * rate) continue;
            ring += amplitudes[i] * std::exp(-t / (0.12 / (1.0 + 0.6 * double(i)))) *
                    sineAt(hz, n, rate, 0.1 * double(i));
        }
        const double strike = strikeFilter.process(noise.nextBipolar()) * std::exp(-t / 0.002) * 0.6;
        asset.samples[size_t(n)] = float(ring * 0.5 + strike);
    }
    applyEdgeFades(asset.samples, 1, framesForSeconds(0.0005, rate), framesForSeconds(0.08, rate));
    normalizePeak(asset.samples, -1.0);
    return asset;
}

// A plucked bell note for the win jingles: a few partials of `hz` with their own decays.
double bellNote(double hz, double t, int64_t n, int rate) {
    if (t < 0.0) return 0.0;
    const double attack = std::min(1.0, t / 0.004);
    double out = 0.0;
    const double ratios[] = {1.0, 2.0, 3.01, 4.2};
    const double amplitudes[] = {1.0, 0.45, 0.2, 0.08};
    for (size_t i = 0; i < std::size(ratios); ++i) {
        if (hz * ratios[i] > 0.45 * rate) continue;
        out += amplitudes[i] * std::exp(-t / (0.45 / (1.0 + double(i)))) * sineAt(hz * ratios[i], n, rate);
    }
    return attack * out;
}

double midiHz(int note) {
    return 440.0 * std::pow(2.0, double(note - 69) / 12.0);
}

// Win jingles, written in C minor (root C5 = MIDI 72, C4 = 60 for the big win) so that banks transpose
// them to the key of the music: notes (MIDI) at beat times of 120 bpm sixteenths.
struct JingleNote {
    double beat;
    int note;
    double amplitude;
};

Asset makeJingle(const std::string& fileName, uint64_t ditherSeed, double seconds,
                 const std::vector<JingleNote>& notes) {
    Asset asset{.fileName = fileName, .sampleRate = kSlotRate, .channels = 1, .ditherSeed = ditherSeed};
    const int rate = asset.sampleRate;
    const int64_t frames = framesForSeconds(seconds, rate);
    asset.samples.resize(size_t(frames));
    for (int64_t n = 0; n < frames; ++n) {
        const double t = double(n) / rate;
        double out = 0.0;
        for (const JingleNote& note : notes)
            out += note.amplitude * bellNote(midiHz(note.note), t - note.beat * 0.5, n, rate);
        asset.samples[size_t(n)] = float(std::tanh(0.6 * out));
    }
    applyEdgeFades(asset.samples, 1, framesForSeconds(0.001, rate), framesForSeconds(0.3, rate));
    normalizePeak(asset.samples, -1.0);
    return asset;
}

Asset makeWinSmall1() {
    return makeJingle("win-small-1-c5.wav", 221, 1.0,
                      {{0.0, 72, 1.0}, {0.25, 75, 0.9}, {0.5, 79, 0.9}, {0.75, 84, 1.0}, {0.75, 72, 0.4}});
}

Asset makeWinSmall2() {
    return makeJingle("win-small-2-c5.wav", 222, 1.0,
                      {{0.0, 79, 0.9}, {0.25, 75, 0.8}, {0.5, 79, 0.9}, {0.75, 84, 1.0}, {0.75, 67, 0.4}});
}

Asset makeWinBig() {
    std::vector<JingleNote> notes;
    const int run[] = {60, 63, 67, 72, 75, 79, 84, 87};
    for (int i = 0; i < 8; ++i)
        notes.push_back({0.25 * i, run[i], 0.8});
    for (int i = 0; i < 3; ++i)
        notes.push_back({2.0, run[i + 3], 0.8}); // a C minor chord on beat 3
    notes.push_back({2.0, 48, 0.6});
    notes.push_back({2.5, 84, 0.7});
    notes.push_back({2.75, 91, 0.5});
    return makeJingle("win-big-c4.wav", 223, 1.9, notes);
}

// Arcade blips for the ambience scatterer: short square-ish beeps with a pitch step.
Asset makeBlip(int variant) {
    Asset asset{.fileName = "blip-" + std::to_string(variant + 1) + ".wav",
                .sampleRate = kSlotRate,
                .channels = 1,
                .ditherSeed = uint64_t(231 + variant)};
    const int rate = asset.sampleRate;
    const int64_t frames = framesForSeconds(0.16, rate);
    asset.samples.resize(size_t(frames));
    const double firstHz[] = {880.0, 1320.0, 660.0};
    const double secondHz[] = {1320.0, 990.0, 990.0};
    for (int64_t n = 0; n < frames; ++n) {
        const double t = double(n) / rate;
        const double hz = t < 0.06 ? firstHz[variant] : secondHz[variant];
        double out = 0.0;
        for (int k = 1; k <= 7; k += 2)
            out += sineAt(hz * k, n, rate) / k; // odd harmonics, soft square
        asset.samples[size_t(n)] = float(out * std::exp(-t / 0.08));
    }
    applyEdgeFades(asset.samples, 1, framesForSeconds(0.002, rate), framesForSeconds(0.03, rate));
    normalizePeak(asset.samples, -1.0);
    return asset;
}

// The reels' spin, in three parts that join seamlessly. A steady motor signal is periodic in the loop's
// 11025 frames (0.5 s): a hum of multiples of 2 Hz evaluated from the frame index, and eight ratchet
// ticks per period whose noise comes from the position in the period. The loop is that signal; the start
// part is the signal of the frames just before the loop's frame 0 (so it ends where the loop begins)
// under a rising envelope with a swell of noise; the stop part is the signal from the loop's frame 0 on,
// slowing down (a time warp whose rate falls from 1 to 0.25) under a falling envelope, with a clunk at
// the end. Loop, start and stop share one scale, so the joins match sample for sample.
constexpr int64_t kSpinLoopFrames = 11025;

double spinSignal(double position) {
    // `position` in loop frames, may be fractional or negative; periodic in kSpinLoopFrames.
    const double period = double(kSpinLoopFrames);
    double p = std::fmod(position, period);
    if (p < 0.0) p += period;
    const double cycles = p / period; // 0..1 over the loop
    double hum = 0.0;
    const int harmonics[] = {32, 64, 96, 128, 190}; // x 2 Hz: 64, 128, 192, 256, 380 Hz
    const double amplitudes[] = {0.5, 0.35, 0.2, 0.12, 0.06};
    for (size_t i = 0; i < std::size(harmonics); ++i)
        hum += amplitudes[i] * sinCycles(harmonics[i] * cycles);
    hum *= 0.8 + 0.2 * sinCycles(4.0 * cycles); // wobble, 8 Hz, whole periods
    double ticks = 0.0;
    for (int k = 0; k < 8; ++k) {
        const double tickStart = double(k) * period / 8.0;
        double age = p - tickStart;
        if (age < 0.0) age += period;
        if (age < 600.0) {
            NoiseSource noise(0x7469636Bull + uint64_t(k) * 31 + uint64_t(age));
            ticks += noise.nextBipolar() * std::exp(-age / 90.0) * (k % 2 == 0 ? 0.9 : 0.6);
        }
    }
    return 0.6 * hum + 0.5 * ticks;
}

std::vector<Asset> makeSpinParts() {
    const int rate = kSlotRate;
    Asset start{.fileName = "spin-start.wav", .sampleRate = rate, .channels = 1, .ditherSeed = 241};
    Asset loop{.fileName = "spin-loop.wav", .sampleRate = rate, .channels = 1, .ditherSeed = 242};
    Asset stop{.fileName = "spin-stop.wav", .sampleRate = rate, .channels = 1, .ditherSeed = 243};
    const int64_t startFrames = 8820; // 0.4 s
    const int64_t stopFrames = 15435; // 0.7 s
    start.samples.resize(size_t(startFrames));
    loop.samples.resize(size_t(kSpinLoopFrames));
    stop.samples.resize(size_t(stopFrames));
    NoiseSource swell(0x7377656Cull);
    OnePoleLowpass swellFilter;
    swellFilter.setCutoff(1800.0, rate);
    for (int64_t n = 0; n < startFrames; ++n) {
        const double x = double(n) / double(startFrames);
        const double envelope = 0.5 - 0.5 * std::cos(kPi * std::min(1.0, x * 1.25)); // 1 over the last 20 %
        const double noise = swellFilter.process(swell.nextBipolar()) * std::sin(kPi * x) * 0.8;
        start.samples[size_t(n)] = float(envelope * spinSignal(double(n - startFrames)) + noise * (1.0 - x));
    }
    for (int64_t n = 0; n < kSpinLoopFrames; ++n)
        loop.samples[size_t(n)] = float(spinSignal(double(n)));
    for (int64_t n = 0; n < stopFrames; ++n) {
        const double x = double(n) / double(stopFrames);
        const double warped = double(n) * (1.0 - 0.375 * x); // rate 1 - 0.75 x: from 1 to 0.25
        const double envelope = x < 0.1 ? 1.0 : 0.5 + 0.5 * std::cos(kPi * (x - 0.1) / 0.9);
        const double t = double(n) / rate;
        const double clunkAge = t - 0.5;
        double clunk = 0.0;
        if (clunkAge >= 0.0)
            clunk =
                std::exp(-clunkAge / 0.04) * sineAt(110.0, n, rate) * std::min(1.0, clunkAge / 0.001) * 0.9;
        stop.samples[size_t(n)] = float(envelope * spinSignal(warped) + clunk);
    }
    // One scale for the three parts.
    float peak = 0.0f;
    for (const Asset* a : {&start, &loop, &stop})
        for (float v : a->samples)
            peak = std::max(peak, std::fabs(v));
    const double scale = std::pow(10.0, -3.0 / 20.0) / double(peak);
    for (Asset* a : {&start, &loop, &stop})
        for (float& v : a->samples)
            v = float(double(v) * scale);
    // Only the outer ends are faded: the first frames of the start and the last of the stop.
    applyEdgeFades(start.samples, 1, framesForSeconds(0.002, rate), 0);
    applyEdgeFades(stop.samples, 1, 0, framesForSeconds(0.02, rate));
    return {start, loop, stop};
}

std::vector<Asset> makeSlotAssets() {
    std::vector<Asset> assets;
    for (int i = 0; i < 4; ++i)
        assets.push_back(makeReelStop(i));
    for (int i = 0; i < 3; ++i)
        assets.push_back(makeCoin(i));
    assets.push_back(makeWinSmall1());
    assets.push_back(makeWinSmall2());
    assets.push_back(makeWinBig());
    for (int i = 0; i < 3; ++i)
        assets.push_back(makeBlip(i));
    for (Asset& part : makeSpinParts())
        assets.push_back(std::move(part));
    return assets;
}

// ---------------------------------------------------------------------------------------------------
// The demo interactive score (content/score.json).

#include "ScoreAssets.inc"

// ---------------------------------------------------------------------------------------------------

// ---------------------------------------------------------------------------------------------------
// Acid loops

struct LoopAsset {
    Asset asset;
    int beats = 4;
    std::optional<int> rootNote; // MIDI; none for drums
    double bpm = 120.0;
};

// One bar at `bpm` and 22050 Hz: exactly 22050 x 240 / bpm frames (the tempos below make it whole).
int64_t barFrames(double bpm) {
    return int64_t(std::llround(22050.0 * 240.0 / bpm));
}

// Folds a render of 2N frames onto N: tails past the bar end continue at its start.
std::vector<float> foldLoop(const std::vector<double>& rendered, int64_t frames) {
    std::vector<float> loop(static_cast<size_t>(frames));
    for (int64_t n = 0; n < frames; ++n)
        loop[size_t(n)] = float(rendered[size_t(n)] + rendered[size_t(n + frames)]);
    return loop;
}

// 44.1 kHz to 22.05 kHz: a 7-tap half-band-ish lowpass (binomial), then every other sample.
std::vector<double> halfRate(const std::vector<float>& x) {
    static constexpr double kTaps[] = {1.0 / 64,  6.0 / 64, 15.0 / 64, 20.0 / 64,
                                       15.0 / 64, 6.0 / 64, 1.0 / 64};
    std::vector<double> y(x.size() / 2);
    for (size_t n = 0; n < y.size(); ++n) {
        double sum = 0.0;
        for (int k = 0; k < 7; ++k) {
            const int64_t i = int64_t(2 * n) + k - 3;
            if (i >= 0 && i < int64_t(x.size())) sum += kTaps[k] * x[size_t(i)];
        }
        y[n] = sum;
    }
    return y;
}

void mixAt(std::vector<double>& out, const std::vector<double>& hit, int64_t at, double gain) {
    for (size_t i = 0; i < hit.size() && at + int64_t(i) < int64_t(out.size()); ++i)
        out[size_t(at + int64_t(i))] += gain * hit[i];
}

// Drums: kick, snare and hats from the one-shots above (halved to 22.05 kHz) on a sixteenth grid.
LoopAsset makeDrumLoop(const char* fileName, double bpm, const char* kick, const char* snare, const char* hat,
                       uint64_t seed) {
    const int64_t frames = barFrames(bpm);
    const std::vector<double> kickHit = halfRate(makeKick().samples);
    const std::vector<double> snareHit = halfRate(makeSnare().samples);
    const std::vector<double> hatHit = halfRate(makeHat().samples);
    std::vector<double> render(size_t(frames * 2), 0.0);
    for (int step = 0; step < 16; ++step) {
        const int64_t at = int64_t(std::llround(double(step) * double(frames) / 16.0));
        if (kick[step] != '.') mixAt(render, kickHit, at, kick[step] == 'X' ? 1.0 : 0.6);
        if (snare[step] != '.') mixAt(render, snareHit, at, snare[step] == 'X' ? 0.9 : 0.3);
        if (hat[step] != '.') mixAt(render, hatHit, at, hat[step] == 'X' ? 0.45 : 0.25);
    }
    LoopAsset loop{.asset =
                       Asset{.fileName = fileName, .sampleRate = 22050, .channels = 1, .ditherSeed = seed},
                   .beats = 4,
                   .bpm = bpm};
    loop.asset.samples = foldLoop(render, frames);
    normalizePeak(loop.asset.samples, -1.0);
    return loop;
}

// A bass pluck note (the A1 pluck's recipe at any pitch) added into `out` at `at`.
void addPluck(std::vector<double>& out, int64_t at, double hz, double seconds, int rate) {
    const int64_t frames = framesForSeconds(seconds, rate);
    const int harmonics = std::max(1, int(0.45 * rate / hz));
    OnePoleLowpass first, second;
    for (int64_t n = 0; n < frames && at + n < int64_t(out.size()); ++n) {
        const double t = double(n) / rate;
        const double cycles = hz * double(n) / rate;
        double saw = 0.0;
        for (int k = 1; k <= harmonics; ++k)
            saw += sinCycles(cycles * k) / k;
        const double cutoff = 2.0 * hz + 2600.0 * std::exp(-t / 0.07) + 300.0 * std::exp(-t / 0.3);
        first.setCutoff(cutoff, rate);
        second.setCutoff(cutoff * 1.5, rate);
        const double body = second.process(first.process(saw * 2.0 / kPi)) * 1.3 + 0.35 * sinCycles(cycles);
        double gain = std::exp(-t / 0.35);
        if (n < 40) gain *= double(n) / 40.0;                     // 2 ms attack
        if (frames - n < 400) gain *= double(frames - n) / 400.0; // release
        out[size_t(at + n)] += std::tanh(1.3 * body * gain);
    }
}

// Bass line: (sixteenth step, semitones above the root, length in sixteenths).
LoopAsset makeBassLoop(const char* fileName, double bpm, int rootMidi, uint64_t seed) {
    const int rate = 22050;
    const int64_t frames = barFrames(bpm);
    const struct {
        int step, semitones, length;
    } notes[] = {{0, 0, 3}, {3, 0, 1}, {4, 12, 2}, {6, 0, 2}, {8, 7, 3}, {11, 5, 1}, {12, 3, 2}, {14, 0, 2}};
    std::vector<double> render(size_t(frames * 2), 0.0);
    const double sixteenthSeconds = 60.0 / bpm / 4.0;
    for (const auto& note : notes) {
        const int64_t at = int64_t(std::llround(double(note.step) * double(frames) / 16.0));
        const double hz = 440.0 * std::exp2((rootMidi + note.semitones - 69) / 12.0);
        addPluck(render, at, hz, note.length * sixteenthSeconds, rate);
    }
    LoopAsset loop{.asset =
                       Asset{.fileName = fileName, .sampleRate = rate, .channels = 1, .ditherSeed = seed},
                   .beats = 4,
                   .rootNote = rootMidi,
                   .bpm = bpm};
    loop.asset.samples = foldLoop(render, frames);
    normalizePeak(loop.asset.samples, -1.0);
    return loop;
}

// Pad: a minor triad plus octave and ninth of soft saws; every partial completes a whole number of cycles
// in the bar (frequencies rounded to multiples of 22050 / N Hz, within a few cents), phases exact in
// integers.
LoopAsset makePadLoopBar(const char* fileName, double bpm, int rootMidi, uint64_t seed) {
    const int rate = 22050;
    const int64_t frames = barFrames(bpm);
    const int intervals[] = {0, 3, 7, 12, 14};
    const double amplitudes[] = {0.8, 0.55, 0.5, 0.35, 0.25};
    NoiseSource phases(seed * 7919);
    std::vector<double> sum(size_t(frames), 0.0);
    for (size_t v = 0; v < std::size(intervals); ++v) {
        const double hz = 440.0 * std::exp2((rootMidi + intervals[v] - 69) / 12.0);
        for (int detune : {-1, 0, 1}) {
            const int64_t cyclesPerLoop = int64_t(std::llround(hz * double(frames) / rate)) + detune;
            for (int64_t k = 1; double(cyclesPerLoop * k) * rate / double(frames) < 5000.0; ++k) {
                const double partialHz = double(cyclesPerLoop * k) * rate / double(frames);
                const double amplitude =
                    amplitudes[v] / double(k) / (1.0 + (partialHz / 900.0) * (partialHz / 900.0)) / 3.0;
                const double phase = phases.nextUnit();
                const int64_t step = (cyclesPerLoop * k) % frames;
                for (int64_t n = 0; n < frames; ++n)
                    sum[size_t(n)] +=
                        amplitude * sinCycles(double((step * n) % frames) / double(frames) + phase);
            }
        }
    }
    LoopAsset loop{.asset =
                       Asset{.fileName = fileName, .sampleRate = rate, .channels = 1, .ditherSeed = seed},
                   .beats = 4,
                   .rootNote = rootMidi,
                   .bpm = bpm};
    loop.asset.samples.resize(size_t(frames));
    for (int64_t n = 0; n < frames; ++n) {
        const double p = double(n) / double(frames);
        loop.asset.samples[size_t(n)] = float(sum[size_t(n)] * (0.85 + 0.15 * sinCycles(p)));
    }
    normalizePeak(loop.asset.samples, -3.0);
    return loop;
}

segue::Result<void> writeAsset(const std::filesystem::path& directory, const Asset& asset) {
    const std::filesystem::path path = directory / asset.fileName;
    auto writer =
        segue::AudioFileWriter::create(path.string(), segue::AudioWriterConfig{
                                                          .format = asset.format,
                                                          .sampleFormat = segue::SampleFormat::Int16,
                                                          .sampleRate = asset.sampleRate,
                                                          .channels = asset.channels,
                                                          .ditherSeed = asset.ditherSeed,
                                                      });
    if (!writer) return writer.error();
    if (auto written = (*writer)->write(asset.samples.data(), framesOf(asset)); !written)
        return written.error();
    if (auto closed = (*writer)->close(); !closed) return closed.error();

    std::error_code sizeError;
    const auto bytes = std::filesystem::file_size(path, sizeError);
    std::printf("%-20s %7lld frames  %5d Hz  %d ch  %7lld bytes  (%s, 16-bit, %.3f s)\n",
                asset.fileName.c_str(), static_cast<long long>(framesOf(asset)), asset.sampleRate,
                asset.channels, sizeError ? -1LL : static_cast<long long>(bytes),
                segue::toString(asset.format), double(framesOf(asset)) / asset.sampleRate);
    return {};
}

} // namespace

int main(int argc, char** argv) {
    const bool slots = argc == 3 && std::string(argv[1]) == "--slots";
    const bool score = argc == 3 && std::string(argv[1]) == "--score";
    if (argc != 2 && !slots && !score) {
        std::fprintf(stderr,
                     "usage: segue-make-assets OUTDIR\n"
                     "       segue-make-assets --slots OUTDIR\n"
                     "       segue-make-assets --score OUTDIR\n"
                     "Synthesises Segue's demo sounds (deterministic) into OUTDIR; with --slots, the\n"
                     "slot-machine sounds of content/slots.json.\n");
        return 2;
    }
    const std::filesystem::path directory(argv[argc - 1]);
    std::error_code directoryError;
    std::filesystem::create_directories(directory, directoryError);
    if (directoryError) {
        std::fprintf(stderr, "segue-make-assets: cannot create %s: %s\n", directory.string().c_str(),
                     directoryError.message().c_str());
        return 1;
    }

    std::vector<Asset> assets;
    if (slots) {
        assets = makeSlotAssets();
    } else if (score) {
        assets = makeScoreAssets(); // the stems of content/score.json
    } else {
        using Maker = Asset (*)();
        const Maker makers[] = {makeKick,  makeSnare,   makeHat,     makeBassPluck,
                                makeChime, makePadLoop, makeAmbience};
        for (Maker make : makers)
            assets.push_back(make());
    }
    int64_t totalBytes = 0;
    for (const Asset& asset : assets) {
        if (auto written = writeAsset(directory, asset); !written) {
            std::fprintf(stderr, "segue-make-assets: %s\n", written.error().describe().c_str());
            return 1;
        }
        std::error_code sizeError;
        const auto bytes = std::filesystem::file_size(directory / asset.fileName, sizeError);
        if (!sizeError) totalBytes += int64_t(bytes);
    }
    std::printf("total %lld bytes in %s\n", static_cast<long long>(totalBytes), directory.string().c_str());

    // Acid loops: written untagged to a temporary file, then tagged by the library (`segue loop tag`).
    const std::filesystem::path loopDirectory =
        argc > 2 ? std::filesystem::path(argv[2]) : directory.parent_path() / "loops";
    std::filesystem::create_directories(loopDirectory, directoryError);
    if (directoryError) {
        std::fprintf(stderr, "segue-make-assets: cannot create %s: %s\n", loopDirectory.string().c_str(),
                     directoryError.message().c_str());
        return 1;
    }
    const LoopAsset loops[] = {
        makeDrumLoop("drums-100bpm.wav", 100.0, "X.....x.X.......", "....X......x..X.", "x.X.x.X.x.X.x.XX",
                     201),
        makeDrumLoop("drums-126bpm.wav", 126.0, "X..x..X...X..x..", "....X.......X..x", "XxXxXxXxXxXxXxXx",
                     202),
        makeBassLoop("bass-120bpm-a.wav", 120.0, 33, 203), // A1
        makeBassLoop("bass-90bpm-e.wav", 90.0, 40, 204),   // E2
        makePadLoopBar("pad-84bpm-d.wav", 84.0, 50, 205),  // D3
    };
    int64_t loopBytes = 0;
    for (const LoopAsset& loop : loops) {
        Asset untagged = loop.asset;
        untagged.fileName = ".untagged-" + loop.asset.fileName;
        if (auto written = writeAsset(loopDirectory, untagged); !written) {
            std::fprintf(stderr, "segue-make-assets: %s\n", written.error().describe().c_str());
            return 1;
        }
        const std::filesystem::path temporary = loopDirectory / untagged.fileName;
        const std::filesystem::path finalPath = loopDirectory / loop.asset.fileName;
        auto tagged = segue::music::tagLoopFile(
            temporary.string(), finalPath.string(),
            segue::music::AcidTag{.beats = loop.beats, .rootNote = loop.rootNote, .bpm = loop.bpm});
        std::filesystem::remove(temporary, directoryError);
        if (!tagged) {
            std::fprintf(stderr, "segue-make-assets: %s\n", tagged.error().describe().c_str());
            return 1;
        }
        std::printf("  tagged %s: %d beats, %.3f bpm, root %s\n", loop.asset.fileName.c_str(), tagged->beats,
                    tagged->bpm,
                    tagged->rootNote ? segue::music::noteName(*tagged->rootNote).c_str() : "none");
        std::error_code sizeError;
        const auto bytes = std::filesystem::file_size(finalPath, sizeError);
        if (!sizeError) loopBytes += int64_t(bytes);
    }
    std::printf("total %lld bytes in %s\n", static_cast<long long>(loopBytes),
                loopDirectory.string().c_str());
    return 0;
}
