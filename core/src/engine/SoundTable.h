#pragma once
// The sounds, control thread only (EngineSounds.cpp): every loaded or loading sound, and the plays that
// wait for a sound still loading (sent or rejected by update() when it arrives).

#include "SoundData.h"

#include "segue/core/Engine.h"
#include "segue/core/Error.h"

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <vector>

namespace segue::detail {

struct SoundRecord {
    std::shared_ptr<SoundData> data; // empty while loading
    bool loading = false;
    bool unloadRequested = false;
    int activeVoices = 0;
    std::optional<Error> loadError;
};

// A play of a sound that is still loading, sent when the sound arrives.
struct DeferredPlay {
    uint32_t voiceId = 0;
    uint32_t soundId = 0;
    uint32_t group = 0;
    PlayParams params;
};

struct SoundTable {
    std::map<uint32_t, SoundRecord> sounds;
    std::vector<DeferredPlay> deferredPlays; // in play() order
    uint32_t nextSoundId = 1;
};

} // namespace segue::detail
