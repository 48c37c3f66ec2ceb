#include "common/atomic_write.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

namespace hfc::common {

bool write_file_atomically(const std::string& path, std::string_view bytes, std::string& error, unsigned mode) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::string leaf = ".";  // appended, not "." + name: GCC 12 warns falsely (-Wrestrict) on that form
  leaf += target.filename().string();
  leaf += ".tmp.XXXXXX";
  std::string tmp = (dir / leaf).string();
  const int fd = ::mkstemp(tmp.data());
  if (fd < 0) {
    error = path + ": cannot create a temporary file in " + dir.string() + " (" + std::strerror(errno) + ")";
    return false;
  }
  const char* step = nullptr;  // the first step that failed, and its errno
  int why = 0;
  auto failed = [&](const char* what) { step = what, why = errno; };
  if (::fchmod(fd, static_cast<mode_t>(mode)) != 0) failed("setting its mode");  // mkstemp makes 0600
  std::size_t done = 0;
  while (!step && done < bytes.size()) {
    const ssize_t w = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) failed("writing");
    else done += static_cast<std::size_t>(w);
  }
  if (!step && ::fsync(fd) != 0) failed("flushing it to disk");
  if (::close(fd) != 0 && !step) failed("closing it");
  if (!step && std::rename(tmp.c_str(), path.c_str()) != 0) failed("moving it into place");
  if (step) {
    error = path + ": " + step + " failed (" + std::strerror(why) + "); nothing was written";
    std::remove(tmp.c_str());
    return false;
  }
  return true;
}

}  // namespace hfc::common
