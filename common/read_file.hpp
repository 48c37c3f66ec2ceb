#pragma once
// Reading a whole file into memory (specs, gain sets, logs): outside the
// control tick only (it allocates).
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

namespace hfc::common {

/// The file's bytes, or std::nullopt if it cannot be opened or read.
inline std::optional<std::string> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) return std::nullopt;
  return std::move(s).str();
}

}  // namespace hfc::common
