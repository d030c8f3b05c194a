#pragma once
// Thread vocabulary of Segue. Every public function and callback says which thread may call it:
//
//   [control]  the game thread (or the CLI's main thread) that owns an Engine and edits it.
//   [audio]    the render thread: a PortAudio callback, the offline driver's loop or the null driver.
//              Never waits: no allocation, no lock, no I/O, no exception.
//   [loader]   the background I/O thread that decodes sounds and fills streams.
//   [any]      any thread.
//
// Threads register their role once; debug builds assert the preconditions with SEGUE_ASSERT_THREAD.

#include <cassert>

namespace segue {

enum class ThreadRole : unsigned char { Unknown, Control, Audio, Loader };

// [any] Marks the calling thread. Rendering threads also enable flush-to-zero (see enableFlushToZero).
void setCurrentThreadRole(ThreadRole role) noexcept;
// [any]
ThreadRole currentThreadRole() noexcept;

// [any] Sets flush-to-zero and denormals-are-zero on the calling thread (the MXCSR flags are per thread).
void enableFlushToZero() noexcept;

// [any] RAII: marks the calling thread as the audio thread for its lifetime (and enables flush-to-zero).
class ScopedAudioThread {
public:
    ScopedAudioThread() noexcept;
    ~ScopedAudioThread();
    ScopedAudioThread(const ScopedAudioThread&) = delete;
    ScopedAudioThread& operator=(const ScopedAudioThread&) = delete;

private:
    ThreadRole m_previous;
};

namespace detail {
inline thread_local bool t_insideRender = false;
} // namespace detail

// [any] True while the calling thread is inside Engine::render(): the code that must never wait. Tests
// that interpose malloc and pthread_mutex_lock use it to count what the render itself calls.
inline bool insideRender() noexcept { return detail::t_insideRender; }

} // namespace segue

// Unknown threads pass (tests and tools that never registered), a thread registered with another role fails.
#define SEGUE_ASSERT_THREAD(role)                                                                            \
    assert(::segue::currentThreadRole() == ::segue::ThreadRole::Unknown ||                                  \
           ::segue::currentThreadRole() == (role))
