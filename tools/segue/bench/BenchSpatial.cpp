// segue bench spatial [--json FILE] [--quick] [--no-openal]: what a 3D voice costs next to a 2D voice and
// next to OpenAL Soft doing the same work, and how far each renders from a double-precision reference of
// Segue's model (docs/benchmarks.md, "Spatial").
//
// Panning rows (48 kHz, 512-frame blocks, RenderMode::Offline, virtual voices off): N looped mono voices
// (1, 64, 1024) of white noise (one second, each voice at its own offset, gain 1/sqrt(N)), each circling the
// listener in the horizontal plane (radius 2 .. 8 m, 0.1 .. 0.5 turns a second, either way round), on an
// Engine whose outputLayout is Stereo or Surround71:
//   Segue 2D   the same voices as 2D voices (PlayParams::pan fixed, gain = the 3D voice's distance gain),
//   Segue 3D   PlayParams::spatial, inverse-clamped distance (reference 1 m, max 100 m, rolloff 1),
//              doppler factor 0 (the panning cost alone); every block each emitter gets its exact position
//              and velocity on the circle (Engine::setVoiceEmitter at the block's first frame),
//   OpenAL 3D  OpenAL Soft's loopback device (ALC_SOFT_loopback) in stereo or 7.1 float, HRTF off, the
//              output limiter off, AL_INVERSE_DISTANCE_CLAMPED with the same parameters, doppler factor 0,
//              every source repositioned (alSource3f position and velocity) every 512 frames.
// Figures: thread CPU time of Engine::render / alcRenderSamplesSOFT per voice per output frame, fastest of
// 3 runs; the control thread's cost of the position updates (setVoiceEmitter + update, alSource3f) apart.
//
// Binaural: the engine has no binaural output layout yet, so the binaural rows are the library-level
// figures of runBinauralBench (BenchBinaural.h: BinauralRenderer per voice against OpenAL's HRTF mode).
//
// Error against a double-precision reference of the model: one emitter held still at 3 m at each of
// kProbeAzimuthsDeg, the noise through each renderer, against source x spatial::distanceGain x
// spatial::panGainsDouble per channel computed in double: error energy / reference energy, in dB. OpenAL is
// compared with the same reference (its distance model set to match), so its figure measures the difference
// between its panning law and Segue's VBAP; its effective channel gains (least squares) are printed beside.
//
// Checks (BenchCheck.h) before anything is reported: every voice started and mixed (engine stats: none
// virtual), every OpenAL source playing; the output of every row within 0.5 dB (Segue at pitch 1; resampled,
// 2D within 2 dB, interpolation taking some of the noise's top, and 3D within 0.5 dB of 2D) or 6 dB (OpenAL:
// its law is not constant-power) of the voices' expected power; in 7.1 the energy of the four surround
// channels as a share of the total within 0.03 of the model's for the moving voices, and the emitters behind
// (120, 150, 180 degrees) really heard from the surround speakers, by both renderers.
//
// Threads: [control], the CLI's thread, which renders inside a ScopedAudioThread.
#include "BenchBinaural.h"
#include "BenchCheck.h"
#include "BenchClock.h"
#include "Commands.h"

#include "segue/core/Engine.h"
#include "segue/core/Threading.h"
#include "segue/core/spatial/SpeakerLayout.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#ifdef SEGUE_HAVE_OPENAL
#include <AL/al.h>
#include <AL/alc.h>
#include <AL/alext.h>
#endif

namespace segue::cli {

namespace {

using spatial::Layout;
using spatial::Vec3;

constexpr int kRate = 48000;
constexpr int kBlock = 512;
constexpr int kSignalFrames = kRate;
constexpr int kCheckBlocks = 8;
constexpr int kProbeFrames = 4096; // frames compared per probe direction
constexpr int kProbeSettle = 1024; // frames skipped after a probe starts (OpenAL's start fade)
constexpr int kMaxLagFrames = 64;  // OpenAL's output may lag its input (its filters): searched
constexpr double kProbeDistance = 3.0;
constexpr double kProbeAzimuthsDeg[] = {0.0, 20.0, 45.0, 90.0, 120.0, 150.0, 180.0, -30.0, -100.0, -150.0};
constexpr spatial::DistanceModel kModel = spatial::DistanceModel::InverseClamped;
constexpr spatial::DistanceParams kDistance{.referenceDistance = 1.0, .maxDistance = 100.0, .rolloff = 1.0};

std::string fixed(double value, int decimals) {
    char text[64];
    std::snprintf(text, sizeof text, "%.*f", decimals, value);
    return text;
}

std::vector<float> noiseSignal() {
    std::mt19937 random(7);
    std::uniform_real_distribution<float> noise(-0.5f, 0.5f);
    std::vector<float> s(static_cast<size_t>(kSignalFrames));
    for (float& x : s)
        x = noise(random);
    return s;
}

double meanSquare(const std::vector<float>& s) {
    double sum = 0.0;
    for (float x : s)
        sum += double(x) * double(x);
    return sum / double(s.size());
}

int offsetOf(int voice) {
    return int((int64_t(voice) * 7919) % kSignalFrames);
}

// Voice v's circle around the listener (at the origin, looking down -Z; azimuth positive to the left).
struct Circle {
    double radius, phase, turnsPerSecond;
    double azimuth(double t) const { return 2.0 * std::numbers::pi * (phase + turnsPerSecond * t); }
    Vec3 position(double t) const {
        const double a = azimuth(t);
        return {-radius * std::sin(a), 0.0, -radius * std::cos(a)};
    }
    Vec3 velocity(double t) const {
        const double a = azimuth(t), w = 2.0 * std::numbers::pi * turnsPerSecond;
        return {-radius * w * std::cos(a), 0.0, radius * w * std::sin(a)};
    }
};

Circle circleOf(int v) {
    const double turns = 0.1 + 0.4 * std::fmod(v * 0.41421356, 1.0);
    return {2.0 + 6.0 * std::fmod(v * 0.7548776662, 1.0), std::fmod(v * 0.6180339887, 1.0),
            v % 2 == 0 ? turns : -turns};
}

// Resampled rows: voice v's pitch, 0.5 .. 2 (the same for every renderer); 1 in the unit-pitch rows.
double pitchOf(int v, bool pitched) {
    return pitched ? 0.5 * std::pow(4.0, std::fmod(v * 0.38196601 + 0.1, 1.0)) : 1.0;
}

double voiceGain(int voices) {
    return 1.0 / std::sqrt(double(voices));
}

int64_t timedBlocks(int voices, bool quick) {
    const int64_t budget = quick ? (int64_t{1} << 21) : (int64_t{1} << 24); // voice-frames per run
    return std::clamp<int64_t>(budget / (int64_t(voices) * kBlock), quick ? 8 : 32, quick ? 200 : 2000);
}

const char* layoutName(Layout layout) {
    return layout == Layout::Stereo ? "stereo" : "7.1";
}

// The model's power per channel of the moving voices over the check blocks (from frame `first`), as a share
// of the total: each voice's g^2 x distanceGain^2 x panGainsDouble^2, sampled every 64 frames.
std::vector<double> modelChannelShare(Layout layout, int voices, int64_t first) {
    const spatial::SpeakerLayout& speakers = spatial::speakerLayout(layout);
    std::vector<double> power(size_t(speakers.channels), 0.0);
    for (int v = 0; v < voices; ++v) {
        const Circle c = circleOf(v);
        const double a = spatial::distanceGain(kModel, c.radius, kDistance);
        for (int64_t n = 0; n < int64_t(kCheckBlocks) * kBlock; n += 64) {
            double pan[spatial::kMaxSpeakers];
            spatial::panGainsDouble(speakers, c.azimuth(double(first + n) / kRate), 0.0, pan);
            for (int ch = 0; ch < speakers.channels; ++ch)
                power[size_t(ch)] += a * a * pan[ch] * pan[ch];
        }
    }
    double total = 0.0;
    for (double p : power)
        total += p;
    for (double& p : power)
        p /= total;
    return power;
}

// sigma^2 x g^2 x sum over voices of distanceGain^2: the expected power summed over channels (panning
// keeps the power at 1).
double expectedPower(int voices, double signalPower) {
    double sum = 0.0;
    for (int v = 0; v < voices; ++v) {
        const double a = spatial::distanceGain(kModel, circleOf(v).radius, kDistance);
        sum += a * a;
    }
    return signalPower * voiceGain(voices) * voiceGain(voices) * sum;
}

struct Row {
    double renderNs = 1e30; // per voice-frame
    double controlNs = 0.0; // per voice-frame, the position updates
    int played = 0;         // voices (sources) playing after the timed blocks
    int virtualVoices = 0;
    int64_t virtualVoiceFrames = 0, started = 0;
    double power = 0.0;               // over the check blocks, summed over channels, per frame
    std::vector<double> channelShare; // of that power
    int64_t checkFirst = 0;
};

double surroundShare(const std::vector<double>& share) {
    return share.size() < 8 ? 0.0 : share[4] + share[5] + share[6] + share[7];
}

// ---- Segue ----------------------------------------------------------------------------------------------

Voice3D emitterAt(const Vec3& position, const Vec3& velocity) {
    Voice3D d;
    d.position = position;
    d.velocity = velocity;
    d.distanceModel = kModel;
    d.distance = kDistance;
    d.dopplerFactor = 0.0;
    return d;
}

Result<std::unique_ptr<Engine>> makeEngine(Layout layout, int voices) {
    return Engine::create(EngineConfig{.sampleRate = kRate,
                                       .blockFrames = kBlock,
                                       .outputChannels = spatial::speakerLayout(layout).channels,
                                       .outputLayout = layout,
                                       .voiceCapacity = std::max(voices, 16),
                                       .commandQueueCapacity = std::max(8192, 4 * voices),
                                       .renderMode = RenderMode::Offline,
                                       .virtualThresholdDb = -INFINITY});
}

Result<Row> runSegue(Layout layout, int voices, bool spatial3d, bool pitched,
                     const std::vector<float>& signal, bool quick) {
    auto created = makeEngine(layout, voices);
    if (!created) return created.error();
    Engine& engine = **created;
    auto sound = engine.loadSoundFromMemory(signal, 1, kRate, "noise");
    if (!sound) return sound.error();
    const double gain = voiceGain(voices);
    std::vector<VoiceHandle> handles;
    for (int v = 0; v < voices; ++v) {
        const Circle c = circleOf(v);
        PlayParams params{.pitchRatio = pitchOf(v, pitched),
                          .loop = LoopMode::Loop,
                          .offsetFrames = offsetOf(v),
                          .startFrame = 0};
        if (spatial3d) {
            params.gainDb = 20.0 * std::log10(gain);
            params.spatial = emitterAt(c.position(0.0), c.velocity(0.0));
        } else {
            params.gainDb = 20.0 * std::log10(gain * spatial::distanceGain(kModel, c.radius, kDistance));
            params.pan = 0.8 * std::sin(double(v));
        }
        handles.push_back(engine.play(*sound, params));
        if (!handles.back().valid())
            return makeError(ErrorCode::CapacityExceeded, "play() refused voice " + std::to_string(v));
    }
    const int channels = spatial::speakerLayout(layout).channels;
    std::vector<float> out(size_t(kBlock) * size_t(channels));
    double controlSeconds = 0.0;
    const auto block = [&] {
        const double c0 = threadCpuSeconds();
        const int64_t frame = engine.renderedFrames();
        if (spatial3d && frame > 0) {
            const double t = double(frame) / kRate;
            for (int v = 0; v < voices; ++v) {
                const Circle c = circleOf(v);
                (void)engine.setVoiceEmitter(handles[size_t(v)], c.position(t), c.velocity(t), {}, frame);
            }
        }
        engine.update();
        const double c1 = threadCpuSeconds();
        controlSeconds += c1 - c0;
        ScopedAudioThread audio;
        engine.render(out.data(), kBlock);
        return threadCpuSeconds() - c1;
    };
    for (int b = 0; b < 4; ++b)
        block();
    const int64_t blocks = timedBlocks(voices, quick);
    const int runs = quick ? 1 : 3;
    Row row;
    double bestControl = 1e30;
    for (int r = 0; r < runs; ++r) {
        double renderSeconds = 0.0;
        controlSeconds = 0.0;
        for (int64_t b = 0; b < blocks; ++b)
            renderSeconds += block();
        const double perVoiceFrame = 1e9 / (double(blocks) * kBlock * voices);
        row.renderNs = std::min(row.renderNs, renderSeconds * perVoiceFrame);
        bestControl = std::min(bestControl, controlSeconds * perVoiceFrame);
    }
    row.controlNs = spatial3d ? bestControl : 0.0;
    engine.update();
    const EngineStats stats = engine.stats();
    row.played = stats.activeVoices;
    row.virtualVoices = stats.virtualVoices;
    row.virtualVoiceFrames = stats.virtualVoiceFrames;
    row.started = stats.voicesStarted;
    row.checkFirst = engine.renderedFrames();
    std::vector<double> power(size_t(channels), 0.0);
    for (int b = 0; b < kCheckBlocks; ++b) {
        block();
        for (int n = 0; n < kBlock; ++n)
            for (int ch = 0; ch < channels; ++ch)
                power[size_t(ch)] += double(out[size_t(n * channels + ch)]) * out[size_t(n * channels + ch)];
    }
    for (double p : power)
        row.power += p;
    for (double p : power)
        row.channelShare.push_back(p / row.power);
    row.power /= double(kCheckBlocks) * kBlock;
    return row;
}

// The reference of one probe: the source from `offset` x distanceGain x panGainsDouble, in double.
std::vector<double> probeReference(Layout layout, double azimuthDeg, const std::vector<float>& signal,
                                   int first, int frames, std::vector<double>* gains = nullptr) {
    const spatial::SpeakerLayout& speakers = spatial::speakerLayout(layout);
    double pan[spatial::kMaxSpeakers];
    spatial::panGainsDouble(speakers, azimuthDeg * std::numbers::pi / 180.0, 0.0, pan);
    const double a = spatial::distanceGain(kModel, kProbeDistance, kDistance);
    if (gains) gains->assign(pan, pan + speakers.channels);
    if (gains)
        for (double& g : *gains)
            g *= a;
    std::vector<double> ref(size_t(frames) * size_t(speakers.channels));
    for (int n = 0; n < frames; ++n)
        for (int ch = 0; ch < speakers.channels; ++ch)
            ref[size_t(n * speakers.channels + ch)] =
                double(signal[size_t((first + n) % kSignalFrames)]) * a * pan[ch];
    return ref;
}

Vec3 probePosition(double azimuthDeg) {
    const double a = azimuthDeg * std::numbers::pi / 180.0;
    return {-kProbeDistance * std::sin(a), 0.0, -kProbeDistance * std::cos(a)};
}

struct Probe {
    double azimuthDeg = 0.0;
    double errorEnergy = 0.0, referenceEnergy = 0.0;
    int lag = 0;
    std::vector<double> gains, modelGains; // effective (least squares) and the model's, per channel
    std::vector<double> outputRms;         // per channel
    double surroundShare = 0.0;            // of the output's energy
    double errorDb() const { return 10.0 * std::log10(std::max(errorEnergy, 1e-300) / referenceEnergy); }
};

// Compares `out` (interleaved, `channels`) from frame `outFirst` with the reference from source frame
// `sourceFirst`, at the lag in 0 .. maxLag that fits best.
Probe compareProbe(Layout layout, double azimuthDeg, const std::vector<float>& signal,
                   const std::vector<float>& out, int outFirst, int sourceFirst, int maxLag) {
    const int channels = spatial::speakerLayout(layout).channels;
    Probe best;
    best.errorEnergy = 1e300;
    for (int lag = 0; lag <= maxLag; ++lag) {
        Probe p;
        p.azimuthDeg = azimuthDeg;
        p.lag = lag;
        const std::vector<double> ref =
            probeReference(layout, azimuthDeg, signal, sourceFirst - lag, kProbeFrames, &p.modelGains);
        for (size_t i = 0; i < ref.size(); ++i) {
            const double y = out[size_t(outFirst) * channels + i];
            p.errorEnergy += (y - ref[i]) * (y - ref[i]);
            p.referenceEnergy += ref[i] * ref[i];
        }
        if (p.errorEnergy < best.errorEnergy) best = p;
    }
    // Effective gains: <y_c, s> / <s, s> at the best lag; the surround share of the output's energy.
    best.gains.assign(size_t(channels), 0.0);
    best.outputRms.assign(size_t(channels), 0.0);
    double ss = 0.0, total = 0.0, surround = 0.0;
    for (int n = 0; n < kProbeFrames; ++n) {
        const double s = signal[size_t((sourceFirst - best.lag + n + kSignalFrames) % kSignalFrames)];
        ss += s * s;
        for (int ch = 0; ch < channels; ++ch) {
            const double y = out[size_t(outFirst + n) * channels + size_t(ch)];
            best.gains[size_t(ch)] += y * s;
            total += y * y;
            best.outputRms[size_t(ch)] += y * y / kProbeFrames;
            if (ch >= 4) surround += y * y;
        }
    }
    for (double& g : best.gains)
        g /= ss;
    for (double& r : best.outputRms)
        r = std::sqrt(r);
    best.surroundShare = channels == 8 ? surround / total : 0.0;
    return best;
}

Result<std::vector<Probe>> probeSegue(Layout layout, const std::vector<float>& signal) {
    auto created = makeEngine(layout, 1);
    if (!created) return created.error();
    Engine& engine = **created;
    auto sound = engine.loadSoundFromMemory(signal, 1, kRate, "noise");
    if (!sound) return sound.error();
    const int channels = spatial::speakerLayout(layout).channels;
    std::vector<Probe> probes;
    for (const double azimuth : kProbeAzimuthsDeg) {
        const int total = kProbeSettle + kProbeFrames;
        const VoiceHandle voice = engine.play(*sound, {.loop = LoopMode::Loop,
                                                       .startFrame = engine.renderedFrames(),
                                                       .spatial = emitterAt(probePosition(azimuth), {})});
        if (!voice.valid()) return makeError(ErrorCode::CapacityExceeded, "play() refused the probe");
        std::vector<float> out(size_t(total) * channels), block(size_t(kBlock) * channels);
        {
            ScopedAudioThread audio;
            for (int done = 0; done < total; done += kBlock) {
                const int n = std::min(kBlock, total - done);
                engine.render(out.data() + size_t(done) * channels, n);
            }
        }
        (void)engine.stop(voice);
        for (int b = 0; b < 2; ++b) { // its stop, and any fade
            engine.update();
            ScopedAudioThread audio;
            engine.render(block.data(), kBlock);
        }
        engine.update();
        probes.push_back(compareProbe(layout, azimuth, signal, out, kProbeSettle, kProbeSettle, 0));
    }
    return probes;
}

// ---- OpenAL Soft ----------------------------------------------------------------------------------------

#ifdef SEGUE_HAVE_OPENAL

// A loopback device in stereo or 7.1 float, HRTF off, set to Segue's distance model, no doppler.
class PanningOpenAl {
public:
    ~PanningOpenAl() {
        clear();
        alcMakeContextCurrent(nullptr);
        if (m_context) alcDestroyContext(m_context);
        if (m_device) alcCloseDevice(m_device);
    }

    bool open(Layout layout, int sources, std::string& error) {
        auto loopbackOpen = reinterpret_cast<LPALCLOOPBACKOPENDEVICESOFT>(
            alcGetProcAddress(nullptr, "alcLoopbackOpenDeviceSOFT"));
        m_render =
            reinterpret_cast<LPALCRENDERSAMPLESSOFT>(alcGetProcAddress(nullptr, "alcRenderSamplesSOFT"));
        if (!loopbackOpen || !m_render) return error = "no ALC_SOFT_loopback", false;
        m_device = loopbackOpen(nullptr);
        if (!m_device) return error = "alcLoopbackOpenDeviceSOFT failed", false;
        m_channels = spatial::speakerLayout(layout).channels;
        const ALCint attrs[] = {ALC_FORMAT_CHANNELS_SOFT,
                                layout == Layout::Stereo ? ALC_STEREO_SOFT : ALC_7POINT1_SOFT,
                                ALC_FORMAT_TYPE_SOFT,
                                ALC_FLOAT_SOFT,
                                ALC_FREQUENCY,
                                kRate,
                                ALC_HRTF_SOFT,
                                ALC_FALSE,
                                ALC_OUTPUT_LIMITER_SOFT,
                                ALC_FALSE,
                                ALC_MONO_SOURCES,
                                sources,
                                ALC_STEREO_SOURCES,
                                0,
                                0};
        m_context = alcCreateContext(m_device, attrs);
        if (!m_context || !alcMakeContextCurrent(m_context)) return error = "alcCreateContext failed", false;
        ALCint hrtf = 0;
        alcGetIntegerv(m_device, ALC_HRTF_SOFT, 1, &hrtf);
        if (hrtf) return error = "HRTF could not be turned off", false;
        alDistanceModel(AL_INVERSE_DISTANCE_CLAMPED);
        alDopplerFactor(0.0f);
        alGenBuffers(1, &m_buffer);
        return alGetError() == AL_NO_ERROR;
    }

    void setSignal(const std::vector<float>& signal) {
        clear();
        alBufferData(m_buffer, AL_FORMAT_MONO_FLOAT32, signal.data(), ALsizei(signal.size() * sizeof(float)),
                     kRate);
    }

    // Adds a looped source at `position`; false when OpenAL refuses one.
    bool addSource(float gain, float pitch, int offsetFrames, const Vec3& position, const Vec3& velocity) {
        ALuint source = 0;
        alGetError();
        alGenSources(1, &source);
        if (alGetError() != AL_NO_ERROR) return false;
        m_sources.push_back(source);
        alSourcei(source, AL_BUFFER, ALint(m_buffer));
        alSourcei(source, AL_LOOPING, AL_TRUE);
        alSourcef(source, AL_GAIN, gain);
        alSourcef(source, AL_PITCH, pitch);
        alSourcef(source, AL_REFERENCE_DISTANCE, float(kDistance.referenceDistance));
        alSourcef(source, AL_MAX_DISTANCE, float(kDistance.maxDistance));
        alSourcef(source, AL_ROLLOFF_FACTOR, float(kDistance.rolloff));
        alSourcei(source, AL_SAMPLE_OFFSET, offsetFrames);
        move(m_sources.size() - 1, position, velocity);
        return alGetError() == AL_NO_ERROR;
    }
    void move(size_t index, const Vec3& p, const Vec3& v) {
        alSource3f(m_sources[index], AL_POSITION, float(p.x), float(p.y), float(p.z));
        alSource3f(m_sources[index], AL_VELOCITY, float(v.x), float(v.y), float(v.z));
    }
    void play() { alSourcePlayv(ALsizei(m_sources.size()), m_sources.data()); }
    int playing() const {
        int n = 0;
        for (ALuint s : m_sources) {
            ALint state = 0;
            alGetSourcei(s, AL_SOURCE_STATE, &state);
            n += state == AL_PLAYING;
        }
        return n;
    }
    void render(float* out, int frames) { m_render(m_device, out, frames); }
    int channels() const { return m_channels; }
    int sources() const { return int(m_sources.size()); }
    void clear() {
        if (m_sources.empty()) return;
        alSourceStopv(ALsizei(m_sources.size()), m_sources.data());
        alDeleteSources(ALsizei(m_sources.size()), m_sources.data());
        m_sources.clear();
    }

private:
    ALCdevice* m_device = nullptr;
    ALCcontext* m_context = nullptr;
    LPALCRENDERSAMPLESSOFT m_render = nullptr;
    ALuint m_buffer = 0;
    int m_channels = 2;
    std::vector<ALuint> m_sources;
};

Row runOpenAl(PanningOpenAl& al, int voices, bool pitched, const std::vector<float>& signal, bool quick) {
    al.setSignal(signal);
    const float gain = float(voiceGain(voices));
    for (int v = 0; v < voices; ++v)
        if (!al.addSource(gain, float(pitchOf(v, pitched)), offsetOf(v), circleOf(v).position(0.0),
                          circleOf(v).velocity(0.0)))
            break;
    al.play();
    const int channels = al.channels();
    std::vector<float> out(size_t(kBlock) * size_t(channels));
    int64_t frame = 0;
    double controlSeconds = 0.0;
    const auto block = [&] {
        const double c0 = threadCpuSeconds();
        if (frame > 0)
            for (int v = 0; v < al.sources(); ++v)
                al.move(size_t(v), circleOf(v).position(double(frame) / kRate),
                        circleOf(v).velocity(double(frame) / kRate));
        const double c1 = threadCpuSeconds();
        controlSeconds += c1 - c0;
        al.render(out.data(), kBlock);
        frame += kBlock;
        return threadCpuSeconds() - c1;
    };
    for (int b = 0; b < 4; ++b)
        block();
    const int64_t blocks = timedBlocks(voices, quick);
    Row row;
    double bestControl = 1e30;
    for (int r = 0; r < (quick ? 1 : 3); ++r) {
        double renderSeconds = 0.0;
        controlSeconds = 0.0;
        for (int64_t b = 0; b < blocks; ++b)
            renderSeconds += block();
        const double perVoiceFrame = 1e9 / (double(blocks) * kBlock * voices);
        row.renderNs = std::min(row.renderNs, renderSeconds * perVoiceFrame);
        bestControl = std::min(bestControl, controlSeconds * perVoiceFrame);
    }
    row.controlNs = bestControl;
    row.played = al.playing();
    row.started = row.played;
    row.checkFirst = frame;
    std::vector<double> power(size_t(channels), 0.0);
    for (int b = 0; b < kCheckBlocks; ++b) {
        block();
        for (int n = 0; n < kBlock * channels; ++n)
            power[size_t(n % channels)] += double(out[size_t(n)]) * out[size_t(n)];
    }
    for (double p : power)
        row.power += p;
    for (double p : power)
        row.channelShare.push_back(p / row.power);
    row.power /= double(kCheckBlocks) * kBlock;
    al.clear();
    return row;
}

std::vector<Probe> probeOpenAl(PanningOpenAl& al, Layout layout, const std::vector<float>& signal) {
    std::vector<Probe> probes;
    const int channels = al.channels();
    for (const double azimuth : kProbeAzimuthsDeg) {
        al.setSignal(signal);
        if (!al.addSource(1.0f, 1.0f, 0, probePosition(azimuth), {})) break;
        al.play();
        const int total = kProbeSettle + kProbeFrames + kBlock;
        std::vector<float> out(size_t(total) * channels);
        for (int done = 0; done < total; done += kBlock)
            al.render(out.data() + size_t(done) * channels, std::min(kBlock, total - done));
        al.clear();
        probes.push_back(
            compareProbe(layout, azimuth, signal, out, kProbeSettle, kProbeSettle, kMaxLagFrames));
    }
    return probes;
}

#endif // SEGUE_HAVE_OPENAL

// ---- report ---------------------------------------------------------------------------------------------

struct ProbeSummary {
    double errorDb = 0.0; // over every probe and channel
    bool ran = false;
};

ProbeSummary summarize(const std::vector<Probe>& probes) {
    double e = 0.0, r = 0.0;
    for (const Probe& p : probes) {
        e += p.errorEnergy;
        r += p.referenceEnergy;
    }
    return {10.0 * std::log10(std::max(e, 1e-300) / std::max(r, 1e-300)), !probes.empty()};
}

nlohmann::json probesJson(const std::vector<Probe>& probes) {
    nlohmann::json list = nlohmann::json::array();
    for (const Probe& p : probes)
        list.push_back({{"azimuth_deg", p.azimuthDeg},
                        {"error_db", p.errorDb()},
                        {"lag_frames", p.lag},
                        {"effective_gains", p.gains},
                        {"model_gains", p.modelGains},
                        {"output_rms", p.outputRms},
                        {"surround_share", p.surroundShare}});
    return list;
}

std::string gainsText(const std::vector<double>& g) {
    std::string text;
    for (double x : g)
        text += (text.empty() ? "" : " ") + fixed(x, 3);
    return text;
}

struct SpatialArgs {
    std::string json;
    bool quick = false;
    bool noOpenAl = false;
    bool noBinaural = false;
    std::vector<int> voices{1, 64, 1024};
};

int runBenchSpatial(const SpatialArgs& args) {
    BenchChecks checks("spatial");
    const std::vector<float> signal = noiseSignal();
    const double signalPower = meanSquare(signal);
    std::printf(
        "segue bench spatial: 48 kHz, %d-frame blocks, looped mono noise, voices circling at 2 .. 8 m, "
        "inverse-clamped distance (1 m, 100 m, rolloff 1), doppler 0, %s (thread CPU time)\n\n",
        kBlock, args.quick ? "quick: one run" : "fastest of 3 runs");
    nlohmann::json report = {{"sample_rate", kRate}, {"block_frames", kBlock}, {"quick", args.quick}};
    nlohmann::json rows = nlohmann::json::array();
    nlohmann::json accuracy = nlohmann::json::object();
    std::printf("%-7s %-7s %6s | %10s %10s %8s %10s | %10s %10s %8s | %s\n", "layout", "pitch", "voices",
                "2D ns/vf", "3D ns/vf", "3D/2D", "3D set ns", "OpenAL ns", "AL set ns", "3D/AL",
                "aim 3D <= 1.2 x 2D");
    int status = 0;
    for (const Layout layout : {Layout::Stereo, Layout::Surround71}) {
        const std::string lname = layoutName(layout);
#ifdef SEGUE_HAVE_OPENAL
        PanningOpenAl al;
        std::string alError;
        const bool haveAl = !args.noOpenAl && al.open(layout, 1100, alError);
        if (!args.noOpenAl && !haveAl)
            std::printf("OpenAL Soft skipped (%s): %s\n", lname.c_str(), alError.c_str());
#else
        const bool haveAl = false;
#endif
        for (const bool pitched : {false, true})
            for (const int voices : args.voices) {
                auto flat = runSegue(layout, voices, false, pitched, signal, args.quick);
                auto moving = runSegue(layout, voices, true, pitched, signal, args.quick);
                if (!flat || !moving) {
                    std::fprintf(stderr, "segue bench spatial: %s\n",
                                 (!flat ? flat.error() : moving.error()).describe().c_str());
                    status = 2;
                    break;
                }
                Row openal;
#ifdef SEGUE_HAVE_OPENAL
                if (haveAl) openal = runOpenAl(al, voices, pitched, signal, args.quick);
#endif
                const double ratio = moving->renderNs / flat->renderNs;
                std::printf("%-7s %-7s %6d | %10.2f %10.2f %8.2f %10.2f | %10s %10s %8s | %s\n",
                            lname.c_str(), pitched ? "0.5..2" : "1", voices, flat->renderNs, moving->renderNs,
                            ratio, moving->controlNs, haveAl ? fixed(openal.renderNs, 2).c_str() : "-",
                            haveAl ? fixed(openal.controlNs, 2).c_str() : "-",
                            haveAl ? fixed(moving->renderNs / openal.renderNs, 2).c_str() : "-",
                            ratio <= 1.2 ? "met" : "not met");
                nlohmann::json row = {{"layout", lname},
                                      {"pitch", pitched ? "0.5..2" : "1"},
                                      {"voices", voices},
                                      {"segue_2d_ns_per_voice_frame", flat->renderNs},
                                      {"segue_3d_ns_per_voice_frame", moving->renderNs},
                                      {"segue_3d_over_2d", ratio},
                                      {"segue_3d_set_emitter_ns_per_voice_frame", moving->controlNs},
                                      {"segue_3d_channel_share", moving->channelShare}};
                if (haveAl)
                    row["openal"] = {{"ns_per_voice_frame", openal.renderNs},
                                     {"set_position_ns_per_voice_frame", openal.controlNs},
                                     {"sources", openal.played},
                                     {"channel_share", openal.channelShare},
                                     {"segue_3d_over_openal", moving->renderNs / openal.renderNs}};
                rows.push_back(row);

                // Checks of the workload.
                const double expected = expectedPower(voices, signalPower);
                const std::string what =
                    lname + ", " + std::to_string(voices) + " voices" + (pitched ? ", pitch 0.5..2" : "");
                for (const auto& [name, r] : {std::pair{"2D", &*flat}, std::pair{"3D", &*moving}}) {
                    checks.expect(r->started == voices && r->played == voices && r->virtualVoices == 0 &&
                                      r->virtualVoiceFrames == 0,
                                  "Segue " + std::string(name) + ", " + what + ": " +
                                      std::to_string(r->started) + " started, " + std::to_string(r->played) +
                                      " playing, " + std::to_string(r->virtualVoices) +
                                      " virtual (expected " + std::to_string(voices) + ", " +
                                      std::to_string(voices) + ", 0)");
                    // At pitch 1 the resampler passes the noise unchanged; resampled, its interpolation takes
                    // some of the noise's high end, the same for 2D and 3D: the 3D row is held to the 2D
                    // row's level.
                    if (!pitched || r == &*flat)
                        checks.expectNear(std::sqrt(r->power), std::sqrt(expected), pitched ? 0.2 : 0.06,
                                          "Segue " + std::string(name) + ", " + what +
                                              (pitched
                                                   ? ": output RMS against the voices' expected (2 dB, "
                                                     "interpolated noise)"
                                                   : ": output RMS against the voices' expected (0.5 dB)"));
                    else
                        checks.expectNear(std::sqrt(r->power), std::sqrt(flat->power), 0.06,
                                          "Segue 3D, " + what +
                                              ": output RMS against the 2D voices' (0.5 dB)");
                }
                if (layout == Layout::Surround71) {
                    const double model = surroundShare(modelChannelShare(layout, voices, moving->checkFirst));
                    const double found = surroundShare(moving->channelShare);
                    checks.expect(std::fabs(found - model) <= 0.03,
                                  "Segue 3D, " + what + ": surround channels carry " + fixed(found, 3) +
                                      " of the energy, the model " + fixed(model, 3) +
                                      " (expected within 0.03)");
                }
                if (haveAl) {
                    checks.expect(openal.played == voices,
                                  "OpenAL, " + what + ": " + std::to_string(openal.played) +
                                      " sources playing (expected " + std::to_string(voices) + ")");
                    const double db = 10.0 * std::log10(std::max(openal.power, 1e-30) / expected);
                    // Its law is not constant-power: a still source at 180 degrees in stereo comes out 4.8 dB
                    // below the model's power (the probes below), so a single voice may sit that far off.
                    checks.expect(std::fabs(db) <= 6.0,
                                  "OpenAL, " + what + ": output power " + fixed(db, 2) +
                                      " dB from the voices' expected (within 6: its own law)");
                }
                std::fflush(stdout);
            }
        if (status != 0) break;

        // Error against the double-precision model, one still emitter at 3 m.
        auto segueProbes = probeSegue(layout, signal);
        if (!segueProbes) {
            std::fprintf(stderr, "segue bench spatial: %s\n", segueProbes.error().describe().c_str());
            status = 2;
            break;
        }
        std::vector<Probe> alProbes;
#ifdef SEGUE_HAVE_OPENAL
        if (haveAl) alProbes = probeOpenAl(al, layout, signal);
#endif
        const ProbeSummary s = summarize(*segueProbes), o = summarize(alProbes);
        accuracy[lname] = {{"segue_error_db", s.errorDb}, {"segue_probes", probesJson(*segueProbes)}};
        if (o.ran) accuracy[lname]["openal"] = {{"error_db", o.errorDb}, {"probes", probesJson(alProbes)}};
        checks.expect(s.errorDb < -90.0, "Segue, " + lname + ": " + fixed(s.errorDb, 1) +
                                             " dB from the double-precision model (expected < -90)");
        for (size_t i = 0; i < segueProbes->size(); ++i) {
            const Probe& p = (*segueProbes)[i];
            if (layout != Layout::Surround71 || std::fabs(p.azimuthDeg) < 120.0) continue;
            double modelShare = 0.0, modelTotal = 0.0;
            for (size_t ch = 0; ch < p.modelGains.size(); ++ch) {
                modelTotal += p.modelGains[ch] * p.modelGains[ch];
                if (ch >= 4) modelShare += p.modelGains[ch] * p.modelGains[ch];
            }
            modelShare /= modelTotal;
            checks.expect(std::fabs(p.surroundShare - modelShare) < 1e-4 && p.surroundShare > 0.5,
                          "Segue, 7.1, emitter behind at " + fixed(p.azimuthDeg, 0) +
                              " degrees: surround share " + fixed(p.surroundShare, 4) + ", the model's " +
                              fixed(modelShare, 4));
            if (i < alProbes.size())
                checks.expect(alProbes[i].surroundShare > 0.5,
                              "OpenAL, 7.1, emitter behind at " + fixed(p.azimuthDeg, 0) +
                                  " degrees: surround share " + fixed(alProbes[i].surroundShare, 3) +
                                  " (expected > 0.5)");
        }
        std::printf("\n%s: error against the double-precision model (still emitter at 3 m; error energy / "
                    "signal energy): Segue %.1f dB, OpenAL %s dB\n",
                    lname.c_str(), s.errorDb, o.ran ? fixed(o.errorDb, 1).c_str() : "-");
        std::printf("  %8s %10s %10s %4s  %-48s %s\n", "azimuth", "Segue dB", "OpenAL dB", "lag",
                    "model gains (Segue's VBAP x distance)", "OpenAL's effective gains");
        for (size_t i = 0; i < segueProbes->size(); ++i) {
            const Probe& p = (*segueProbes)[i];
            std::printf("  %8.0f %10.1f %10s %4s  %-48s %s\n", p.azimuthDeg, p.errorDb(),
                        i < alProbes.size() ? fixed(alProbes[i].errorDb(), 1).c_str() : "-",
                        i < alProbes.size() ? std::to_string(alProbes[i].lag).c_str() : "-",
                        gainsText(p.modelGains).c_str(),
                        i < alProbes.size() ? gainsText(alProbes[i].gains).c_str() : "-");
        }
        std::printf("\n");
        std::fflush(stdout);
    }
    report["panning"] = rows;
    report["panning_accuracy"] = accuracy;

    // Binaural: the library-level bench (the engine has no binaural output layout yet).
    if (args.noBinaural) {
        report["checks"] = checks.json();
        if (!args.json.empty()) std::ofstream(args.json) << report.dump(2) << "\n";
        const int checked = checks.finish();
        return status != 0 ? status : checked;
    }
    std::printf(
        "binaural (library level: BinauralRenderer per voice, as `segue bench binaural`; the engine has "
        "no binaural output yet)\n");
    BinauralBenchOptions options;
    options.quick = args.quick;
    options.openal = !args.noOpenAl;
    options.voices = args.voices;
    report["binaural"] = runBinauralBench(options, checks);
    report["binaural"]["level"] = "library (BinauralRenderer), not through Engine";
    // The aim (binaural at most 2x OpenAL's HRTF cost at equal or better accuracy), from its figures.
    const nlohmann::json& bin = report["binaural"];
    if (bin.contains("rows")) {
        std::printf("\nbinaural against the aim (Segue at most 2x OpenAL Soft's HRTF cost):\n");
        for (const nlohmann::json& row : bin["rows"]) {
            if (!row.contains("openal")) continue;
            const double ratio = row["openal"]["segue_over_openal"].get<double>();
            std::printf("  %5d %-7s Segue / OpenAL %.2f: %s\n", row["voices"].get<int>(),
                        row["motion"].get<std::string>().c_str(), ratio, ratio <= 2.0 ? "met" : "not met");
        }
        if (bin.contains("accuracy") && bin["accuracy"].contains("openal_vs_sofa")) {
            const double segue = bin["accuracy"]["segue_vs_sofa"]["spectral_error_rms_db"].get<double>();
            const double openal = bin["accuracy"]["openal_vs_sofa"]["spectral_error_rms_db"].get<double>();
            std::printf("  spectral error against the SOFA data: Segue %.3f dB, OpenAL %.3f dB RMS: %s\n",
                        segue, openal, segue <= openal ? "equal or better" : "worse");
        }
    }
    report["checks"] = checks.json();
    if (!args.json.empty()) {
        std::ofstream out(args.json);
        out << report.dump(2) << "\n";
        if (!out) {
            std::fprintf(stderr, "segue bench spatial: cannot write %s\n", args.json.c_str());
            return 2;
        }
    }
    const int checked = checks.finish();
    return status != 0 ? status : checked;
}

void addBenchSpatialCommand(CLI::App& bench, int& exitCode) {
    auto args = std::make_shared<SpatialArgs>();
    CLI::App* cmd = bench.add_subcommand(
        "spatial",
        "3D voices (stereo and 7.1 panning, binaural): cost against 2D voices and OpenAL Soft, and "
        "error against a double-precision model");
    cmd->add_option("--json", args->json, "Write every number to this JSON file");
    cmd->add_flag("--quick", args->quick, "Fewer frames, one run");
    cmd->add_flag("--no-openal", args->noOpenAl, "Do not run OpenAL Soft beside it");
    cmd->add_flag("--no-binaural", args->noBinaural, "Panning rows only (skip the binaural bench)");
    cmd->add_option("--voices", args->voices, "Voice counts (default 1 64 1024)")->check(CLI::Range(1, 1024));
    cmd->callback([args, &exitCode] { exitCode = runBenchSpatial(*args); });
}

const CommandRegistration kBenchSpatialRegistration{"bench", 55, addBenchSpatialCommand};

} // namespace

} // namespace segue::cli
