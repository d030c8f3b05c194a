#pragma once
// Reads what a WAV or AIFF header claims about the body, independently of libsndfile.
//
// libsndfile quietly shortens the frame count of a truncated WAV or AIFF to what the file holds (it only
// notes "should be" in its log). To report truncation instead of playing a shortened sound, the reader
// compares libsndfile's count with the count the header declares, which this scanner extracts.
//
// Threads: [control][loader].

#include <cstdint>
#include <optional>
#include <string>

namespace segue::io {

// Frames the header of `path` declares: the WAV `data` chunk size divided by the frame size, or the
// AIFF `COMM` frame count. nullopt when the container is not WAV/AIFF, the encoding has no fixed frame
// size, the header uses a streaming placeholder size (0 or 0xFFFFFFFF), or no such chunk is found.
// `majorFormat` and `subFormat` are libsndfile's SF_FORMAT_TYPEMASK / SF_FORMAT_SUBMASK parts.
std::optional<int64_t> declaredFrames(const std::string& path, int majorFormat, int subFormat, int channels);

} // namespace segue::io
