// libFuzzer target for the one JSON entry point of every reader (core/util/bounded_json.h):
// any bytes give a document or a problem, never a crash, a hang or a deep recursion; a
// document that parses reads back equal from its own dump.
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string_view>

#include "core/util/bounded_json.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  vantage::JsonLimits limits;
  limits.maxDepth = 16;
  limits.maxValues = 5000;
  vantage::JsonProblem problem;
  const std::optional<nlohmann::json> doc = vantage::parseJsonBounded(text, limits, &problem);
  if (!doc) {
    if (problem.message.empty()) __builtin_trap();  // a refusal always says why
    return 0;
  }
  const std::string dumped = doc->dump();
  const std::optional<nlohmann::json> again = vantage::parseJsonBounded(dumped, limits, &problem);
  if (!again || *again != *doc) __builtin_trap();
  return 0;
}
