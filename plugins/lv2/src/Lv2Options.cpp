// The options, features and log of one LV2 instance (see Lv2Options.h).
#include "Lv2Options.h"
#include "Lv2Atoms.h"

#include <lv2/atom/atom.h>
#include <lv2/buf-size/buf-size.h>
#include <lv2/parameters/parameters.h>

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace segue::plugins::lv2 {

namespace {

char* absoluteToAbstract(LV2_State_Map_Path_Handle, const char* path) {
    return strdup(path ? path : "");
}
char* abstractToAbsolute(LV2_State_Map_Path_Handle, const char* path) {
    return strdup(path ? path : "");
}
void freeMappedPath(LV2_State_Free_Path_Handle, char* path) {
    std::free(path);
}

} // namespace

// ---- the log ----

Lv2Log::Lv2Log() {
    m_log = LV2_Log_Log{this, &printfCallback, &vprintfCallback};
}

void Lv2Log::enterAudioCall() noexcept {
    m_audioThread.store(pthread_self(), std::memory_order_relaxed);
    m_inAudioCall.store(true, std::memory_order_release);
}

void Lv2Log::leaveAudioCall() noexcept {
    m_inAudioCall.store(false, std::memory_order_release);
}

bool Lv2Log::quiet() const noexcept {
    if (m_inRun.load(std::memory_order_relaxed)) return true;
    return m_inAudioCall.load(std::memory_order_acquire) &&
           pthread_equal(m_audioThread.load(std::memory_order_relaxed), pthread_self());
}

// No thread_local: in a dlopened library its first use allocates.
int Lv2Log::vprintfCallback(LV2_Log_Handle handle, LV2_URID, const char* format, va_list args) {
    auto* log = static_cast<Lv2Log*>(handle);
    if (log->quiet()) {
        log->m_dropped.fetch_add(1, std::memory_order_relaxed);
        return 0;
    }
    std::fputs("lv2: ", stderr);
    return std::vfprintf(stderr, format, args);
}

int Lv2Log::printfCallback(LV2_Log_Handle handle, LV2_URID type, const char* format, ...) {
    va_list args;
    va_start(args, format);
    const int n = vprintfCallback(handle, type, format, args);
    va_end(args);
    return n;
}

// ---- options and features ----

void Lv2Features::build(double rate, uint32_t maxFrames, LV2_Worker_Schedule* schedule, LV2_Log_Log* log) {
    UridMap& map = UridMap::global();
    const LV2_URID atomInt = map.map(LV2_ATOM__Int), atomFloat = map.map(LV2_ATOM__Float);
    m_minBlock = 1;
    m_maxBlock = int32_t(maxFrames);
    m_nominalBlock = int32_t(std::min<uint32_t>(maxFrames, 512));
    m_sequenceSize = int32_t(kAtomBytes);
    m_rateFloat = float(rate);
    m_options = {LV2_Options_Option{LV2_OPTIONS_INSTANCE, 0, map.map(LV2_BUF_SIZE__minBlockLength),
                                    sizeof(int32_t), atomInt, &m_minBlock},
                 LV2_Options_Option{LV2_OPTIONS_INSTANCE, 0, map.map(LV2_BUF_SIZE__maxBlockLength),
                                    sizeof(int32_t), atomInt, &m_maxBlock},
                 LV2_Options_Option{LV2_OPTIONS_INSTANCE, 0, map.map(LV2_BUF_SIZE__nominalBlockLength),
                                    sizeof(int32_t), atomInt, &m_nominalBlock},
                 LV2_Options_Option{LV2_OPTIONS_INSTANCE, 0, map.map(LV2_BUF_SIZE__sequenceSize),
                                    sizeof(int32_t), atomInt, &m_sequenceSize},
                 LV2_Options_Option{LV2_OPTIONS_INSTANCE, 0, map.map(LV2_PARAMETERS__sampleRate),
                                    sizeof(float), atomFloat, &m_rateFloat},
                 LV2_Options_Option{LV2_OPTIONS_INSTANCE, 0, 0, 0, 0, nullptr}};
    m_mapPath = LV2_State_Map_Path{this, &absoluteToAbstract, &abstractToAbsolute};
    m_freePath = LV2_State_Free_Path{this, &freeMappedPath};
    m_store = {LV2_Feature{LV2_URID__map, map.mapFeature()},
               LV2_Feature{LV2_URID__unmap, map.unmapFeature()},
               LV2_Feature{LV2_OPTIONS__options, m_options.data()},
               LV2_Feature{LV2_BUF_SIZE__boundedBlockLength, nullptr},
               LV2_Feature{LV2_WORKER__schedule, schedule},
               LV2_Feature{LV2_LOG__log, log},
               LV2_Feature{LV2_STATE__mapPath, &m_mapPath},
               LV2_Feature{LV2_STATE__freePath, &m_freePath},
               LV2_Feature{LV2_CORE__isLive, nullptr},
               LV2_Feature{LV2_CORE__inPlaceBroken, nullptr},
               LV2_Feature{LV2_CORE__hardRTCapable, nullptr}};
    m_features.clear();
    for (LV2_Feature& f : m_store)
        m_features.push_back(&f);
    m_features.push_back(nullptr);
}

} // namespace segue::plugins::lv2
