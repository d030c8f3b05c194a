#pragma once
// SndFile: a small owning wrapper of a libsndfile handle for the loop code (private to segue_music).
//
// Threads: [control][loader].

#include "segue/core/Error.h"

#include <sndfile.h>

#include <cstdint>
#include <string>
#include <vector>

namespace segue::music::detail {

class SndFile {
public:
    // Opens for reading; errors name the path (FileNotFound, UnsupportedFormat).
    static Result<SndFile> openRead(const std::string& path);
    // Opens for writing with `info` filled in (format, channels, samplerate).
    static Result<SndFile> openWrite(const std::string& path, SF_INFO info);

    SndFile(SndFile&& other) noexcept;
    SndFile& operator=(SndFile&& other) noexcept;
    SndFile(const SndFile&) = delete;
    SndFile& operator=(const SndFile&) = delete;
    ~SndFile();

    SNDFILE* get() const noexcept { return m_file; }
    const SF_INFO& info() const noexcept { return m_info; }
    const std::string& path() const noexcept { return m_path; }
    // The bytes of the first chunk with this four-character id; empty when there is none.
    std::vector<uint8_t> chunk(const char* id) const;
    // Closes now; reports libsndfile's error (a write that failed at close).
    Result<void> close();

private:
    SndFile(SNDFILE* file, SF_INFO info, std::string path) : m_file(file), m_info(info), m_path(std::move(path)) {}
    SNDFILE* m_file = nullptr;
    SF_INFO m_info{};
    std::string m_path;
};

} // namespace segue::music::detail
