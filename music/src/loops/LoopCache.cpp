// LoopCache: rendered loops in memory and, optionally, as raw float files on disk.
//
// Disk format (native endianness; the cache is a local accelerator, not an interchange format):
//   8 bytes magic "SEGLOOP1", u32 channels, u32 reserved, i64 frames, then frames x channels f32.
// Files are written to a temporary name and renamed, so a crash never leaves a half-written entry.
#include "segue/music/loops/LoopStretch.h"

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace segue::music {

namespace {
constexpr char kMagic[8] = {'S', 'E', 'G', 'L', 'O', 'O', 'P', '1'};
}

LoopCache::LoopCache(std::string directory) : m_directory(std::move(directory)) {
    std::error_code ec;
    if (!m_directory.empty()) std::filesystem::create_directories(m_directory, ec);
}

std::string LoopCache::diskPath(const Key& key) const {
    uint64_t semitoneBits = 0;
    std::memcpy(&semitoneBits, &key.semitones, sizeof semitoneBits);
    char name[192];
    std::snprintf(name, sizeof name, "%016llx-%lld-%lld-%016llx-%s-%dch%s%.0llx.f32",
                  static_cast<unsigned long long>(key.contentHash), static_cast<long long>(key.inputFrames),
                  static_cast<long long>(key.outputFrames), static_cast<unsigned long long>(semitoneBits),
                  toString(key.quality), key.channels, key.tempoHash ? "-tempo" : "",
                  static_cast<unsigned long long>(key.tempoHash));
    return (std::filesystem::path(m_directory) / name).string();
}

std::shared_ptr<const std::vector<float>> LoopCache::find(const Key& key) {
    std::lock_guard lock(m_mutex);
    if (auto it = m_entries.find(key); it != m_entries.end()) {
        ++m_stats.memoryHits;
        return it->second;
    }
    if (!m_directory.empty()) {
        std::ifstream file(diskPath(key), std::ios::binary);
        if (file) {
            char magic[8];
            uint32_t channels = 0, reserved = 0;
            int64_t frames = 0;
            file.read(magic, 8);
            file.read(reinterpret_cast<char*>(&channels), 4);
            file.read(reinterpret_cast<char*>(&reserved), 4);
            file.read(reinterpret_cast<char*>(&frames), 8);
            if (file && std::memcmp(magic, kMagic, 8) == 0 && int(channels) == key.channels &&
                frames == key.outputFrames) {
                auto audio = std::make_shared<std::vector<float>>(size_t(frames) * channels);
                file.read(reinterpret_cast<char*>(audio->data()),
                          std::streamsize(audio->size() * sizeof(float)));
                if (file) {
                    ++m_stats.diskHits;
                    std::shared_ptr<const std::vector<float>> shared = std::move(audio);
                    m_entries[key] = shared;
                    return shared;
                }
            }
            ++m_stats.diskErrors;
        }
    }
    ++m_stats.misses;
    return nullptr;
}

void LoopCache::store(const Key& key, std::shared_ptr<const std::vector<float>> audio) {
    std::lock_guard lock(m_mutex);
    if (!m_directory.empty() && audio) {
        const std::string path = diskPath(key);
        const std::string temporary = path + ".tmp";
        {
            std::ofstream file(temporary, std::ios::binary | std::ios::trunc);
            const uint32_t channels = uint32_t(key.channels), reserved = 0;
            const int64_t frames = key.outputFrames;
            file.write(kMagic, 8);
            file.write(reinterpret_cast<const char*>(&channels), 4);
            file.write(reinterpret_cast<const char*>(&reserved), 4);
            file.write(reinterpret_cast<const char*>(&frames), 8);
            file.write(reinterpret_cast<const char*>(audio->data()),
                       std::streamsize(audio->size() * sizeof(float)));
            if (!file) ++m_stats.diskErrors;
        }
        std::error_code ec;
        std::filesystem::rename(temporary, path, ec);
        if (ec) {
            ++m_stats.diskErrors;
            std::filesystem::remove(temporary, ec);
        } else {
            ++m_stats.diskWrites;
        }
    }
    m_entries[key] = std::move(audio);
}

void LoopCache::clearMemory() {
    std::lock_guard lock(m_mutex);
    m_entries.clear();
}

LoopCache::Stats LoopCache::stats() const {
    std::lock_guard lock(m_mutex);
    return m_stats;
}

} // namespace segue::music
