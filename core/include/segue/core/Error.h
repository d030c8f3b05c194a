#pragma once
// Errors of Segue: one enum with a name for each code, and Result<T>, a value or an Error.
// No exception crosses the audio thread or the plug-in ABI; control-thread APIs return Result.

#include <cassert>
#include <string>
#include <utility>
#include <variant>

namespace segue {

enum class ErrorCode {
    InvalidArgument,   // a value out of range in an API call or a command line
    FileNotFound,      // a path that does not exist
    FileUnreadable,    // exists but cannot be opened or read
    UnsupportedFormat, // not an audio format libsndfile decodes, or a format Segue refuses
    LimitExceeded,     // too long, too many channels, rate out of 8 kHz..192 kHz, file too large
    CorruptFile,       // a header that lies, a truncated body, NaN samples
    SceneSyntax,       // malformed JSON
    SceneSchema,       // well-formed JSON with the wrong shape, type or value
    RoutingCycle,      // a bus graph edit that would close a loop
    CapacityExceeded,  // voices, buses, nodes or queue slots exhausted
    NotFound,          // an id, handle or device that does not exist
    DeviceError,       // PortAudio refused
    WriteFailed,       // an output file could not be written
    Internal,
};

// [any] Stable, lower-case name of a code, for messages and JSON.
const char* toString(ErrorCode code) noexcept;

struct Error {
    ErrorCode code;
    std::string message; // names the file and the place in it, what was expected and what was found

    // [any] "scene-syntax: demo.json:3:7: ..." style text.
    std::string describe() const { return std::string(toString(code)) + ": " + message; }
};

// A value or an Error. Small on purpose: the public headers carry no third-party types.
template <class T> class [[nodiscard]] Result {
public:
    Result(T value) : m_state(std::in_place_index<0>, std::move(value)) {}
    Result(Error error) : m_state(std::in_place_index<1>, std::move(error)) {}

    bool ok() const noexcept { return m_state.index() == 0; }
    explicit operator bool() const noexcept { return ok(); }

    T& value() & {
        assert(ok());
        return std::get<0>(m_state);
    }
    const T& value() const& {
        assert(ok());
        return std::get<0>(m_state);
    }
    T&& value() && {
        assert(ok());
        return std::get<0>(std::move(m_state));
    }
    T& operator*() & { return value(); }
    const T& operator*() const& { return value(); }
    T* operator->() { return &value(); }
    const T* operator->() const { return &value(); }

    const Error& error() const& {
        assert(!ok());
        return std::get<1>(m_state);
    }
    Error&& error() && {
        assert(!ok());
        return std::get<1>(std::move(m_state));
    }

private:
    std::variant<T, Error> m_state;
};

template <> class [[nodiscard]] Result<void> {
public:
    Result() = default;
    Result(Error error) : m_error(std::move(error)), m_ok(false) {}

    bool ok() const noexcept { return m_ok; }
    explicit operator bool() const noexcept { return m_ok; }
    const Error& error() const& {
        assert(!m_ok);
        return m_error;
    }
    Error&& error() && {
        assert(!m_ok);
        return std::move(m_error);
    }

private:
    Error m_error{ErrorCode::Internal, {}};
    bool m_ok = true;
};

// [any] An Error whose message is printable whatever the file names and values quoted in it: bytes that
// are not UTF-8 are escaped as \xNN (printableText, segue/core/MessageText.h), so the message can be shown
// and written as a JSON string without failing.
Error makeError(ErrorCode code, std::string message);

} // namespace segue
