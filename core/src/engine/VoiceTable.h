#pragma once
// VoiceIdMap: voice id -> slot index, owned by the audio thread. Open addressing with linear probing
// and backward-shift deletion in storage allocated once; lookups of unknown ids return -1.

#include <cstdint>
#include <vector>

namespace segue::detail {

class VoiceIdMap {
public:
    explicit VoiceIdMap(int slots) {
        size_t size = 16;
        while (size < size_t(slots) * 2) size <<= 1;
        m_keys.assign(size, 0);
        m_values.assign(size, -1);
        m_mask = size - 1;
    }
    // [audio]
    int find(uint32_t id) const noexcept {
        if (id == 0) return -1;
        for (size_t i = hash(id);; i = (i + 1) & m_mask) {
            if (m_keys[i] == id) return m_values[i];
            if (m_keys[i] == 0) return -1;
        }
    }
    // [audio] The map never holds more than `slots` ids, so there is always a free bucket.
    void insert(uint32_t id, int slot) noexcept {
        size_t i = hash(id);
        while (m_keys[i] != 0 && m_keys[i] != id) i = (i + 1) & m_mask;
        m_keys[i] = id;
        m_values[i] = slot;
    }
    // [audio]
    void erase(uint32_t id) noexcept {
        size_t i = hash(id);
        while (m_keys[i] != id) {
            if (m_keys[i] == 0) return;
            i = (i + 1) & m_mask;
        }
        // Backward-shift: pull later members of the probe run into the hole.
        size_t hole = i;
        for (size_t j = (hole + 1) & m_mask; m_keys[j] != 0; j = (j + 1) & m_mask) {
            const size_t home = hash(m_keys[j]);
            const bool movable = ((j - home) & m_mask) >= ((j - hole) & m_mask);
            if (movable) {
                m_keys[hole] = m_keys[j];
                m_values[hole] = m_values[j];
                hole = j;
            }
        }
        m_keys[hole] = 0;
        m_values[hole] = -1;
    }

private:
    size_t hash(uint32_t id) const noexcept { return (size_t(id) * 0x9E3779B97F4A7C15ull >> 17) & m_mask; }
    std::vector<uint32_t> m_keys;
    std::vector<int> m_values;
    size_t m_mask = 0;
};

} // namespace segue::detail
