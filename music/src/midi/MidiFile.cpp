// Standard MIDI File reader (see MidiFile.h). Every read is bounds-checked; errors carry the byte offset.
#include "segue/music/midi/MidiFile.h"

#include <algorithm>
#include <fstream>
#include <iterator>

namespace segue::music::midi {

namespace {

class Reader {
public:
    Reader(const uint8_t* data, size_t size, const std::string& name)
        : m_data(data), m_size(size), m_name(name) {}

    Error fail(size_t at, const std::string& what) const {
        return makeError(ErrorCode::CorruptFile, m_name + ": byte " + std::to_string(at) + ": " + what);
    }
    Error refuse(size_t at, const std::string& what) const {
        return makeError(ErrorCode::UnsupportedFormat, m_name + ": byte " + std::to_string(at) + ": " + what);
    }

    Result<MidiFile> parse() {
        MidiFile file;
        if (m_size < 14 || std::string(reinterpret_cast<const char*>(m_data), 4) != "MThd")
            return fail(0, m_size < 4
                               ? "expected a Standard MIDI File (\"MThd\" header), found " +
                                     std::to_string(m_size) + " bytes"
                               : "expected a Standard MIDI File (\"MThd\" header), found something else");
        const uint32_t headerLength = be32(4);
        if (headerLength < 6)
            return fail(4, "expected a header chunk of at least 6 bytes, found length " +
                               std::to_string(headerLength));
        if (uint64_t(headerLength) > m_size - 8)
            return fail(4, "the header chunk claims " + std::to_string(headerLength) + " bytes, only " +
                               std::to_string(m_size - 8) + " remain (truncated file)");
        file.format = be16(8);
        const int declaredTracks = be16(10);
        const uint16_t division = uint16_t(be16(12));
        if (file.format == 2)
            return refuse(8, "format 2 (independent sequences) is not supported; expected format 0 or 1");
        if (file.format > 2) return fail(8, "expected format 0 or 1, found " + std::to_string(file.format));
        if (division & 0x8000u)
            return refuse(
                12, "SMPTE time division (frames per second and ticks per frame) is not supported; expected "
                    "ticks per quarter note");
        if (division == 0) return fail(12, "expected ticks per quarter note >= 1, found 0");
        if (file.format == 0 && declaredTracks != 1)
            return fail(10, "expected 1 track in a format 0 file, found " + std::to_string(declaredTracks));
        file.ticksPerQuarter = division;
        size_t pos = 8 + headerLength;
        int track = 0;
        while (track < declaredTracks) {
            if (pos == m_size)
                return fail(pos, "the header declares " + std::to_string(declaredTracks) + " tracks, found " +
                                     std::to_string(track) + " (truncated file)");
            if (m_size - pos < 8)
                return fail(pos, "expected a chunk header (8 bytes), found " + std::to_string(m_size - pos) +
                                     " (truncated file)");
            const std::string type(reinterpret_cast<const char*>(m_data + pos), 4);
            const uint32_t length = be32(pos + 4);
            if (uint64_t(length) > m_size - pos - 8)
                return fail(pos + 4, "chunk '" + printable(type) + "' claims " + std::to_string(length) +
                                         " bytes, only " + std::to_string(m_size - pos - 8) +
                                         " remain (truncated file)");
            const size_t body = pos + 8;
            pos = body + length;
            if (type != "MTrk") continue; // unknown chunk types are skipped (the spec asks readers to)
            if (Result<void> r = parseTrack(file, track, body, body + length); !r)
                return std::move(r).error();
            ++track;
        }
        file.trackCount = track;
        std::stable_sort(file.events.begin(), file.events.end(),
                         [](const MidiFileEvent& a, const MidiFileEvent& b) { return a.tick < b.tick; });
        std::stable_sort(file.tempi.begin(), file.tempi.end(),
                         [](const MidiTempo& a, const MidiTempo& b) { return a.tick < b.tick; });
        std::stable_sort(
            file.timeSignatures.begin(), file.timeSignatures.end(),
            [](const MidiTimeSignature& a, const MidiTimeSignature& b) { return a.tick < b.tick; });
        return file;
    }

private:
    int be16(size_t at) const { return (int(m_data[at]) << 8) | int(m_data[at + 1]); }
    uint32_t be32(size_t at) const {
        return (uint32_t(m_data[at]) << 24) | (uint32_t(m_data[at + 1]) << 16) |
               (uint32_t(m_data[at + 2]) << 8) | uint32_t(m_data[at + 3]);
    }
    static std::string printable(const std::string& type) {
        std::string out;
        for (char c : type)
            out += (c >= 32 && c < 127) ? c : '?';
        return out;
    }

    // A variable-length quantity: at most 4 bytes, 28 bits.
    Result<uint32_t> vlq(size_t& pos, size_t end, const char* what) const {
        const size_t start = pos;
        uint32_t value = 0;
        for (int i = 0; i < 4; ++i) {
            if (pos >= end)
                return fail(pos, std::string("expected ") + what +
                                     " (variable-length quantity), found the end of the track chunk");
            const uint8_t b = m_data[pos++];
            value = (value << 7) | (b & 0x7Fu);
            if (!(b & 0x80u)) return value;
        }
        return fail(start, std::string("expected ") + what +
                               " (variable-length quantity of at most 4 bytes), found a longer one");
    }

    Result<void> parseTrack(MidiFile& file, int track, size_t pos, size_t end) {
        int64_t tick = 0;
        uint8_t running = 0;
        while (pos < end) {
            Result<uint32_t> delta = vlq(pos, end, "a delta time");
            if (!delta) return std::move(delta).error();
            tick += *delta;
            if (pos >= end)
                return fail(pos, "expected an event after the delta time, found the end of the track chunk");
            const size_t at = pos;
            uint8_t status = m_data[pos];
            if (status & 0x80u) {
                ++pos;
            } else {
                if (!running)
                    return fail(at, "expected a status byte, found data byte " + std::to_string(status) +
                                        " with no running status");
                status = running;
            }
            if (status == 0xFF) { // meta event
                running = 0;
                if (pos >= end)
                    return fail(pos, "expected a meta event type, found the end of the track chunk");
                const uint8_t type = m_data[pos++];
                Result<uint32_t> length = vlq(pos, end, "a meta event length");
                if (!length) return std::move(length).error();
                if (*length > end - pos)
                    return fail(at, "meta event claims " + std::to_string(*length) + " bytes, only " +
                                        std::to_string(end - pos) + " remain in the track chunk");
                const size_t data = pos;
                pos += *length;
                if (type == 0x51) {
                    if (*length != 3)
                        return fail(at, "expected a set-tempo meta event of 3 bytes, found " +
                                            std::to_string(*length));
                    const uint32_t micros =
                        (uint32_t(m_data[data]) << 16) | (uint32_t(m_data[data + 1]) << 8) | m_data[data + 2];
                    if (micros == 0)
                        return fail(data,
                                    "expected a tempo of at least 1 microsecond per quarter note, found 0");
                    file.tempi.push_back({tick, micros});
                } else if (type == 0x58) {
                    if (*length != 4)
                        return fail(at, "expected a time-signature meta event of 4 bytes, found " +
                                            std::to_string(*length));
                    const int numerator = m_data[data], log2 = m_data[data + 1];
                    if (numerator < 1 || log2 > 6)
                        return fail(data, "expected a time signature n/2^d with n >= 1 and d <= 6, found " +
                                              std::to_string(numerator) + "/2^" + std::to_string(log2));
                    file.timeSignatures.push_back({tick, numerator, 1 << log2});
                } else if (type == 0x2F) {
                    file.endTick = std::max(file.endTick, tick);
                    return {}; // end of track: whatever follows in the chunk is ignored
                }
            } else if (status == 0xF0 || status == 0xF7) { // sysex or escape: skipped
                running = 0;
                Result<uint32_t> length = vlq(pos, end, "a sysex length");
                if (!length) return std::move(length).error();
                if (*length > end - pos)
                    return fail(at, "sysex event claims " + std::to_string(*length) + " bytes, only " +
                                        std::to_string(end - pos) + " remain in the track chunk");
                pos += *length;
            } else if (status >= 0xF0) {
                return fail(at, "expected a channel, meta or sysex event, found system message " +
                                    std::to_string(status) + " (not allowed in a MIDI file)");
            } else {
                running = status;
                const int dataBytes = (status & 0xF0) == 0xC0 || (status & 0xF0) == 0xD0 ? 1 : 2;
                MidiFileEvent e;
                e.tick = tick;
                e.track = track;
                e.size = 1 + dataBytes;
                e.bytes[0] = status;
                for (int i = 0; i < dataBytes; ++i) {
                    if (pos >= end)
                        return fail(
                            pos,
                            "expected a data byte of a channel message, found the end of the track chunk");
                    const uint8_t b = m_data[pos];
                    if (b & 0x80u)
                        return fail(pos, "expected a data byte (0..127) of a channel message, found " +
                                             std::to_string(b));
                    e.bytes[1 + i] = b;
                    ++pos;
                }
                if ((status & 0xF0) == 0x90 && e.bytes[2] == 0) e.bytes[0] = uint8_t(0x80 | (status & 0x0F));
                if (file.events.size() >= kMaxMidiEvents)
                    return makeError(ErrorCode::LimitExceeded,
                                     m_name + ": byte " + std::to_string(at) + ": more than " +
                                         std::to_string(kMaxMidiEvents) + " channel events");
                file.events.push_back(e);
            }
            file.endTick = std::max(file.endTick, tick);
        }
        return {}; // a track without an end-of-track event ends with its chunk
    }

    const uint8_t* m_data;
    size_t m_size;
    std::string m_name;
};

} // namespace

Result<MidiFile> parseMidiFile(const uint8_t* data, size_t size, const std::string& name) {
    if (size > kMaxMidiFileBytes)
        return makeError(ErrorCode::LimitExceeded, name + ": " + std::to_string(size) +
                                                       " bytes; a MIDI file may hold at most " +
                                                       std::to_string(kMaxMidiFileBytes));
    static const uint8_t kEmpty = 0;
    return Reader(data ? data : &kEmpty, data ? size : 0, name).parse();
}

Result<MidiFile> loadMidiFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return makeError(ErrorCode::FileNotFound, path + ": cannot open the MIDI file");
    in.seekg(0, std::ios::end);
    const std::streamoff length = in.tellg();
    if (length < 0) return makeError(ErrorCode::FileUnreadable, path + ": cannot read the MIDI file");
    if (uint64_t(length) > kMaxMidiFileBytes)
        return makeError(ErrorCode::LimitExceeded, path + ": " + std::to_string(length) +
                                                       " bytes; a MIDI file may hold at most " +
                                                       std::to_string(kMaxMidiFileBytes));
    in.seekg(0);
    std::vector<uint8_t> bytes(static_cast<size_t>(length));
    if (length > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), length))
        return makeError(ErrorCode::FileUnreadable, path + ": cannot read the MIDI file");
    return parseMidiFile(bytes.data(), bytes.size(), path);
}

} // namespace segue::music::midi
