// Engine: 3D voices and listeners as the control thread sees them ([control]): descriptions and
// arguments checked with messages that name what is wrong, then sent as frame-stamped commands
// (SpatialVoices.cpp applies them on the audio thread).
#include "EngineImpl.h"

#include "segue/core/Threading.h"

#include <cmath>
#include <cstdio>

namespace segue {

using namespace detail;
using spatial::Vec3;

namespace {

bool finite(const Vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

std::string text(const Vec3& v) {
    char buffer[96];
    std::snprintf(buffer, sizeof buffer, "(%g, %g, %g)", v.x, v.y, v.z);
    return buffer;
}

std::string number(double x) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%g", x);
    return buffer;
}

Result<void> checkVector(const std::string& what, const Vec3& v) {
    if (!finite(v))
        return makeError(ErrorCode::InvalidArgument, what + ": expected finite components, found " + text(v));
    return {};
}

Result<void> checkRange(const std::string& what, double x, double low, double high, const char* unit = "") {
    if (!(x >= low && x <= high))
        return makeError(ErrorCode::InvalidArgument, what + ": expected " + number(low) + " .. " +
                                                         number(high) + unit + ", found " + number(x));
    return {};
}

Result<void> dropped(const char* call) {
    return makeError(ErrorCode::CapacityExceeded,
                     std::string(call) + ": the command was dropped: the command queue and its overflow list "
                                         "are full (EngineConfig.commandOverflowCapacity)");
}

Result<void> checkListenerIndex(const char* call, int index) {
    if (index < 0 || index >= kMaxListeners)
        return makeError(ErrorCode::InvalidArgument, std::string(call) + ": listener index: expected 0 .. " +
                                                         std::to_string(kMaxListeners - 1) + ", found " +
                                                         std::to_string(index));
    return {};
}

} // namespace

Result<void> validate(const Voice3D& d) {
    if (auto r = checkVector("spatial.position", d.position); !r) return r;
    if (auto r = checkVector("spatial.velocity", d.velocity); !r) return r;
    if (auto r = checkVector("spatial.direction", d.direction); !r) return r;
    if (d.distanceModel > spatial::DistanceModel::ExponentClamped)
        return makeError(ErrorCode::InvalidArgument, "spatial.distanceModel: not a DistanceModel (" +
                                                         std::to_string(int(d.distanceModel)) + ")");
    if (auto r = spatial::validate(d.distance); !r)
        return makeError(ErrorCode::InvalidArgument, "spatial.distance: " + r.error().message);
    if (auto r = spatial::validate(d.cone); !r)
        return makeError(ErrorCode::InvalidArgument, "spatial.cone: " + r.error().message);
    if (auto r = checkRange("spatial.coneOuterLowpassHz", d.coneOuterLowpassHz, 0.0, 1e6, " Hz (0 = none)");
        !r)
        return r;
    if (auto r = checkRange("spatial.dopplerFactor", d.dopplerFactor, 0.0, 10.0); !r) return r;
    if (auto r = checkRange("spatial.spread", d.spread, 0.0, 1.0); !r) return r;
    if (auto r = checkRange("spatial.occlusion", d.occlusion, 0.0, 1.0); !r) return r;
    if (auto r = checkRange("spatial.obstruction", d.obstruction, 0.0, 1.0); !r) return r;
    const OcclusionResponse& o = d.occlusionResponse;
    if (auto r = checkRange("spatial.occlusionResponse.occludedGainDb", o.occludedGainDb, -120.0, 0.0, " dB");
        !r)
        return r;
    if (auto r =
            checkRange("spatial.occlusionResponse.obstructedGainDb", o.obstructedGainDb, -120.0, 0.0, " dB");
        !r)
        return r;
    if (auto r = checkRange("spatial.occlusionResponse.occludedLowpassHz", o.occludedLowpassHz, 0.0, 1e6,
                            " Hz (0 = none)");
        !r)
        return r;
    if (auto r = checkRange("spatial.occlusionResponse.obstructedLowpassHz", o.obstructedLowpassHz, 0.0, 1e6,
                            " Hz (0 = none)");
        !r)
        return r;
    return {};
}

namespace {

// The live record of a 3D voice, or the error for `call`.
Result<VoiceRecord*> spatialRecord(VoiceRegistry& registry, VoiceHandle voice, const char* call) {
    auto it = voice.valid() ? registry.liveVoices.find(voice.id) : registry.liveVoices.end();
    if (it == registry.liveVoices.end())
        return makeError(ErrorCode::NotFound, std::string(call) + ": voice " + std::to_string(voice.id) +
                                                  " is not live (it ended, or was never issued)");
    if (!it->second.spatial)
        return makeError(ErrorCode::InvalidArgument,
                         std::string(call) + ": voice " + std::to_string(voice.id) +
                             " is a 2D voice (play it with PlayParams::spatial set to place it in 3D)");
    return &it->second;
}

DeferredPlay* deferredPlay(SoundTable& library, uint32_t voiceId) {
    for (DeferredPlay& p : library.deferredPlays)
        if (p.voiceId == voiceId) return &p;
    return nullptr;
}

} // namespace

Result<void> Engine::setVoiceEmitter(VoiceHandle voice, const Vec3& position, const Vec3& velocity,
                                     const Vec3& direction, int64_t atFrame) {
    SEGUE_ASSERT_THREAD(ThreadRole::Control);
    Impl& m = *m_impl;
    if (auto r = checkVector("setVoiceEmitter: position", position); !r) return r;
    if (auto r = checkVector("setVoiceEmitter: velocity", velocity); !r) return r;
    if (auto r = checkVector("setVoiceEmitter: direction", direction); !r) return r;
    auto record = spatialRecord(m.registry, voice, "setVoiceEmitter");
    if (!record) return std::move(record).error();
    if ((*record)->waiting) { // its sound is loading: the play starts from here
        if (DeferredPlay* p = deferredPlay(m.library, voice.id)) {
            p->params.spatial->position = position;
            p->params.spatial->velocity = velocity;
            p->params.spatial->direction = direction;
        }
        return {};
    }
    if (!m.send(
            makeCommand(VoiceEmitter{voice.id, position, velocity, spatial::normalized(direction)}, atFrame)))
        return dropped("setVoiceEmitter");
    return {};
}

Result<void> Engine::setVoiceOcclusion(VoiceHandle voice, double occlusion, double obstruction,
                                       int64_t atFrame, int64_t smoothingFrames) {
    SEGUE_ASSERT_THREAD(ThreadRole::Control);
    Impl& m = *m_impl;
    if (auto r = checkRange("setVoiceOcclusion: occlusion", occlusion, 0.0, 1.0); !r) return r;
    if (auto r = checkRange("setVoiceOcclusion: obstruction", obstruction, 0.0, 1.0); !r) return r;
    auto record = spatialRecord(m.registry, voice, "setVoiceOcclusion");
    if (!record) return std::move(record).error();
    if ((*record)->waiting) {
        if (DeferredPlay* p = deferredPlay(m.library, voice.id)) {
            p->params.spatial->occlusion = occlusion;
            p->params.spatial->obstruction = obstruction;
        }
        return {};
    }
    if (!m.send(makeCommand(VoiceOcclusion{voice.id, occlusion, obstruction, smoothingFrames}, atFrame)))
        return dropped("setVoiceOcclusion");
    return {};
}

Result<void> Engine::setListener(int index, const Vec3& position, const Vec3& velocity, const Vec3& forward,
                                 const Vec3& up, int64_t atFrame) {
    SEGUE_ASSERT_THREAD(ThreadRole::Control);
    if (auto r = checkListenerIndex("setListener", index); !r) return r;
    if (auto r = checkVector("setListener: position", position); !r) return r;
    if (auto r = checkVector("setListener: velocity", velocity); !r) return r;
    if (auto r = checkVector("setListener: forward", forward); !r) return r;
    if (auto r = checkVector("setListener: up", up); !r) return r;
    const Vec3 f = spatial::normalized(forward), u = spatial::normalized(up);
    if (f == Vec3{})
        return makeError(ErrorCode::InvalidArgument,
                         "setListener: forward: expected a non-zero vector, found " + text(forward));
    if (u == Vec3{})
        return makeError(ErrorCode::InvalidArgument,
                         "setListener: up: expected a non-zero vector, found " + text(up));
    const Vec3 right = spatial::cross(f, u);
    if (spatial::length(right) < 1e-6)
        return makeError(ErrorCode::InvalidArgument,
                         "setListener: forward " + text(forward) + " and up " + text(up) +
                             " are parallel: they must span the listener's orientation");
    if (!m_impl->send(
            makeCommand(ListenerMotion{index, position, velocity, f, spatial::normalized(right)}, atFrame)))
        return dropped("setListener");
    return {};
}

Result<void> Engine::enableListener(int index, int64_t atFrame) {
    SEGUE_ASSERT_THREAD(ThreadRole::Control);
    if (auto r = checkListenerIndex("enableListener", index); !r) return r;
    if (!m_impl->send(makeCommand(ListenerEnable{index, true}, atFrame))) return dropped("enableListener");
    return {};
}

Result<void> Engine::disableListener(int index, int64_t atFrame) {
    SEGUE_ASSERT_THREAD(ThreadRole::Control);
    if (auto r = checkListenerIndex("disableListener", index); !r) return r;
    if (!m_impl->send(makeCommand(ListenerEnable{index, false}, atFrame))) return dropped("disableListener");
    return {};
}

} // namespace segue
