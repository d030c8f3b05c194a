// PortAudioOutput and listOutputDevices: real-time output through PortAudio.
// The PortAudio callback is the audio thread: it only calls Engine::render and counts underruns.
#include "segue/core/Drivers.h"
#include "segue/core/Threading.h"

#include <portaudio.h>

#include <atomic>

namespace segue {

namespace {

// Pa_Initialize / Pa_Terminate are reference counted by PortAudio itself; this keeps the pairing local.
struct PortAudioSession {
    PaError error;
    PortAudioSession() : error(Pa_Initialize()) {}
    ~PortAudioSession() {
        if (error == paNoError) Pa_Terminate();
    }
};

Error paError(const std::string& what, PaError error) {
    return makeError(ErrorCode::DeviceError, what + ": " + Pa_GetErrorText(error));
}

} // namespace

struct PortAudioOutput::Impl {
    Engine& engine;
    PortAudioSession session;
    PaStream* stream = nullptr;
    std::string deviceName;
    double latencySeconds = 0.0;
    std::atomic<int64_t> underruns{0};
    std::atomic<int64_t> callbacks{0};
    bool audioThreadMarked = false; // audio thread only

    explicit Impl(Engine& e) : engine(e) {}

    static int callback(const void*, void* output, unsigned long frames, const PaStreamCallbackTimeInfo*,
                        PaStreamCallbackFlags flags, void* user) {
        auto* self = static_cast<Impl*>(user);
        if (!self->audioThreadMarked) {
            setCurrentThreadRole(ThreadRole::Audio);
            enableFlushToZero();
            self->audioThreadMarked = true;
        }
        if (flags & paOutputUnderflow) self->underruns.fetch_add(1, std::memory_order_relaxed);
        self->callbacks.fetch_add(1, std::memory_order_relaxed);
        self->engine.render(static_cast<float*>(output), int(frames));
        return paContinue;
    }
};

PortAudioOutput::PortAudioOutput(std::unique_ptr<Impl> impl) : m_impl(std::move(impl)) {}

PortAudioOutput::~PortAudioOutput() {
    if (m_impl && m_impl->stream) {
        Pa_StopStream(m_impl->stream);
        Pa_CloseStream(m_impl->stream);
    }
}

Result<std::unique_ptr<PortAudioOutput>> PortAudioOutput::start(Engine& engine,
                                                                const PortAudioOptions& options) {
    auto impl = std::make_unique<Impl>(engine);
    if (impl->session.error != paNoError) return paError("PortAudio initialisation", impl->session.error);
    PaDeviceIndex device = Pa_GetDefaultOutputDevice();
    if (!options.deviceName.empty()) {
        device = paNoDevice;
        for (PaDeviceIndex i = 0; i < Pa_GetDeviceCount(); ++i) {
            const PaDeviceInfo* info = Pa_GetDeviceInfo(i);
            if (info && info->maxOutputChannels > 0 &&
                std::string(info->name).find(options.deviceName) != std::string::npos) {
                device = i;
                break;
            }
        }
        if (device == paNoDevice)
            return makeError(ErrorCode::NotFound, "no output device whose name contains '" +
                                                      options.deviceName + "' (see `segue devices`)");
    }
    if (device == paNoDevice) return makeError(ErrorCode::DeviceError, "no default output device");
    const PaDeviceInfo* info = Pa_GetDeviceInfo(device);
    const EngineConfig& config = engine.config();
    if (info->maxOutputChannels < config.outputChannels)
        return makeError(ErrorCode::DeviceError, std::string("output device '") + info->name + "' has " +
                                                     std::to_string(info->maxOutputChannels) +
                                                     " output channels; the engine's layout " +
                                                     spatial::toString(outputLayoutOf(config)) + " needs " +
                                                     std::to_string(config.outputChannels));
    PaStreamParameters out{};
    out.device = device;
    out.channelCount = config.outputChannels;
    out.sampleFormat = paFloat32;
    out.suggestedLatency =
        options.latencySeconds > 0.0 ? options.latencySeconds : info->defaultLowOutputLatency;
    const unsigned long perBuffer =
        options.framesPerBuffer > 0 ? (unsigned long)options.framesPerBuffer : paFramesPerBufferUnspecified;
    PaError error = Pa_OpenStream(&impl->stream, nullptr, &out, config.sampleRate, perBuffer,
                                  paClipOff | paDitherOff, &Impl::callback, impl.get());
    if (error != paNoError) {
        impl->stream = nullptr;
        return paError(std::string("opening '") + info->name + "' at " + std::to_string(config.sampleRate) +
                           " Hz",
                       error);
    }
    if (const PaStreamInfo* si = Pa_GetStreamInfo(impl->stream)) impl->latencySeconds = si->outputLatency;
    impl->deviceName = info->name;
    error = Pa_StartStream(impl->stream);
    if (error != paNoError) {
        Pa_CloseStream(impl->stream);
        impl->stream = nullptr;
        return paError("starting the stream", error);
    }
    return std::unique_ptr<PortAudioOutput>(new PortAudioOutput(std::move(impl)));
}

const std::string& PortAudioOutput::deviceName() const {
    return m_impl->deviceName;
}
int64_t PortAudioOutput::underruns() const {
    return m_impl->underruns.load(std::memory_order_relaxed);
}
int64_t PortAudioOutput::callbacks() const {
    return m_impl->callbacks.load(std::memory_order_relaxed);
}
double PortAudioOutput::outputLatencySeconds() const {
    return m_impl->latencySeconds;
}

Result<std::vector<OutputDevice>> listOutputDevices() {
    PortAudioSession session;
    if (session.error != paNoError) return paError("PortAudio initialisation", session.error);
    std::vector<OutputDevice> devices;
    const PaDeviceIndex defaultDevice = Pa_GetDefaultOutputDevice();
    for (PaDeviceIndex i = 0; i < Pa_GetDeviceCount(); ++i) {
        const PaDeviceInfo* info = Pa_GetDeviceInfo(i);
        if (!info || info->maxOutputChannels <= 0) continue;
        const PaHostApiInfo* host = Pa_GetHostApiInfo(info->hostApi);
        devices.push_back({i, info->name, host ? host->name : "?", info->maxOutputChannels,
                           info->defaultSampleRate, info->defaultLowOutputLatency, i == defaultDevice});
    }
    return devices;
}

} // namespace segue
