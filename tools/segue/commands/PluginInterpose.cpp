// Interposes the C allocator and the pthread lock functions in the `segue` program, so that
// `segue plugin validate` can count the calls a plug-in makes inside process() (its `realtime` test).
// Counting happens only on a thread whose segue::plugins::rt::t_watching is set; otherwise every call
// goes straight to glibc, so the rest of the program is unaffected.
#include "segue/plugins/Validator.h"

#include <dlfcn.h>
#include <pthread.h>
#include <semaphore.h>

#include <cstddef>

extern "C" {
void* __libc_malloc(size_t);
void __libc_free(void*);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
}

namespace {

using segue::plugins::rt::g_allocations;
using segue::plugins::rt::g_locks;
using segue::plugins::rt::t_watching;

inline void countAllocation() {
    if (t_watching) g_allocations.fetch_add(1, std::memory_order_relaxed);
}
inline void countLock() {
    if (t_watching) g_locks.fetch_add(1, std::memory_order_relaxed);
}
template <class F> F nextSymbol(const char* name) {
    return reinterpret_cast<F>(dlsym(RTLD_NEXT, name));
}

struct MarkInterposed {
    MarkInterposed() { segue::plugins::rt::g_interposed.store(true); }
} g_markInterposed;

} // namespace

extern "C" {

void* malloc(size_t size) {
    countAllocation();
    return __libc_malloc(size);
}
void free(void* p) {
    __libc_free(p);
}
void* calloc(size_t n, size_t size) {
    countAllocation();
    return __libc_calloc(n, size);
}
void* realloc(void* p, size_t size) {
    countAllocation();
    return __libc_realloc(p, size);
}
int posix_memalign(void** out, size_t alignment, size_t size) {
    countAllocation();
    *out = __libc_memalign(alignment, size);
    return *out ? 0 : 12;
}
void* aligned_alloc(size_t alignment, size_t size) {
    countAllocation();
    return __libc_memalign(alignment, size);
}
int pthread_mutex_lock(pthread_mutex_t* m) {
    static auto real = nextSymbol<int (*)(pthread_mutex_t*)>("pthread_mutex_lock");
    countLock();
    return real(m);
}
int pthread_mutex_trylock(pthread_mutex_t* m) {
    static auto real = nextSymbol<int (*)(pthread_mutex_t*)>("pthread_mutex_trylock");
    countLock();
    return real(m);
}
int pthread_cond_wait(pthread_cond_t* c, pthread_mutex_t* m) {
    static auto real = nextSymbol<int (*)(pthread_cond_t*, pthread_mutex_t*)>("pthread_cond_wait");
    countLock();
    return real(c, m);
}
int sem_wait(sem_t* s) {
    static auto real = nextSymbol<int (*)(sem_t*)>("sem_wait");
    countLock();
    return real(s);
}

} // extern "C"
