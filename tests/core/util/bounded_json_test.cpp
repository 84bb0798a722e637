#include "core/util/bounded_json.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

namespace vantage {
namespace {

JsonProblem problemOf(const std::string& text, const JsonLimits& limits = {}) {
  JsonProblem p;
  EXPECT_FALSE(parseJsonBounded(text, limits, &p).has_value()) << text.substr(0, 80);
  return p;
}

TEST(BoundedJson, ParsesADocumentLikeNlohmann) {
  const std::string text = R"({"a": [1, 2.5, "x", null, true], "b": {"c": {"d": -3}}})";
  JsonProblem p;
  const std::optional<nlohmann::json> doc = parseJsonBounded(text, {}, &p);
  ASSERT_TRUE(doc.has_value()) << p.message;
  EXPECT_EQ(*doc, nlohmann::json::parse(text));
}

// 100k levels would overflow the stack of a recursive reader or copy: refused at the limit,
// with the pointer of where it went too deep.
TEST(BoundedJson, RefusesDeepNestingWithoutRecursion) {
  const int depth = 100000;
  const std::string text = std::string(depth, '[') + std::string(depth, ']');
  JsonLimits limits;
  limits.maxDepth = 4;
  const JsonProblem p = problemOf(text, limits);
  EXPECT_EQ(p.pointer, "/0/0/0/0");
  EXPECT_EQ(p.message, "nested deeper than 4 levels");
  std::string objects;
  for (int i = 0; i < depth; ++i) objects += "{\"k\":";
  objects += "1" + std::string(depth, '}');
  EXPECT_EQ(problemOf(objects).message, "nested deeper than 32 levels");
}

TEST(BoundedJson, RefusesDuplicateKeysAtAnyDepth) {
  JsonProblem p = problemOf(R"({"complete": false, "complete": true})");
  EXPECT_EQ(p.pointer, "/complete");
  EXPECT_EQ(p.message, "duplicate key (each key may appear once per object)");
  EXPECT_EQ(p.duplicateKey, "complete");
  p = problemOf(R"({"a": [{"x": 1}, {"y/z": 1, "y/z": 2}]})");
  EXPECT_EQ(p.pointer, "/a/1/y~1z");
  EXPECT_EQ(p.duplicateKey, "y/z");
}

TEST(BoundedJson, RefusesOversizedTextValuesAndStrings) {
  JsonLimits limits;
  limits.maxBytes = 10;
  JsonProblem p = problemOf("[1,2,3,4,5,6]", limits);
  EXPECT_EQ(p.pointer, "");
  EXPECT_EQ(p.message, "the document is 13 bytes, more than the limit of 10");
  limits = {};
  limits.maxValues = 3;
  EXPECT_EQ(problemOf("[1,2,3]", limits).message, "more than 3 JSON values");
  limits = {};
  limits.maxStringBytes = 4;
  p = problemOf(R"({"s": "12345"})", limits);
  EXPECT_EQ(p.pointer, "/s");
  EXPECT_EQ(p.message, "string of 5 bytes, more than the limit of 4");
  limits = {};
  limits.maxKeyBytes = 2;
  EXPECT_EQ(problemOf(R"({"abc": 1})", limits).message, "key of 3 bytes, more than the limit of 2");
}

TEST(BoundedJson, NamesWhereTheTextIsNotJson) {
  JsonProblem p = problemOf("{\"a\": [1, 2,\n ]}");
  EXPECT_EQ(p.pointer, "/a/2");
  EXPECT_EQ(p.message.rfind("invalid JSON: parse error at line 2", 0), 0u) << p.message;
  p = problemOf("{\"fps\": 1e999}");
  EXPECT_EQ(p.pointer, "/fps");
  EXPECT_NE(p.message.find("number overflow parsing '1e999'"), std::string::npos) << p.message;
  p = problemOf("");
  EXPECT_NE(p.message.find("invalid JSON"), std::string::npos) << p.message;
}

}  // namespace
}  // namespace vantage
