// The product's one JSON library (nlohmann::json) behind a small interface:
// every file we write is valid JSON (JSON has no inf or nan: non-finite
// numbers become null), written atomically; every file we read is parsed, not
// pattern-matched, and a parse error names the file.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace salientgs {

// Keys keep the order in which a writer adds them.
using Json = nlohmann::ordered_json;

// `v`, or null when it is not finite.
Json JsonNumber(double v);

// Writes `value` (two-space indent, newline at the end) to `path` atomically.
void WriteJsonFile(const std::string& path, const Json& value);

// Parses `path`; throws salientgs::Error naming it when it is missing or not JSON.
Json ReadJsonFile(const std::string& path);

// The number at `key` of an object, or NaN when it is absent, null or not a number.
double JsonNumberOr(const Json& object, const std::string& key);

}  // namespace salientgs
