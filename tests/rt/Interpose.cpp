// Interposes the C allocator, pthread locks and file I/O in this test binary and counts the calls made
// from inside Engine::render() (segue::insideRender()). glibc's __libc_* entry points do the real work.
#include "Interpose.h"

#include "segue/core/Threading.h"

#include <dlfcn.h>
#include <pthread.h>
#include <semaphore.h>
#include <unistd.h>

#include <cstddef>
#include <cstdio>

extern "C" {
void* __libc_malloc(size_t);
void __libc_free(void*);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
}

namespace segue::test {
std::atomic<long> g_renderAllocations{0};
std::atomic<long> g_renderFrees{0};
std::atomic<long> g_renderLocks{0};
std::atomic<long> g_renderIo{0};
std::atomic<long> g_watchedLocks{0};
thread_local bool t_watchLocks = false;
} // namespace segue::test

using segue::insideRender;
using namespace segue::test;

namespace {
void countLock() noexcept {
    if (insideRender()) g_renderLocks.fetch_add(1, std::memory_order_relaxed);
    if (t_watchLocks) g_watchedLocks.fetch_add(1, std::memory_order_relaxed);
}
template <class F> F next(const char* name) {
    return reinterpret_cast<F>(dlsym(RTLD_NEXT, name));
}
} // namespace

extern "C" {

void* malloc(size_t size) {
    if (insideRender()) g_renderAllocations.fetch_add(1, std::memory_order_relaxed);
    return __libc_malloc(size);
}
void free(void* p) {
    if (p && insideRender()) g_renderFrees.fetch_add(1, std::memory_order_relaxed);
    __libc_free(p);
}
void* calloc(size_t n, size_t size) {
    if (insideRender()) g_renderAllocations.fetch_add(1, std::memory_order_relaxed);
    return __libc_calloc(n, size);
}
void* realloc(void* p, size_t size) {
    if (insideRender()) g_renderAllocations.fetch_add(1, std::memory_order_relaxed);
    return __libc_realloc(p, size);
}
int posix_memalign(void** out, size_t alignment, size_t size) {
    if (insideRender()) g_renderAllocations.fetch_add(1, std::memory_order_relaxed);
    *out = __libc_memalign(alignment, size);
    return *out ? 0 : 12;
}
void* aligned_alloc(size_t alignment, size_t size) {
    if (insideRender()) g_renderAllocations.fetch_add(1, std::memory_order_relaxed);
    return __libc_memalign(alignment, size);
}

int pthread_mutex_lock(pthread_mutex_t* m) {
    static auto real = next<int (*)(pthread_mutex_t*)>("pthread_mutex_lock");
    countLock();
    return real(m);
}
int pthread_mutex_trylock(pthread_mutex_t* m) {
    static auto real = next<int (*)(pthread_mutex_t*)>("pthread_mutex_trylock");
    countLock();
    return real(m);
}
int pthread_cond_wait(pthread_cond_t* c, pthread_mutex_t* m) {
    static auto real = next<int (*)(pthread_cond_t*, pthread_mutex_t*)>("pthread_cond_wait");
    countLock();
    return real(c, m);
}
int sem_wait(sem_t* s) {
    static auto real = next<int (*)(sem_t*)>("sem_wait");
    countLock();
    return real(s);
}
ssize_t read(int fd, void* buffer, size_t count) {
    static auto real = next<ssize_t (*)(int, void*, size_t)>("read");
    if (insideRender()) g_renderIo.fetch_add(1, std::memory_order_relaxed);
    return real(fd, buffer, count);
}
ssize_t write(int fd, const void* buffer, size_t count) {
    static auto real = next<ssize_t (*)(int, const void*, size_t)>("write");
    if (insideRender()) g_renderIo.fetch_add(1, std::memory_order_relaxed);
    return real(fd, buffer, count);
}

} // extern "C"
