// SceneTimeline: sends a scene's events to an Engine, each carrying its frame, so that a scene renders
// identically at any block size and in real time.
//
// Threads: [control].

#include "segue/core/Scene.h"

namespace segue {

SceneTimeline::SceneTimeline(const SceneDesc& scene, const SceneInstance& instance)
    : m_events(&scene.events), m_instance(&instance) {}

bool SceneTimeline::finished() const {
    if (m_next < m_events->size()) return false;
    for (const auto& extension : m_instance->extensions)
        if (!extension->finished()) return false;
    return true;
}

int64_t SceneTimeline::lastEventFrame() const {
    return m_events->empty() ? -1 : m_events->back().frame;
}

int SceneTimeline::dispatch(Engine& engine, int64_t untilFrame) {
    const auto bus = [&](const std::string& id) {
        const auto it = m_instance->buses.find(id);
        return it == m_instance->buses.end() ? BusHandle{} : it->second;
    };
    const auto voice = [&](const std::string& name) {
        const auto it = m_voices.find(name);
        return it == m_voices.end() ? VoiceHandle{} : it->second; // an empty handle is a no-op
    };
    int sent = 0;
    for (const auto& extension : m_instance->extensions) extension->dispatch(engine, untilFrame);
    while (m_next < m_events->size() && (*m_events)[m_next].frame < untilFrame) {
        const SceneEvent& event = (*m_events)[m_next++];
        ++sent;
        switch (event.action) {
        case SceneAction::Play: {
            const auto sound = m_instance->sounds.find(event.sound);
            if (sound == m_instance->sounds.end()) break;
            PlayParams params = event.play;
            params.bus = bus(event.bus.empty() ? "master" : event.bus);
            params.startFrame = event.frame;
            const VoiceHandle handle = engine.play(sound->second, params);
            if (!event.voice.empty()) m_voices[event.voice] = handle;
            break;
        }
        case SceneAction::Stop:
            engine.stop(voice(event.voice), event.fade, event.frame);
            break;
        case SceneAction::SetGain:
            engine.setVoiceGain(voice(event.voice), event.value, event.frame, event.rampFrames);
            break;
        case SceneAction::SetPan:
            engine.setVoicePan(voice(event.voice), event.value, event.frame, event.rampFrames);
            break;
        case SceneAction::SetPitch:
            engine.setVoicePitch(voice(event.voice), event.value, event.frame, event.rampFrames);
            break;
        case SceneAction::SetBusGain:
            engine.setBusGain(bus(event.bus), event.value, event.frame, event.rampFrames);
            break;
        case SceneAction::SetBusMute:
            engine.setBusMute(bus(event.bus), event.value != 0.0, event.frame);
            break;
        case SceneAction::SetParam:
            engine.setInsertParameter(bus(event.bus), event.insert, event.parameterId, event.value,
                                      event.frame);
            break;
        }
    }
    return sent;
}

} // namespace segue
