// Names of the error codes. They are stable: scripts and JSON output match on them.

#include "segue/core/Error.h"
#include "segue/core/MessageText.h"

namespace segue {

const char* toString(ErrorCode code) noexcept {
    switch (code) {
    case ErrorCode::InvalidArgument:
        return "invalid-argument";
    case ErrorCode::FileNotFound:
        return "file-not-found";
    case ErrorCode::FileUnreadable:
        return "file-unreadable";
    case ErrorCode::UnsupportedFormat:
        return "unsupported-format";
    case ErrorCode::LimitExceeded:
        return "limit-exceeded";
    case ErrorCode::CorruptFile:
        return "corrupt-file";
    case ErrorCode::SceneSyntax:
        return "scene-syntax";
    case ErrorCode::SceneSchema:
        return "scene-schema";
    case ErrorCode::RoutingCycle:
        return "routing-cycle";
    case ErrorCode::CapacityExceeded:
        return "capacity-exceeded";
    case ErrorCode::NotFound:
        return "not-found";
    case ErrorCode::DeviceError:
        return "device-error";
    case ErrorCode::WriteFailed:
        return "write-failed";
    case ErrorCode::Internal:
        return "internal";
    }
    return "unknown";
}

Error makeError(ErrorCode code, std::string message) {
    return Error{code, printableText(message)};
}

} // namespace segue
