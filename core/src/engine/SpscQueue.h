#pragma once
// Fixed-capacity single-producer / single-consumer queue. Indices are published with release and read
// with acquire on the indices themselves (no standalone fences, which ThreadSanitizer cannot see).
// push() on a full queue returns false (the caller counts it); it never blocks. Storage is allocated
// once, in the constructor, on the control thread.

#include <atomic>
#include <cstddef>
#include <memory>
#include <new>
#include <type_traits>

namespace segue::detail {

template <class T> class SpscQueue {
    static_assert(std::is_trivially_copyable_v<T>, "queue items are copied on the audio thread");

public:
    explicit SpscQueue(size_t capacity) : m_capacity(capacity + 1), m_items(new T[capacity + 1]) {}

    // [producer]
    bool push(const T& item) noexcept {
        const size_t tail = m_tail.load(std::memory_order_relaxed);
        size_t next = tail + 1;
        if (next == m_capacity) next = 0;
        if (next == m_head.load(std::memory_order_acquire)) return false;
        m_items[tail] = item;
        m_tail.store(next, std::memory_order_release);
        return true;
    }

    // [consumer]
    bool pop(T& item) noexcept {
        const size_t head = m_head.load(std::memory_order_relaxed);
        if (head == m_tail.load(std::memory_order_acquire)) return false;
        item = m_items[head];
        size_t next = head + 1;
        if (next == m_capacity) next = 0;
        m_head.store(next, std::memory_order_release);
        return true;
    }

    // [consumer] Reads the front without removing it.
    const T* peek() const noexcept {
        const size_t head = m_head.load(std::memory_order_relaxed);
        if (head == m_tail.load(std::memory_order_acquire)) return nullptr;
        return &m_items[head];
    }

    // [any] Approximate when called from a third thread.
    bool empty() const noexcept {
        return m_head.load(std::memory_order_acquire) == m_tail.load(std::memory_order_acquire);
    }
    size_t capacity() const noexcept { return m_capacity - 1; }

private:
    const size_t m_capacity;
    std::unique_ptr<T[]> m_items;
    alignas(64) std::atomic<size_t> m_head{0}; // consumer
    alignas(64) std::atomic<size_t> m_tail{0}; // producer
};

} // namespace segue::detail
