// segue.h: buses: finding them, the game's own, routing, sends, mute and solo, insert chains and their
// parameters by name.
//
// Threads: [control] (the thread that created the engine).
#include "CApiEngine.h"

#include <string>
#include <vector>

using namespace segue;
using namespace segue::capi;

namespace {
// Who owns a bus the game may not destroy: "the master bus", "scene 3", or "" (the game's own).
std::string busOwner(const segue_engine& e, segue_bus bus) {
    if (bus.id == e.engine->masterBus().id) return "the master bus";
    for (const auto& [id, scene] : e.scenes)
        for (const auto& [name, handle] : scene->instance.buses)
            if (handle.id == bus.id) return "a bus of scene " + std::to_string(id) + " (unload the scene)";
    return "";
}

template <class Send>
segue_result busSwitch(segue_engine* engine, const char* function, segue_bus bus, int32_t on, int64_t atFrame,
                       Send&& send) {
    return controlCall(engine, function, [&](segue_engine& e) -> segue_result {
        if (on != 0 && on != 1)
            return fail(SEGUE_ERROR_INVALID_ARGUMENT,
                        std::string(function) + ": expected 0 or 1, found " + std::to_string(on));
        if (const segue_result r = checkFrame(function, "at_frame", atFrame, -1); r != SEGUE_OK) return r;
        if (const segue_result r = checkBus(e, bus, function); r != SEGUE_OK) return r;
        if (!send(*e.engine)) return commandDropped(function);
        return succeed();
    });
}

// The parameter `name` of insert `insert` of a live bus, or the error (message set).
segue_result findParameter(segue_engine& e, const char* function, segue_bus bus, int32_t insert,
                           const char* name, ParameterInfo& out) {
    if (name == nullptr) return fail(SEGUE_ERROR_NULL_POINTER, std::string(function) + ": parameter is NULL");
    if (const segue_result r = checkBus(e, bus, function); r != SEGUE_OK) return r;
    auto info = e.engine->insertParameter(BusHandle{bus.id}, insert, name);
    if (!info) return fail(function, info.error());
    out = std::move(*info);
    return SEGUE_OK;
}
} // namespace

extern "C" {

segue_result segue_bus_master(segue_engine* engine, segue_bus* out_bus) {
    return controlCall(engine, "segue_bus_master", [&](segue_engine& e) -> segue_result {
        if (out_bus == nullptr) return fail(SEGUE_ERROR_NULL_POINTER, "segue_bus_master: out_bus is NULL");
        out_bus->id = e.engine->masterBus().id;
        return succeed();
    });
}

segue_result segue_bus_find(segue_engine* engine, const char* bus_id, segue_bus* out_bus) {
    static const char* const kFunction = "segue_bus_find";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (bus_id == nullptr || out_bus == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER,
                        std::string(kFunction) + ": bus_id and out_bus must not be NULL");
        const std::string id = bus_id;
        if (id == "master") {
            out_bus->id = e.engine->masterBus().id;
            return succeed();
        }
        int found = 0;
        for (const auto& [sceneId, scene] : e.scenes) {
            const auto it = scene->instance.buses.find(id);
            if (it == scene->instance.buses.end()) continue;
            if (found++ == 0) out_bus->id = it->second.id;
        }
        if (found == 1) return succeed();
        if (found > 1)
            return fail(SEGUE_ERROR_INVALID_ARGUMENT, std::string(kFunction) + ": " + std::to_string(found) +
                                                          " loaded scenes have a bus with id \"" + id +
                                                          "\" (use segue_scene_bus_find)");
        return fail(SEGUE_ERROR_NOT_FOUND,
                    std::string(kFunction) + ": no loaded scene has a bus with id \"" + id + "\"");
    });
}

segue_result segue_scene_bus_find(segue_engine* engine, segue_scene scene, const char* bus_id,
                                  segue_bus* out_bus) {
    static const char* const kFunction = "segue_scene_bus_find";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (bus_id == nullptr || out_bus == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER,
                        std::string(kFunction) + ": bus_id and out_bus must not be NULL");
        LoadedScene* loaded = nullptr;
        if (const segue_result found = findScene(e, scene, kFunction, loaded); found != SEGUE_OK)
            return found;
        const auto it = loaded->instance.buses.find(bus_id);
        if (it == loaded->instance.buses.end())
            return fail(SEGUE_ERROR_NOT_FOUND, std::string(kFunction) + ": " + loaded->desc.path +
                                                   ": /buses: no bus with id \"" + bus_id + "\"");
        out_bus->id = it->second.id;
        return succeed();
    });
}

segue_result segue_bus_set_gain(segue_engine* engine, segue_bus bus, double gain_db, int64_t at_frame,
                                int64_t ramp_frames) {
    static const char* const kFunction = "segue_bus_set_gain";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (const segue_result r = checkGainChange(kFunction, gain_db, at_frame, ramp_frames); r != SEGUE_OK)
            return r;
        if (const segue_result r = checkBus(e, bus, kFunction); r != SEGUE_OK) return r;
        if (!e.engine->setBusGain(BusHandle{bus.id}, gain_db, at_frame, ramp_frames))
            return commandDropped(kFunction);
        return succeed();
    });
}

segue_bus_desc segue_bus_desc_default(void) {
    segue_bus_desc desc{};
    desc.struct_size = sizeof(segue_bus_desc);
    return desc;
}

segue_result segue_bus_create(segue_engine* engine, const segue_bus_desc* desc, segue_bus* out_bus) {
    static const char* const kFunction = "segue_bus_create";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (desc == nullptr || out_bus == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER,
                        std::string(kFunction) + ": desc and out_bus must not be NULL");
        if (desc->struct_size != sizeof(segue_bus_desc))
            return fail(SEGUE_ERROR_INVALID_ARGUMENT,
                        std::string(kFunction) + ": desc.struct_size: expected " +
                            std::to_string(sizeof(segue_bus_desc)) +
                            " (use segue_bus_desc_default()), found " + std::to_string(desc->struct_size));
        if (desc->name == nullptr || desc->name[0] == '\0')
            return fail(SEGUE_ERROR_INVALID_ARGUMENT,
                        std::string(kFunction) + ": desc.name: a bus needs a name");
        if (const segue_result r = checkRange(kFunction, "desc.gain_db", desc->gain_db, -300.0, 24.0, "dB");
            r != SEGUE_OK)
            return r;
        if (desc->parent.id != 0)
            if (const segue_result r = checkBus(e, desc->parent, kFunction, "desc.parent"); r != SEGUE_OK)
                return r;
        BusDesc made;
        made.name = desc->name;
        made.parent = BusHandle{desc->parent.id};
        made.gainDb = desc->gain_db;
        made.muted = desc->muted != 0;
        auto created = e.engine->createBus(made);
        if (!created && created.error().code == ErrorCode::CapacityExceeded)
            return fail(SEGUE_ERROR_CAPACITY_EXCEEDED,
                        std::string(kFunction) + ": all " + std::to_string(e.engine->config().busCapacity) +
                            " bus slots are in use (the master's, every loaded scene's and the game's own)");
        if (!created) return fail(kFunction, created.error());
        e.ownBuses.insert(created->id);
        out_bus->id = created->id;
        return succeed();
    });
}

segue_result segue_bus_destroy(segue_engine* engine, segue_bus bus) {
    static const char* const kFunction = "segue_bus_destroy";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (const segue_result r = checkBus(e, bus, kFunction); r != SEGUE_OK) return r;
        if (e.ownBuses.count(bus.id) == 0) {
            const std::string owner = busOwner(e, bus);
            return fail(SEGUE_ERROR_INVALID_ARGUMENT,
                        std::string(kFunction) + ": bus " + std::to_string(bus.id) + " is " +
                            (owner.empty() ? "not the game's" : owner) +
                            ": only buses of segue_bus_create are destroyed here");
        }
        if (Result<void> done = e.engine->destroyBus(BusHandle{bus.id}); !done)
            return fail(kFunction, done.error());
        e.ownBuses.erase(bus.id);
        return succeed();
    });
}

segue_result segue_bus_set_parent(segue_engine* engine, segue_bus bus, segue_bus parent) {
    static const char* const kFunction = "segue_bus_set_parent";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (const segue_result r = checkBus(e, bus, kFunction); r != SEGUE_OK) return r;
        if (const segue_result r = checkBus(e, parent, kFunction, "parent"); r != SEGUE_OK) return r;
        if (Result<void> done = e.engine->setBusParent(BusHandle{bus.id}, BusHandle{parent.id}); !done)
            return fail(kFunction, done.error());
        return succeed();
    });
}

segue_result segue_bus_set_send(segue_engine* engine, segue_bus from, segue_bus to, double gain_db,
                                segue_send_tap tap) {
    static const char* const kFunction = "segue_bus_set_send";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (const segue_result r = checkBus(e, from, kFunction, "from"); r != SEGUE_OK) return r;
        if (const segue_result r = checkBus(e, to, kFunction, "to"); r != SEGUE_OK) return r;
        if (const segue_result r = checkRange(kFunction, "gain_db", gain_db, -300.0, 24.0, "dB");
            r != SEGUE_OK)
            return r;
        if (tap != SEGUE_SEND_POST_FADER && tap != SEGUE_SEND_PRE_FADER)
            return fail(SEGUE_ERROR_INVALID_ARGUMENT, std::string(kFunction) +
                                                          ": tap: expected SEGUE_SEND_POST_FADER (0) or "
                                                          "SEGUE_SEND_PRE_FADER (1), found " +
                                                          std::to_string(tap));
        const SendTap where = tap == SEGUE_SEND_PRE_FADER ? SendTap::PreFader : SendTap::PostFader;
        if (Result<void> done = e.engine->setSend(BusHandle{from.id}, BusHandle{to.id}, gain_db, where);
            !done)
            return fail(kFunction, done.error());
        return succeed();
    });
}

segue_result segue_bus_set_send_gain(segue_engine* engine, segue_bus from, segue_bus to, double gain_db,
                                     int64_t at_frame, int64_t ramp_frames) {
    static const char* const kFunction = "segue_bus_set_send_gain";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (const segue_result r = checkGainChange(kFunction, gain_db, at_frame, ramp_frames); r != SEGUE_OK)
            return r;
        if (const segue_result r = checkBus(e, from, kFunction, "from"); r != SEGUE_OK) return r;
        if (const segue_result r = checkBus(e, to, kFunction, "to"); r != SEGUE_OK) return r;
        if (!e.engine->hasSend(BusHandle{from.id}, BusHandle{to.id}))
            return fail(SEGUE_ERROR_NOT_FOUND, std::string(kFunction) + ": bus " + std::to_string(from.id) +
                                                   " has no send to bus " + std::to_string(to.id));
        if (!e.engine->setSendGain(BusHandle{from.id}, BusHandle{to.id}, gain_db, at_frame, ramp_frames))
            return commandDropped(kFunction);
        return succeed();
    });
}

segue_result segue_bus_remove_send(segue_engine* engine, segue_bus from, segue_bus to) {
    static const char* const kFunction = "segue_bus_remove_send";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (const segue_result r = checkBus(e, from, kFunction, "from"); r != SEGUE_OK) return r;
        if (const segue_result r = checkBus(e, to, kFunction, "to"); r != SEGUE_OK) return r;
        if (Result<void> done = e.engine->removeSend(BusHandle{from.id}, BusHandle{to.id}); !done)
            return fail(kFunction, done.error());
        return succeed();
    });
}

segue_result segue_bus_set_mute(segue_engine* engine, segue_bus bus, int32_t muted, int64_t at_frame) {
    return busSwitch(engine, "segue_bus_set_mute", bus, muted, at_frame,
                     [&](Engine& en) { return en.setBusMute(BusHandle{bus.id}, muted != 0, at_frame); });
}

segue_result segue_bus_set_solo(segue_engine* engine, segue_bus bus, int32_t soloed, int64_t at_frame) {
    return busSwitch(engine, "segue_bus_set_solo", bus, soloed, at_frame,
                     [&](Engine& en) { return en.setBusSolo(BusHandle{bus.id}, soloed != 0, at_frame); });
}

segue_result segue_bus_set_inserts(segue_engine* engine, segue_bus bus, const char* inserts_json) {
    static const char* const kFunction = "segue_bus_set_inserts";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (inserts_json == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER, std::string(kFunction) + ": inserts_json is NULL");
        if (const segue_result r = checkBus(e, bus, kFunction); r != SEGUE_OK) return r;
        const std::string label = std::string(kFunction) + ": inserts_json";
        auto chain = parseInsertChain(inserts_json, label, SceneRegistry::global());
        if (!chain) return fail(toResult(chain.error().code), chain.error().message);
        std::vector<std::shared_ptr<Node>> nodes;
        for (size_t i = 0; i < chain->size(); ++i) {
            auto node =
                createBuiltinNode((*chain)[i], "/inserts/" + std::to_string(i), SceneRegistry::global());
            if (!node) return fail(toResult(node.error().code), label + ": " + node.error().message);
            nodes.push_back(std::move(*node));
        }
        if (Result<void> done = e.engine->setInserts(BusHandle{bus.id}, std::move(nodes)); !done)
            return fail(kFunction, done.error());
        return succeed();
    });
}

segue_result segue_bus_set_parameter(segue_engine* engine, segue_bus bus, int32_t insert,
                                     const char* parameter, double value, int64_t at_frame) {
    static const char* const kFunction = "segue_bus_set_parameter";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (const segue_result r = checkFrame(kFunction, "at_frame", at_frame, -1); r != SEGUE_OK) return r;
        ParameterInfo info;
        if (const segue_result r = findParameter(e, kFunction, bus, insert, parameter, info); r != SEGUE_OK)
            return r;
        if (const segue_result r =
                checkRange(kFunction, std::string("'") + parameter + "' of insert " + std::to_string(insert),
                           value, info.minValue, info.maxValue, info.unit);
            r != SEGUE_OK)
            return r;
        if (!e.engine->setInsertParameter(BusHandle{bus.id}, insert, info.id, value, at_frame))
            return commandDropped(kFunction);
        return succeed();
    });
}

segue_result segue_bus_get_parameter_info(segue_engine* engine, segue_bus bus, int32_t insert,
                                          const char* parameter, segue_parameter_info* out_info) {
    static const char* const kFunction = "segue_bus_get_parameter_info";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (out_info == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER, std::string(kFunction) + ": out_info is NULL");
        if (out_info->struct_size != sizeof(segue_parameter_info))
            return fail(SEGUE_ERROR_INVALID_ARGUMENT, std::string(kFunction) +
                                                          ": out_info->struct_size: expected " +
                                                          std::to_string(sizeof(segue_parameter_info)) +
                                                          ", found " + std::to_string(out_info->struct_size));
        ParameterInfo info;
        if (const segue_result r = findParameter(e, kFunction, bus, insert, parameter, info); r != SEGUE_OK)
            return r;
        out_info->min_value = info.minValue;
        out_info->max_value = info.maxValue;
        out_info->default_value = info.defaultValue;
        copyName(out_info->unit, sizeof out_info->unit, info.unit);
        return succeed();
    });
}

} // extern "C"
