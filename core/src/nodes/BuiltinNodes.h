#pragma once
// The registry of built-in node types: creation by type name and parameter lookup by name, shared by
// createBuiltinNode (Scene.h) and the scene parser, so both check names and ranges the same way.
//
// Threads: [any] (the tables are immutable); creation is [control].

#include "nodes/BuiltinNode.h"
#include "segue/core/Error.h"

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace segue::nodes {

// "gain", "filter", "delay", in that order.
const std::vector<std::string>& builtinNodeTypes();
// Null for an unknown type.
std::unique_ptr<BuiltinNode> makeBuiltinNode(const std::string& type);
// The parameter table of a type (empty for an unknown type).
std::vector<BuiltinParameter> builtinParameters(const std::string& type);

// Checks one parameter of a node of `type` (which must be known). `where` is the JSON pointer of the
// insert; on success returns the parameter's id. The error message starts with the pointer
// (<where>/params/<name>) and lists valid names or the valid range; the caller prefixes the file name.
Result<uint32_t> checkBuiltinParameter(const std::string& type, const std::string& name, double value,
                                       const std::string& where);

// Escapes a JSON-pointer token (RFC 6901: ~ -> ~0, / -> ~1).
std::string escapePointerToken(const std::string& token);
// Shortest text that reads back as the same double ("0.7", "20000", "1e-05").
std::string formatNumber(double value);

} // namespace segue::nodes
