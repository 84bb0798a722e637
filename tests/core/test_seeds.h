// The seeds a test repeats its measurement over. The sanitizer build (ASan + UBSan, about ten
// times slower) runs the first only: the same code paths; the normal build measures them all.
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <vector>

namespace vantage::test {

inline std::vector<uint64_t> testSeeds(std::initializer_list<uint64_t> seeds) {
#ifdef VANTAGE_SANITIZED_BUILD
  return {*seeds.begin()};
#else
  return seeds;
#endif
}

// The same for a table of cases (mountings, poses) a test repeats its measurement over.
template <typename T, size_t N>
std::vector<T> testCases(const T (&cases)[N]) {
#ifdef VANTAGE_SANITIZED_BUILD
  return {cases[0]};
#else
  return std::vector<T>(cases, cases + N);
#endif
}

}  // namespace vantage::test
