// Thread roles and flush-to-zero.
//
// The role is a thread_local: each thread says once what it is, and SEGUE_ASSERT_THREAD checks it in debug
// builds. Flush-to-zero lives in a per-thread floating-point control register (MXCSR on x86, FPCR on
// AArch64), so every rendering thread has to set it itself.

#include "segue/core/Threading.h"

#if defined(__x86_64__) || defined(__SSE__)
#include <xmmintrin.h>
#define SEGUE_FTZ_X86 1
#elif defined(__aarch64__)
#define SEGUE_FTZ_AARCH64 1
#endif

#include <cstdint>

namespace segue {

namespace {

thread_local ThreadRole t_role = ThreadRole::Unknown;
// Floating-point control state saved by the outermost ScopedAudioThread of this thread.
thread_local int t_scopeDepth = 0;
thread_local uint64_t t_savedFpControl = 0;

uint64_t readFpControl() noexcept {
#if defined(SEGUE_FTZ_X86)
    return _mm_getcsr();
#elif defined(SEGUE_FTZ_AARCH64)
    uint64_t fpcr = 0;
    __asm__ __volatile__("mrs %0, fpcr" : "=r"(fpcr));
    return fpcr;
#else
    return 0;
#endif
}

void writeFpControl(uint64_t value) noexcept {
#if defined(SEGUE_FTZ_X86)
    _mm_setcsr(static_cast<unsigned int>(value));
#elif defined(SEGUE_FTZ_AARCH64)
    __asm__ __volatile__("msr fpcr, %0" : : "r"(value));
#else
    (void)value;
#endif
}

} // namespace

void setCurrentThreadRole(ThreadRole role) noexcept {
    t_role = role;
    if (role == ThreadRole::Audio) enableFlushToZero();
}

ThreadRole currentThreadRole() noexcept {
    return t_role;
}

void enableFlushToZero() noexcept {
#if defined(SEGUE_FTZ_X86)
    // MXCSR bit 15 = FTZ (flush denormal results to zero), bit 6 = DAZ (treat denormal inputs as zero).
    constexpr unsigned int flushToZeroBit = 0x8000u;
    constexpr unsigned int denormalsAreZeroBit = 0x0040u;
    writeFpControl(readFpControl() | flushToZeroBit | denormalsAreZeroBit);
#elif defined(SEGUE_FTZ_AARCH64)
    // FPCR bit 24 = FZ: denormal inputs and results are flushed to zero (covers both FTZ and DAZ).
    constexpr uint64_t flushToZeroBit = uint64_t{1} << 24;
    writeFpControl(readFpControl() | flushToZeroBit);
#endif
}

ScopedAudioThread::ScopedAudioThread() noexcept : m_previous(currentThreadRole()) {
    if (t_scopeDepth++ == 0) t_savedFpControl = readFpControl();
    setCurrentThreadRole(ThreadRole::Audio);
}

// Restores the role, and (when the outermost scope ends) the floating-point control state the thread had
// before: a test or tool thread that rendered for a while does not keep flush-to-zero afterwards.
ScopedAudioThread::~ScopedAudioThread() {
    t_role = m_previous;
    if (--t_scopeDepth == 0) writeFpControl(t_savedFpControl);
}

} // namespace segue
