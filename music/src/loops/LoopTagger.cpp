// LoopTagger: writes acid chunks (segue loop tag, segue stretch, the demo content generator).
#include "segue/music/loops/LoopMetadata.h"

#include "SndFile.h"

#include <sndfile.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace segue::music {

namespace {

void putU32(uint8_t* p, uint32_t v) {
    for (int i = 0; i < 4; ++i)
        p[i] = uint8_t(v >> (8 * i));
}
void putU16(uint8_t* p, uint16_t v) {
    p[0] = uint8_t(v);
    p[1] = uint8_t(v >> 8);
}

std::string number(double value) {
    char text[64];
    std::snprintf(text, sizeof text, "%.6g", value);
    return text;
}

// Checks a tag against a loop of `frames` at `sampleRate`; returns the tempo to store.
Result<double> checkTag(const std::string& path, const AcidTag& tag, int64_t frames, int sampleRate) {
    auto bad = [&](const std::string& field, const std::string& expected, const std::string& found) {
        return makeError(ErrorCode::InvalidArgument, path + ": " + field + ": expected " + expected + ", found " + found);
    };
    if (tag.meterNumerator < 1 || tag.meterNumerator > 64 || tag.meterDenominator < 1 || tag.meterDenominator > 64 ||
        (tag.meterDenominator & (tag.meterDenominator - 1)) != 0)
        return bad("meter", "n/d with n in 1..64 and d a power of two up to 64",
                   std::to_string(tag.meterNumerator) + "/" + std::to_string(tag.meterDenominator));
    if (tag.rootNote && (*tag.rootNote < 0 || *tag.rootNote > 127))
        return bad("root note", "a MIDI note 0..127", std::to_string(*tag.rootNote));
    if (tag.beats < 0 || tag.beats > 65535) return bad("beats", "0..65535", std::to_string(tag.beats));
    const double derived = deriveLoopBpm(tag.beats, tag.meterDenominator, sampleRate, frames);
    if (tag.kind == LoopKind::Loop) {
        if (tag.beats < 1) return bad("beats", "at least 1 for a loop", std::to_string(tag.beats));
        if (derived < kMinLoopBpm || derived > kMaxLoopBpm)
            return bad("beats", "beats that fit the length (" + number(kMinLoopBpm) + ".." + number(kMaxLoopBpm) + " bpm)",
                       std::to_string(tag.beats) + " beats in " + std::to_string(frames) + " frames at " +
                           std::to_string(sampleRate) + " Hz = " + number(derived) + " bpm");
    }
    double bpm = tag.bpm ? *tag.bpm : derived;
    if (!tag.bpm && bpm <= 0.0) bpm = 120.0; // a one-shot without beats: ACID's default
    if (!std::isfinite(bpm) || bpm <= 0.0 || bpm > kMaxStoredBpm)
        return bad("bpm", "a tempo in (0, " + number(kMaxStoredBpm) + "]", number(bpm));
    return bpm;
}

} // namespace

std::vector<uint8_t> encodeAcidChunk(const AcidTag& tag, double bpm) {
    std::vector<uint8_t> bytes(24, 0);
    uint32_t flags = 0;
    uint16_t root = 0x3C; // ACID writes C when no root is set
    if (tag.kind == LoopKind::OneShot) flags |= 0x01;
    if (tag.rootNote) {
        flags |= 0x02;
        const int pitchClass = *tag.rootNote % 12;
        root = uint16_t(0x30 + pitchClass);
        if (*tag.rootNote >= 60 && *tag.rootNote < 72) flags |= 0x10;
    }
    if (tag.stretch && tag.kind == LoopKind::Loop) flags |= 0x04;
    putU32(bytes.data() + 0, flags);
    putU16(bytes.data() + 4, root);
    putU16(bytes.data() + 6, 0x8000);
    // offset 8: f32 0
    putU32(bytes.data() + 12, uint32_t(tag.beats));
    putU16(bytes.data() + 16, uint16_t(tag.meterDenominator));
    putU16(bytes.data() + 18, uint16_t(tag.meterNumerator));
    const float tempo = float(bpm);
    std::memcpy(bytes.data() + 20, &tempo, 4);
    return bytes;
}

namespace {

Result<void> attachAcid(detail::SndFile& out, std::vector<uint8_t>& bytes) {
    SF_CHUNK_INFO chunk{};
    std::strcpy(chunk.id, "acid");
    chunk.id_size = 4;
    chunk.datalen = unsigned(bytes.size());
    chunk.data = bytes.data();
    if (const int error = sf_set_chunk(out.get(), &chunk); error != SF_ERR_NO_ERROR)
        return makeError(ErrorCode::WriteFailed, out.path() + ": cannot add the acid chunk (" +
                                                     std::string(sf_error_number(error)) + ")");
    return {};
}

} // namespace

Result<LoopMetadata> tagLoopFile(const std::string& inputPath, const std::string& outputPath, const AcidTag& tag) {
    auto opened = detail::SndFile::openRead(inputPath);
    if (!opened) return std::move(opened).error();
    detail::SndFile& in = *opened;
    const SF_INFO& inInfo = in.info();
    const int type = inInfo.format & SF_FORMAT_TYPEMASK;
    const int subtype = inInfo.format & SF_FORMAT_SUBMASK;
    if (type != SF_FORMAT_WAV && type != SF_FORMAT_WAVEX && type != SF_FORMAT_AIFF)
        return makeError(ErrorCode::UnsupportedFormat, inputPath + ": expected a WAV or AIFF file to tag");
    const bool integer = subtype == SF_FORMAT_PCM_16 || subtype == SF_FORMAT_PCM_24 || subtype == SF_FORMAT_PCM_32 ||
                         subtype == SF_FORMAT_PCM_U8;
    const bool floating = subtype == SF_FORMAT_FLOAT || subtype == SF_FORMAT_DOUBLE;
    if (!integer && !floating)
        return makeError(ErrorCode::UnsupportedFormat,
                         inputPath + ": expected PCM 8/16/24/32-bit or float samples (the audio is copied bit-exact)");
    if (std::filesystem::exists(outputPath) && std::filesystem::equivalent(inputPath, outputPath))
        return makeError(ErrorCode::InvalidArgument, outputPath + ": the output must not be the input");

    auto bpm = checkTag(inputPath, tag, int64_t(inInfo.frames), inInfo.samplerate);
    if (!bpm) return std::move(bpm).error();

    SF_INFO outInfo{};
    outInfo.samplerate = inInfo.samplerate;
    outInfo.channels = inInfo.channels;
    outInfo.format = SF_FORMAT_WAV | subtype;
    auto created = detail::SndFile::openWrite(outputPath, outInfo);
    if (!created) return std::move(created).error();
    detail::SndFile& out = *created;

    // Chunks before any audio.
    std::vector<uint8_t> acid = encodeAcidChunk(tag, *bpm);
    if (auto attached = attachAcid(out, acid); !attached) return std::move(attached).error();
    SF_INSTRUMENT instrument{};
    if (sf_command(in.get(), SFC_GET_INSTRUMENT, &instrument, sizeof instrument) == SF_TRUE)
        sf_command(out.get(), SFC_SET_INSTRUMENT, &instrument, sizeof instrument);

    const int channels = inInfo.channels;
    constexpr sf_count_t kBlock = 4096;
    sf_count_t copied = 0;
    if (integer) {
        std::vector<int> buffer(size_t(kBlock * channels));
        for (sf_count_t got; (got = sf_readf_int(in.get(), buffer.data(), kBlock)) > 0; copied += got)
            if (sf_writef_int(out.get(), buffer.data(), got) != got)
                return makeError(ErrorCode::WriteFailed, outputPath + ": write failed");
    } else {
        std::vector<double> buffer(size_t(kBlock * channels));
        for (sf_count_t got; (got = sf_readf_double(in.get(), buffer.data(), kBlock)) > 0; copied += got)
            if (sf_writef_double(out.get(), buffer.data(), got) != got)
                return makeError(ErrorCode::WriteFailed, outputPath + ": write failed");
    }
    if (copied != inInfo.frames)
        return makeError(ErrorCode::CorruptFile, inputPath + ": body: expected " + std::to_string(inInfo.frames) +
                                                     " frames, found " + std::to_string(copied));
    if (auto closed = out.close(); !closed) return std::move(closed).error();
    return readLoopMetadata(outputPath);
}

Result<void> writeLoopWav(const std::string& outputPath, const float* interleaved, int64_t frames, int channels,
                          int sampleRate, LoopSampleFormat format, const AcidTag& tag) {
    auto bpm = checkTag(outputPath, tag, frames, sampleRate);
    if (!bpm) return std::move(bpm).error();
    SF_INFO info{};
    info.samplerate = sampleRate;
    info.channels = channels;
    info.format = SF_FORMAT_WAV | (format == LoopSampleFormat::Int16   ? SF_FORMAT_PCM_16
                                   : format == LoopSampleFormat::Int24 ? SF_FORMAT_PCM_24
                                                                       : SF_FORMAT_FLOAT);
    auto created = detail::SndFile::openWrite(outputPath, info);
    if (!created) return std::move(created).error();
    detail::SndFile& out = *created;
    std::vector<uint8_t> acid = encodeAcidChunk(tag, *bpm);
    if (auto attached = attachAcid(out, acid); !attached) return std::move(attached).error();
    sf_command(out.get(), SFC_SET_CLIPPING, nullptr, SF_TRUE);
    if (sf_writef_float(out.get(), interleaved, frames) != frames)
        return makeError(ErrorCode::WriteFailed, outputPath + ": write failed");
    return out.close();
}

} // namespace segue::music
