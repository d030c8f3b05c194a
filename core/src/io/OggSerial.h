#pragma once
// libsndfile gives every Ogg stream it writes a random serial number, so two renders of the same samples
// differ in 8 bytes a page (the serial and the page's CRC). setOggSerial rewrites a finished Ogg file's
// pages in place with a given serial and their CRCs recomputed: Ogg Vorbis and Ogg Opus renders are then
// bit-identical like the PCM ones.
//
// Threads: [control].

#include "segue/core/Error.h"

#include <cstdint>
#include <string>

namespace segue::io {

// [control] Every page of the single-stream Ogg file `path` gets `serial`; CorruptFile when a page
// header is not where the previous page's length says.
Result<void> setOggSerial(const std::string& path, uint32_t serial);

// [any] The CRC of Ogg pages (polynomial 0x04c11db7, not reflected, initial value 0).
uint32_t oggCrc(const uint8_t* data, size_t size, uint32_t crc = 0);

} // namespace segue::io
