// Fuzz target: the "banks" section of a scene on its own. Each input replaces the section of the
// slot-machine demo (content/slots.json, applied once: its sounds and buses are what the section names)
// and goes through parseBanks. Any bytes give a BankSet or an Error naming the scene file; a BankSet
// drives a BankPlayer (every bank triggered and released on two emitters, 4 s dispatched) without a crash,
// with events sorted by frame.
#include "segue/core/Engine.h"
#include "segue/core/Scene.h"
#include "segue/music/banks/BankPlayer.h"
#include "segue/music/banks/BankScene.h"

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>

namespace {

struct Fixture {
    std::unique_ptr<segue::Engine> engine;
    segue::SceneDesc scene;
    segue::SceneInstance instance;
};

Fixture& fixture() {
    static Fixture f = [] {
        segue::music::registerBankSceneExtension(); // "banks" is a known section (taken out below)
        Fixture fx;
        auto scene = segue::loadSceneFile(SEGUE_SOURCE_DIR "/content/slots.json");
        if (!scene) std::abort();
        fx.scene = std::move(*scene);
        fx.scene.sections.erase("banks"); // the section is the input's; the scene applies without it
        fx.scene.path = "/fuzz/banks.json";
        auto engine = segue::Engine::create(
            segue::EngineConfig{.sampleRate = fx.scene.sampleRate, .renderMode = segue::RenderMode::Offline});
        if (!engine) std::abort();
        fx.engine = std::move(*engine);
        auto instance = segue::applyScene(*fx.engine, fx.scene);
        if (!instance) std::abort();
        fx.instance = std::move(*instance);
        return fx;
    }();
    return f;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    Fixture& f = fixture();
    segue::SceneDesc scene = f.scene;
    scene.sections["banks"] = std::string(reinterpret_cast<const char*>(data), size);
    auto set = segue::music::parseBanks(scene, f.instance, *f.engine);
    if (!set) {
        if (set.error().message.find("/fuzz/banks.json") == std::string::npos) __builtin_trap();
        return 0;
    }
    for (size_t i = 1; i < set->events.size(); ++i)
        if (set->events[i].frame < set->events[i - 1].frame) __builtin_trap();
    segue::music::NullBankOutput output;
    auto player =
        segue::music::BankPlayer::create(std::make_shared<const segue::music::BankSet>(*set), output,
                                         segue::music::BankPlayerConfig{.recordPlays = false});
    if (!player) return 0; // refused as a whole (a message naming the file was checked above)
    const int64_t rate = set->sampleRate;
    for (int pass = 0; pass < 2; ++pass)
        for (const auto& bank : set->banks) {
            (*player)->trigger(bank.id, pass ? "a" : "b", rate / 10 * pass);
            if (pass) (*player)->release(bank.id, "a", rate);
        }
    (*player)->dispatch(4 * rate);
    return 0;
}
