// The vehicle process's real-time set-up: each requested step is reported; a
// failed one warns, or refuses to fly where the set-up is required. Only
// steps that cannot harm the test machine run here (no SCHED_FIFO, no
// mlockall: a real-time busy loop or a locked sanitizer shadow would).
#include <gtest/gtest.h>

#include <sched.h>

#include <cstdio>
#include <string>

#include "flight/link_keys.hpp"
#include "flight/realtime_setup.hpp"
#include "flight_fixture.hpp"

namespace hfc::flight {
namespace {

TEST(RealtimeSetup, NothingRequestedNothingDone) {
  const RealtimeReport r = apply_realtime({});
  EXPECT_TRUE(r.steps.empty());
  EXPECT_FALSE(r.refused());
  EXPECT_EQ(r.text(), "");
}

TEST(RealtimeSetup, AFailedStepWarnsOrRefusesWhereRequired) {
  RealtimeOptions o;
  o.cpu = 1 << 20;  // no such CPU
  o.policy = RealtimeOptions::Policy::Fifo;
  o.priority = 0;  // outside 1..99: refused before any scheduling change
  o.prefault_stack_bytes = 256 * 1024;
  const RealtimeReport warn = apply_realtime(o);
  ASSERT_EQ(warn.steps.size(), 3u);
  EXPECT_FALSE(warn.steps[0].ok);
  EXPECT_FALSE(warn.steps[1].ok);
  EXPECT_TRUE(warn.steps[2].ok);
  EXPECT_FALSE(warn.refused());
  EXPECT_NE(warn.text().find("warning: CPU affinity to CPU 1048576 (beyond this system's CPU set)"), std::string::npos) << warn.text();
  EXPECT_NE(warn.text().find("warning: scheduling SCHED_FIFO priority 0 (priority outside 1..99)"), std::string::npos) << warn.text();
  EXPECT_NE(warn.text().find("ok: stack pre-faulted (262144 bytes)"), std::string::npos) << warn.text();
  o.required = true;
  const RealtimeReport refuse = apply_realtime(o);
  EXPECT_TRUE(refuse.refused());
  EXPECT_NE(refuse.text().find("refused: CPU affinity"), std::string::npos) << refuse.text();
}

TEST(RealtimeSetup, PinningToTheCurrentCpuSucceeds) {
  RealtimeOptions o;
  o.cpu = sched_getcpu();
  ASSERT_GE(o.cpu, 0);
  o.required = true;
  const RealtimeReport r = apply_realtime(o);
  ASSERT_EQ(r.steps.size(), 1u);
  EXPECT_TRUE(r.steps[0].ok) << r.text();
  EXPECT_FALSE(r.refused());
  EXPECT_EQ(sched_getcpu(), o.cpu);
}

// hfc-fly vehicle with a required set-up that cannot be had: exit 1 before the
// first tick, the failed step named, nothing written.
TEST(RealtimeSetup, TheVehicleProcessRefusesToFlyWhenARequiredStepFails) {
  const std::string dir = testing::run_dir("realtime_refusal");
  std::string error;
  ASSERT_TRUE(write_link_keys(dir + "/keys.json", generate_link_keys({0, 1, 2}), error)) << error;
  const std::string cmd = std::string(HFC_FLY_COMMAND) + " vehicle " + testing::data_path("scenarios/section54_line.json") + " --id leader --gains " +
                          testing::exported_gain_set("flight_test_2d") + " --development-keys --keys " + dir + "/keys.json --out " + dir +
                          " --port-base 64100 --rt-cpu 1048576 --rt-required 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  const int status = ::pclose(p);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << out;
  EXPECT_NE(out.find("the required real-time set-up failed; not flying"), std::string::npos) << out;
  EXPECT_NE(out.find("refused: CPU affinity to CPU 1048576"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/leader.log"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/leader.summary.json"));
}

}  // namespace
}  // namespace hfc::flight
