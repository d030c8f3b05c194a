#pragma once
// Private helpers around libsndfile shared by the reader and the writer: an owning handle, the names of
// containers and encodings, and the checked open that every reader goes through.
//
// Threads: [control][loader]. A handle is used by one thread at a time.

#include "segue/core/AudioFile.h"

#include <sndfile.h>

#include <string>

namespace segue::io {

// Owns one SNDFILE*; closes it on destruction.
class SndfileHandle {
public:
    SndfileHandle() = default;
    explicit SndfileHandle(SNDFILE* file) noexcept : m_file(file) {}
    ~SndfileHandle() { reset(); }
    SndfileHandle(SndfileHandle&& other) noexcept : m_file(other.m_file) { other.m_file = nullptr; }
    SndfileHandle& operator=(SndfileHandle&& other) noexcept {
        if (this != &other) {
            reset();
            m_file = other.m_file;
            other.m_file = nullptr;
        }
        return *this;
    }
    SndfileHandle(const SndfileHandle&) = delete;
    SndfileHandle& operator=(const SndfileHandle&) = delete;

    SNDFILE* get() const noexcept { return m_file; }
    explicit operator bool() const noexcept { return m_file != nullptr; }
    // Closes the file and returns libsndfile's result (0 on success).
    int close() noexcept {
        const int result = m_file != nullptr ? sf_close(m_file) : 0;
        m_file = nullptr;
        return result;
    }
    void reset() noexcept { (void)close(); }

private:
    SNDFILE* m_file = nullptr;
};

// "WAV", "AIFF", "FLAC" ... for an SF_FORMAT_TYPEMASK value; nullptr for a container Segue does not know.
const char* containerName(int majorFormat) noexcept;
// "PCM_16", "FLOAT", "VORBIS" ... for an SF_FORMAT_SUBMASK value; nullptr when unknown.
const char* encodingName(int subFormat) noexcept;
// Bytes per sample for plain PCM, float and companded encodings (one sample = one frame per channel);
// 0 for block codecs whose frame count cannot be derived from a byte count.
int bytesPerSample(int subFormat) noexcept;

// An opened, checked file: the header is read and passed AudioLimits, no frame is decoded yet.
struct OpenedFile {
    SndfileHandle handle;
    AudioFileInfo info;
    int sfFormat = 0;
};

// [control][loader] Opens `path` for reading and checks it: existence, size, container, encoding,
// channels, sample rate, frame count, and a data chunk the body is too short for (truncation).
Result<OpenedFile> openChecked(const std::string& path, const AudioLimits& limits);

} // namespace segue::io
