// SceneTimeline: sends a scene's events to an Engine, each carrying its frame, so that a scene renders
// identically at any block size and in real time.
//
// Threads: [control].

#include "scene/ParameterRunner.h"
#include "scene/VoiceParameterRunner.h"
#include "segue/core/Scene.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace segue {

SceneTimeline::SceneTimeline(const SceneDesc& scene, const SceneInstance& instance)
    : m_events(&scene.events), m_listeners(&scene.listeners), m_instance(&instance),
      m_parameters(scene.parameters.empty() && scene.snapshots.empty()
                       ? nullptr
                       : std::make_shared<ParameterRunner>(scene, instance)) {
    if (std::any_of(scene.parameters.begin(), scene.parameters.end(),
                    [](const SceneParameter& p) { return p.scope == ParameterScope::Voice; }))
        m_voiceParameters = std::make_shared<VoiceParameterRunner>(scene);
}

Result<void> SceneTimeline::setParameter(const std::string& id, double value, int64_t atFrame) {
    Result<GameParameterHandle> handle = findParameter(id);
    if (!handle) return std::move(handle).error();
    return m_parameters->set(handle->index, value, atFrame);
}

Result<GameParameterHandle> SceneTimeline::findParameter(const std::string& id) const {
    if (!m_parameters)
        return makeError(ErrorCode::NotFound, "no game parameter '" + id + "' (the scene has none)");
    if (m_voiceParameters && m_voiceParameters->declares(id))
        return makeError(ErrorCode::InvalidArgument,
                         "game parameter '" + id +
                             "' has \"scope\": \"voice\": set it on a voice (segue_voice_set_parameter, "
                             "SceneTimeline::setVoiceParameter)");
    Result<int> index = m_parameters->index(id);
    if (!index) return std::move(index).error();
    return GameParameterHandle{int32_t(*index)};
}

Result<void> SceneTimeline::setParameter(GameParameterHandle parameter, double value, int64_t atFrame) {
    if (!m_parameters || !m_parameters->global(parameter.index))
        return makeError(ErrorCode::NotFound, "no global game parameter with handle " +
                                                  std::to_string(parameter.index) + " in this scene");
    return m_parameters->set(parameter.index, value, atFrame);
}

Result<double> SceneTimeline::parameter(const std::string& id) const {
    if (!m_parameters)
        return makeError(ErrorCode::NotFound, "no game parameter '" + id + "' (the scene has none)");
    return m_parameters->target(id);
}

Result<void> SceneTimeline::setSnapshot(const std::string& id, bool active, int64_t atFrame) {
    if (!m_parameters) return makeError(ErrorCode::NotFound, "no snapshot '" + id + "' (the scene has none)");
    return m_parameters->setSnapshot(id, active, atFrame);
}

Result<bool> SceneTimeline::snapshotActive(const std::string& id) const {
    if (!m_parameters) return makeError(ErrorCode::NotFound, "no snapshot '" + id + "' (the scene has none)");
    return m_parameters->snapshotActive(id);
}

Result<double> SceneTimeline::snapshotWeight(const std::string& id, int64_t frame) const {
    if (!m_parameters) return makeError(ErrorCode::NotFound, "no snapshot '" + id + "' (the scene has none)");
    return m_parameters->snapshotWeight(id, frame);
}

Result<double> SceneTimeline::drivenBusGainDb(const std::string& bus, int64_t frame) const {
    if (!m_parameters)
        return makeError(ErrorCode::NotFound,
                         "no parameter or snapshot drives the gain of bus '" + bus + "'");
    return m_parameters->busGainDb(bus, frame);
}

bool SceneTimeline::finished() const {
    if (m_next < m_events->size() || !m_ramps.empty()) return false;
    if (m_parameters && !m_parameters->idle()) return false;
    if (m_voiceParameters && !m_voiceParameters->idle()) return false;
    for (const auto& extension : m_instance->extensions)
        if (!extension->finished()) return false;
    return true;
}

bool SceneTimeline::hasVoiceParameters(const std::string& sound) const {
    return m_voiceParameters && m_voiceParameters->hasParameters(sound);
}

PlayParams SceneTimeline::voiceStartParams(const std::string& sound, const PlayParams& play) const {
    return m_voiceParameters ? m_voiceParameters->startParams(sound, play) : play;
}

void SceneTimeline::trackVoice(VoiceHandle voice, const std::string& sound, const PlayParams& play,
                               int64_t startFrame) {
    if (m_voiceParameters) m_voiceParameters->track(voice, sound, play, startFrame);
}

Result<void> SceneTimeline::setVoiceParameter(VoiceHandle voice, const std::string& id, double value,
                                              int64_t atFrame) {
    if (!(m_voiceParameters && m_voiceParameters->declares(id)) && m_parameters && m_parameters->target(id))
        return makeError(ErrorCode::InvalidArgument,
                         "game parameter '" + id +
                             "' is global (no \"scope\": \"voice\"): set it on the scene "
                             "(segue_parameter_set, SceneTimeline::setParameter), not on a voice");
    if (!m_voiceParameters)
        return makeError(ErrorCode::NotFound, "no voice parameter '" + id +
                                                  "' (the scene has no \"scope\": \"voice\" parameters)");
    return m_voiceParameters->set(voice, id, value, atFrame);
}

Result<double> SceneTimeline::voiceParameter(VoiceHandle voice, const std::string& id) const {
    if (!m_voiceParameters)
        return makeError(ErrorCode::NotFound, "no voice parameter '" + id +
                                                  "' (the scene has no \"scope\": \"voice\" parameters)");
    return m_voiceParameters->target(voice, id);
}

bool SceneTimeline::tracksVoice(VoiceHandle voice) const {
    return m_voiceParameters && m_voiceParameters->tracks(voice);
}

size_t SceneTimeline::trackedVoices() const {
    return m_voiceParameters ? m_voiceParameters->voices() : 0;
}

int64_t SceneTimeline::lastEventFrame() const {
    return m_events->empty() ? -1 : m_events->back().frame;
}

namespace {

double rampValue(ParamCurve curve, double from, double to, double x) {
    switch (curve) {
    case ParamCurve::Linear:
        break;
    case ParamCurve::Exponential:
        if (from > 0.0 && to > 0.0) return std::exp(std::log(from) + (std::log(to) - std::log(from)) * x);
        break;
    case ParamCurve::SCurve:
        x = 0.5 - 0.5 * std::cos(std::numbers::pi * x);
        break;
    }
    return from + (to - from) * x;
}

} // namespace

// Sends the points of every ramp in progress whose frame is before `beforeFrame`: one on each multiple of
// kParamRampGridFrames inside the ramp and one at its end (exactly the target value).
void SceneTimeline::sendRampPoints(Engine& engine, int64_t beforeFrame) {
    for (ParamRamp& ramp : m_ramps) {
        const auto bus = m_instance->buses.find(ramp.bus);
        const BusHandle handle = bus == m_instance->buses.end() ? BusHandle{} : bus->second;
        const int64_t end = ramp.startFrame + ramp.frames;
        while (ramp.nextFrame <= end && ramp.nextFrame < beforeFrame) {
            const double x = double(ramp.nextFrame - ramp.startFrame) / double(ramp.frames);
            const double value =
                ramp.nextFrame == end ? ramp.to : rampValue(ramp.curve, ramp.from, ramp.to, x);
            engine.setInsertParameter(handle, ramp.insert, ramp.parameterId, value, ramp.nextFrame);
            const int64_t grid = (ramp.nextFrame / kParamRampGridFrames + 1) * kParamRampGridFrames;
            ramp.nextFrame = ramp.nextFrame == end ? end + 1 : std::min(grid, end);
        }
    }
    std::erase_if(m_ramps, [](const ParamRamp& r) { return r.nextFrame > r.startFrame + r.frames; });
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
    // Every voice this scene's events, music and banks start belongs to the instance's group.
    // and counts its frames from the instance's origin.
    struct Scope {
        Engine& engine;
        VoiceGroup group;
        int64_t origin;
        ~Scope() {
            engine.setDefaultVoiceGroup(group);
            engine.setFrameOrigin(origin);
        }
    } scope{engine, engine.setDefaultVoiceGroup(m_instance->group),
            engine.setFrameOrigin(m_instance->originFrame)};
    untilFrame -= m_instance->originFrame;
    int sent = 0;
    if (!m_listenersSent && untilFrame > 0) {
        // The scene's listeners, where its "listeners" section puts them, from its first frame.
        m_listenersSent = true;
        for (size_t i = 0; i < m_listeners->size(); ++i) {
            const SceneListener& l = (*m_listeners)[i];
            (void)engine.setListener(int(i), l.position, l.velocity, l.forward, l.up,
                                     0); // checked by the parser
            (void)(l.enabled ? engine.enableListener(int(i), 0) : engine.disableListener(int(i), 0));
        }
    }
    // Game parameters first: the sets (and snapshot starts and stops) of the events due now, then their
    // targets up to untilFrame, so that
    // the targets of the modules (the music intensity, bank ranges) are known before the modules run.
    if (m_parameters) {
        for (size_t i = m_next; i < m_events->size() && (*m_events)[i].frame < untilFrame; ++i) {
            const SceneEvent& event = (*m_events)[i];
            if (event.action == SceneAction::SetParameter && event.voice.empty())
                (void)m_parameters->set(event.param, event.value, event.frame); // checked by the parser
            if (event.action == SceneAction::StartSnapshot || event.action == SceneAction::StopSnapshot)
                (void)m_parameters->setSnapshot(event.param, event.action == SceneAction::StartSnapshot,
                                                event.frame);
        }
        m_parameters->dispatch(engine, untilFrame);
    }
    for (const auto& extension : m_instance->extensions)
        extension->dispatch(engine, untilFrame);
    while (true) {
        const int64_t nextEvent =
            m_next < m_events->size() ? (*m_events)[m_next].frame : std::numeric_limits<int64_t>::max();
        sendRampPoints(engine, std::min(nextEvent, untilFrame));
        if (nextEvent >= untilFrame) break;
        const SceneEvent& event = (*m_events)[m_next++];
        ++sent;
        switch (event.action) {
        case SceneAction::Play: {
            const auto sound = m_instance->sounds.find(event.sound);
            if (sound == m_instance->sounds.end()) break;
            PlayParams params = event.play;
            params.bus = bus(event.bus.empty() ? "master" : event.bus);
            params.startFrame = event.frame;
            const bool perVoice = m_voiceParameters && m_voiceParameters->hasParameters(event.sound);
            const VoiceHandle handle = engine.play(
                sound->second, perVoice ? m_voiceParameters->startParams(event.sound, params) : params);
            if (perVoice) m_voiceParameters->track(handle, event.sound, params, event.frame);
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
            // A later change of the same parameter ends a ramp in progress.
            std::erase_if(m_ramps, [&](const ParamRamp& r) {
                return r.bus == event.bus && r.insert == event.insert && r.parameterId == event.parameterId;
            });
            if (event.rampFrames > 0) {
                m_ramps.push_back(ParamRamp{.bus = event.bus,
                                            .insert = event.insert,
                                            .parameterId = event.parameterId,
                                            .from = event.rampFromValue,
                                            .to = event.value,
                                            .startFrame = event.frame,
                                            .frames = event.rampFrames,
                                            .curve = event.curve,
                                            .nextFrame = event.frame});
                sendRampPoints(engine, event.frame + 1); // the starting point, before later events
            } else {
                engine.setInsertParameter(bus(event.bus), event.insert, event.parameterId, event.value,
                                          event.frame);
            }
            break;
        case SceneAction::Midi:
            engine.sendMidi(bus(event.bus), event.insert, event.midi, event.frame);
            break;
        case SceneAction::SetParameter: // global ones were set before the extensions ran (above)
            if (!event.voice.empty() && m_voiceParameters)
                (void)m_voiceParameters->set(voice(event.voice), event.param, event.value, event.frame);
            break;
        case SceneAction::MoveEmitter: // the parser checked the values; a voice that ended is a no-op
            (void)engine.setVoiceEmitter(voice(event.voice), event.spatial.position, event.spatial.velocity,
                                         event.spatial.direction, event.frame);
            break;
        case SceneAction::SetListener: {
            const SceneSpatialEvent& l = event.spatial;
            (void)engine.setListener(l.listener, l.position, l.velocity, l.forward, l.up, event.frame);
            (void)(l.enabled ? engine.enableListener(l.listener, event.frame)
                             : engine.disableListener(l.listener, event.frame));
            break;
        }
        case SceneAction::SetOcclusion:
            (void)engine.setVoiceOcclusion(voice(event.voice), event.spatial.occlusion,
                                           event.spatial.obstruction, event.frame, event.rampFrames);
            break;
        case SceneAction::StartSnapshot: // started or stopped before the extensions ran (above)
        case SceneAction::StopSnapshot:
            break;
        }
    }
    if (m_voiceParameters) m_voiceParameters->dispatch(engine, untilFrame);
    return sent;
}

} // namespace segue
