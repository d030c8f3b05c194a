// Probing, decoding and streaming audio files through libsndfile.
//
// Every path goes through openChecked (SndfileSupport.cpp), which refuses a file before a frame is decoded
// when its container, encoding, channel count, sample rate, length or size is out of AudioLimits, or when
// its WAV/AIFF header declares more frames than the body holds. Reading then checks that the body really
// delivers the frames the header promised, and that every sample is finite.
//
// Threads: probeAudioFile and decodeAudioFile are [control][loader]; an open reader is used by one
// [loader] thread at a time.

#include "segue/core/AudioFile.h"

#include "io/SndfileSupport.h"

#include <algorithm>
#include <cmath>
#include <new>

namespace segue {

namespace {

const char* describeNonFinite(float sample) {
    return std::isnan(sample) ? "NaN" : "infinite";
}

class SndfileReader final : public AudioFileReader {
public:
    explicit SndfileReader(io::OpenedFile opened) : m_file(std::move(opened)) {}

    const AudioFileInfo& info() const override { return m_file.info; }

    Result<int64_t> read(float* interleaved, int64_t frames) override {
        const AudioFileInfo& info = m_file.info;
        if (frames < 0 || (frames > 0 && interleaved == nullptr))
            return makeError(ErrorCode::InvalidArgument,
                             info.path + ": read of " + std::to_string(frames) + " frames into " +
                                 (interleaved == nullptr ? "a null buffer" : "a buffer"));
        const int64_t wantedFrames = std::min(frames, info.frames - m_positionFrames);
        if (wantedFrames <= 0) return int64_t{0};

        const sf_count_t gotFrames = sf_readf_float(m_file.handle.get(), interleaved, wantedFrames);
        if (gotFrames < wantedFrames) {
            const int64_t endFrame = m_positionFrames + std::max<int64_t>(gotFrames, 0);
            std::string message = info.path + ": truncated: the header declares " +
                                  std::to_string(info.frames) + " frames but the body ends after frame " +
                                  std::to_string(endFrame);
            if (sf_error(m_file.handle.get()) != SF_ERR_NO_ERROR)
                message += std::string(" (libsndfile: ") + sf_strerror(m_file.handle.get()) + ")";
            m_positionFrames = endFrame;
            return makeError(ErrorCode::CorruptFile, std::move(message));
        }

        const int64_t sampleCount = gotFrames * info.channels;
        for (int64_t i = 0; i < sampleCount; ++i) {
            if (!std::isfinite(interleaved[i])) {
                const int64_t frame = m_positionFrames + i / info.channels;
                const int channel = int(i % info.channels);
                m_positionFrames += gotFrames;
                return makeError(ErrorCode::CorruptFile,
                                 info.path + ": " + describeNonFinite(interleaved[i]) + " sample at frame " +
                                     std::to_string(frame) + ", channel " + std::to_string(channel) +
                                     " (expected finite samples)");
            }
        }
        m_positionFrames += gotFrames;
        return int64_t{gotFrames};
    }

    Result<void> seek(int64_t frame) override {
        const AudioFileInfo& info = m_file.info;
        if (frame < 0 || frame > info.frames)
            return makeError(ErrorCode::InvalidArgument, info.path + ": seek to frame " +
                                                             std::to_string(frame) + " outside 0.." +
                                                             std::to_string(info.frames));
        if (sf_seek(m_file.handle.get(), frame, SEEK_SET) < 0)
            return makeError(ErrorCode::FileUnreadable, info.path + ": cannot seek to frame " +
                                                            std::to_string(frame) + ": " +
                                                            sf_strerror(m_file.handle.get()));
        m_positionFrames = frame;
        return {};
    }

private:
    // [loader] Owned by the one thread that reads.
    io::OpenedFile m_file;
    int64_t m_positionFrames = 0;
};

} // namespace

Result<AudioFileInfo> probeAudioFile(const std::string& path, const AudioLimits& limits) {
    auto opened = io::openChecked(path, limits);
    if (!opened) return std::move(opened).error();
    return std::move(opened->info);
}

Result<std::unique_ptr<AudioFileReader>> AudioFileReader::open(const std::string& path,
                                                               const AudioLimits& limits) {
    auto opened = io::openChecked(path, limits);
    if (!opened) return std::move(opened).error();
    return std::unique_ptr<AudioFileReader>(std::make_unique<SndfileReader>(std::move(opened).value()));
}

Result<DecodedAudio> decodeAudioFile(const std::string& path, const AudioLimits& limits) {
    auto reader = AudioFileReader::open(path, limits);
    if (!reader) return std::move(reader).error();

    DecodedAudio decoded;
    decoded.info = (*reader)->info();
    const int64_t frames = decoded.info.frames;
    const int channels = decoded.info.channels;
    try {
        decoded.samples.resize(size_t(frames) * size_t(channels));
    } catch (const std::bad_alloc&) {
        return makeError(ErrorCode::LimitExceeded, path + ": cannot allocate " + std::to_string(frames) +
                                                       " frames of " + std::to_string(channels) +
                                                       " channels");
    }

    constexpr int64_t chunkFrames = int64_t{1} << 16;
    int64_t doneFrames = 0;
    while (doneFrames < frames) {
        const int64_t wantedFrames = std::min(chunkFrames, frames - doneFrames);
        auto got =
            (*reader)->read(decoded.samples.data() + size_t(doneFrames) * size_t(channels), wantedFrames);
        if (!got) return std::move(got).error();
        if (*got == 0)
            return makeError(ErrorCode::CorruptFile,
                             path + ": the body ends after frame " + std::to_string(doneFrames) +
                                 ", the header declares " + std::to_string(frames) + " frames");
        doneFrames += *got;
    }
    return decoded;
}

} // namespace segue
