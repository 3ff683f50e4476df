// Small helpers shared by the io readers (private to src/io): whole-file reading with typed
// errors, line splitting and strict number parsing with std::from_chars.
#pragma once

#include <charconv>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "scenelab/core/error.hpp"

namespace scenelab::io_detail {

/// The bytes of `path`; IoError when it is missing, not a regular file, unreadable or empty.
std::string read_whole_file(const std::filesystem::path& path);

/// "file:line" for error messages (line is 1-based).
inline std::string at_line(const std::filesystem::path& path, std::size_t line) {
  return path.string() + ":" + std::to_string(line);
}

/// Splits `text` into lines (without the '\n'; a trailing '\r' is dropped). A final line
/// without a newline is kept; a trailing empty line after the last '\n' is not.
std::vector<std::string_view> split_lines(std::string_view text);

/// Splits on runs of spaces and tabs.
std::vector<std::string_view> split_ws(std::string_view line);

/// Whole-token integer / floating-point parsing; false on any leftover character.
inline bool parse_int(std::string_view s, int& out) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && p == s.data() + s.size() && !s.empty();
}
inline bool parse_double(std::string_view s, double& out) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && p == s.data() + s.size() && !s.empty();
}

}  // namespace scenelab::io_detail
