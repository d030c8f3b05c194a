// Names of libsndfile formats and the checked open shared by probe, decode and the streaming reader.

#include "io/SndfileSupport.h"

#include "io/ContainerHeader.h"

#include "segue/core/Threading.h"

#include <cassert>
#include <cstdio>
#include <filesystem>
#include <system_error>

namespace segue::io {

const char* containerName(int majorFormat) noexcept {
    switch (majorFormat) {
    case SF_FORMAT_WAV:
        return "WAV";
    case SF_FORMAT_WAVEX:
        return "WAVEX";
    case SF_FORMAT_RF64:
        return "RF64";
    case SF_FORMAT_W64:
        return "W64";
    case SF_FORMAT_AIFF:
        return "AIFF";
    case SF_FORMAT_FLAC:
        return "FLAC";
    case SF_FORMAT_OGG:
        return "OGG";
    case SF_FORMAT_CAF:
        return "CAF";
    case SF_FORMAT_AU:
        return "AU";
    case SF_FORMAT_MPEG:
        return "MPEG";
    case SF_FORMAT_RAW:
        return "RAW";
    case SF_FORMAT_PAF:
        return "PAF";
    case SF_FORMAT_SVX:
        return "SVX";
    case SF_FORMAT_NIST:
        return "NIST";
    case SF_FORMAT_VOC:
        return "VOC";
    case SF_FORMAT_IRCAM:
        return "IRCAM";
    case SF_FORMAT_MAT4:
        return "MAT4";
    case SF_FORMAT_MAT5:
        return "MAT5";
    case SF_FORMAT_PVF:
        return "PVF";
    case SF_FORMAT_XI:
        return "XI";
    case SF_FORMAT_HTK:
        return "HTK";
    case SF_FORMAT_SDS:
        return "SDS";
    case SF_FORMAT_AVR:
        return "AVR";
    case SF_FORMAT_SD2:
        return "SD2";
    case SF_FORMAT_WVE:
        return "WVE";
    case SF_FORMAT_MPC2K:
        return "MPC2K";
    default:
        return nullptr;
    }
}

const char* encodingName(int subFormat) noexcept {
    switch (subFormat) {
    case SF_FORMAT_PCM_S8:
        return "PCM_S8";
    case SF_FORMAT_PCM_16:
        return "PCM_16";
    case SF_FORMAT_PCM_24:
        return "PCM_24";
    case SF_FORMAT_PCM_32:
        return "PCM_32";
    case SF_FORMAT_PCM_U8:
        return "PCM_U8";
    case SF_FORMAT_FLOAT:
        return "FLOAT";
    case SF_FORMAT_DOUBLE:
        return "DOUBLE";
    case SF_FORMAT_ULAW:
        return "ULAW";
    case SF_FORMAT_ALAW:
        return "ALAW";
    case SF_FORMAT_IMA_ADPCM:
        return "IMA_ADPCM";
    case SF_FORMAT_MS_ADPCM:
        return "MS_ADPCM";
    case SF_FORMAT_GSM610:
        return "GSM610";
    case SF_FORMAT_VOX_ADPCM:
        return "VOX_ADPCM";
    case SF_FORMAT_NMS_ADPCM_16:
        return "NMS_ADPCM_16";
    case SF_FORMAT_NMS_ADPCM_24:
        return "NMS_ADPCM_24";
    case SF_FORMAT_NMS_ADPCM_32:
        return "NMS_ADPCM_32";
    case SF_FORMAT_G721_32:
        return "G721_32";
    case SF_FORMAT_G723_24:
        return "G723_24";
    case SF_FORMAT_G723_40:
        return "G723_40";
    case SF_FORMAT_DWVW_12:
        return "DWVW_12";
    case SF_FORMAT_DWVW_16:
        return "DWVW_16";
    case SF_FORMAT_DWVW_24:
        return "DWVW_24";
    case SF_FORMAT_DWVW_N:
        return "DWVW_N";
    case SF_FORMAT_DPCM_8:
        return "DPCM_8";
    case SF_FORMAT_DPCM_16:
        return "DPCM_16";
    case SF_FORMAT_VORBIS:
        return "VORBIS";
    case SF_FORMAT_OPUS:
        return "OPUS";
    case SF_FORMAT_ALAC_16:
        return "ALAC_16";
    case SF_FORMAT_ALAC_20:
        return "ALAC_20";
    case SF_FORMAT_ALAC_24:
        return "ALAC_24";
    case SF_FORMAT_ALAC_32:
        return "ALAC_32";
    case SF_FORMAT_MPEG_LAYER_I:
        return "MPEG_LAYER_I";
    case SF_FORMAT_MPEG_LAYER_II:
        return "MPEG_LAYER_II";
    case SF_FORMAT_MPEG_LAYER_III:
        return "MPEG_LAYER_III";
    default:
        return nullptr;
    }
}

int bytesPerSample(int subFormat) noexcept {
    switch (subFormat) {
    case SF_FORMAT_PCM_S8:
    case SF_FORMAT_PCM_U8:
    case SF_FORMAT_ULAW:
    case SF_FORMAT_ALAW:
        return 1;
    case SF_FORMAT_PCM_16:
        return 2;
    case SF_FORMAT_PCM_24:
        return 3;
    case SF_FORMAT_PCM_32:
    case SF_FORMAT_FLOAT:
        return 4;
    case SF_FORMAT_DOUBLE:
        return 8;
    default:
        return 0;
    }
}

namespace {

std::string hex(int value) {
    char text[16];
    std::snprintf(text, sizeof text, "0x%04x", unsigned(value));
    return text;
}

// libsndfile's open failures: its own message, classified. A system error (permissions, I/O) means the
// file cannot be read; an unrecognised container or encoding means it is not audio Segue can decode;
// anything else is a container libsndfile recognised whose header it could not make sense of.
Error openFailure(const std::string& path) {
    const int code = sf_error(nullptr);
    const std::string message = path + ": libsndfile cannot open it: " + sf_strerror(nullptr);
    switch (code) {
    case SF_ERR_SYSTEM:
        return makeError(ErrorCode::FileUnreadable, message);
    case SF_ERR_UNRECOGNISED_FORMAT:
    case SF_ERR_UNSUPPORTED_ENCODING:
        return makeError(ErrorCode::UnsupportedFormat, message);
    default:
        return makeError(ErrorCode::CorruptFile, message);
    }
}

} // namespace

Result<OpenedFile> openChecked(const std::string& path, const AudioLimits& limits) {
    assert(currentThreadRole() != ThreadRole::Audio && "audio files are never opened on the audio thread");
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::file_status status = fs::status(path, ec);
    if (status.type() == fs::file_type::not_found)
        return makeError(ErrorCode::FileNotFound, path + ": no such file");
    if (ec) return makeError(ErrorCode::FileUnreadable, path + ": cannot stat: " + ec.message());
    if (fs::is_directory(status))
        return makeError(ErrorCode::FileUnreadable, path + ": is a directory, expected an audio file");
    const auto fileBytes = fs::file_size(path, ec);
    if (!ec && int64_t(fileBytes) > limits.maxFileBytes)
        return makeError(ErrorCode::LimitExceeded, path + ": file is " + std::to_string(fileBytes) +
                                                       " bytes, the limit is " +
                                                       std::to_string(limits.maxFileBytes) + " bytes");

    SF_INFO sfInfo{};
    SndfileHandle handle(sf_open(path.c_str(), SFM_READ, &sfInfo));
    if (!handle) return openFailure(path);

    // Integer encodings are read as float normalised to [-1, 1) (16-bit: k / 32768). That is libsndfile's
    // default; set it explicitly so no caller's earlier sf_command can change it. (The inverse,
    // SFC_SET_SCALE_FLOAT_INT_READ, only matters when reading float files through the int API: unused.)
    sf_command(handle.get(), SFC_SET_NORM_FLOAT, nullptr, SF_TRUE);

    const int majorFormat = sfInfo.format & SF_FORMAT_TYPEMASK;
    const int subFormat = sfInfo.format & SF_FORMAT_SUBMASK;
    const char* container = containerName(majorFormat);
    const char* encoding = encodingName(subFormat);
    if (container == nullptr)
        return makeError(ErrorCode::UnsupportedFormat,
                         path + ": unknown container (libsndfile major format " + hex(majorFormat) + ")");
    if (encoding == nullptr)
        return makeError(ErrorCode::UnsupportedFormat, path + ": " + container +
                                                           " with an unknown encoding (libsndfile subtype " +
                                                           hex(subFormat) + ")");

    OpenedFile opened;
    opened.sfFormat = sfInfo.format;
    AudioFileInfo& info = opened.info;
    info.path = path;
    info.container = container;
    info.encoding = encoding;
    info.sampleRate = sfInfo.samplerate;
    info.channels = sfInfo.channels;
    info.frames = sfInfo.frames;

    if (info.channels < 1)
        return makeError(ErrorCode::CorruptFile,
                         path + ": header declares " + std::to_string(info.channels) + " channels");
    if (info.channels > limits.maxChannels)
        return makeError(ErrorCode::LimitExceeded, path + ": " + std::to_string(info.channels) +
                                                       " channels, at most " +
                                                       std::to_string(limits.maxChannels) + " are supported");
    if (info.sampleRate < limits.minSampleRate || info.sampleRate > limits.maxSampleRate)
        return makeError(ErrorCode::LimitExceeded, path + ": sample rate " + std::to_string(info.sampleRate) +
                                                       " Hz is outside " +
                                                       std::to_string(limits.minSampleRate) + ".." +
                                                       std::to_string(limits.maxSampleRate) + " Hz");
    if (info.frames < 0)
        return makeError(ErrorCode::CorruptFile,
                         path + ": header declares " + std::to_string(info.frames) + " frames");
    if (info.frames > limits.maxFrames)
        return makeError(ErrorCode::LimitExceeded, path + ": " + std::to_string(info.frames) +
                                                       " frames, the limit is " +
                                                       std::to_string(limits.maxFrames) + " frames");

    // libsndfile shortens a truncated WAV/AIFF to what is there; compare with what the header declares.
    if (const auto declared = declaredFrames(path, majorFormat, subFormat, info.channels);
        declared && *declared > info.frames)
        return makeError(ErrorCode::CorruptFile,
                         path + ": truncated: the header declares " + std::to_string(*declared) +
                             " frames but the body holds " + std::to_string(info.frames) + " (" +
                             std::to_string(*declared - info.frames) + " frames missing)");

    opened.handle = std::move(handle);
    return opened;
}

} // namespace segue::io
