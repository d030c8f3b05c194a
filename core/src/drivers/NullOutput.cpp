// NullOutput: a real-time render thread paced by the system clock, for machines without sound hardware.
#include "segue/core/Drivers.h"
#include "segue/core/Threading.h"

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

namespace segue {

struct NullOutput::Impl {
    Engine& engine;
    std::atomic<bool> running{true};
    std::vector<float> buffer;
    std::thread thread;

    explicit Impl(Engine& e)
        : engine(e), buffer(size_t(e.config().blockFrames) * size_t(e.config().outputChannels)) {}

    void run() {
        ScopedAudioThread audio;
        const auto period = std::chrono::duration<double>(double(engine.config().blockFrames) / engine.config().sampleRate);
        auto next = std::chrono::steady_clock::now();
        while (running.load(std::memory_order_acquire)) {
            engine.render(buffer.data(), engine.config().blockFrames);
            next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
            std::this_thread::sleep_until(next);
        }
    }
};

NullOutput::NullOutput(std::unique_ptr<Impl> impl) : m_impl(std::move(impl)) {}

NullOutput::~NullOutput() {
    m_impl->running.store(false, std::memory_order_release);
    m_impl->thread.join();
}

Result<std::unique_ptr<NullOutput>> NullOutput::start(Engine& engine) {
    auto impl = std::make_unique<Impl>(engine);
    Impl* raw = impl.get();
    raw->thread = std::thread([raw] { raw->run(); });
    return std::unique_ptr<NullOutput>(new NullOutput(std::move(impl)));
}

} // namespace segue
