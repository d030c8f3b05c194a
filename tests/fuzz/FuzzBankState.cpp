// Fuzz target: the short-cue banks' saved repetition memory ({"segue_bank_state": 1, ...}), restored
// into the slot-machine demo's banks. Errors name the state file and change nothing: after a failed
// restore the saved state is byte-identical to the one before it; after a successful one, save ->
// restore -> save is byte-identical.
#include "segue/core/Engine.h"
#include "segue/core/Scene.h"
#include "segue/music/MusicScene.h"
#include "segue/music/banks/BankScene.h"

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>

namespace {

struct Fixture {
    std::unique_ptr<segue::Engine> engine;
    segue::SceneInstance instance;
    segue::music::BankPlayer* player = nullptr;
};

Fixture& fixture() {
    static Fixture f = [] {
        segue::music::registerBankSceneExtension();
        Fixture fx;
        auto scene = segue::loadSceneFile(SEGUE_SOURCE_DIR "/content/slots.json");
        if (!scene) std::abort();
        segue::EngineConfig config;
        config.sampleRate = scene->sampleRate;
        config.renderMode = segue::RenderMode::Offline;
        auto engine = segue::Engine::create(config);
        if (!engine) std::abort();
        fx.engine = std::move(*engine);
        auto instance = segue::applyScene(*fx.engine, *scene);
        if (!instance) std::abort();
        fx.instance = std::move(*instance);
        fx.player = segue::music::findBankPlayer(fx.instance);
        if (!fx.player) std::abort();
        return fx;
    }();
    return f;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    segue::music::BankPlayer& player = *fixture().player;
    const std::string before = player.saveStateText();
    const std::string text(reinterpret_cast<const char*>(data), size);
    auto restored = player.restoreStateText(text, "/fuzz/state.json");
    if (!restored) {
        if (restored.error().message.find("/fuzz/state.json") == std::string::npos) __builtin_trap();
        if (player.saveStateText() != before) __builtin_trap(); // nothing changes on error
        return 0;
    }
    const std::string saved = player.saveStateText();
    if (!player.restoreStateText(saved, "/fuzz/saved.json")) __builtin_trap();
    if (player.saveStateText() != saved) __builtin_trap();
    return 0;
}
