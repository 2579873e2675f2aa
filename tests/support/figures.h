// Figures a test measured, recorded as properties of the running test so that they land in its
// XML report (ctest --output-junit FILE, or the test's --gtest_output=xml) instead of scrolling
// by on stdout.
#pragma once

#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <type_traits>

namespace svolod::test_support {

namespace figures_detail {
inline std::string Part(const std::string& s) {
  return s;
}
inline std::string Part(const char* s) {
  return s;
}
// Integers exactly, floating point to six significant digits (a p-value of 1e-07 stays 1e-07).
template <typename T, typename = std::enable_if_t<std::is_arithmetic_v<T>>>
std::string Part(T value) {
  if constexpr (std::is_integral_v<T>) {
    return std::to_string(value);
  } else {
    char text[32];
    std::snprintf(text, sizeof text, "%.6g", static_cast<double>(value));
    return text;
  }
}
}  // namespace figures_detail

// The key of a figure measured for one case of many: the words and values joined by '_'
// ("furnace", "r", 0.5 -> "furnace_r_0.5").
template <typename... Parts>
std::string FigureKey(const Parts&... parts) {
  std::string key;
  ((key += (key.empty() ? "" : "_") + figures_detail::Part(parts)), ...);
  return key;
}

template <typename T>
void RecordFigure(const std::string& key, T value) {
  ::testing::Test::RecordProperty(key, figures_detail::Part(value));
}

}  // namespace svolod::test_support
