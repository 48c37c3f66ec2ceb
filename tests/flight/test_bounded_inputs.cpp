// Bounded inputs and clean failures of the flight side (issue 14): every
// input file is a regular file under the size limit, every scenario number
// within its documented limits, every command-line number a whole number in
// range, and hfc-fly exits with its documented status, naming what it
// refused, before any work starts.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "common/read_file.hpp"
#include "flight/link_keys.hpp"
#include "flight/telemetry_log.hpp"
#include "flight_fixture.hpp"

namespace hfc::flight {
namespace {

struct FlyResult {
  int status = -1;
  std::string out;
};

// hfc-fly with `args`, killed after 20 s (a hang is a failure, not a stuck test).
FlyResult fly(const std::string& args) {
  FlyResult r;
  const std::string cmd = "timeout 20 " + std::string(HFC_FLY_COMMAND) + " " + args + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) r.out += buf;
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

// The shipped section54_line scenario with `from` replaced by `to`, paths absolute.
std::string scenario_with(const std::string& from, const std::string& to, const std::string& name) {
  std::string t = *common::read_file(testing::data_path("scenarios/section54_line.json"));
  for (auto at = t.find("\"../"); at != std::string::npos; at = t.find("\"../", at)) t.replace(at, 4, "\"" + testing::data_path(""));
  if (!from.empty()) {
    const auto at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    t.replace(at, from.size(), to);
  }
  const std::string f = testing::run_dir("bounded") + "/" + name + ".json";
  std::ofstream(f) << t;
  return f;
}

TEST(BoundedInputs, OnlyRegularFilesUnderTheLimitAreReadAndAFifoNeverHangs) {
  const std::string dir = testing::run_dir("bounded_files");
  const std::string fifo = dir + "/gains.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string sc = testing::data_path("scenarios/section54_line.json");
  for (const std::string& gains : {fifo, std::string("/dev/zero"), dir}) {
    const FlyResult r = fly("run " + sc + " --gains " + gains + " --development-keys --out " + dir + "/out");
    EXPECT_EQ(r.status, 1) << gains << ": " << r.out;
    EXPECT_NE(r.out.find(gains + ": not a regular file"), std::string::npos) << r.out;
  }
  EXPECT_EQ(common::cannot_read(dir + "/missing.json"), dir + "/missing.json: cannot open the file");
  EXPECT_FALSE(common::read_file(fifo));  // returns at once
}

TEST(BoundedInputs, AnUnusableOutputFolderIsRefusedNotAborted) {
  const std::string dir = testing::run_dir("bounded_out");
  const std::string sc = testing::data_path("scenarios/section54_line.json"), gains = testing::exported_gain_set("flight_test_2d");
  std::ofstream(dir + "/a_file") << "x";
  for (const std::string& out : {dir + "/a_file", std::string("/proc/hfc_out")}) {
    const FlyResult r = fly("run " + sc + " --gains " + gains + " --development-keys --out " + out);
    EXPECT_EQ(r.status, 1) << out << ": " << r.out;
    EXPECT_NE(r.out.find("--out " + out + ": cannot use it as the output folder"), std::string::npos) << r.out;
  }
}

// `csv --out` onto a folder: refused (the rename cannot replace a folder) and no temporary file left behind.
TEST(BoundedInputs, CsvOntoAFolderIsRefusedAndLeavesNoTemporaryFile) {
  namespace fs = std::filesystem;
  const std::string dir = testing::run_dir("bounded_csv");
  std::string error;
  {
    auto w = TelemetryWriter::open(dir + "/v.log", {{"t", "s"}}, {}, error);
    ASSERT_TRUE(w) << error;
    const double row[1] = {0};
    w->record(row);
  }
  fs::create_directories(dir + "/target");
  const FlyResult r = fly("csv " + dir + "/v.log --out " + dir + "/target");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find(dir + "/target: "), std::string::npos) << r.out;
  for (const auto& e : fs::directory_iterator(dir)) EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  EXPECT_TRUE(fs::is_empty(dir + "/target"));
}

TEST(BoundedInputs, ScenarioNumbersBeyondTheirLimitsAreRefusedBeforeAnyWork) {
  const std::pair<std::pair<std::string, std::string>, std::string> cases[] = {
      {{"\"duration_s\": 120", "\"duration_s\": 1e7"}, "/duration_s: expected more than 0 and at most 86400 s"},
      {{"\"control_rate_hz\": 50", "\"control_rate_hz\": 1e-300"}, "/control_rate_hz: expected 1 to 1000 Hz"},
      {{"\"integration_step_s\": 0.005", "\"integration_step_s\": 1e-12"}, "/integration_step_s"},
      {{"\"seed\": 1", "\"seed\": 4294967296"}, "/seed: expected a whole number"},
      {{"\"id\": \"follower\"", "\"id\": \"leader\""}, "/vehicles/1/id: \"leader\" is already a vehicle of the scenario"},
  };
  int i = 0;
  for (const auto& [edit, field] : cases) {
    const ScenarioLoad l = load_scenario(scenario_with(edit.first, edit.second, "limit" + std::to_string(i++)));
    EXPECT_FALSE(l) << edit.second;
    EXPECT_NE(l.error.find(field), std::string::npos) << l.error;
  }
}

TEST(BoundedInputs, CommandLineNumbersAreWholeAndInRange) {
  const std::string dir = testing::run_dir("bounded_cli");
  std::string error;
  ASSERT_TRUE(write_link_keys(dir + "/keys.json", generate_link_keys({0, 1, 2}), error)) << error;
  const std::string base = "vehicle " + testing::data_path("scenarios/section54_line.json") + " --id leader --gains " +
                           testing::exported_gain_set("flight_test_2d") + " --development-keys --keys " + dir + "/keys.json --out " + dir;
  EXPECT_EQ(fly(base + " --port-base 47a00").status, 2);  // std::stoi read it as 47 and bound port 48
  EXPECT_EQ(fly(base + " --time-scale 1e-300x").status, 2);
  const FlyResult wrap = fly(base + " --port-base 70000");
  EXPECT_EQ(wrap.status, 1) << wrap.out;
  EXPECT_NE(wrap.out.find("must lie in 1024..65535"), std::string::npos) << wrap.out;
  const FlyResult low = fly(base + " --port-base 80");
  EXPECT_EQ(low.status, 1) << low.out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/leader.log"));
}

}  // namespace
}  // namespace hfc::flight
