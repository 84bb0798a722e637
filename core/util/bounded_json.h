// The one entry point for JSON text that comes from a file: parsed with limits on size,
// nesting, value count and string length, refusing duplicate keys (readers disagree on which
// one counts) and out-of-range numbers, iteratively (no recursion a deep document can
// exhaust). Site, project and recording files and glTF models all go through it.
#pragma once

#include <cstddef>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <string_view>

namespace vantage {

struct JsonLimits {
  size_t maxBytes = size_t{64} << 20;
  int maxDepth = 32;  // of arrays and objects
  size_t maxValues = 200000;
  size_t maxStringBytes = size_t{2} << 20;
  size_t maxKeyBytes = 256;
};

// What is wrong with a document: where, as a JSON Pointer ("" for the whole text), and what.
struct JsonProblem {
  std::string pointer;
  std::string message;
  std::string duplicateKey;  // the key, when the problem is a duplicate key
};

// The document, or nullopt with the first problem in *problem.
std::optional<nlohmann::json> parseJsonBounded(std::string_view text, const JsonLimits& limits,
                                               JsonProblem* problem);

}  // namespace vantage
