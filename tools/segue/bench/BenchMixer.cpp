// segue bench mixer [--json FILE] [--quick]: the cost of a voice through the public Engine API, per
// interpolation tier, next to the accuracy of that tier's kernel; with OpenAL Soft's loopback device running
// the same workload side by side when SEGUE_HAVE_OPENAL is defined.
//
// Workload: N voices (1, 64, 1024, 4096) of a looped mono 44.1 kHz sound, each at a random pitch in 0.5 .. 2
// (seeded), mixed to 48 kHz stereo in 512-frame blocks. Timing is wall clock (steady_clock) and the
// time-stamp counter (__rdtsc; it ticks at the nominal TSC rate, not the core's current clock).
//
// Virtual voices are off (virtualThresholdDb = -inf): at 4096 voices the bench's gain of
// -20 log10(N) - 6 dB puts every voice below the default -80 dB threshold, and nothing would be mixed.
// Before a row is reported the bench checks its workload (BenchCheck.h): every voice real and playing,
// none virtual, and the output RMS over kCheckBlocks blocks after the timed ones within 1 % of the same
// mix computed from the sound's formula (referenceRms: each voice's harmonics at its exact 32.32
// position, its gain and equal-power pan, summed in double).
//
// Threads: runs on the CLI's [control] thread, which renders inside a ScopedAudioThread.

#include "BenchCheck.h"
#include "Commands.h"

// Private to core (the [dsp] tests share it); included by path, the segue target sees public headers only.
#include "dsp/SignalAnalysis.h"

#include "segue/core/AudioFile.h"
#include "segue/core/Engine.h"
#include "segue/core/Threading.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <tuple>
#include <unistd.h>
#include <vector>
#include <x86intrin.h>

#ifdef SEGUE_HAVE_OPENAL
#include <AL/al.h>
#include <AL/alc.h>
#include <AL/alext.h>
#endif

namespace segue::cli {

namespace {

constexpr int kOutputRate = 48000;
constexpr int kSourceRate = 44100;
constexpr int kBlockFrames = 512;
constexpr int kVoiceCounts[] = {1, 64, 1024, 4096};
constexpr int kCheckBlocks = 8; // blocks rendered after the timed ones to check the output level
constexpr InterpolationTier kTiers[] = {InterpolationTier::Linear, InterpolationTier::Cubic,
                                        InterpolationTier::Sinc};

struct BenchArgs {
    std::string json;
    bool quick = false;
    uint64_t seed = 1;
    std::vector<int> voices{std::begin(kVoiceCounts), std::end(kVoiceCounts)};
    double virtualThresholdDb = -INFINITY; // -80 reproduces the workload that measured nothing
    bool openal = true;
};

struct Timing {
    int voices = 0;
    int activeVoices = 0;           // voices that actually played (sources for OpenAL)
    int virtualVoices = 0;          // Segue: voices playing virtually (not mixed) after the timed blocks
    int64_t virtualVoiceFrames = 0; // Segue: voice-frames advanced without mixing, over the whole run
    double outputRms = 0.0;         // over kCheckBlocks blocks after the timed ones, both channels
    double expectedRms = 0.0;       // the same mix from the sound's formula (referenceRms)
    int64_t frames = 0;             // output frames rendered while timed
    double seconds = 0.0;
    double nsPerVoiceFrame = 0.0;
    double cyclesPerVoiceFrame = 0.0;
    double realTimeMultiple = 0.0; // output seconds per wall second
};

struct Accuracy {
    double sinad1k = 0, sinad5k = 0, sinad10k = 0; // dB, 44.1 -> 48 kHz
    double aliasRejectionDb = 0;                   // 15 kHz pitched up 2x
    double pitchErrorCents = 0;                    // Segue: largest |error| over 5 pitches; OpenAL: at 1 kHz
};

struct TierResult {
    InterpolationTier tier{};
    Accuracy accuracy;
    double kernelNsPerVoiceFrame = 0; // resample() alone, mono source, the same random steps
    std::vector<Timing> segue;
    std::string openalResampler; // empty: not run
    Accuracy openalAccuracy;
    std::vector<Timing> openal;
};

int64_t timedBlocks(int voices, bool quick) {
    const int64_t budget = quick ? (int64_t{1} << 22) : (int64_t{1} << 26); // voice-frames per measurement
    return std::clamp<int64_t>(budget / (int64_t(voices) * kBlockFrames), quick ? 10 : 40,
                               quick ? 200 : 4000);
}

std::vector<double> randomPitches(int voices, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> dist(0.5, 2.0);
    std::vector<double> pitches(static_cast<size_t>(voices));
    for (double& p : pitches)
        p = dist(rng);
    return pitches;
}

constexpr int kHarmonics = 8;
constexpr double kLoopAmplitude = 0.3;

// One second of a 441 Hz tone with harmonics: a whole number of cycles, so the loop is seamless.
std::vector<float> loopSound() {
    std::vector<float> samples(kSourceRate);
    for (int i = 0; i < kSourceRate; ++i) {
        const double t = double(i) / kSourceRate;
        double v = 0.0;
        for (int h = 1; h <= kHarmonics; ++h)
            v += std::sin(2.0 * std::numbers::pi * 441.0 * h * t) / h;
        samples[size_t(i)] = float(kLoopAmplitude * v);
    }
    return samples;
}

int repeats(bool quick) {
    return quick ? 2 : 3;
}

// Runs `block` `blocks` times, `runs` times over, and keeps the fastest run: the one least disturbed by
// other processes on the machine.
template <class Block>
void timeFastest(Block&& block, int64_t blocks, int runs, double& seconds, uint64_t& cycles) {
    seconds = 1e30;
    for (int run = 0; run < runs; ++run) {
        const auto t0 = std::chrono::steady_clock::now();
        const uint64_t c0 = __rdtsc();
        for (int64_t b = 0; b < blocks; ++b)
            block();
        const uint64_t c = __rdtsc() - c0;
        const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (t < seconds) {
            seconds = t;
            cycles = c;
        }
    }
}

Timing finishTiming(int voices, int active, int64_t frames, double seconds, uint64_t cycles) {
    Timing t;
    t.voices = voices;
    t.activeVoices = active;
    t.frames = frames;
    t.seconds = seconds;
    const double voiceFrames = double(voices) * double(frames);
    t.nsPerVoiceFrame = seconds * 1e9 / voiceFrames;
    t.cyclesPerVoiceFrame = double(cycles) / voiceFrames;
    t.realTimeMultiple = (double(frames) / kOutputRate) / seconds;
    return t;
}

Accuracy kernelAccuracy(InterpolationTier tier) {
    Accuracy a;
    a.sinad1k = dsp::measureSinadDb({.tier = tier, .toneHz = 1000.0});
    a.sinad5k = dsp::measureSinadDb({.tier = tier, .toneHz = 5000.0});
    a.sinad10k = dsp::measureSinadDb({.tier = tier, .toneHz = 10000.0});
    a.aliasRejectionDb = dsp::measureAliasRejection({.tier = tier, .toneHz = 15000.0, .pitch = 2.0}).imageDb;
    return a;
}

double worstPitchErrorCents(InterpolationTier tier) {
    double worst = 0.0;
    for (double pitch : {0.5, 0.75, 1.25992105, 1.5, 2.0}) {
        const double cents = dsp::measurePitchErrorCents(
            {.tier = tier, .toneHz = 1000.0, .pitch = pitch, .outputFrames = 480000});
        worst = std::max(worst, std::abs(cents));
    }
    return worst;
}

// resample() alone: 64 mono voices at the bench's random steps, 512-frame blocks.
double kernelNsPerVoiceFrame(InterpolationTier tier, uint64_t seed, bool quick) {
    const std::vector<float> sound = loopSound();
    const int guard = kMaxKernelExtent + 1;
    std::vector<float> src(sound.size() * 3 + 2 * size_t(guard));
    for (size_t i = 0; i < src.size(); ++i)
        src[i] = sound[i % sound.size()];
    const std::vector<double> pitches = randomPitches(64, seed);
    std::vector<uint64_t> steps;
    for (double p : pitches)
        steps.push_back(stepFromRatio(p * kSourceRate / kOutputRate));
    std::vector<SourcePosition> positions(steps.size(), SourcePosition{guard, 0x12345u});
    std::vector<float> left(kBlockFrames), right(kBlockFrames);
    const int blocks = quick ? 40 : 200;
    double best = 1e30;
    float sink = 0.0f;
    for (int rep = 0; rep < 3; ++rep) {
        const auto t0 = std::chrono::steady_clock::now();
        for (int b = 0; b < blocks; ++b) {
            for (size_t v = 0; v < steps.size(); ++v) {
                SourcePosition& pos = positions[v];
                if (pos.frame > int64_t(sound.size()) + guard) pos.frame -= int64_t(sound.size());
                resample(tier, src.data(), 1, pos, steps[v], left.data(), right.data(), kBlockFrames);
                sink += left[7];
            }
        }
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        best = std::min(best, s * 1e9 / (double(blocks) * double(steps.size()) * kBlockFrames));
    }
    if (sink == 12345.678f) std::fprintf(stderr, " ");
    return best;
}

// ---- Segue through the public Engine API ----------------------------------------------------------------

double meanSquare(const std::vector<float>& samples) {
    double sum = 0.0;
    for (float x : samples)
        sum += double(x) * double(x);
    return samples.empty() ? 0.0 : sum / double(samples.size());
}

// The bench's voice gain: the sum of N voices peaks near -6 dBFS.
double voiceGainDb(int voices) {
    return -20.0 * std::log10(double(voices)) - 6.0;
}

double voicePan(int v) {
    return std::sin(double(v)) * 0.8;
}

// The bench's mix over `frames` output frames from engine frame `first`, computed from the sound's formula:
// voice v reads source frame offset_v + frame x step_v (32.32, as the engine steps), where the sound is
// 0.3 sum_h sin(2 pi h x / 100) / h (441 Hz at 44.1 kHz: a 100-frame period); its gain and equal-power pan
// as in the engine. Returns the RMS over both channels.
double referenceRms(int voices, uint64_t seed, int64_t first, int64_t frames) {
    const std::vector<double> pitches = randomPitches(voices, seed);
    const double gain = std::pow(10.0, voiceGainDb(voices) / 20.0);
    std::vector<double> left(size_t(frames), 0.0), right(size_t(frames), 0.0);
    for (int v = 0; v < voices; ++v) {
        const uint64_t step = stepFromRatio(pitches[size_t(v)] * kSourceRate / kOutputRate);
        const uint64_t advanced = uint64_t(first) * step; // 32.32 source frames since the start
        const double position = double((int64_t(v) * 7919) % kSourceRate) + double(advanced >> 32) +
                                double(advanced & 0xffffffffu) / 4294967296.0;
        const double phase = 2.0 * std::numbers::pi * std::fmod(position, 100.0) / 100.0;
        const double delta = 2.0 * std::numbers::pi * (double(step) / 4294967296.0) / 100.0;
        const double theta = (voicePan(v) + 1.0) * std::numbers::pi / 4.0;
        const double gainLeft = gain * double(float(std::cos(theta)));
        const double gainRight = gain * double(float(std::sin(theta)));
        for (int64_t n = 0; n < frames; ++n) {
            const double x = phase + delta * double(n);
            const double c = std::cos(x), s1 = std::sin(x);
            // sin(h x) by the Chebyshev recurrence sin((h + 1) x) = 2 cos x sin(h x) - sin((h - 1) x).
            double previous = 0.0, current = s1, sum = 0.0;
            for (int h = 1; h <= kHarmonics; ++h) {
                sum += current / h;
                const double next = 2.0 * c * current - previous;
                previous = current;
                current = next;
            }
            const double sample = kLoopAmplitude * sum;
            left[size_t(n)] += gainLeft * sample;
            right[size_t(n)] += gainRight * sample;
        }
    }
    double sumSquares = 0.0;
    for (int64_t n = 0; n < frames; ++n)
        sumSquares += left[size_t(n)] * left[size_t(n)] + right[size_t(n)] * right[size_t(n)];
    return std::sqrt(sumSquares / (2.0 * double(frames)));
}

Result<Timing> benchSegue(InterpolationTier tier, int voices, const std::string& wavPath, uint64_t seed,
                          bool quick, double virtualThresholdDb) {
    auto created = Engine::create(EngineConfig{.sampleRate = kOutputRate,
                                               .blockFrames = kBlockFrames,
                                               .outputChannels = 2,
                                               .voiceCapacity = 4096,
                                               .interpolation = tier,
                                               .renderMode = RenderMode::Offline,
                                               .virtualThresholdDb = virtualThresholdDb});
    if (!created) return created.error();
    Engine& engine = **created;
    auto sound = engine.loadSound(wavPath, LoadOptions{.stream = StreamMode::Memory});
    if (!sound) return sound.error();
    const std::vector<double> pitches = randomPitches(voices, seed);
    const double gainDb = voiceGainDb(voices);
    for (int v = 0; v < voices; ++v) {
        PlayParams params{.gainDb = gainDb,
                          .pan = voicePan(v),
                          .pitchRatio = pitches[size_t(v)],
                          .loop = LoopMode::Loop,
                          .offsetFrames = (int64_t(v) * 7919) % kSourceRate,
                          .interpolation = tier};
        if (!engine.play(*sound, params).valid())
            return makeError(ErrorCode::CapacityExceeded, "play() refused voice " + std::to_string(v));
    }
    std::vector<float> out(size_t(kBlockFrames) * 2);
    const int64_t blocks = timedBlocks(voices, quick);
    double seconds = 0.0;
    uint64_t cycles = 0;
    {
        ScopedAudioThread audio;
        for (int b = 0; b < 4; ++b)
            engine.render(out.data(), kBlockFrames); // voices start, caches warm
        timeFastest([&] { engine.render(out.data(), kBlockFrames); }, blocks, repeats(quick), seconds,
                    cycles);
    }
    engine.update();
    const EngineStats timed = engine.stats();
    // The check: what the timed blocks mixed, heard over the next kCheckBlocks.
    double sumSquares = 0.0;
    const int64_t checkFirst = engine.renderedFrames();
    {
        ScopedAudioThread audio;
        for (int b = 0; b < kCheckBlocks; ++b) {
            engine.render(out.data(), kBlockFrames);
            sumSquares += meanSquare(out);
        }
    }
    Timing t = finishTiming(voices, timed.activeVoices, blocks * kBlockFrames, seconds, cycles);
    t.virtualVoices = timed.virtualVoices;
    t.virtualVoiceFrames = timed.virtualVoiceFrames;
    t.outputRms = std::sqrt(sumSquares / kCheckBlocks);
    // Every tier renders the same voices over the same frames: one reference serves them all.
    static std::map<std::tuple<int, uint64_t, int64_t>, double> references;
    auto [at, added] = references.try_emplace({voices, seed, checkFirst}, 0.0);
    if (added) at->second = referenceRms(voices, seed, checkFirst, int64_t(kCheckBlocks) * kBlockFrames);
    t.expectedRms = at->second;
    return t;
}

// Every voice real and mixed, none virtual, and the output at N voices' level.
void checkSegue(BenchChecks& checks, InterpolationTier tier, const Timing& t) {
    char what[160];
    std::snprintf(what, sizeof what,
                  "%s, %d voices: real voices mixed = %d (expected %d, %d virtual, %lld "
                  "virtual voice-frames)",
                  toString(tier), t.voices, t.activeVoices - t.virtualVoices, t.voices, t.virtualVoices,
                  (long long)t.virtualVoiceFrames);
    checks.expect(t.activeVoices == t.voices && t.virtualVoices == 0 && t.virtualVoiceFrames == 0, what);
    std::snprintf(what, sizeof what, "%s, %d voices: output RMS", toString(tier), t.voices);
    checks.expectNear(t.outputRms, t.expectedRms, 0.01, what);
}

// ---- OpenAL Soft through its loopback device ------------------------------------------------------------

#ifdef SEGUE_HAVE_OPENAL

struct OpenAl {
    ALCdevice* device = nullptr;
    ALCcontext* context = nullptr;
    LPALCRENDERSAMPLESSOFT renderSamples = nullptr;
    LPALGETSTRINGISOFT getStringi = nullptr;

    bool open(std::string& error) {
        auto loopbackOpen = reinterpret_cast<LPALCLOOPBACKOPENDEVICESOFT>(
            alcGetProcAddress(nullptr, "alcLoopbackOpenDeviceSOFT"));
        renderSamples =
            reinterpret_cast<LPALCRENDERSAMPLESSOFT>(alcGetProcAddress(nullptr, "alcRenderSamplesSOFT"));
        if (!loopbackOpen || !renderSamples) return error = "no ALC_SOFT_loopback", false;
        device = loopbackOpen(nullptr);
        if (!device) return error = "alcLoopbackOpenDeviceSOFT failed", false;
        const ALCint attrs[] = {ALC_FORMAT_CHANNELS_SOFT,
                                ALC_STEREO_SOFT,
                                ALC_FORMAT_TYPE_SOFT,
                                ALC_FLOAT_SOFT,
                                ALC_FREQUENCY,
                                kOutputRate,
                                ALC_MONO_SOURCES,
                                4096,
                                ALC_STEREO_SOURCES,
                                0,
                                0};
        context = alcCreateContext(device, attrs);
        if (!context || !alcMakeContextCurrent(context)) return error = "alcCreateContext failed", false;
        if (!alIsExtensionPresent("AL_SOFT_source_resampler"))
            return error = "no AL_SOFT_source_resampler", false;
        getStringi = reinterpret_cast<LPALGETSTRINGISOFT>(alGetProcAddress("alGetStringiSOFT"));
        if (!getStringi) return error = "no alGetStringiSOFT", false;
        alDistanceModel(AL_NONE);
        return true;
    }
    ~OpenAl() {
        alcMakeContextCurrent(nullptr);
        if (context) alcDestroyContext(context);
        if (device) alcCloseDevice(device);
    }

    // The resampler for a tier: its linear, its cubic, and its 24-point band-limited sinc (bsinc24, named
    // "23rd order Sinc" in OpenAL Soft 1.19 and "BSinc24" later).
    int resamplerFor(InterpolationTier tier, std::string& name) const {
        const ALint count = alGetInteger(AL_NUM_RESAMPLERS_SOFT);
        std::vector<std::string> wanted;
        if (tier == InterpolationTier::Linear) wanted = {"Linear"};
        if (tier == InterpolationTier::Cubic) wanted = {"Cubic"};
        if (tier == InterpolationTier::Sinc) wanted = {"BSinc24", "bsinc24", "23rd order Sinc"};
        for (const std::string& w : wanted) {
            for (ALint i = 0; i < count; ++i) {
                const char* n = getStringi(AL_RESAMPLER_NAME_SOFT, i);
                if (n && std::string(n) == w) return name = n, int(i);
            }
        }
        return -1;
    }

    struct Voices {
        std::vector<ALuint> sources;
        std::vector<ALuint> buffers;
        ~Voices() {
            if (!sources.empty()) {
                alSourceStopv(ALsizei(sources.size()), sources.data());
                alDeleteSources(ALsizei(sources.size()), sources.data());
            }
            if (!buffers.empty()) alDeleteBuffers(ALsizei(buffers.size()), buffers.data());
        }
    };

    ALuint makeBuffer(Voices& v, const std::vector<float>& samples) const {
        ALuint buffer = 0;
        alGenBuffers(1, &buffer);
        alBufferData(buffer, AL_FORMAT_MONO_FLOAT32, samples.data(), ALsizei(samples.size() * sizeof(float)),
                     kSourceRate);
        v.buffers.push_back(buffer);
        return buffer;
    }

    bool addSource(Voices& v, ALuint buffer, int resampler, double pitch, double gain, bool loop,
                   double offsetFrames) const {
        ALuint source = 0;
        alGetError();
        alGenSources(1, &source);
        if (alGetError() != AL_NO_ERROR) return false;
        v.sources.push_back(source);
        alSourcei(source, AL_BUFFER, ALint(buffer));
        alSourcei(source, AL_LOOPING, loop ? AL_TRUE : AL_FALSE);
        alSourcei(source, AL_SOURCE_RELATIVE, AL_TRUE);
        alSource3f(source, AL_POSITION, 0.0f, 0.0f, 0.0f);
        alSourcef(source, AL_PITCH, float(pitch));
        alSourcef(source, AL_GAIN, float(gain));
        alSourcei(source, AL_SOURCE_RESAMPLER_SOFT, resampler);
        alSourcef(source, AL_SAMPLE_OFFSET, float(offsetFrames));
        return alGetError() == AL_NO_ERROR;
    }
};

Timing benchOpenAl(OpenAl& al, int resampler, int voices, uint64_t seed, bool quick) {
    OpenAl::Voices v;
    const ALuint buffer = al.makeBuffer(v, loopSound());
    const std::vector<double> pitches = randomPitches(voices, seed);
    const double gain = std::pow(10.0, voiceGainDb(voices) / 20.0);
    int active = 0;
    for (int i = 0; i < voices; ++i) {
        if (!al.addSource(v, buffer, resampler, pitches[size_t(i)], gain, true,
                          double((i * 7919) % kSourceRate)))
            break;
        ++active;
    }
    if (!v.sources.empty()) alSourcePlayv(ALsizei(v.sources.size()), v.sources.data());
    std::vector<float> out(size_t(kBlockFrames) * 2);
    for (int b = 0; b < 4; ++b)
        al.renderSamples(al.device, out.data(), kBlockFrames);
    const int64_t blocks = timedBlocks(voices, quick);
    double seconds = 0.0;
    uint64_t cycles = 0;
    timeFastest([&] { al.renderSamples(al.device, out.data(), kBlockFrames); }, blocks, repeats(quick),
                seconds, cycles);
    return finishTiming(voices, active, blocks * kBlockFrames, seconds, cycles);
}

// A single tone through OpenAL: the left channel of `frames` output frames after a settling time.
std::vector<float> openAlTone(OpenAl& al, int resampler, double toneHz, double pitch, int frames) {
    OpenAl::Voices v;
    const int settle = 4800;
    const int sourceFrames =
        int(std::ceil((frames + settle + 1024) * pitch * kSourceRate / kOutputRate)) + 1024;
    std::vector<float> tone(static_cast<size_t>(sourceFrames));
    for (int i = 0; i < sourceFrames; ++i)
        tone[size_t(i)] = float(0.5 * std::sin(2.0 * std::numbers::pi * toneHz * i / kSourceRate));
    const ALuint buffer = al.makeBuffer(v, tone);
    std::vector<float> left;
    if (!al.addSource(v, buffer, resampler, pitch, 1.0, false, 0.0)) return left;
    alSourcePlay(v.sources[0]);
    std::vector<float> out(size_t(kBlockFrames) * 2);
    for (int done = 0; done < settle + frames; done += kBlockFrames) {
        al.renderSamples(al.device, out.data(), kBlockFrames);
        for (int n = 0; n < kBlockFrames; ++n)
            if (done + n >= settle && int(left.size()) < frames) left.push_back(out[size_t(2 * n)]);
    }
    return left;
}

// OpenAL Soft steps in coarser fixed point than Segue, so its tones come out slightly off pitch: estimate
// each frequency first (that error is reported as its pitch error) and fit the sine there.
double fittedFrequency(const std::vector<float>& y, double nominal) {
    const double f = dsp::estimateFrequency(y.data(), int64_t(y.size()), nominal);
    return std::abs(f - nominal) < 1e-3 * nominal ? f : nominal;
}

Accuracy openAlAccuracy(OpenAl& al, int resampler) {
    Accuracy a;
    const int frames = 48000;
    double reference = 0.0;
    for (double hz : {1000.0, 5000.0, 10000.0}) {
        const std::vector<float> y = openAlTone(al, resampler, hz, 1.0, frames);
        const double nominal = hz / kOutputRate;
        const double f = fittedFrequency(y, nominal);
        const dsp::SineFit fit = dsp::fitSine(y.data(), int64_t(y.size()), f);
        if (hz == 1000.0) {
            reference = fit.amplitude;
            a.sinad1k = fit.sinadDb;
            a.pitchErrorCents = 1200.0 * std::log2(f / nominal);
        }
        if (hz == 5000.0) a.sinad5k = fit.sinadDb;
        if (hz == 10000.0) a.sinad10k = fit.sinadDb;
    }
    // 15 kHz at pitch 2: the 30 kHz image folds to about 18 kHz; its level against the 1 kHz tone's level.
    const std::vector<float> y = openAlTone(al, resampler, 15000.0, 2.0, frames);
    const double f = fittedFrequency(y, 18000.0 / kOutputRate);
    const dsp::SineFit image = dsp::fitSine(y.data(), int64_t(y.size()), f);
    a.aliasRejectionDb = image.amplitude > 0.0 ? 20.0 * std::log10(reference / image.amplitude) : 300.0;
    return a;
}

#endif // SEGUE_HAVE_OPENAL

// ---- report ---------------------------------------------------------------------------------------------

std::string cpuModel() {
    std::ifstream in("/proc/cpuinfo");
    std::string line;
    while (std::getline(in, line)) {
        if (line.rfind("model name", 0) == 0) {
            const auto colon = line.find(':');
            if (colon != std::string::npos) return line.substr(colon + 2);
        }
    }
    return "unknown";
}

nlohmann::json toJson(const Timing& t) {
    return {{"voices", t.voices},
            {"activeVoices", t.activeVoices},
            {"frames", t.frames},
            {"seconds", t.seconds},
            {"nsPerVoiceFrame", t.nsPerVoiceFrame},
            {"cyclesPerVoiceFrame", t.cyclesPerVoiceFrame},
            {"realTimeMultiple", t.realTimeMultiple},
            {"virtualVoices", t.virtualVoices},
            {"outputRms", t.outputRms},
            {"expectedRms", t.expectedRms}};
}

nlohmann::json toJson(const Accuracy& a) {
    return {{"sinad1kHzDb", a.sinad1k},
            {"sinad5kHzDb", a.sinad5k},
            {"sinad10kHzDb", a.sinad10k},
            {"aliasRejection15kHzUp2xDb", a.aliasRejectionDb},
            {"pitchErrorCents", a.pitchErrorCents}};
}

void printTier(const TierResult& r) {
    std::printf("\n%s (kernel alone %.2f ns/voice-frame)\n", toString(r.tier), r.kernelNsPerVoiceFrame);
    std::printf("  %6s | %9s %9s %9s |", "voices", "ns/vframe", "cyc/vfr", "x realtime");
    if (!r.openal.empty()) {
        std::printf(" OpenAL '%s': %9s %9s %9s | %s", r.openalResampler.c_str(), "ns/vframe", "cyc/vfr",
                    "x realtime", "OpenAL time / Segue time");
    }
    std::printf("\n");
    for (size_t i = 0; i < r.segue.size(); ++i) {
        const Timing& s = r.segue[i];
        std::printf("  %6d | %9.2f %9.2f %9.1f |", s.voices, s.nsPerVoiceFrame, s.cyclesPerVoiceFrame,
                    s.realTimeMultiple);
        if (i < r.openal.size()) {
            const Timing& a = r.openal[i];
            std::printf(" %*s %9.2f %9.2f %9.1f | %.2f", int(r.openalResampler.size() + 10), "",
                        a.nsPerVoiceFrame, a.cyclesPerVoiceFrame, a.realTimeMultiple,
                        a.nsPerVoiceFrame / s.nsPerVoiceFrame);
            if (a.activeVoices != a.voices) std::printf(" (OpenAL played %d)", a.activeVoices);
        }
        if (s.activeVoices != s.voices) std::printf(" (Segue played %d)", s.activeVoices);
        std::printf("\n");
    }
    std::printf(
        "  error: SINAD %.1f / %.1f / %.1f dB at 1 / 5 / 10 kHz, alias rejection %.1f dB, pitch error %.1e "
        "cent\n",
        r.accuracy.sinad1k, r.accuracy.sinad5k, r.accuracy.sinad10k, r.accuracy.aliasRejectionDb,
        r.accuracy.pitchErrorCents);
    if (!r.openalResampler.empty()) {
        std::printf(
            "  OpenAL Soft '%s': SINAD %.1f / %.1f / %.1f dB, alias rejection %.1f dB, pitch error %.3f "
            "cent\n",
            r.openalResampler.c_str(), r.openalAccuracy.sinad1k, r.openalAccuracy.sinad5k,
            r.openalAccuracy.sinad10k, r.openalAccuracy.aliasRejectionDb, r.openalAccuracy.pitchErrorCents);
    }
}

// Accuracy side by side: one column per tier (and OpenAL's resampler for it), one row per measure.
void printAccuracy(const std::vector<TierResult>& results) {
    std::printf(
        "\naccuracy, 44.1 -> 48 kHz (Segue: its kernels through resample(); OpenAL Soft: through its "
        "loopback device; SINAD with amplitude and phase fitted, for OpenAL at its measured frequency)\n");
    std::printf("  %-28s", "");
    for (const TierResult& r : results) {
        std::printf(" %10s", toString(r.tier));
        if (!r.openalResampler.empty()) std::printf(" %10s", "OpenAL");
    }
    std::printf("\n");
    auto row = [&](const char* name, double Accuracy::*field, const char* format) {
        std::printf("  %-28s", name);
        for (const TierResult& r : results) {
            std::printf(format, r.accuracy.*field);
            if (!r.openalResampler.empty()) std::printf(format, r.openalAccuracy.*field);
        }
        std::printf("\n");
    };
    row("SINAD 1 kHz (dB)", &Accuracy::sinad1k, " %10.1f");
    row("SINAD 5 kHz (dB)", &Accuracy::sinad5k, " %10.1f");
    row("SINAD 10 kHz (dB)", &Accuracy::sinad10k, " %10.1f");
    row("alias rejection 15k x2 (dB)", &Accuracy::aliasRejectionDb, " %10.1f");
    row("pitch error (cent)", &Accuracy::pitchErrorCents, " %10.2g");
}

int runBenchMixer(const BenchArgs& args) {
    namespace fs = std::filesystem;
    (void)sincTable();
    const fs::path wav =
        fs::temp_directory_path() / ("segue-bench-mixer-" + std::to_string(::getpid()) + ".wav");
    {
        auto writer =
            AudioFileWriter::create(wav.string(), AudioWriterConfig{.format = FileFormat::Wav,
                                                                    .sampleFormat = SampleFormat::Float32,
                                                                    .sampleRate = kSourceRate,
                                                                    .channels = 1});
        if (!writer) {
            std::fprintf(stderr, "segue bench mixer: %s\n", writer.error().describe().c_str());
            return 2;
        }
        const std::vector<float> sound = loopSound();
        auto written = (*writer)->write(sound.data(), int64_t(sound.size()));
        auto closed = (*writer)->close();
        if (!written || !closed) {
            std::fprintf(stderr, "segue bench mixer: cannot write %s\n", wav.string().c_str());
            return 2;
        }
    }

#ifdef SEGUE_HAVE_OPENAL
    OpenAl al;
    std::string alError;
    const bool haveAl = al.open(alError);
    if (!haveAl) std::fprintf(stderr, "segue bench mixer: OpenAL Soft skipped: %s\n", alError.c_str());
#endif

    std::printf("segue bench mixer: looped mono %d Hz sound, random pitch 0.5..2 (seed %llu), %d Hz stereo, "
                "%d-frame blocks%s\n",
                kSourceRate, static_cast<unsigned long long>(args.seed), kOutputRate, kBlockFrames,
                args.quick ? ", quick" : "");
    std::printf("CPU: %s; cycles are TSC ticks\n", cpuModel().c_str());
    std::fflush(stdout);

    std::vector<TierResult> results;
    BenchChecks checks("mixer");
    int status = 0;
    for (InterpolationTier tier : kTiers) {
        TierResult r;
        r.tier = tier;
        r.accuracy = kernelAccuracy(tier);
        r.accuracy.pitchErrorCents = worstPitchErrorCents(tier);
        r.kernelNsPerVoiceFrame = kernelNsPerVoiceFrame(tier, args.seed, args.quick);
        for (int voices : args.voices) {
            auto t = benchSegue(tier, voices, wav.string(), args.seed, args.quick, args.virtualThresholdDb);
            if (!t) {
                std::fprintf(stderr, "segue bench mixer: %s, %d voices: %s\n", toString(tier), voices,
                             t.error().describe().c_str());
                status = 2;
                break;
            }
            checkSegue(checks, tier, *t);
            r.segue.push_back(*t);
        }
#ifdef SEGUE_HAVE_OPENAL
        if (haveAl && args.openal) {
            const int resampler = al.resamplerFor(tier, r.openalResampler);
            if (resampler >= 0) {
                r.openalAccuracy = openAlAccuracy(al, resampler);
                for (int voices : args.voices) {
                    r.openal.push_back(benchOpenAl(al, resampler, voices, args.seed, args.quick));
                    const Timing& a = r.openal.back();
                    checks.expect(a.activeVoices == a.voices,
                                  std::string("OpenAL ") + toString(tier) + ", " + std::to_string(a.voices) +
                                      " voices: sources playing = " + std::to_string(a.activeVoices));
                }
            } else {
                r.openalResampler.clear();
            }
        }
#endif
        printTier(r);
        std::fflush(stdout);
        results.push_back(std::move(r));
    }
    printAccuracy(results);
    std::error_code ignored;
    fs::remove(wav, ignored);

    if (!args.json.empty()) {
        nlohmann::json doc;
        doc["benchmark"] = "mixer";
        doc["cpu"] = cpuModel();
        doc["date"] = [] {
            char text[32];
            const std::time_t now = std::time(nullptr);
            std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
            return std::string(text);
        }();
        doc["quick"] = args.quick;
        doc["checks"] = checks.json();
        doc["seed"] = args.seed;
        doc["workload"] = {{"sourceRate", kSourceRate},   {"outputRate", kOutputRate}, {"outputChannels", 2},
                           {"blockFrames", kBlockFrames}, {"pitchMin", 0.5},           {"pitchMax", 2.0}};
        for (const TierResult& r : results) {
            nlohmann::json t;
            t["tier"] = toString(r.tier);
            t["accuracy"] = toJson(r.accuracy);
            t["kernelNsPerVoiceFrame"] = r.kernelNsPerVoiceFrame;
            t["segue"] = nlohmann::json::array();
            for (const Timing& s : r.segue)
                t["segue"].push_back(toJson(s));
            if (!r.openalResampler.empty()) {
                t["openal"] = {{"resampler", r.openalResampler},
                               {"accuracy", toJson(r.openalAccuracy)},
                               {"timings", nlohmann::json::array()}};
                for (const Timing& a : r.openal)
                    t["openal"]["timings"].push_back(toJson(a));
            }
            doc["tiers"].push_back(t);
        }
        std::ofstream out(args.json);
        out << doc.dump(2) << "\n";
        if (!out) {
            std::fprintf(stderr, "segue bench mixer: cannot write %s\n", args.json.c_str());
            return 2;
        }
    }
    const int checked = checks.finish();
    return status != 0 ? status : checked;
}

} // namespace

// [control] Adds `mixer` to the `bench` command group.
void addBenchMixerCommand(CLI::App& bench, int& exitCode) {
    auto args = std::make_shared<BenchArgs>();
    CLI::App* mixer = bench.add_subcommand(
        "mixer",
        "Voices through the Engine per interpolation tier, next to each tier's accuracy and OpenAL Soft");
    mixer->add_option("--json", args->json, "Write every number to this JSON file");
    mixer->add_flag("--quick", args->quick, "Fewer frames per measurement");
    mixer->add_option("--seed", args->seed, "Seed of the random pitches");
    mixer->add_option("--voices", args->voices, "Voice counts to measure (default 1 64 1024 4096)")
        ->check(CLI::Range(1, 4096));
    mixer->add_option("--virtual-threshold-db", args->virtualThresholdDb,
                      "Engine's virtual-voice threshold (default -inf: every voice mixed; -80 is the "
                      "engine's default, under which the checks fail at 4096 voices)");
    mixer->add_flag("!--no-openal", args->openal, "Skip OpenAL Soft");
    mixer->callback([args, &exitCode] { exitCode = runBenchMixer(*args); });
}

static const CommandRegistration registration{"bench", 10, addBenchMixerCommand};

} // namespace segue::cli
