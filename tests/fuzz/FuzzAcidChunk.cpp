// Fuzz target: loop metadata (the WAV acid and smpl chunks, AIFF basc) as read by the loop module.
// Any file must give metadata that passes validateLoopMetadata, or an Error naming the file; never a
// crash, a hang or a sanitizer report, and never metadata with a non-finite or non-positive tempo.
#include "segue/music/loops/LoopMetadata.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>
#include <unistd.h>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    // libsndfile reads files: the input goes through a per-process file (the name tells WAV from AIFF).
    const bool aiff = size >= 4 && data[0] == 'F' && data[1] == 'O' && data[2] == 'R' && data[3] == 'M';
    const std::string path = "/tmp/segue-fuzz-acid-" + std::to_string(::getpid()) + (aiff ? ".aiff" : ".wav");
    std::ofstream(path, std::ios::binary | std::ios::trunc)
        .write(reinterpret_cast<const char*>(data), std::streamsize(size));
    auto metadata = segue::music::readLoopMetadata(path);
    if (metadata) {
        if (!segue::music::validateLoopMetadata(*metadata)) __builtin_trap(); // read must validate
        if (metadata->kind == segue::music::LoopKind::Loop &&
            !(std::isfinite(metadata->bpm) && metadata->bpm > 0.0))
            __builtin_trap();
        if (metadata->loopStartFrame < 0 || metadata->loopEndFrame > metadata->fileFrames) __builtin_trap();
    } else if (metadata.error().message.find(path) == std::string::npos) {
        __builtin_trap(); // messages name the file
    }
    ::unlink(path.c_str());
    return 0;
}
