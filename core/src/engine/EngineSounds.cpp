// Engine: sounds ([control]). Loading happens on the loader thread; nothing here waits for it except
// loadSound(), waitForSound() and, in offline renders, waitForStreams(). A play of a sound still loading
// waits in deferredPlays and is sent (or rejected) by update() when the sound arrives.
#include "EngineImpl.h"

#include "segue/core/Threading.h"

#include <algorithm>

namespace segue {

using namespace detail;

SoundHandle Engine::loadSoundAsync(const std::string& path, const LoadOptions& options) {
    SEGUE_ASSERT_THREAD(ThreadRole::Control);
    const uint32_t id = m_impl->library.nextSoundId++;
    SoundRecord record;
    record.loading = true;
    m_impl->library.sounds[id] = std::move(record);
    m_impl->loader->requestSound(id, path, options.stream);
    return SoundHandle{id};
}

namespace {
// Takes a finished load into its record.
void settle(SoundRecord& record, Result<std::shared_ptr<SoundData>> result, const EngineConfig& config) {
    record.loading = false;
    if (!result) {
        record.loadError = std::move(result).error();
        return;
    }
    record.data = std::move(*result);
    if (record.data->streamed && config.streamCapacity == 0) {
        record.loadError =
            makeError(ErrorCode::CapacityExceeded,
                      record.data->path + ": needs streaming, but EngineConfig.streamCapacity is 0");
        record.data.reset();
    }
}
} // namespace

void Engine::Impl::pollLoads() {
    loader->takeFinished([&](uint32_t id, Result<std::shared_ptr<SoundData>> done) {
        auto it = library.sounds.find(id);
        if (it != library.sounds.end() && it->second.loading) settle(it->second, std::move(done), config);
    });
}

SoundState Engine::soundState(SoundHandle sound) {
    SEGUE_ASSERT_THREAD(ThreadRole::Control);
    auto it = m_impl->library.sounds.find(sound.id);
    if (it == m_impl->library.sounds.end()) return SoundState::Unknown;
    if (it->second.loading)
        if (auto done = m_impl->loader->tryTakeSound(sound.id))
            settle(it->second, std::move(*done), m_impl->config);
    if (it->second.loading) return SoundState::Loading;
    return it->second.data ? SoundState::Ready : SoundState::Failed;
}

std::optional<Error> Engine::soundError(SoundHandle sound) const {
    auto it = m_impl->library.sounds.find(sound.id);
    if (it == m_impl->library.sounds.end()) return makeError(ErrorCode::NotFound, "unknown sound handle");
    return it->second.loadError;
}

Result<void> Engine::waitForSound(SoundHandle sound) {
    SEGUE_ASSERT_THREAD(ThreadRole::Control);
    auto it = m_impl->library.sounds.find(sound.id);
    if (it == m_impl->library.sounds.end()) return makeError(ErrorCode::NotFound, "unknown sound handle");
    SoundRecord& record = it->second;
    if (record.loading) settle(record, m_impl->loader->waitSound(sound.id), m_impl->config);
    if (record.loadError) return *record.loadError;
    return {};
}

Result<SoundHandle> Engine::loadSound(const std::string& path, const LoadOptions& options) {
    const SoundHandle handle = loadSoundAsync(path, options);
    if (auto done = waitForSound(handle); !done) {
        m_impl->library.sounds.erase(handle.id);
        return std::move(done).error();
    }
    return handle;
}

Result<SoundInfo> Engine::soundInfo(SoundHandle sound) const {
    auto it = m_impl->library.sounds.find(sound.id);
    if (it == m_impl->library.sounds.end() || !it->second.data)
        return makeError(ErrorCode::NotFound, "unknown or not yet loaded sound");
    const SoundData& d = *it->second.data;
    return SoundInfo{d.path, d.sampleRate, d.channels, d.frames, d.streamed};
}

void Engine::unloadSound(SoundHandle sound) {
    Impl& m = *m_impl;
    auto it = m.library.sounds.find(sound.id);
    if (it == m.library.sounds.end()) return;
    it->second.unloadRequested = true;
    // Plays still waiting for it will never start.
    for (auto d = m.library.deferredPlays.begin(); d != m.library.deferredPlays.end();) {
        if (d->soundId != sound.id) {
            ++d;
            continue;
        }
        const uint32_t voice = d->voiceId;
        d = m.library.deferredPlays.erase(d);
        m.rejectOnControl(voice, VoiceEndReason::Cancelled);
    }
    update();
}

void Engine::Impl::resolveDeferredPlays(int64_t untilFrame, bool wait) {
    if (library.deferredPlays.empty()) return;
    struct OriginScope { // the waiting plays carry absolute frames
        int64_t& origin;
        int64_t saved;
        ~OriginScope() { origin = saved; }
    } scope{registry.frameOrigin, registry.frameOrigin};
    registry.frameOrigin = 0;
    const int64_t heard = renderedFrames.load(std::memory_order_acquire);
    std::vector<DeferredPlay> waiting;
    std::vector<DeferredPlay> queue;
    queue.swap(library.deferredPlays);
    for (DeferredPlay& play : queue) {
        auto it = library.sounds.find(play.soundId);
        if (it == library.sounds.end()) {
            rejectOnControl(play.voiceId, VoiceEndReason::LoadFailed);
            continue;
        }
        SoundRecord& record = it->second;
        const bool due = play.params.startFrame < 0 || play.params.startFrame < untilFrame;
        if (record.loading && wait && due) settle(record, loader->waitSound(play.soundId), config);
        if (record.loading) {
            waiting.push_back(std::move(play));
            continue;
        }
        if (!record.data) {
            rejectOnControl(play.voiceId, VoiceEndReason::LoadFailed);
            continue;
        }
        auto voice = registry.liveVoices.find(play.voiceId);
        if (voice == registry.liveVoices.end()) continue; // stopped meanwhile
        const int64_t late = play.params.startFrame >= 0 ? heard - play.params.startFrame : 0;
        if (late > 0 && play.params.whenLate == LatePlay::Reject) {
            rejectOnControl(play.voiceId, VoiceEndReason::Late);
            continue;
        }
        PlayParams params = play.params;
        if (late > 0) {
            params.startFrame = -1;
            EngineEvent event{};
            event.type = EngineEventType::VoiceLate;
            event.voice = VoiceHandle{play.voiceId};
            event.frame = heard;
            event.count = late;
            backlog(event);
        }
        voice->second.waiting = false;
        if (const VoiceEndReason refused = startPlay(play.voiceId, play.group, record, params);
            refused != VoiceEndReason::None)
            rejectOnControl(play.voiceId, refused);
    }
    // Plays made while this ran (none today) come after the ones still waiting.
    waiting.insert(waiting.end(), std::make_move_iterator(library.deferredPlays.begin()),
                   std::make_move_iterator(library.deferredPlays.end()));
    library.deferredPlays = std::move(waiting);
}

} // namespace segue
