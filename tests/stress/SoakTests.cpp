// Soak: scene load and unload cycles leave no memory behind (LeakSanitizer in the sanitize build reports
// leaks; this test measures growth of the heap in use). Short form in CI; -DSEGUE_LONG_TESTS=ON runs
// 1,000 cycles.
#include "TestSupport.h"

#include "segue/core/Engine.h"
#include "segue/core/Scene.h"

#include <catch2/catch.hpp>

#include <malloc.h>
#include <vector>

using namespace segue;
using namespace segue::test;

namespace {

#if SEGUE_LONG_TESTS
constexpr int kCycles = 1000;
#else
constexpr int kCycles = 60;
#endif

size_t heapInUse() {
    return mallinfo2().uordblks;
}

void cycle(const SceneDesc& desc) {
    auto engine = Engine::create({.sampleRate = desc.sampleRate,
                                  .blockFrames = 512,
                                  .outputChannels = desc.outputChannels,
                                  .voiceCapacity = 64,
                                  .streamCapacity = 2,
                                  .streamRingFrames = 8192,
                                  .commandQueueCapacity = 1024,
                                  .eventQueueCapacity = 1024});
    REQUIRE(engine.ok());
    auto instance = applyScene(**engine, desc);
    REQUIRE(instance.ok());
    SceneTimeline timeline(desc, *instance);
    std::vector<float> block(512 * size_t(desc.outputChannels));
    for (int64_t frame = 0; frame < 48000; frame += 512) {
        timeline.dispatch(**engine, frame + 512);
        (*engine)->waitForStreams(512);
        (*engine)->render(block.data(), 512);
        (*engine)->update();
    }
    for (const auto& [id, sound] : instance->sounds)
        (*engine)->unloadSound(sound);
}

} // namespace

TEST_CASE("Scene load and unload cycles do not grow the heap", "[stress][soak]") {
    auto desc = loadSceneFile(sourcePath("content/demo.json"));
    REQUIRE(desc.ok());
    for (int i = 0; i < 5; ++i)
        cycle(*desc); // warm-up: first-use allocations (tables, stdio buffers)
    const size_t before = heapInUse();
    for (int i = 0; i < kCycles; ++i)
        cycle(*desc);
    const size_t after = heapInUse();
    INFO("heap in use " << before << " -> " << after << " bytes after " << kCycles << " cycles");
    // Run with glibc's tcache off (ctest sets GLIBC_TUNABLES): then the figure is exact and a clean cycle
    // leaves it unchanged (241,168 -> 241,168 bytes); 4 KiB allows for an allocator's bookkeeping, not
    // for a leak of 70 bytes a cycle (4 bytes a cycle in the 1,000-cycle form).
    REQUIRE(after <= before + 4096);
}
