// write_file_atomically: the whole file or the old one, never a part; a
// failure names the file, leaves the old contents and no temporary behind.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "common/atomic_write.hpp"
#include "common/read_file.hpp"

namespace hfc::common {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("hfc_test_atomic_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::size_t entries(const fs::path& d) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d)) ++n;
  return n;
}

TEST(AtomicWrite, ReplacesTheWholeFileReadableByEveryone) {
  const fs::path d = fresh_dir("replace");
  const std::string path = (d / "set.json").string();
  std::string error;
  ASSERT_TRUE(write_file_atomically(path, "first", error)) << error;
  const std::string big(1 << 20, 'x');  // more than one write() may take
  ASSERT_TRUE(write_file_atomically(path, big, error)) << error;
  EXPECT_EQ(read_file(path).value_or(""), big);
  EXPECT_EQ(entries(d), 1u);  // no temporary left
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0644u);
  fs::remove_all(d);
}

TEST(AtomicWrite, AFailureNamesTheFileAndKeepsTheOldContents) {
  const fs::path d = fresh_dir("fail");
  std::string error;
  // The target is a non-empty folder: rename cannot replace it.
  const fs::path target = d / "busy";
  fs::create_directories(target / "inside");
  EXPECT_FALSE(write_file_atomically(target.string(), "new", error));
  EXPECT_NE(error.find(target.string() + ": moving it into place failed"), std::string::npos) << error;
  EXPECT_NE(error.find("nothing was written"), std::string::npos) << error;
  EXPECT_TRUE(fs::is_directory(target / "inside"));
  EXPECT_EQ(entries(d), 1u);  // the temporary was removed
  // A folder that does not exist: no temporary can be made there.
  error.clear();
  const std::string missing = (d / "no_such_folder" / "x.json").string();
  EXPECT_FALSE(write_file_atomically(missing, "new", error));
  EXPECT_NE(error.find(missing + ": cannot create a temporary file"), std::string::npos) << error;
  EXPECT_FALSE(fs::exists(missing));
  fs::remove_all(d);
}

}  // namespace
}  // namespace hfc::common
