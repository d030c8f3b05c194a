// LoopStretch: sources, tempo arithmetic, prepareLoop and Engine registration.
#include "segue/music/loops/LoopStretch.h"

#include "RubberBandOffline.h"

#include "segue/core/AudioFile.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>

namespace segue::music {

namespace {

constexpr uint64_t kFnvOffset = 0xcbf29ce484222325ull;
constexpr uint64_t kFnvPrime = 0x100000001b3ull;

uint64_t fnv1a(uint64_t hash, const void* data, size_t bytes) {
    const auto* p = static_cast<const uint8_t*>(data);
    for (size_t i = 0; i < bytes; ++i) {
        hash ^= p[i];
        hash *= kFnvPrime;
    }
    return hash;
}

template <class T> uint64_t fnv1aValue(uint64_t hash, T value) {
    return fnv1a(hash, &value, sizeof value);
}

uint64_t foldMetadata(uint64_t hash, const LoopMetadata& m) {
    hash = fnv1aValue(hash, m.loopStartFrame);
    hash = fnv1aValue(hash, m.loopEndFrame);
    hash = fnv1aValue(hash, m.beats);
    hash = fnv1aValue(hash, m.meterNumerator);
    hash = fnv1aValue(hash, m.meterDenominator);
    hash = fnv1aValue(hash, m.sampleRate);
    hash = fnv1aValue(hash, m.channels);
    return hash;
}

std::string number(double value) {
    char text[64];
    std::snprintf(text, sizeof text, "%.6g", value);
    return text;
}

} // namespace

const char* toString(StretchQuality quality) noexcept {
    switch (quality) {
    case StretchQuality::Fast:
        return "fast";
    case StretchQuality::Finer:
        return "finer";
    case StretchQuality::Short:
        return "short";
    }
    return "?";
}

Result<StretchQuality> parseStretchQuality(const std::string& text) {
    if (text == "fast") return StretchQuality::Fast;
    if (text == "finer") return StretchQuality::Finer;
    if (text == "short") return StretchQuality::Short;
    return makeError(ErrorCode::InvalidArgument,
                     "quality: expected fast, finer or short, found '" + text + "'");
}

Result<LoopSource> loadLoopSource(const std::string& path, const LoopOverrides& overrides) {
    auto metadata = readLoopMetadata(path, overrides);
    if (!metadata) return std::move(metadata).error();
    auto decoded = decodeAudioFile(path);
    if (!decoded) return std::move(decoded).error();
    const int channels = decoded->info.channels;
    const LoopMetadata& m = *metadata;
    auto audio = std::make_shared<std::vector<float>>(decoded->samples.begin() + m.loopStartFrame * channels,
                                                      decoded->samples.begin() + m.loopEndFrame * channels);
    uint64_t hash = kFnvOffset;
    std::ifstream file(path, std::ios::binary);
    char buffer[65536];
    while (file.read(buffer, sizeof buffer) || file.gcount() > 0)
        hash = fnv1a(hash, buffer, size_t(file.gcount()));
    LoopSource source;
    source.metadata = *metadata;
    source.audio = std::move(audio);
    source.contentHash = foldMetadata(hash, source.metadata);
    return source;
}

LoopSource makeLoopSource(std::vector<float> interleaved, LoopMetadata metadata) {
    LoopSource source;
    if (metadata.channels <= 0) metadata.channels = 1;
    metadata.fileFrames = int64_t(interleaved.size()) / metadata.channels;
    if (metadata.loopEndFrame <= metadata.loopStartFrame) {
        metadata.loopStartFrame = 0;
        metadata.loopEndFrame = metadata.fileFrames;
    }
    if (metadata.bpm <= 0.0)
        metadata.bpm = deriveLoopBpm(metadata.beats, metadata.meterDenominator, metadata.sampleRate,
                                     metadata.loopFrames());
    uint64_t hash = fnv1a(kFnvOffset, interleaved.data(), interleaved.size() * sizeof(float));
    source.contentHash = foldMetadata(hash, metadata);
    source.metadata = std::move(metadata);
    source.audio = std::make_shared<const std::vector<float>>(std::move(interleaved));
    return source;
}

double transposeSemitones(const LoopMetadata& metadata, const Transpose& transpose) noexcept {
    if (metadata.kind == LoopKind::OneShot || !metadata.rootNote) return 0.0;
    switch (transpose.mode) {
    case Transpose::Mode::None:
        return 0.0;
    case Transpose::Mode::ToKey:
        return double(smallestInterval(*metadata.rootNote, transpose.targetNote));
    case Transpose::Mode::Semitones:
        return transpose.semitones;
    }
    return 0.0;
}

double exactLoopFrames(double quarterNotes, double bpm, int sampleRate) noexcept {
    return bpm > 0.0 ? quarterNotes * 60.0 * double(sampleRate) / bpm : 0.0;
}

int64_t repetitionStartFrame(double exactFrames, int64_t k) noexcept {
    return int64_t(std::llround(double(k) * exactFrames));
}

int64_t repetitionFrames(double exactFrames, int64_t k) noexcept {
    return repetitionStartFrame(exactFrames, k + 1) - repetitionStartFrame(exactFrames, k);
}

namespace {

// What a prepared loop says of itself, before its audio.
std::shared_ptr<PreparedLoop> describeLoop(const LoopMetadata& m, double targetBpm, double semitones,
                                           StretchQuality quality) {
    auto loop = std::make_shared<PreparedLoop>();
    loop->channels = m.channels;
    loop->sampleRate = m.sampleRate;
    loop->kind = m.kind;
    loop->beats = m.beats;
    loop->meterNumerator = m.meterNumerator;
    loop->meterDenominator = m.meterDenominator;
    loop->sourceBpm = m.bpm;
    loop->targetBpm = targetBpm;
    loop->quality = quality;
    loop->semitones = semitones;
    loop->rootNote = m.rootNote;
    if (m.rootNote && semitones != 0.0) loop->rootNote = *m.rootNote + int(std::lround(semitones));
    return loop;
}

} // namespace

Result<std::shared_ptr<const PreparedLoop>> prepareLoop(const LoopSource& source, double targetBpm,
                                                        const Transpose& transpose, StretchQuality quality,
                                                        LoopCache& cache) {
    const LoopMetadata& m = source.metadata;
    if (!source.audio || source.frames() <= 0)
        return makeError(ErrorCode::InvalidArgument, m.path + ": the loop source holds no audio");
    if (!std::isfinite(targetBpm) || targetBpm < kMinLoopBpm || targetBpm > kMaxLoopBpm)
        return makeError(ErrorCode::InvalidArgument, m.path + ": target tempo: expected " +
                                                         number(kMinLoopBpm) + ".." + number(kMaxLoopBpm) +
                                                         " bpm, found " + number(targetBpm));
    const double semitones = transposeSemitones(m, transpose);
    if (!std::isfinite(semitones) || std::abs(semitones) > 24.0)
        return makeError(ErrorCode::InvalidArgument,
                         m.path + ": transposition: expected -24..24 semitones, found " + number(semitones));

    auto loop = describeLoop(m, targetBpm, semitones, quality);

    const int64_t inputFrames = source.frames();
    if (m.kind == LoopKind::OneShot) {
        loop->name = m.path + " (one-shot)";
        loop->audio = source.audio;
        loop->frames = inputFrames;
        loop->exactFrames = double(inputFrames);
        loop->targetBpm = m.bpm;
        loop->passthrough = true;
        return std::shared_ptr<const PreparedLoop>(std::move(loop));
    }

    loop->exactFrames = exactLoopFrames(m.quarterNotes(), targetBpm, m.sampleRate);
    loop->frames = std::llround(loop->exactFrames);
    loop->timeRatio = double(loop->frames) / double(inputFrames);
    char settings[160];
    std::snprintf(settings, sizeof settings, " @ %.3f bpm %+.2f st %s", targetBpm, semitones,
                  toString(quality));
    loop->name = m.path + settings;
    if (loop->frames == inputFrames && semitones == 0.0) {
        loop->audio = source.audio; // native tempo and key: not processed at all
        loop->passthrough = true;
        return std::shared_ptr<const PreparedLoop>(std::move(loop));
    }

    const LoopCache::Key key{.contentHash = source.contentHash,
                             .inputFrames = inputFrames,
                             .outputFrames = loop->frames,
                             .semitones = semitones,
                             .quality = quality,
                             .channels = m.channels};
    if (auto cached = cache.find(key)) {
        loop->audio = std::move(cached);
        loop->fromCache = true;
        return std::shared_ptr<const PreparedLoop>(std::move(loop));
    }
    auto rendered = std::make_shared<const std::vector<float>>(
        detail::renderSeamlessLoop(source.audio->data(), inputFrames, m.channels, m.sampleRate, loop->frames,
                                   std::exp2(semitones / 12.0), quality));
    cache.store(key, rendered);
    loop->audio = std::move(rendered);
    return std::shared_ptr<const PreparedLoop>(std::move(loop));
}

Result<std::shared_ptr<const PreparedLoop>> prepareLoopAlongTempo(const LoopSource& source,
                                                                  const TempoMap& tempo, double fromBeat,
                                                                  double toBeat, const Transpose& transpose,
                                                                  StretchQuality quality, LoopCache& cache) {
    const LoopMetadata& m = source.metadata;
    if (!source.audio || source.frames() <= 0)
        return makeError(ErrorCode::InvalidArgument, m.path + ": the loop source holds no audio");
    if (m.kind != LoopKind::Loop || m.quarterNotes() <= 0.0)
        return makeError(ErrorCode::InvalidArgument, m.path + ": only a loop with beats follows a tempo map");
    if (!(std::isfinite(fromBeat) && std::isfinite(toBeat) && toBeat > fromBeat))
        return makeError(ErrorCode::InvalidArgument, m.path + ": beat range: expected from < to, found " +
                                                         number(fromBeat) + ".." + number(toBeat));
    // The tempo at the ends of the range and at every point inside it (ramps are monotonic between).
    std::vector<double> tempi{tempo.bpmAtBeat(fromBeat), tempo.bpmAtBeat(toBeat)};
    for (const TempoPoint& p : tempo.points())
        if (p.beat > fromBeat && p.beat < toBeat) {
            tempi.push_back(p.bpm);
            if (p.rampBeats > 0.0) tempi.push_back(p.rampToBpm);
        }
    for (double bpm : tempi)
        if (!std::isfinite(bpm) || bpm < kMinLoopBpm || bpm > kMaxLoopBpm)
            return makeError(ErrorCode::InvalidArgument,
                             m.path + ": tempo along the cue: expected " + number(kMinLoopBpm) + ".." +
                                 number(kMaxLoopBpm) + " bpm, found " + number(bpm));
    const double semitones = transposeSemitones(m, transpose);
    if (!std::isfinite(semitones) || std::abs(semitones) > 24.0)
        return makeError(ErrorCode::InvalidArgument,
                         m.path + ": transposition: expected -24..24 semitones, found " + number(semitones));
    const MusicClock clock(tempo, MeterMap{}, m.sampleRate, 0, fromBeat);
    const double beats = toBeat - fromBeat;
    const auto frameOfBeat = [&clock, fromBeat](double t) { return clock.frameOfBeat(fromBeat + t); };
    const int64_t outputFrames = frameOfBeat(beats);
    if (double(outputFrames) > 3600.0 * m.sampleRate)
        return makeError(ErrorCode::InvalidArgument,
                         m.path + ": " + number(beats) + " beats along the tempo map last more than an hour");

    auto loop = describeLoop(m, tempo.bpmAtBeat(fromBeat), semitones, quality);
    loop->frames = outputFrames;
    loop->exactFrames = double(outputFrames);
    loop->followsTempo = true;
    const double inputFrames = beats * double(source.frames()) / m.quarterNotes();
    loop->timeRatio = double(outputFrames) / inputFrames;
    char settings[200];
    std::snprintf(settings, sizeof settings, " along the tempo map, beats %.6g..%.6g %+.2f st %s", fromBeat,
                  toBeat, semitones, toString(quality));
    loop->name = m.path + settings;

    uint64_t tempoHash = fnv1aValue(fnv1aValue(kFnvOffset, fromBeat), toBeat);
    for (const TempoPoint& p : tempo.points())
        tempoHash = fnv1aValue(fnv1aValue(fnv1aValue(fnv1aValue(tempoHash, p.beat), p.bpm), p.rampToBpm),
                               p.rampBeats);
    if (tempoHash == 0) tempoHash = 1;
    const LoopCache::Key key{.contentHash = source.contentHash,
                             .inputFrames = source.frames(),
                             .outputFrames = outputFrames,
                             .semitones = semitones,
                             .quality = quality,
                             .channels = m.channels,
                             .tempoHash = tempoHash};
    if (auto cached = cache.find(key)) {
        loop->audio = std::move(cached);
        loop->fromCache = true;
        return std::shared_ptr<const PreparedLoop>(std::move(loop));
    }
    auto rendered = std::make_shared<const std::vector<float>>(detail::renderLoopAlongTempo(
        source.audio->data(), source.frames(), m.quarterNotes(), m.channels, m.sampleRate, beats, frameOfBeat,
        kTempoSegmentsPerBeat, std::exp2(semitones / 12.0), quality));
    cache.store(key, rendered);
    loop->audio = std::move(rendered);
    return std::shared_ptr<const PreparedLoop>(std::move(loop));
}

Result<SoundHandle> registerPreparedLoop(Engine& engine, const PreparedLoop& loop) {
    if (!loop.audio) return makeError(ErrorCode::InvalidArgument, loop.name + ": no audio");
    return engine.loadSoundFromMemory(*loop.audio, loop.channels, loop.sampleRate, loop.name);
}

} // namespace segue::music
