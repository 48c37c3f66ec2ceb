#pragma once
// Reading a whole file into memory (specs, gain sets, logs, keys): outside the
// control tick only (it allocates). Only regular files of at most
// kMaxInputFileBytes are read: a FIFO would block a reader for ever and a
// device such as /dev/zero would fill the memory (issue 14's bounded inputs).
#include <sys/stat.h>

#include <cstdint>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

namespace hfc::common {

/// 256 MiB: ten times the largest shipped input (a 3-D gain set's vertex table
/// at 10^6 values is about 11 MB of base64).
inline constexpr std::uint64_t kMaxInputFileBytes = 256ull << 20;

/// The file's bytes, or std::nullopt if it cannot be opened or read, is not a
/// regular file, or is larger than kMaxInputFileBytes (cannot_read says which).
inline std::optional<std::string> read_file(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode) || static_cast<std::uint64_t>(st.st_size) > kMaxInputFileBytes) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad() || s.str().size() > kMaxInputFileBytes) return std::nullopt;  // grew while read
  return std::move(s).str();
}

/// Why read_file(path) gave nothing, naming the file: "PATH: cannot open the
/// file", "PATH: not a regular file (...)" or "PATH: larger than ... (...)".
inline std::string cannot_read(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
    return path + ": not a regular file (a FIFO, device or folder is never read as input)";
  if (::stat(path.c_str(), &st) == 0 && static_cast<std::uint64_t>(st.st_size) > kMaxInputFileBytes)
    return path + ": larger than " + std::to_string(kMaxInputFileBytes >> 20) + " MiB, the limit for an input file";
  return path + ": cannot open the file";
}

}  // namespace hfc::common
