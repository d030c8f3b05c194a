// Thread roles, flush-to-zero and error names (the small pieces of core/src that the io layer uses).
// Each flush-to-zero check runs on its own thread: the flags are per thread and must not leak into
// other tests.

#include "segue/core/Error.h"
#include "segue/core/Threading.h"

#include <catch2/catch.hpp>

#include <atomic>
#include <cstdint>
#include <set>
#include <string>
#include <thread>

#if defined(__x86_64__) || defined(__SSE__)
#include <xmmintrin.h>
#endif

using namespace segue;

namespace {

// 1e-30 * 1e-10 = 1e-40 is below FLT_MIN (1.18e-38): a denormal, or zero under flush-to-zero.
float tinyProduct() {
    volatile float small = 1.0e-30f;
    volatile float scale = 1.0e-10f;
    return small * scale;
}

// New threads inherit the creator's control register: start each check from a known state.
void disableFlushToZero() {
#if defined(__x86_64__) || defined(__SSE__)
    _mm_setcsr(_mm_getcsr() & ~0x8040u);
#elif defined(__aarch64__)
    uint64_t fpcr = 0;
    __asm__ __volatile__("mrs %0, fpcr" : "=r"(fpcr));
    fpcr &= ~(uint64_t{1} << 24);
    __asm__ __volatile__("msr fpcr, %0" : : "r"(fpcr));
#endif
}

} // namespace

TEST_CASE("enableFlushToZero flushes denormal results on the calling thread only", "[io][threading]") {
    float before = -1.0f, after = -1.0f, otherThread = -1.0f;
    std::atomic<int> stage{0};
    std::thread other([&] {
        disableFlushToZero();
        stage.store(1, std::memory_order_release);
        while (stage.load(std::memory_order_acquire) != 2)
            std::this_thread::yield();
        otherThread = tinyProduct(); // the first thread has enabled flush-to-zero by now
    });
    std::thread first([&] {
        disableFlushToZero();
        before = tinyProduct();
        while (stage.load(std::memory_order_acquire) != 1)
            std::this_thread::yield();
        enableFlushToZero();
        after = tinyProduct();
        stage.store(2, std::memory_order_release);
    });
    first.join();
    other.join();
    CHECK(before == Approx(1.0e-40f).epsilon(0.01)); // a denormal, kept
    CHECK(after == 0.0f);
    CHECK(otherThread > 0.0f);
}

TEST_CASE("ScopedAudioThread sets the role and flush-to-zero, and restores both", "[io][threading]") {
    ThreadRole inside = ThreadRole::Unknown, afterScope = ThreadRole::Audio;
    float product = -1.0f;
    float productAfter = -1.0f;
    std::thread([&] {
        disableFlushToZero();
        setCurrentThreadRole(ThreadRole::Loader);
        {
            ScopedAudioThread audio;
            { ScopedAudioThread nested; }
            inside = currentThreadRole();
            product = tinyProduct(); // still flushed after the nested scope ended
        }
        afterScope = currentThreadRole();
        productAfter = tinyProduct(); // the outermost scope restored the thread's previous state
    }).join();
    CHECK(inside == ThreadRole::Audio);
    CHECK(product == 0.0f);
    CHECK(afterScope == ThreadRole::Loader);
    CHECK(productAfter > 0.0f);
    CHECK(currentThreadRole() == ThreadRole::Unknown); // the test thread was never registered
}

TEST_CASE("error codes have distinct lower-case-hyphen names", "[io][error]") {
    CHECK(std::string(toString(ErrorCode::FileNotFound)) == "file-not-found");
    CHECK(std::string(toString(ErrorCode::CorruptFile)) == "corrupt-file");
    CHECK(std::string(toString(ErrorCode::LimitExceeded)) == "limit-exceeded");
    CHECK(std::string(toString(ErrorCode::UnsupportedFormat)) == "unsupported-format");
    std::set<std::string> names;
    for (int code = int(ErrorCode::InvalidArgument); code <= int(ErrorCode::Internal); ++code) {
        const std::string name = toString(ErrorCode(code));
        CHECK(name.find_first_not_of("abcdefghijklmnopqrstuvwxyz-") == std::string::npos);
        names.insert(name);
    }
    CHECK(names.size() == size_t(ErrorCode::Internal) + 1);
    CHECK(Error{ErrorCode::CorruptFile, "a.wav: bad"}.describe() == "corrupt-file: a.wav: bad");
}
