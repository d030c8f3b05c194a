#pragma once
// The options and host features one LV2 instance is made with (buf-size bounds, the sample rate, URID
// map/unmap, worker:schedule, log, state paths, isLive / inPlaceBroken / hardRTCapable), and its log.
//
// The log never does I/O on the audio thread: a message is dropped (and counted) while the instance's
// run() is running, on any thread, and for the whole of an [audio] call (process(), reset()) on the thread
// making it: a worker response delivered after run(), work done inline offline. Elsewhere it goes to
// stderr.
//
// Threads: Lv2Features [control] (at instantiation); Lv2Log::setInRun/enterAudioCall/leaveAudioCall [audio],
// its callbacks [any].
#include "Lv2Internal.h"

#include <lv2/log/log.h>
#include <lv2/state/state.h>
#include <lv2/worker/worker.h>

#include <pthread.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <vector>

namespace segue::plugins::lv2 {

class Lv2Log {
public:
    Lv2Log();
    Lv2Log(const Lv2Log&) = delete;
    Lv2Log& operator=(const Lv2Log&) = delete;

    LV2_Log_Log* feature() noexcept { return &m_log; }
    void setInRun(bool inRun) noexcept { m_inRun.store(inRun, std::memory_order_relaxed); }
    void enterAudioCall() noexcept;
    void leaveAudioCall() noexcept;
    // Messages dropped so far (logged where no I/O is allowed).
    int64_t dropped() const noexcept { return m_dropped.load(std::memory_order_relaxed); }

private:
    static int printfCallback(LV2_Log_Handle handle, LV2_URID type, const char* format, ...);
    static int vprintfCallback(LV2_Log_Handle handle, LV2_URID type, const char* format, va_list args);
    bool quiet() const noexcept;

    LV2_Log_Log m_log{};
    std::atomic<bool> m_inRun{false};
    std::atomic<bool> m_inAudioCall{false};
    std::atomic<pthread_t> m_audioThread{}; // valid while m_inAudioCall
    std::atomic<int64_t> m_dropped{0};
};

class Lv2Features {
public:
    Lv2Features() = default;
    Lv2Features(const Lv2Features&) = delete;
    Lv2Features& operator=(const Lv2Features&) = delete;

    // [control] Fills the options for `rate` and blocks up to `maxFrames`, and the feature list.
    void build(double rate, uint32_t maxFrames, LV2_Worker_Schedule* schedule, LV2_Log_Log* log);
    // NULL-terminated, for lilv_plugin_instantiate.
    const LV2_Feature* const* all() const noexcept { return m_features.data(); }
    const LV2_Feature* mapPath() const noexcept { return &m_store[kMapPath]; }
    const LV2_Feature* freePath() const noexcept { return &m_store[kFreePath]; }
    const LV2_Feature* schedule() const noexcept { return &m_store[kSchedule]; }

private:
    static constexpr size_t kSchedule = 4, kMapPath = 6, kFreePath = 7;

    int32_t m_minBlock = 1, m_maxBlock = 0, m_nominalBlock = 0, m_sequenceSize = 0;
    float m_rateFloat = 0.0f;
    std::array<LV2_Options_Option, 6> m_options{};
    LV2_State_Map_Path m_mapPath{};
    LV2_State_Free_Path m_freePath{};
    std::array<LV2_Feature, 11> m_store{};
    std::vector<const LV2_Feature*> m_features;
};

} // namespace segue::plugins::lv2
