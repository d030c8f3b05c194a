// Engine::loadSoundFromMemory: sounds made in memory (stretched loops, synthesised material) become
// in-memory sounds exactly like decoded files: frames between zero guard regions, published to voices
// through a SoundRecord that is ready at once.
//
// Threads: [control].
#include "EngineImpl.h"

#include "segue/core/Threading.h"

#include <cmath>
#include <cstring>

namespace segue {

using namespace detail;

Result<SoundHandle> Engine::loadSoundFromMemory(std::vector<float> interleaved, int channels, int sampleRate,
                                                const std::string& name) {
    SEGUE_ASSERT_THREAD(ThreadRole::Control);
    const std::string label = name.empty() ? std::string("<memory>") : name;
    if (channels < 1 || channels > 2)
        return makeError(ErrorCode::LimitExceeded,
                         label + ": channels: expected 1 or 2, found " + std::to_string(channels));
    if (sampleRate < 8000 || sampleRate > 192000)
        return makeError(ErrorCode::LimitExceeded,
                         label + ": sampleRate: expected 8000..192000, found " + std::to_string(sampleRate));
    if (interleaved.empty() || interleaved.size() % size_t(channels) != 0)
        return makeError(ErrorCode::InvalidArgument,
                         label + ": expected a whole, non-zero number of frames, found " +
                             std::to_string(interleaved.size()) + " samples for " + std::to_string(channels) +
                             " channels");
    for (size_t i = 0; i < interleaved.size(); ++i)
        if (!std::isfinite(interleaved[i]))
            return makeError(ErrorCode::CorruptFile,
                             label + ": sample " + std::to_string(i) + " is not finite");

    auto sound = std::make_shared<SoundData>();
    sound->path = label;
    sound->sampleRate = sampleRate;
    sound->channels = channels;
    sound->frames = int64_t(interleaved.size() / size_t(channels));
    sound->streamed = false;
    sound->storage.assign(size_t(sound->frames + 2 * kGuardFrames) * size_t(channels), 0.0f);
    std::memcpy(sound->storage.data() + kGuardFrames * channels, interleaved.data(),
                interleaved.size() * sizeof(float));

    const uint32_t id = m_impl->library.nextSoundId++;
    SoundRecord record;
    record.data = std::move(sound);
    record.loading = false;
    m_impl->library.sounds[id] = std::move(record);
    return SoundHandle{id};
}

} // namespace segue
