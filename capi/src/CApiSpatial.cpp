// segue.h: 3D voices and listeners (docs/spatial.md): the 3D description, emitter motion, occlusion and
// the listeners, each a checked call into Engine's 3D methods.
//
// Threads: [control] (the thread that created the engine), but segue_voice_3d_default: [any].
#include "CApiSpatial.h"

#include "CApiEngine.h"

#include <cmath>
#include <cstdio>
#include <string>

using namespace segue;
using namespace segue::capi;

namespace {

spatial::Vec3 vec(segue_vec3 v) {
    return {v.x, v.y, v.z};
}

std::string number(double x) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", x);
    return text;
}

// The engine's refusal as a C result: its code, and the message after the function's name.
segue_result engineRefusal(const char* function, const Error& error) {
    return fail(toResult(error.code), std::string(function) + ": " + error.message);
}

} // namespace

namespace segue::capi {

Result<Voice3D> toVoice3D(const segue_voice_3d& s, const char* function) {
    const auto bad = [&](const std::string& field, const std::string& expected, const std::string& found) {
        return makeError(ErrorCode::InvalidArgument, std::string(function) + ": spatial." + field +
                                                         ": expected " + expected + ", found " + found);
    };
    if (s.struct_size != sizeof(segue_voice_3d))
        return bad("struct_size", std::to_string(sizeof(segue_voice_3d)) + " (use segue_voice_3d_default())",
                   std::to_string(s.struct_size));
    if (s.distance_model < SEGUE_DISTANCE_NONE || s.distance_model > SEGUE_DISTANCE_EXPONENT_CLAMPED)
        return bad("distance_model", "0 .. 6 (SEGUE_DISTANCE_*)", std::to_string(s.distance_model));
    const struct {
        const char* name;
        double value, low, high;
    } ranges[] = {{"cone_outer_gain_db", s.cone_outer_gain_db, -120.0, 0.0},
                  {"occluded_gain_db", s.occluded_gain_db, -120.0, 0.0},
                  {"obstructed_gain_db", s.obstructed_gain_db, -120.0, 0.0}};
    for (const auto& r : ranges)
        if (!(r.value >= r.low && r.value <= r.high))
            return bad(r.name, number(r.low) + " .. " + number(r.high), number(r.value));
    Voice3D v;
    v.position = vec(s.position);
    v.velocity = vec(s.velocity);
    v.direction = vec(s.direction);
    v.distanceModel = spatial::DistanceModel(s.distance_model);
    v.distance = {s.reference_distance_m, s.max_distance_m, s.rolloff};
    v.cone = {s.cone_inner_deg, s.cone_outer_deg,
              s.cone_outer_gain_db <= -120.0 ? 0.0 : std::pow(10.0, s.cone_outer_gain_db / 20.0)};
    v.coneOuterLowpassHz = s.cone_outer_lowpass_hz;
    v.dopplerFactor = s.doppler_factor;
    v.spread = s.spread;
    v.occlusion = s.occlusion;
    v.obstruction = s.obstruction;
    v.occlusionResponse = {s.occluded_gain_db, s.occluded_lowpass_hz, s.obstructed_gain_db,
                           s.obstructed_lowpass_hz};
    // Every other field's check is the engine's own (Spatial3D.h), so the two never disagree.
    if (Result<void> checked = validate(v); !checked)
        return makeError(ErrorCode::InvalidArgument, std::string(function) + ": " + checked.error().message);
    return v;
}

} // namespace segue::capi

extern "C" {

segue_voice_3d segue_voice_3d_default(void) {
    const Voice3D d;
    segue_voice_3d s{};
    s.struct_size = sizeof(segue_voice_3d);
    s.distance_model = segue_distance_model(d.distanceModel);
    s.reference_distance_m = d.distance.referenceDistance;
    s.max_distance_m = d.distance.maxDistance;
    s.rolloff = d.distance.rolloff;
    s.cone_inner_deg = d.cone.innerAngleDeg;
    s.cone_outer_deg = d.cone.outerAngleDeg;
    s.cone_outer_gain_db = d.cone.outerGain > 0.0 ? 20.0 * std::log10(d.cone.outerGain) : -120.0;
    s.cone_outer_lowpass_hz = d.coneOuterLowpassHz;
    s.doppler_factor = d.dopplerFactor;
    s.spread = d.spread;
    s.occlusion = d.occlusion;
    s.obstruction = d.obstruction;
    s.occluded_gain_db = d.occlusionResponse.occludedGainDb;
    s.occluded_lowpass_hz = d.occlusionResponse.occludedLowpassHz;
    s.obstructed_gain_db = d.occlusionResponse.obstructedGainDb;
    s.obstructed_lowpass_hz = d.occlusionResponse.obstructedLowpassHz;
    return s;
}

segue_result segue_voice_set_3d(segue_engine* engine, segue_voice voice, segue_vec3 position,
                                segue_vec3 velocity, segue_vec3 direction, int64_t at_frame) {
    static const char* const kFunction = "segue_voice_set_3d";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (const segue_result r = checkFrame(kFunction, "at_frame", at_frame, -1); r != SEGUE_OK) return r;
        if (const segue_result r = checkLiveVoice(e, voice, kFunction); r != SEGUE_OK) return r;
        if (Result<void> done = e.engine->setVoiceEmitter(VoiceHandle{voice.id}, vec(position), vec(velocity),
                                                          vec(direction), at_frame);
            !done)
            return engineRefusal(kFunction, done.error());
        return succeed();
    });
}

segue_result segue_voice_set_occlusion(segue_engine* engine, segue_voice voice, double occlusion,
                                       double obstruction, int64_t at_frame, int64_t ramp_frames) {
    static const char* const kFunction = "segue_voice_set_occlusion";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (const segue_result r = checkRange(kFunction, "occlusion", occlusion, 0.0, 1.0); r != SEGUE_OK)
            return r;
        if (const segue_result r = checkRange(kFunction, "obstruction", obstruction, 0.0, 1.0); r != SEGUE_OK)
            return r;
        if (const segue_result r = checkFrame(kFunction, "at_frame", at_frame, -1); r != SEGUE_OK) return r;
        if (const segue_result r = checkFrame(kFunction, "ramp_frames", ramp_frames, -1); r != SEGUE_OK)
            return r;
        if (const segue_result r = checkLiveVoice(e, voice, kFunction); r != SEGUE_OK) return r;
        if (Result<void> done = e.engine->setVoiceOcclusion(VoiceHandle{voice.id}, occlusion, obstruction,
                                                            at_frame, ramp_frames);
            !done)
            return engineRefusal(kFunction, done.error());
        return succeed();
    });
}

segue_result segue_listener_set(segue_engine* engine, int32_t index, segue_vec3 position, segue_vec3 velocity,
                                segue_vec3 forward, segue_vec3 up, int64_t at_frame) {
    static const char* const kFunction = "segue_listener_set";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (const segue_result r = checkFrame(kFunction, "at_frame", at_frame, -1); r != SEGUE_OK) return r;
        if (Result<void> done =
                e.engine->setListener(index, vec(position), vec(velocity), vec(forward), vec(up), at_frame);
            !done)
            return engineRefusal(kFunction, done.error());
        return succeed();
    });
}

segue_result segue_listener_enable(segue_engine* engine, int32_t index, int32_t enabled, int64_t at_frame) {
    static const char* const kFunction = "segue_listener_enable";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (const segue_result r = checkFrame(kFunction, "at_frame", at_frame, -1); r != SEGUE_OK) return r;
        Result<void> done =
            enabled ? e.engine->enableListener(index, at_frame) : e.engine->disableListener(index, at_frame);
        if (!done) return engineRefusal(kFunction, done.error());
        return succeed();
    });
}

} // extern "C"
