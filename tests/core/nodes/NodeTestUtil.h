#pragma once
// Helpers for the built-in node tests: drive a node over a planar buffer with parameter events at
// absolute frames, in blocks of a given pattern of sizes.

#include "nodes/BuiltinNode.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace segue::test {

struct TimedParameter {
    int64_t frame;
    uint32_t id;
    double value;
};

struct RenderResult {
    std::vector<std::vector<float>> channels;
    std::vector<ProcessStatus> statuses; // one per block
};

// Processes `input` (planar) in place-copies, cycling through `blockSizes`; events are delivered in the
// block that contains their frame, with the matching frameOffset. `silentFlags` marks blocks whose input
// is all zero (computed from the data).
inline RenderResult renderNode(Node& node, const std::vector<std::vector<float>>& input,
                               const std::vector<TimedParameter>& events,
                               const std::vector<int>& blockSizes) {
    RenderResult result;
    result.channels = input; // processed in place, like the engine does
    const int channels = int(input.size());
    const int64_t frames = int64_t(input[0].size());
    size_t nextEvent = 0;
    size_t blockIndex = 0;
    std::vector<NodeEvent> blockEvents;
    blockEvents.reserve(events.size());
    for (int64_t start = 0; start < frames;) {
        const int size = int(std::min<int64_t>(blockSizes[blockIndex++ % blockSizes.size()], frames - start));
        blockEvents.clear();
        while (nextEvent < events.size() && events[nextEvent].frame < start + size) {
            NodeEvent e;
            e.type = NodeEventType::Parameter;
            e.frameOffset = int32_t(events[nextEvent].frame - start);
            e.parameterId = events[nextEvent].id;
            e.value = events[nextEvent].value;
            blockEvents.push_back(e);
            ++nextEvent;
        }
        std::vector<float*> pointers;
        bool silent = true;
        for (int c = 0; c < channels; ++c) {
            pointers.push_back(result.channels[size_t(c)].data() + start);
            for (int i = 0; i < size; ++i)
                silent = silent && pointers.back()[i] == 0.0f;
        }
        ProcessContext context;
        context.inputs = pointers.data();
        context.outputs = pointers.data();
        context.channels = channels;
        context.frames = size;
        context.events = blockEvents.data();
        context.eventCount = int(blockEvents.size());
        context.engineFrame = start;
        context.inputSilent = silent;
        result.statuses.push_back(node.process(context));
        start += size;
    }
    return result;
}

inline std::vector<float> whiteNoise(int64_t frames, uint32_t seed, float amplitude = 0.5f) {
    std::mt19937 random(seed);
    std::uniform_real_distribution<float> uniform(-amplitude, amplitude);
    std::vector<float> out(static_cast<size_t>(frames));
    for (float& x : out)
        x = uniform(random);
    return out;
}

inline std::vector<float> sineWave(double frequencyHz, int sampleRate, int64_t frames, double amplitude) {
    std::vector<float> out(static_cast<size_t>(frames));
    for (int64_t i = 0; i < frames; ++i)
        out[size_t(i)] =
            float(amplitude * std::sin(2.0 * 3.14159265358979323846 * frequencyHz * double(i) / sampleRate));
    return out;
}

inline double rms(const std::vector<float>& x, size_t begin, size_t end) {
    double sum = 0.0;
    for (size_t i = begin; i < end; ++i)
        sum += double(x[i]) * double(x[i]);
    return std::sqrt(sum / double(end - begin));
}

inline bool bitIdentical(const std::vector<std::vector<float>>& a, const std::vector<std::vector<float>>& b) {
    if (a.size() != b.size()) return false;
    for (size_t c = 0; c < a.size(); ++c) {
        if (a[c].size() != b[c].size()) return false;
        for (size_t i = 0; i < a[c].size(); ++i)
            if (std::bit_cast<uint32_t>(a[c][i]) != std::bit_cast<uint32_t>(b[c][i])) return false;
    }
    return true;
}

} // namespace segue::test
