// SndFile: owning libsndfile handle.
#include "SndFile.h"

#include <cstring>
#include <filesystem>
#include <utility>

namespace segue::music::detail {

Result<SndFile> SndFile::openRead(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) return makeError(ErrorCode::FileNotFound, path + ": no such file");
    SF_INFO info{};
    SNDFILE* file = sf_open(path.c_str(), SFM_READ, &info);
    if (!file)
        return makeError(ErrorCode::UnsupportedFormat,
                         path + ": cannot be read as audio (" + std::string(sf_strerror(nullptr)) + ")");
    return SndFile(file, info, path);
}

Result<SndFile> SndFile::openWrite(const std::string& path, SF_INFO info) {
    if (!sf_format_check(&info))
        return makeError(ErrorCode::UnsupportedFormat, path + ": libsndfile cannot write this format");
    SNDFILE* file = sf_open(path.c_str(), SFM_WRITE, &info);
    if (!file)
        return makeError(ErrorCode::WriteFailed, path + ": cannot be written (" + std::string(sf_strerror(nullptr)) + ")");
    return SndFile(file, info, path);
}

SndFile::SndFile(SndFile&& other) noexcept
    : m_file(std::exchange(other.m_file, nullptr)), m_info(other.m_info), m_path(std::move(other.m_path)) {}

SndFile& SndFile::operator=(SndFile&& other) noexcept {
    if (this != &other) {
        if (m_file) sf_close(m_file);
        m_file = std::exchange(other.m_file, nullptr);
        m_info = other.m_info;
        m_path = std::move(other.m_path);
    }
    return *this;
}

SndFile::~SndFile() {
    if (m_file) sf_close(m_file);
}

std::vector<uint8_t> SndFile::chunk(const char* id) const {
    SF_CHUNK_INFO query{};
    std::strncpy(query.id, id, sizeof query.id - 1);
    query.id_size = unsigned(std::strlen(id));
    SF_CHUNK_ITERATOR* it = sf_get_chunk_iterator(m_file, &query);
    if (!it) return {};
    SF_CHUNK_INFO found{};
    if (sf_get_chunk_size(it, &found) != SF_ERR_NO_ERROR || found.datalen == 0) return {};
    std::vector<uint8_t> bytes(found.datalen);
    found.data = bytes.data();
    if (sf_get_chunk_data(it, &found) != SF_ERR_NO_ERROR) return {};
    bytes.resize(found.datalen);
    return bytes;
}

Result<void> SndFile::close() {
    if (!m_file) return {};
    const int error = sf_close(std::exchange(m_file, nullptr));
    if (error != 0) return makeError(ErrorCode::WriteFailed, m_path + ": " + sf_error_number(error));
    return {};
}

} // namespace segue::music::detail
