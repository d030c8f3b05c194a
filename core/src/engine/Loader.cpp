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
constexpr size_t kJobQueueCapacity = 4096; // more wait in order on the control side
} // namespace

Loader::Loader(std::vector<StreamSlot>& slots, const AudioLimits& limits, int64_t streamThresholdFrames)
    : m_slots(slots), m_limits(limits), m_streamThresholdFrames(streamThresholdFrames),
      m_jobs(kJobQueueCapacity), m_finished(kJobQueueCapacity),
      m_slotClosed(new std::atomic<uint8_t>[slots.size()]), m_scratch(size_t(kFillChunkFrames) * 2) {
    for (size_t i = 0; i < slots.size(); ++i)
        m_slotClosed[i].store(1, std::memory_order_relaxed);
    m_thread = std::thread([this] { run(); });
}

Loader::~Loader() {
    m_stop.store(true, std::memory_order_release);
    wake();
    m_thread.join();
    Job* job = nullptr;
    while (m_jobs.pop(job))
        delete job;
    Finished* finished = nullptr;
    while (m_finished.pop(finished))
        delete finished;
    for (Finished* f : m_finishedBacklog)
        delete f;
}

void Loader::wake() noexcept {
    if (!m_wakePending.exchange(true, std::memory_order_acq_rel)) m_wake.release();
}

void Loader::flushJobs() {
    bool sent = false;
    while (!m_jobBacklog.empty() && m_jobs.push(m_jobBacklog.front().get())) {
        m_jobBacklog.front().release(); // the loader owns it now
        m_jobBacklog.pop_front();
        sent = true;
    }
    if (sent) wake();
}

void Loader::post(std::unique_ptr<Job> job) {
    flushJobs();
    if (m_jobBacklog.empty() && m_jobs.push(job.get())) {
        job.release(); // the loader owns it now
        wake();
        return;
    }
    m_jobBacklog.push_back(std::move(job)); // sent, in order, by the next call that finds room
}

void Loader::requestSound(uint32_t soundId, const std::string& path, StreamMode mode) {
    SEGUE_ASSERT_THREAD(ThreadRole::Control);
    m_results[soundId] = std::nullopt;
    auto job = std::make_unique<Job>();
    job->kind = Job::Kind::Decode;
    job->decode = DecodeJob{soundId, path, mode};
    post(std::move(job));
}

void Loader::drainFinished() {
    flushJobs();
    Finished* finished = nullptr;
    while (m_finished.pop(finished)) {
        std::unique_ptr<Finished> owned(finished);
        auto it = m_results.find(owned->soundId);
        if (it != m_results.end()) it->second = std::move(owned->result);
    }
}

Result<std::shared_ptr<SoundData>> Loader::waitSound(uint32_t soundId) {
    auto it = m_results.find(soundId);
    if (it == m_results.end()) return makeError(ErrorCode::NotFound, "no load pending for this sound");
    for (;;) {
        const uint32_t seen = m_progress.load(std::memory_order_acquire);
        drainFinished();
        if (it->second) break;
        if (!m_jobBacklog.empty())
            std::this_thread::sleep_for(kPollInterval); // the job itself still waits for room
        else
            m_progress.wait(seen, std::memory_order_acquire);
    }
    Result<std::shared_ptr<SoundData>> result = std::move(*it->second);
    m_results.erase(it);
    return result;
}

std::optional<Result<std::shared_ptr<SoundData>>> Loader::tryTakeSound(uint32_t soundId) {
    drainFinished();
    auto it = m_results.find(soundId);
    if (it == m_results.end() || !it->second.has_value()) return std::nullopt;
    Result<std::shared_ptr<SoundData>> result = std::move(*it->second);
    m_results.erase(it);
    return result;
}

void Loader::openStream(const StreamRequest& request) {
    // The slot is closed, so the loader does not touch its flag until it takes this job.
    m_slotClosed[size_t(request.slot)].store(0, std::memory_order_relaxed);
    auto job = std::make_unique<Job>();
    job->kind = Job::Kind::Open;
    job->stream = request;
    post(std::move(job));
}

void Loader::closeStream(int slot) {
    auto job = std::make_unique<Job>();
    job->kind = Job::Kind::Close;
    job->slot = slot;
    post(std::move(job));
}

bool Loader::slotClosed(int slot) const noexcept {
    return m_slotClosed[size_t(slot)].load(std::memory_order_acquire) != 0;
}

void Loader::waitForStreams() {
    // Every open stream must be re-primed against the audio thread's current read position.
    const uint32_t ticket = ++m_nextTicket;
    auto job = std::make_unique<Job>();
    job->kind = Job::Kind::Prime;
    job->ticket = ticket;
    post(std::move(job));
    for (;;) {
        const uint32_t seen = m_progress.load(std::memory_order_acquire);
        if (m_primedTicket.load(std::memory_order_acquire) == ticket) return;
        flushJobs();
        if (!m_jobBacklog.empty())
            std::this_thread::sleep_for(kPollInterval);
        else
            m_progress.wait(seen, std::memory_order_acquire);
    }
}

int64_t Loader::fileFrameOf(const StreamRequest& request, int64_t timelineFrame) const {
    const int64_t linear = request.offsetFrames + timelineFrame;
    if (request.loop == LoopMode::Once || linear < request.loopEnd) return linear;
    const int64_t length = request.loopEnd - request.loopStart;
    return request.loopStart + (linear - request.loopEnd) % length;
}

bool Loader::takeJobs() {
    bool any = false;
    Job* raw = nullptr;
    while (m_jobs.pop(raw)) {
        any = true;
        std::unique_ptr<Job> job(raw);
        switch (job->kind) {
        case Job::Kind::Decode:
            m_decodeJobs.push_back(std::move(job->decode));
            break;
        case Job::Kind::Open:
            open(job->stream);
            break;
        case Job::Kind::Close:
            m_active.erase(job->slot);
            m_slotClosed[size_t(job->slot)].store(1, std::memory_order_release);
            break;
        case Job::Kind::Prime:
            for (auto& [slot, stream] : m_active)
                stream.primed = false;
            m_primeWanted = job->ticket;
            break;
        }
    }
    return any;
}

void Loader::signalProgress() noexcept {
    m_progress.fetch_add(1, std::memory_order_release);
    m_progress.notify_all();
}

void Loader::run() {
    setCurrentThreadRole(ThreadRole::Loader);
    while (!m_stop.load(std::memory_order_acquire)) {
        const bool tookJobs = takeJobs();
        // Fill every stream; those that are full or ended are primed.
        bool wrote = false, allPrimed = true;
        for (auto& [slot, stream] : m_active) {
            const bool progressed = fill(stream);
            wrote = wrote || progressed;
            if (!progressed) stream.primed = true;
            allPrimed = allPrimed && stream.primed;
        }
        if (allPrimed && m_primeWanted != m_primedTicket.load(std::memory_order_relaxed)) {
            m_primedTicket.store(m_primeWanted, std::memory_order_release);
            signalProgress();
        }
        flushFinished();
        // Then one chunk of decoding: streams are visited again before the next chunk.
        const bool decodesHeld = m_holdDecodes.load(std::memory_order_relaxed);
        if (!m_decoding && !m_decodeJobs.empty() && !decodesHeld) {
            DecodeJob job = std::move(m_decodeJobs.front());
            m_decodeJobs.pop_front();
            beginDecode(std::move(job));
        }
        if (m_decoding) {
            continueDecode();
            continue;
        }
        if (!wrote && !tookJobs && m_finishedBacklog.empty() && (m_decodeJobs.empty() || decodesHeld)) {
            (void)m_wake.try_acquire_for(kPollInterval);
            m_wakePending.store(false, std::memory_order_release);
        }
    }
}

void Loader::publish(uint32_t soundId, Result<std::shared_ptr<SoundData>> result) {
    m_finishedBacklog.push_back(new Finished{soundId, std::move(result)});
    flushFinished();
}

void Loader::flushFinished() {
    bool sent = false;
    while (!m_finishedBacklog.empty() && m_finished.push(m_finishedBacklog.front())) {
        m_finishedBacklog.pop_front();
        sent = true;
    }
    if (sent) signalProgress();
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
