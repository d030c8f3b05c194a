#include "Loader.h"

#include "segue/core/Threading.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

namespace segue::detail {

namespace {
constexpr int64_t kFillChunkFrames = 4096;
constexpr int64_t kDecodeChunkFrames = 32768; // between two passes over the streams
constexpr auto kPollInterval = std::chrono::milliseconds(2);
} // namespace

Loader::Loader(std::vector<StreamSlot>& slots, const AudioLimits& limits, int64_t streamThresholdFrames)
    : m_slots(slots), m_limits(limits), m_streamThresholdFrames(streamThresholdFrames),
      m_slotClosed(slots.size(), 1), m_slotPrimed(slots.size(), 1), m_scratch(size_t(kFillChunkFrames) * 2),
      m_thread([this] { run(); }) {}

Loader::~Loader() {
    {
        std::lock_guard lock(m_mutex);
        m_stop = true;
    }
    m_wake.notify_all();
    m_thread.join();
}

void Loader::requestSound(uint32_t soundId, const std::string& path, StreamMode mode) {
    SEGUE_ASSERT_THREAD(ThreadRole::Control);
    {
        std::lock_guard lock(m_mutex);
        m_results[soundId] = std::nullopt;
        m_decodeJobs.push_back({soundId, path, mode});
    }
    m_wake.notify_all();
}

Result<std::shared_ptr<SoundData>> Loader::waitSound(uint32_t soundId) {
    std::unique_lock lock(m_mutex);
    auto it = m_results.find(soundId);
    if (it == m_results.end()) return makeError(ErrorCode::NotFound, "no load pending for this sound");
    m_progress.wait(lock, [&] { return it->second.has_value(); });
    Result<std::shared_ptr<SoundData>> result = std::move(*it->second);
    m_results.erase(it);
    return result;
}

std::optional<Result<std::shared_ptr<SoundData>>> Loader::tryTakeSound(uint32_t soundId) {
    std::lock_guard lock(m_mutex);
    auto it = m_results.find(soundId);
    if (it == m_results.end() || !it->second.has_value()) return std::nullopt;
    Result<std::shared_ptr<SoundData>> result = std::move(*it->second);
    m_results.erase(it);
    return result;
}

void Loader::openStream(const StreamRequest& request) {
    {
        std::lock_guard lock(m_mutex);
        m_slotClosed[size_t(request.slot)] = 0;
        m_slotPrimed[size_t(request.slot)] = 0;
        m_openJobs.push_back(request);
    }
    m_wake.notify_all();
}

void Loader::closeStream(int slot) {
    {
        std::lock_guard lock(m_mutex);
        m_closeJobs.push_back(slot);
    }
    m_wake.notify_all();
}

bool Loader::slotClosed(int slot) {
    std::lock_guard lock(m_mutex);
    return m_slotClosed[size_t(slot)] != 0;
}

bool Loader::allPrimedLocked() {
    if (!m_openJobs.empty()) return false;
    return std::all_of(m_slotPrimed.begin(), m_slotPrimed.end(), [](uint8_t p) { return p != 0; });
}

void Loader::waitForStreams() {
    std::unique_lock lock(m_mutex);
    // Every open stream must be re-primed against the audio thread's current read position.
    std::fill(m_slotPrimed.begin(), m_slotPrimed.end(), uint8_t{0});
    for (size_t i = 0; i < m_slotClosed.size(); ++i)
        if (m_slotClosed[i]) m_slotPrimed[i] = 1;
    m_wake.notify_all();
    m_progress.wait(lock, [&] { return allPrimedLocked(); });
}

int64_t Loader::fileFrameOf(const StreamRequest& request, int64_t timelineFrame) const {
    const int64_t linear = request.offsetFrames + timelineFrame;
    if (request.loop == LoopMode::Once || linear < request.loopEnd) return linear;
    const int64_t length = request.loopEnd - request.loopStart;
    return request.loopStart + (linear - request.loopEnd) % length;
}

void Loader::run() {
    setCurrentThreadRole(ThreadRole::Loader);
    std::unique_lock lock(m_mutex);
    while (!m_stop) {
        while (!m_closeJobs.empty()) {
            const int slot = m_closeJobs.front();
            m_closeJobs.pop_front();
            m_active.erase(slot);
            m_slotClosed[size_t(slot)] = 1;
            m_slotPrimed[size_t(slot)] = 1;
        }
        while (!m_openJobs.empty()) {
            StreamRequest request = std::move(m_openJobs.front());
            m_openJobs.pop_front();
            lock.unlock();
            open(request);
            lock.lock();
        }
        // Fill every stream; mark those that are full or ended as primed.
        bool wrote = false;
        for (auto& [slot, stream] : m_active) {
            lock.unlock();
            const bool progressed = fill(stream);
            lock.lock();
            wrote = wrote || progressed;
            if (!progressed) m_slotPrimed[size_t(slot)] = 1;
        }
        m_progress.notify_all();
        // Then one chunk of decoding: streams are visited again before the next chunk.
        const bool decodesHeld = m_holdDecodes.load(std::memory_order_relaxed);
        if (!m_decoding && !m_decodeJobs.empty() && !decodesHeld) {
            DecodeJob job = std::move(m_decodeJobs.front());
            m_decodeJobs.pop_front();
            lock.unlock();
            beginDecode(std::move(job));
            lock.lock();
        }
        if (m_decoding) {
            lock.unlock();
            continueDecode();
            lock.lock();
            continue;
        }
        if (!wrote && (m_decodeJobs.empty() || decodesHeld) && m_openJobs.empty() && m_closeJobs.empty())
            m_wake.wait_for(lock, kPollInterval);
    }
}

void Loader::publish(uint32_t soundId, Result<std::shared_ptr<SoundData>> result) {
    {
        std::lock_guard lock(m_mutex);
        m_results[soundId] = std::move(result);
    }
    m_progress.notify_all();
}

void Loader::beginDecode(DecodeJob job) {
    auto probe = probeAudioFile(job.path, m_limits);
    if (!probe) return publish(job.soundId, std::move(probe).error());
    const bool stream = job.mode == StreamMode::Stream ||
                        (job.mode == StreamMode::Auto && probe->frames > m_streamThresholdFrames);
    auto sound = std::make_shared<SoundData>();
    sound->path = job.path;
    sound->sampleRate = probe->sampleRate;
    sound->channels = probe->channels;
    sound->frames = probe->frames;
    sound->streamed = stream;
    if (stream) return publish(job.soundId, std::shared_ptr<SoundData>(std::move(sound)));
    auto reader = AudioFileReader::open(job.path, m_limits);
    if (!reader) return publish(job.soundId, std::move(reader).error());
    const int channels = (*reader)->info().channels;
    sound->channels = channels;
    sound->frames = (*reader)->info().frames;
    try {
        sound->storage.assign(size_t(sound->frames + 2 * kGuardFrames) * size_t(channels), 0.0f);
    } catch (const std::bad_alloc&) {
        return publish(job.soundId,
                       makeError(ErrorCode::LimitExceeded, job.path + ": cannot allocate " +
                                                               std::to_string(sound->frames) + " frames of " +
                                                               std::to_string(channels) + " channels"));
    }
    m_decoding = Decoding{std::move(job), std::move(*reader), std::move(sound), 0, 0.0f};
}

bool Loader::continueDecode() {
    Decoding& d = *m_decoding;
    SoundData& sound = *d.sound;
    const int channels = sound.channels;
    const int64_t wanted = std::min(kDecodeChunkFrames, sound.frames - d.doneFrames);
    if (wanted > 0) {
        float* dst = sound.storage.data() + size_t(kGuardFrames + d.doneFrames) * size_t(channels);
        auto got = d.reader->read(dst, wanted);
        if (!got || *got == 0) {
            Error error =
                !got ? std::move(got).error()
                     : makeError(ErrorCode::CorruptFile,
                                 d.job.path + ": the body ends after frame " + std::to_string(d.doneFrames) +
                                     ", the header declares " + std::to_string(sound.frames) + " frames");
            const uint32_t id = d.job.soundId;
            m_decoding.reset();
            publish(id, std::move(error));
            return true;
        }
        for (int64_t i = 0; i < *got * channels; ++i)
            d.peak = std::max(d.peak, std::fabs(dst[i]));
        d.doneFrames += *got;
        if (d.doneFrames < sound.frames) return false;
    }
    sound.peak = d.peak;
    const uint32_t id = d.job.soundId;
    std::shared_ptr<SoundData> done = std::move(d.sound);
    m_decoding.reset();
    publish(id, std::move(done));
    return true;
}

void Loader::open(const StreamRequest& request) {
    StreamSlot& slot = m_slots[size_t(request.slot)];
    ActiveStream stream;
    stream.request = request;
    slot.writeFrame.store(0, std::memory_order_relaxed);
    slot.readFrame.store(0, std::memory_order_relaxed);
    slot.endFrame.store(std::numeric_limits<int64_t>::max(), std::memory_order_relaxed);
    slot.failed.store(false, std::memory_order_relaxed);
    auto reader = AudioFileReader::open(request.path, m_limits);
    if (!reader) {
        slot.failed.store(true, std::memory_order_relaxed);
        slot.endFrame.store(0, std::memory_order_relaxed);
        stream.ended = true;
    } else {
        stream.reader = std::move(*reader);
        slot.channels = stream.reader->info().channels;
        stream.filePosition = fileFrameOf(request, 0);
        if (stream.filePosition != 0 && !stream.reader->seek(stream.filePosition)) {
            slot.failed.store(true, std::memory_order_relaxed);
            stream.ended = true;
        }
        fill(stream); // prime before the voice may read
    }
    // Publishing the generation releases everything written above to the audio thread.
    slot.generation.store(request.generation, std::memory_order_release);
    m_active[request.slot] = std::move(stream);
}

bool Loader::fill(ActiveStream& stream) {
    if (stream.ended) return false;
    StreamSlot& slot = m_slots[size_t(stream.request.slot)];
    const int channels = slot.channels;
    bool wrote = false;
    for (;;) {
        const int64_t readFrame = slot.readFrame.load(std::memory_order_acquire);
        if (stream.written < readFrame) {
            // The voice ran ahead of us (a starved real-time stream): skip to where it plays now.
            stream.written = readFrame;
            stream.filePosition = fileFrameOf(stream.request, readFrame);
            if (!stream.reader->seek(stream.filePosition)) {
                stream.ended = true;
                return wrote;
            }
        }
        const int64_t space = readFrame + slot.capacityFrames - kStreamHistoryFrames - stream.written;
        if (space <= 0) return wrote;
        int64_t want = std::min(space, kFillChunkFrames);
        if (stream.request.loop == LoopMode::Loop)
            want = std::min(want, stream.request.loopEnd - stream.filePosition);
        auto got = stream.reader->read(m_scratch.data(), want);
        if (!got || *got <= 0) {
            if (stream.request.loop == LoopMode::Loop && got &&
                stream.filePosition > stream.request.loopStart) {
                // A loop end past the real end of the file: wrap here.
                stream.filePosition = stream.request.loopStart;
                if (!stream.reader->seek(stream.filePosition)) {
                    stream.ended = true;
                    return wrote;
                }
                continue;
            }
            if (!got) slot.failed.store(true, std::memory_order_relaxed);
            slot.endFrame.store(stream.written, std::memory_order_release);
            stream.ended = true;
            return true;
        }
        for (int64_t i = 0; i < *got; ++i) {
            float* dst = slot.frameAt(stream.written + i);
            const float* src = m_scratch.data() + i * channels;
            dst[0] = src[0];
            dst[1] = channels > 1 ? src[1] : src[0];
        }
        stream.written += *got;
        stream.filePosition += *got;
        slot.writeFrame.store(stream.written, std::memory_order_release);
        wrote = true;
        if (stream.request.loop == LoopMode::Loop && stream.filePosition >= stream.request.loopEnd) {
            stream.filePosition = stream.request.loopStart;
            if (!stream.reader->seek(stream.filePosition)) {
                stream.ended = true;
                return wrote;
            }
        }
    }
}

} // namespace segue::detail
