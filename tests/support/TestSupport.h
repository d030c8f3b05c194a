#pragma once
// Helpers shared by the test suite: temporary folders, synthetic audio files, paths into the tree.

#include <cstdint>
#include <string>
#include <vector>

namespace segue::test {

// A fresh, empty folder under the build tree's test scratch space, unique per call.
std::string makeTempDir(const std::string& tag);
// Source-tree path: sourcePath("content/demo.json").
std::string sourcePath(const std::string& relative);
// Writes interleaved float samples as a 32-bit float WAV (or 16-bit PCM when pcm16). Aborts the test on failure.
void writeWav(const std::string& path, const std::vector<float>& interleaved, int channels, int sampleRate,
              bool pcm16 = false);
// A sine: frames of `channels` identical channels, amplitude `amplitude`.
std::vector<float> sine(double frequencyHz, int sampleRate, int64_t frames, int channels = 1,
                        double amplitude = 0.5);
// Writes raw bytes to a file.
void writeBytes(const std::string& path, const std::string& bytes);

} // namespace segue::test
