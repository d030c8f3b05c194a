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
// Usage: segue-make-assets OUTDIR
//
// Threads: a single-threaded command-line tool; everything runs on its [control] thread.

#include "segue/core/AudioFile.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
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
    if (argc != 2) {
        std::fprintf(stderr, "usage: segue-make-assets OUTDIR\n"
                             "Synthesises Segue's demo sounds (deterministic) into OUTDIR.\n");
        return 2;
    }
    const std::filesystem::path directory(argv[1]);
    std::error_code directoryError;
    std::filesystem::create_directories(directory, directoryError);
    if (directoryError) {
        std::fprintf(stderr, "segue-make-assets: cannot create %s: %s\n", directory.string().c_str(),
                     directoryError.message().c_str());
        return 1;
    }

    using Maker = Asset (*)();
    const Maker makers[] = {makeKick,  makeSnare,   makeHat,     makeBassPluck,
                            makeChime, makePadLoop, makeAmbience};
    int64_t totalBytes = 0;
    for (Maker make : makers) {
        const Asset asset = make();
        if (auto written = writeAsset(directory, asset); !written) {
            std::fprintf(stderr, "segue-make-assets: %s\n", written.error().describe().c_str());
            return 1;
        }
        std::error_code sizeError;
        const auto bytes = std::filesystem::file_size(directory / asset.fileName, sizeError);
        if (!sizeError) totalBytes += int64_t(bytes);
    }
    std::printf("total %lld bytes in %s\n", static_cast<long long>(totalBytes), directory.string().c_str());
    return 0;
}
