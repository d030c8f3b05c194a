// LoopMetadata: acid / basc / smpl through libsndfile, tempo derivation, validation and note names.
#include "segue/music/loops/LoopMetadata.h"

#include "SndFile.h"

#include <sndfile.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace segue::music {

namespace {

std::string number(double value) {
    if (std::isnan(value)) return "nan";
    if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
    char text[64];
    std::snprintf(text, sizeof text, "%.6g", value);
    return text;
}

Error malformed(const std::string& path, const std::string& field, const std::string& expected,
                const std::string& found) {
    return makeError(ErrorCode::CorruptFile, path + ": " + field + ": expected " + expected + ", found " + found);
}

uint32_t readU32(const uint8_t* p) { return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24; }
uint16_t readU16(const uint8_t* p) { return uint16_t(p[0] | p[1] << 8); }

bool powerOfTwo(int value) { return value > 0 && (value & (value - 1)) == 0; }

struct FieldLabels {
    std::string beats, tempo, meter, root, region;
};

Result<void> validateWithLabels(const LoopMetadata& m, const FieldLabels& labels) {
    if (m.chunk == LoopChunk::Acid &&
        (!std::isfinite(m.storedBpm) || m.storedBpm <= 0.0 || m.storedBpm > kMaxStoredBpm))
        return malformed(m.path, labels.tempo, "a tempo in (0, " + number(kMaxStoredBpm) + "] bpm",
                         number(m.storedBpm));
    if (m.rootNote && (*m.rootNote < 0 || *m.rootNote > 127))
        return malformed(m.path, labels.root, "a MIDI note 0..127", std::to_string(*m.rootNote));
    if (m.loopStartFrame < 0 || m.loopEndFrame > m.fileFrames || m.loopEndFrame <= m.loopStartFrame)
        return malformed(m.path, labels.region, "a loop inside 0.." + std::to_string(m.fileFrames) + " frames",
                         std::to_string(m.loopStartFrame) + ".." + std::to_string(m.loopEndFrame));
    if (m.kind == LoopKind::OneShot) return {};
    if (m.meterNumerator < 1 || m.meterNumerator > 64 || !powerOfTwo(m.meterDenominator) || m.meterDenominator > 64)
        return malformed(m.path, labels.meter, "a meter n/d with n in 1..64 and d a power of two up to 64",
                         std::to_string(m.meterNumerator) + "/" + std::to_string(m.meterDenominator));
    if (m.beats < 1 || m.beats > 65535)
        return malformed(m.path, labels.beats, "1..65535 beats for a loop", std::to_string(m.beats));
    if (!std::isfinite(m.bpm) || m.bpm < kMinLoopBpm || m.bpm > kMaxLoopBpm)
        return malformed(m.path, labels.beats,
                         "beats that fit the length (" + number(kMinLoopBpm) + ".." + number(kMaxLoopBpm) + " bpm)",
                         std::to_string(m.beats) + " beats in " + std::to_string(m.loopFrames()) + " frames at " +
                             std::to_string(m.sampleRate) + " Hz = " + number(m.bpm) + " bpm");
    return {};
}

FieldLabels labelsFor(const LoopMetadata& m, const LoopOverrides& o) {
    const std::string chunk = m.chunk == LoopChunk::Acid ? "acid chunk" : m.chunk == LoopChunk::Basc ? "basc chunk" : "loop";
    FieldLabels l;
    l.beats = o.beats ? "overrides: beats" : chunk + ": beats";
    l.tempo = chunk + ": tempo";
    l.meter = (o.meterNumerator || o.meterDenominator) ? "overrides: meter" : chunk + ": meter";
    l.root = o.rootNote ? "overrides: root note" : chunk + ": root note";
    l.region = (o.loopStartFrame || o.loopEndFrame) ? "overrides: loop points" : "smpl chunk: loop points";
    return l;
}

} // namespace

double deriveLoopBpm(int beats, int meterDenominator, int sampleRate, int64_t frames) noexcept {
    if (beats <= 0 || frames <= 0 || meterDenominator <= 0 || sampleRate <= 0) return 0.0;
    return double(beats) * (4.0 / double(meterDenominator)) * 60.0 * double(sampleRate) / double(frames);
}

Result<void> validateLoopMetadata(const LoopMetadata& metadata) {
    return validateWithLabels(metadata, labelsFor(metadata, {}));
}

Result<LoopMetadata> readLoopMetadata(const std::string& path, const LoopOverrides& overrides) {
    auto opened = detail::SndFile::openRead(path);
    if (!opened) return std::move(opened).error();
    detail::SndFile& file = *opened;
    const SF_INFO& info = file.info();

    LoopMetadata m;
    m.path = path;
    m.sampleRate = info.samplerate;
    m.channels = info.channels;
    m.fileFrames = int64_t(info.frames);
    const int type = info.format & SF_FORMAT_TYPEMASK;

    SF_LOOP_INFO loopInfo{};
    const bool hasLoopInfo = sf_command(file.get(), SFC_GET_LOOP_INFO, &loopInfo, sizeof loopInfo) == SF_TRUE;

    // The raw acid chunk, for the flags SFC_GET_LOOP_INFO drops.
    std::vector<uint8_t> acid;
    if (type == SF_FORMAT_WAV || type == SF_FORMAT_WAVEX) acid = file.chunk("acid");
    if (!acid.empty() && acid.size() < 24)
        return malformed(path, "acid chunk", "24 bytes", std::to_string(acid.size()) + " bytes");

    if (!acid.empty()) {
        m.chunk = LoopChunk::Acid;
        const uint32_t flags = readU32(acid.data());
        m.flags = AcidFlags{.oneShot = (flags & 0x01) != 0,
                            .rootNoteSet = (flags & 0x02) != 0,
                            .stretch = (flags & 0x04) != 0,
                            .diskBased = (flags & 0x08) != 0,
                            .highOctave = (flags & 0x10) != 0,
                            .raw = flags};
        if (hasLoopInfo) {
            m.kind = loopInfo.loop_mode == SF_LOOP_NONE ? LoopKind::OneShot : LoopKind::Loop;
            m.beats = loopInfo.num_beats;
            m.meterNumerator = loopInfo.time_sig_num;
            m.meterDenominator = loopInfo.time_sig_den;
            // The tempo comes from the raw bytes: libsndfile turns a NaN tempo into inf.
            float tempo;
            std::memcpy(&tempo, acid.data() + 20, 4);
            m.storedBpm = tempo;
            if (loopInfo.root_key >= 0) m.rootNote = loopInfo.root_key + (m.flags.highOctave ? 12 : 0);
        } else {
            // libsndfile did not parse it: read the same fields from the raw bytes.
            m.kind = m.flags.oneShot ? LoopKind::OneShot : LoopKind::Loop;
            m.beats = int(readU32(acid.data() + 12));
            m.meterDenominator = readU16(acid.data() + 16);
            m.meterNumerator = readU16(acid.data() + 18);
            float tempo;
            std::memcpy(&tempo, acid.data() + 20, 4);
            m.storedBpm = tempo;
            if (m.flags.rootNoteSet) m.rootNote = readU16(acid.data() + 4) + (m.flags.highOctave ? 12 : 0);
        }
    } else if (hasLoopInfo && (type == SF_FORMAT_AIFF)) {
        m.chunk = LoopChunk::Basc;
        m.kind = loopInfo.loop_mode == SF_LOOP_NONE ? LoopKind::OneShot : LoopKind::Loop;
        m.beats = loopInfo.num_beats;
        m.meterNumerator = loopInfo.time_sig_num;
        m.meterDenominator = loopInfo.time_sig_den;
        if (loopInfo.root_key >= 0) m.rootNote = loopInfo.root_key;
    }

    SF_INSTRUMENT instrument{};
    if (sf_command(file.get(), SFC_GET_INSTRUMENT, &instrument, sizeof instrument) == SF_TRUE) {
        if (instrument.basenote > 0) m.sampleBaseNote = int(instrument.basenote);
        for (int i = 0; i < std::min(instrument.loop_count, 16); ++i) {
            const auto& loop = instrument.loops[i];
            const int mode = loop.mode == SF_LOOP_ALTERNATING ? 1 : loop.mode == SF_LOOP_BACKWARD ? 2 : 0;
            m.sampleLoops.push_back({int64_t(loop.start), int64_t(loop.end), mode, loop.count});
        }
    }

    m.loopStartFrame = 0;
    m.loopEndFrame = m.fileFrames;
    for (const SampleLoop& loop : m.sampleLoops)
        if (loop.mode == 0 && loop.endFrame > loop.startFrame) {
            m.loopStartFrame = loop.startFrame;
            m.loopEndFrame = loop.endFrame;
            break;
        }

    if (overrides.kind) m.kind = *overrides.kind;
    if (overrides.beats) m.beats = *overrides.beats;
    if (overrides.meterNumerator) m.meterNumerator = *overrides.meterNumerator;
    if (overrides.meterDenominator) m.meterDenominator = *overrides.meterDenominator;
    if (overrides.rootNote) m.rootNote = *overrides.rootNote;
    if (overrides.clearRootNote) m.rootNote.reset();
    if (overrides.loopStartFrame) m.loopStartFrame = *overrides.loopStartFrame;
    if (overrides.loopEndFrame) m.loopEndFrame = *overrides.loopEndFrame;
    // Overrides may turn a plain file into a loop.
    if (m.chunk == LoopChunk::None && overrides.kind && *overrides.kind == LoopKind::Loop) m.kind = LoopKind::Loop;

    m.bpm = deriveLoopBpm(m.beats, m.meterDenominator, m.sampleRate, m.loopFrames());
    if (auto valid = validateWithLabels(m, labelsFor(m, overrides)); !valid) return std::move(valid).error();
    return m;
}

// ---- keys -----------------------------------------------------------------------------------------

Result<int> parseNoteName(const std::string& text) {
    auto bad = [&] {
        return makeError(ErrorCode::InvalidArgument,
                         "note '" + text + "': expected a note name such as C, F#, Bb or A3");
    };
    if (text.empty()) return bad();
    static constexpr int kPitchClass[] = {9, 11, 0, 2, 4, 5, 7}; // A B C D E F G
    const char letter = char(std::toupper(static_cast<unsigned char>(text[0])));
    if (letter < 'A' || letter > 'G') return bad();
    int pitchClass = kPitchClass[letter - 'A'];
    size_t i = 1;
    while (i < text.size() && (text[i] == '#' || text[i] == 'b')) {
        pitchClass += text[i] == '#' ? 1 : -1;
        ++i;
    }
    if (i == text.size()) return 48 + ((pitchClass % 12) + 12) % 12;
    int octave = 0;
    try {
        size_t used = 0;
        octave = std::stoi(text.substr(i), &used);
        if (i + used != text.size()) return bad();
    } catch (...) {
        return bad();
    }
    const int midi = (octave + 1) * 12 + pitchClass;
    if (midi < 0 || midi > 127) return bad();
    return midi;
}

std::string noteName(int midiNote) {
    static const char* kNames[] = {"C", "C#", "D", "D#", "E", "F", "F#", "G", "G#", "A", "A#", "B"};
    const int pitchClass = ((midiNote % 12) + 12) % 12;
    const int octave = (midiNote - pitchClass) / 12 - 1;
    return std::string(kNames[pitchClass]) + std::to_string(octave);
}

int smallestInterval(int fromNote, int toNote) noexcept {
    int d = ((toNote - fromNote) % 12 + 12) % 12;
    if (d > 5) d -= 12;
    return d;
}

} // namespace segue::music
