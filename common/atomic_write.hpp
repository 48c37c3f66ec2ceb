#pragma once
// Writing a file so that a crash or a full disk never leaves a part of it:
// outside the control tick only (it allocates and makes system calls).
#include <string>
#include <string_view>

namespace hfc::common {

/// Writes `bytes` to `path` through a temporary file in the same folder
/// (mkstemp, mode `mode` (0644: outputs are for everyone to read; 0600 for
/// secrets), fsync, then rename over `path`): a reader sees the old file or
/// the whole new one. On failure the temporary is removed, `path` is
/// untouched, `error` names the file and the step, and it returns false.
bool write_file_atomically(const std::string& path, std::string_view bytes, std::string& error, unsigned mode = 0644);

}  // namespace hfc::common
