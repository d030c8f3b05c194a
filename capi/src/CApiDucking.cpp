// segue.h: ducking rules (docs/parameters.md#ducking-and-sidechain), over Engine::addDuckRule.
//
// Threads: [control] (the thread that created the engine), except segue_duck_rule_default ([any]).
#include "CApiEngine.h"

#include <string>

using namespace segue;
using namespace segue::capi;

extern "C" {

segue_duck_rule segue_duck_rule_default(void) {
    const DuckRule defaults;
    segue_duck_rule rule{};
    rule.struct_size = sizeof(segue_duck_rule);
    rule.trigger = SEGUE_DUCK_ON_VOICES;
    rule.depth_db = defaults.depthDb;
    rule.threshold_db = defaults.thresholdDb;
    rule.attack_frames = defaults.attackFrames;
    rule.hold_frames = defaults.holdFrames;
    rule.release_frames = defaults.releaseFrames;
    return rule;
}

segue_result segue_duck_rule_add(segue_engine* engine, const segue_duck_rule* rule,
                                 segue_duck_rule_handle* out_rule) {
    static const char* const kFunction = "segue_duck_rule_add";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (rule == nullptr || out_rule == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER,
                        std::string(kFunction) + ": rule and out_rule must not be NULL");
        if (rule->struct_size != sizeof(segue_duck_rule))
            return fail(SEGUE_ERROR_INVALID_ARGUMENT,
                        std::string(kFunction) + ": rule.struct_size: expected " +
                            std::to_string(sizeof(segue_duck_rule)) +
                            " (use segue_duck_rule_default()), found " + std::to_string(rule->struct_size));
        if (const segue_result r = checkBus(e, rule->target, kFunction, "rule.target"); r != SEGUE_OK)
            return r;
        if (const segue_result r = checkBus(e, rule->source, kFunction, "rule.source"); r != SEGUE_OK)
            return r;
        if (rule->trigger != SEGUE_DUCK_ON_VOICES && rule->trigger != SEGUE_DUCK_ON_LEVEL)
            return fail(SEGUE_ERROR_INVALID_ARGUMENT,
                        std::string(kFunction) +
                            ": rule.trigger: expected SEGUE_DUCK_ON_VOICES (0) or "
                            "SEGUE_DUCK_ON_LEVEL (1), found " +
                            std::to_string(rule->trigger));
        if (const segue_result r = checkFrame(kFunction, "rule.attack_frames", rule->attack_frames, 0);
            r != SEGUE_OK)
            return r;
        if (const segue_result r = checkFrame(kFunction, "rule.hold_frames", rule->hold_frames, 0);
            r != SEGUE_OK)
            return r;
        if (const segue_result r = checkFrame(kFunction, "rule.release_frames", rule->release_frames, 0);
            r != SEGUE_OK)
            return r;
        DuckRule made;
        made.target = BusHandle{rule->target.id};
        made.source = BusHandle{rule->source.id};
        made.trigger = rule->trigger == SEGUE_DUCK_ON_LEVEL ? DuckTrigger::Level : DuckTrigger::Voices;
        made.depthDb = rule->depth_db;
        made.thresholdDb = rule->threshold_db;
        made.attackFrames = rule->attack_frames;
        made.holdFrames = rule->hold_frames;
        made.releaseFrames = rule->release_frames;
        Result<DuckRuleHandle> added = e.engine->addDuckRule(made);
        if (!added) return fail(kFunction, added.error());
        out_rule->id = added->id;
        return succeed();
    });
}

segue_result segue_duck_rule_remove(segue_engine* engine, segue_duck_rule_handle rule) {
    static const char* const kFunction = "segue_duck_rule_remove";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (Result<void> done = e.engine->removeDuckRule(DuckRuleHandle{rule.id}); !done)
            return fail(kFunction, done.error());
        return succeed();
    });
}

} // extern "C"
