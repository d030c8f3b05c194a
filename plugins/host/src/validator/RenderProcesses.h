#pragma once
// Render processes: renders made in forked children on memory filled with a chosen byte (HeapFill), sent
// back as bytes (encodeRenders / decodeRenders). Used by the "determinism" and "blocks" tests.
//
// Threads: the test's child process.
#include "validator/ValidatorSupport.h"

namespace segue::plugins::validator {

// While it lives, memory the allocator hands out holds the byte `fill`, so what a plug-in reads without
// having written it reads as that byte (glibc; elsewhere it does nothing). M_PERTURB makes malloc fill
// what it returns with ~perturb and free fill what it takes back with perturb, but neither touches the
// chunks of the per-thread cache (tcache: requests up to 1032 bytes, 7 chunks per size), which are
// handed out again as they were freed, so refill() takes those chunks out, fills them and gives them
// back: they hold `fill` too, but for their first 16 bytes, where the cache keeps its own link and key
// (the same in every run: not caught there). Call it again after other code freed small blocks.
class HeapFill {
public:
    explicit HeapFill(uint8_t fill) : m_fill(fill) {
#ifdef __GLIBC__
        mallopt(M_PERTURB, int(m_fill ^ 0xFFu)); // malloc fills with perturb ^ 0xFF (a fill of 0xFF: off)
        // Larger blocks, 2 KB .. 80 KB (below the default mmap threshold of 128 KB), filled and freed, so
        // the bins hold the fill too (what realloc grows into in place). Once: releasing them trims the
        // heap, and growing it again costs page faults.
        void* blocks[10];
        size_t size = 2048;
        for (void*& p : blocks) {
            p = std::malloc(size);
            if (p) std::memset(p, m_fill, size);
            size = size * 3 / 2;
        }
        for (void* p : blocks)
            std::free(p);
#endif
        refill();
    }
    ~HeapFill() {
#ifdef __GLIBC__
        mallopt(M_PERTURB, 0);
#endif
    }
    HeapFill(const HeapFill&) = delete;
    HeapFill& operator=(const HeapFill&) = delete;

#ifdef __GLIBC__
    static constexpr bool kAvailable = true;
#else
    static constexpr bool kAvailable = false;
#endif

    // Fills the per-thread cache again (some 15 us).
    void refill() const {
#ifdef __GLIBC__
        constexpr int kPerSize = 8; // one more than the cache holds
        void* chunks[kPerSize];
        for (size_t size = 16; size <= 1040; size += 16) { // one request per cache size class
            for (void*& p : chunks) {
                p = std::malloc(size);
                if (p) std::memset(p, m_fill, malloc_usable_size(p));
            }
            for (void* p : chunks)
                std::free(p);
        }
#endif
    }

private:
    uint8_t m_fill;
};

// One render of a parameter set, as a render process sends it back.
struct Render {
    std::string parameters; // "defaults", "all minimum", "all maximum", "random set 1" ...
    uint32_t channels = 0;
    std::vector<float> samples; // runSequence's layout
};

inline std::string encodeRenders(const std::vector<Render>& renders) {
    std::string out;
    const auto put = [&](const void* data, size_t size) { out.append(static_cast<const char*>(data), size); };
    for (const Render& r : renders) {
        const uint64_t nameSize = r.parameters.size(), count = r.samples.size();
        put(&nameSize, sizeof nameSize);
        put(r.parameters.data(), r.parameters.size());
        put(&r.channels, sizeof r.channels);
        put(&count, sizeof count);
        put(r.samples.data(), r.samples.size() * sizeof(float));
    }
    return out;
}

inline std::vector<Render> decodeRenders(const std::string& bytes) {
    std::vector<Render> renders;
    size_t at = 0;
    const auto get = [&](void* data, size_t size) {
        if (bytes.size() - at < size) fail("a render process sent a truncated result");
        std::memcpy(data, bytes.data() + at, size);
        at += size;
    };
    while (at < bytes.size()) {
        Render r;
        uint64_t nameSize = 0, count = 0;
        get(&nameSize, sizeof nameSize);
        if (nameSize > 256) fail("a render process sent a malformed result");
        r.parameters.resize(size_t(nameSize));
        get(r.parameters.data(), r.parameters.size());
        get(&r.channels, sizeof r.channels);
        get(&count, sizeof count);
        if (count > (bytes.size() - at) / sizeof(float)) fail("a render process sent a truncated result");
        r.samples.resize(size_t(count));
        get(r.samples.data(), r.samples.size() * sizeof(float));
        renders.push_back(std::move(r));
    }
    return renders;
}

// The render processes of the determinism test, children of the test's process. They are forked one
// after the other with nothing allocated in between, so each starts from the same copy of the test's
// process (the same heap layout, so the same addresses for the plug-in: only the fill differs). Killed
// with the test's process (a hang in one of them is the test's timeout) or when this object goes.
class RenderProcesses {
public:
    static constexpr size_t kMax = 4;
    RenderProcesses() = default;
    RenderProcesses(const RenderProcesses&) = delete;
    RenderProcesses& operator=(const RenderProcesses&) = delete;
    ~RenderProcesses() {
        for (size_t i = 0; i < m_count; ++i) {
            if (m_fds[i] >= 0) close(m_fds[i]);
            if (m_pids[i] > 0) {
                kill(m_pids[i], SIGKILL);
                waitpid(m_pids[i], nullptr, 0);
            }
        }
    }

    // Forks one process per fill; each writes "P" and body(fill), or "F" and why it failed.
    void start(const uint8_t* fills, size_t count, const std::function<std::string(uint8_t)>& body) {
        const pid_t parent = getpid();
        std::fflush(stdout);
        std::fflush(stderr);
        for (size_t i = 0; i < count && i < kMax; ++i) {
            int fds[2];
            if (pipe(fds) != 0) fail("pipe() failed");
            const pid_t pid = fork();
            if (pid < 0) {
                close(fds[0]);
                close(fds[1]);
                fail("fork() failed");
            }
            if (pid == 0) {
                close(fds[0]);
                for (size_t j = 0; j < m_count; ++j)
                    close(m_fds[j]);
#ifdef __linux__
                prctl(PR_SET_PDEATHSIG, SIGKILL);
                if (getppid() != parent) _exit(1);
#endif
                std::string line;
                try {
                    line = "P";
                    line += body(fills[i]); // (not "P" + ...: g++ 12 warns falsely, -Wrestrict)
                } catch (const Failure& f) {
                    line = "F" + f.reason;
                } catch (const std::exception& e) {
                    line = std::string("Fexception: ") + e.what();
                } catch (...) {
                    line = "Funknown exception";
                }
                size_t written = 0;
                while (written < line.size()) {
                    const ssize_t n = write(fds[1], line.data() + written, line.size() - written);
                    if (n < 0 && errno == EINTR) continue;
                    if (n <= 0) break;
                    written += size_t(n);
                }
                close(fds[1]);
                _exit(0);
            }
            close(fds[1]);
            m_pids[m_count] = pid;
            m_fds[m_count] = fds[0];
            ++m_count;
        }
    }

    // Waits for process i: what its body returned, or fail() with its reason.
    std::string result(size_t i) {
        std::string text;
        char buffer[65536];
        for (;;) {
            const ssize_t n = read(m_fds[i], buffer, sizeof buffer);
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0) break;
            text.append(buffer, size_t(n));
        }
        close(m_fds[i]);
        m_fds[i] = -1;
        int status = 0;
        while (waitpid(m_pids[i], &status, 0) < 0 && errno == EINTR) {
        }
        m_pids[i] = 0;
        if (WIFSIGNALED(status)) fail(signalDescription(WTERMSIG(status)));
        if (!text.empty() && text[0] == 'F') fail(text.substr(1));
        if (text.empty() || text[0] != 'P')
            fail("a render process exited with status " + std::to_string(WEXITSTATUS(status)) +
                 " and no result");
        return text.substr(1);
    }

private:
    pid_t m_pids[kMax] = {};
    int m_fds[kMax] = {-1, -1, -1, -1};
    size_t m_count = 0;
};
} // namespace segue::plugins::validator
