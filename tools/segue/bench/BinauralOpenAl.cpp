// OpenAL Soft's HRTF mode on a loopback device (BinauralOpenAl.h).
#include "BinauralOpenAl.h"

#include "BenchClock.h"

#ifdef SEGUE_HAVE_OPENAL
#include <AL/al.h>
#include <AL/alc.h>
#include <AL/alext.h>
#endif

namespace segue::cli {

#ifdef SEGUE_HAVE_OPENAL

struct BinauralOpenAl::Impl {
    ALCdevice* device = nullptr;
    ALCcontext* context = nullptr;
    LPALCRENDERSAMPLESSOFT renderSamples = nullptr;
    int sampleRate = 0;

    ~Impl() {
        alcMakeContextCurrent(nullptr);
        if (context) alcDestroyContext(context);
        if (device) alcCloseDevice(device);
    }

    // Sources and buffers of one run, deleted with it.
    struct Sources {
        std::vector<ALuint> sources;
        ALuint buffer = 0;
        ~Sources() {
            if (!sources.empty()) {
                alSourceStopv(ALsizei(sources.size()), sources.data());
                alDeleteSources(ALsizei(sources.size()), sources.data());
            }
            if (buffer) alDeleteBuffers(1, &buffer);
        }
    };

    void makeBuffer(Sources& s, const std::vector<float>& samples) const {
        alGenBuffers(1, &s.buffer);
        alBufferData(s.buffer, AL_FORMAT_MONO_FLOAT32, samples.data(),
                     ALsizei(samples.size() * sizeof(float)), sampleRate);
    }
    bool addSource(Sources& s, bool loop, float gain, int offsetFrames) const {
        ALuint source = 0;
        alGetError();
        alGenSources(1, &source);
        if (alGetError() != AL_NO_ERROR) return false;
        s.sources.push_back(source);
        alSourcei(source, AL_BUFFER, ALint(s.buffer));
        alSourcei(source, AL_LOOPING, loop ? AL_TRUE : AL_FALSE);
        alSourcei(source, AL_SOURCE_RELATIVE, AL_TRUE);
        alSource3f(source, AL_POSITION, 0.0f, 0.0f, -1.0f);
        alSourcef(source, AL_GAIN, gain);
        alSourcei(source, AL_SAMPLE_OFFSET, offsetFrames);
        return alGetError() == AL_NO_ERROR;
    }
};

BinauralOpenAl::BinauralOpenAl() = default;
BinauralOpenAl::~BinauralOpenAl() = default;

bool BinauralOpenAl::open(int sampleRate, int sources, std::string& error) {
    auto loopbackOpen = reinterpret_cast<LPALCLOOPBACKOPENDEVICESOFT>(
        alcGetProcAddress(nullptr, "alcLoopbackOpenDeviceSOFT"));
    auto renderSamples =
        reinterpret_cast<LPALCRENDERSAMPLESSOFT>(alcGetProcAddress(nullptr, "alcRenderSamplesSOFT"));
    if (!loopbackOpen || !renderSamples) return error = "no ALC_SOFT_loopback", false;
    m_impl = std::make_unique<Impl>();
    m_impl->renderSamples = renderSamples;
    m_impl->sampleRate = sampleRate;
    m_impl->device = loopbackOpen(nullptr);
    if (!m_impl->device) return error = "alcLoopbackOpenDeviceSOFT failed", false;
    if (!alcIsExtensionPresent(m_impl->device, "ALC_SOFT_HRTF")) return error = "no ALC_SOFT_HRTF", false;
    const ALCint attrs[] = {ALC_FORMAT_CHANNELS_SOFT,
                            ALC_STEREO_SOFT,
                            ALC_FORMAT_TYPE_SOFT,
                            ALC_FLOAT_SOFT,
                            ALC_FREQUENCY,
                            sampleRate,
                            ALC_HRTF_SOFT,
                            ALC_TRUE,
                            ALC_MONO_SOURCES,
                            sources,
                            ALC_STEREO_SOURCES,
                            0,
                            0};
    m_impl->context = alcCreateContext(m_impl->device, attrs);
    if (!m_impl->context || !alcMakeContextCurrent(m_impl->context))
        return error = "alcCreateContext failed", false;
    ALCint status = 0, enabled = 0;
    alcGetIntegerv(m_impl->device, ALC_HRTF_STATUS_SOFT, 1, &status);
    alcGetIntegerv(m_impl->device, ALC_HRTF_SOFT, 1, &enabled);
    if (!enabled || (status != ALC_HRTF_ENABLED_SOFT && status != ALC_HRTF_REQUIRED_SOFT))
        return error = "HRTF not enabled (ALC_HRTF_STATUS_SOFT " + std::to_string(status) + ")", false;
    const ALCchar* name = alcGetString(m_impl->device, ALC_HRTF_SPECIFIER_SOFT);
    m_hrtfName = name ? name : "?";
    alDistanceModel(AL_NONE);
    return true;
}

BinauralOpenAl::Run BinauralOpenAl::runImpl(const std::vector<float>& signal, int voices, float gain,
                                            const std::vector<int>& offsets, const void* context,
                                            spatial::Vec3 (*direction)(const void*, int, int),
                                            int updateFrames, int updates, int keepFrames) {
    Run out;
    Impl::Sources s;
    m_impl->makeBuffer(s, signal);
    for (int v = 0; v < voices; ++v) {
        if (!m_impl->addSource(s, true, gain, offsets[size_t(v)])) break;
        ++out.sources;
    }
    std::vector<float> buffer(size_t(updateFrames) * 2);
    const auto place = [&](int u) {
        for (int v = 0; v < out.sources; ++v) {
            const spatial::Vec3 d = direction(context, v, u);
            alSource3f(s.sources[size_t(v)], AL_POSITION, float(d.x), float(d.y), float(d.z));
        }
    };
    place(0);
    if (!s.sources.empty()) alSourcePlayv(ALsizei(s.sources.size()), s.sources.data());
    m_impl->renderSamples(m_impl->device, buffer.data(), updateFrames); // the start (no fade measured)
    for (int u = 1; u <= updates; ++u) {
        const double t0 = threadCpuSeconds();
        place(u);
        const double t1 = threadCpuSeconds();
        m_impl->renderSamples(m_impl->device, buffer.data(), updateFrames);
        const double t2 = threadCpuSeconds();
        out.updateSeconds += t1 - t0;
        out.renderSeconds += t2 - t1;
        if ((updates - u + 1) * updateFrames <= keepFrames)
            out.kept.insert(out.kept.end(), buffer.begin(), buffer.end());
    }
    return out;
}

bool BinauralOpenAl::impulseResponse(const spatial::Vec3& direction, int frames, std::vector<double>& left,
                                     std::vector<double>& right) {
    // The impulse comes after 4096 frames of silence, so the source's first mix (and any fade) is over.
    constexpr int kSettle = 4096;
    std::vector<float> signal(size_t(kSettle + frames), 0.0f);
    signal[kSettle] = 1.0f;
    Impl::Sources s;
    m_impl->makeBuffer(s, signal);
    if (!m_impl->addSource(s, false, 1.0f, 0)) return false;
    alSource3f(s.sources[0], AL_POSITION, float(direction.x), float(direction.y), float(direction.z));
    alSourcePlay(s.sources[0]);
    std::vector<float> settle(size_t(kSettle) * 2), out(size_t(frames) * 2);
    m_impl->renderSamples(m_impl->device, settle.data(), kSettle);
    m_impl->renderSamples(m_impl->device, out.data(), frames);
    left.assign(size_t(frames), 0.0);
    right.assign(size_t(frames), 0.0);
    for (int n = 0; n < frames; ++n) {
        left[size_t(n)] = out[size_t(2 * n)];
        right[size_t(n)] = out[size_t(2 * n + 1)];
    }
    return true;
}

#else

struct BinauralOpenAl::Impl {};
BinauralOpenAl::BinauralOpenAl() = default;
BinauralOpenAl::~BinauralOpenAl() = default;
bool BinauralOpenAl::open(int, int, std::string& error) {
    error = "built without OpenAL Soft (libopenal-dev)";
    return false;
}
BinauralOpenAl::Run BinauralOpenAl::runImpl(const std::vector<float>&, int, float, const std::vector<int>&,
                                            const void*, spatial::Vec3 (*)(const void*, int, int), int, int,
                                            int) {
    return {};
}
bool BinauralOpenAl::impulseResponse(const spatial::Vec3&, int, std::vector<double>&, std::vector<double>&) {
    return false;
}

#endif

} // namespace segue::cli
