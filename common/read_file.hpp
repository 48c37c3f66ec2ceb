#pragma once
// Reading a whole file into memory (specs, gain sets, logs, keys): outside the
// control tick only (it allocates). Only regular files of at most
// kMaxInputFileBytes are read: a FIFO would block a reader for ever and a
// device such as /dev/zero would fill the memory (issue 14's bounded inputs).
#include <sys/stat.h>

#include <cstdint>
#include <fstream>
#include <optional>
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
  // Sized once from stat and read in one call: a stream copy grew the string
  // by doubling and copied it again (a 64 MB log spent most of its read there).
  std::string bytes(static_cast<std::size_t>(st.st_size), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (static_cast<std::size_t>(in.gcount()) != bytes.size()) return std::nullopt;  // shrank while read
  if (in.peek() != std::ifstream::traits_type::eof()) return std::nullopt;          // grew while read
  return bytes;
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
