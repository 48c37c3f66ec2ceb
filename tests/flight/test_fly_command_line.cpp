// hfc-fly's command line (flight/fly_command.cpp, CLI11): help on stdout with
// exit 0 for the program and every subcommand, --version with the commit and
// the schemas, --opt=value, and every malformed line a usage error (exit 2)
// that says what is wrong, on stderr.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <string>

#include "flight/gain_set.hpp"
#include "flight_fixture.hpp"

namespace hfc::flight {
namespace {

struct Outcome {
  int status = -1;
  std::string out, err;
};

Outcome fly(const std::string& args) {
  const std::string err_file = testing::run_dir("command_line") + "/stderr.txt";
  Outcome r;
  FILE* p = ::popen(("timeout 20 " + std::string(HFC_FLY_COMMAND) + " " + args + " 2>" + err_file).c_str(), "r");
  char buf[512];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) r.out.append(buf, n);
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  FILE* e = std::fopen(err_file.c_str(), "r");
  while (e && std::fgets(buf, sizeof buf, e)) r.err += buf;
  if (e) std::fclose(e);
  return r;
}

TEST(FlyCommandLine, EverySubcommandHasItsHelpOnStdoutWithExitZero) {
  const Outcome top = fly("--help");
  EXPECT_EQ(top.status, 0);
  for (const char* sub : {"run", "csv", "keys", "vehicle", "ground"}) EXPECT_NE(top.out.find(sub), std::string::npos) << top.out;
  for (const char* sub : {"run", "csv", "keys", "vehicle", "ground"}) {
    const Outcome h = fly(std::string(sub) + " --help");
    EXPECT_EQ(h.status, 0) << sub << ": " << h.err;
    EXPECT_NE(h.out.find(std::string("Usage: hfc-fly ") + sub), std::string::npos) << h.out;
    EXPECT_TRUE(h.err.empty()) << sub << ": " << h.err;
  }
  EXPECT_NE(fly("vehicle --help").out.find("--rt-policy"), std::string::npos);
}

TEST(FlyCommandLine, VersionNamesTheCommitAndTheSchemas) {
  const Outcome v = fly("--version");
  EXPECT_EQ(v.status, 0);
  EXPECT_EQ(v.out.rfind("hfc-fly ", 0), 0u) << v.out;
  EXPECT_NE(v.out.find(kGainSetSchema), std::string::npos) << v.out;
  EXPECT_NE(v.out.find("hfc.telemetry/2"), std::string::npos) << v.out;
}

TEST(FlyCommandLine, MalformedLinesAreUsageErrorsThatSayWhatIsWrong) {
  const std::string sc = testing::data_path("scenarios/section54_line.json");
  struct Case {
    std::string args, says;
  };
  for (const Case& c : std::vector<Case>{
           {"", "A subcommand is required"},
           {"bogus", "\"bogus\" is not a subcommand"},
           {"run " + sc, "--gains is required"},
           {"run " + sc + " --gains g --out o --plant quadratic", "--plant"},
           {"run " + sc + " --gains g --out o --plant linear --compare", "excludes"},
           {"run " + sc + " --gains g --out o --no-such-option", "--no-such-option"},
           {"csv", "logs is required"},
           {"keys " + sc, "--out is required"},
           {"vehicle " + sc + " --id leader --gains g --keys k --out o --port-base 47a00", "--port-base"},
           {"vehicle " + sc + " --id leader --gains g --keys k --out o --time-scale 0", "--time-scale 0"},
           {"vehicle " + sc + " --id leader --gains g --keys k --out o --rt-policy idle", "--rt-policy"},
       }) {
    const Outcome r = fly(c.args);
    EXPECT_EQ(r.status, 2) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << c.args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << c.args;
  }
}

TEST(FlyCommandLine, OptionsTakeTheirValueAfterAnEqualsSign) {
  const std::string dir = testing::run_dir("command_line_equals");
  const Outcome r = fly("keys " + testing::data_path("scenarios/section54_line.json") + " --out=" + dir + "/keys.json");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("wrote " + dir + "/keys.json"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace hfc::flight
