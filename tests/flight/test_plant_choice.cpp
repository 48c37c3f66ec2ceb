// Which plant a scenario flies (its "plant" object, hfc-fly's --plant and
// --compare) and the side-by-side comparison of the two plants.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "common/json.hpp"
#include "common/read_file.hpp"
#include "flight/plant_comparison.hpp"
#include "flight_fixture.hpp"

namespace hfc::flight {
namespace {

// The shipped section54_line scenario with `plant` (a JSON object's text, or
// "" for none) inserted, written to a temporary file with absolute paths.
std::string scenario_with(const std::string& plant, const std::string& name) {
  std::string t = *common::read_file(testing::data_path("scenarios/section54_line.json"));
  auto replace_all = [&](const std::string& from, const std::string& to) {
    for (auto at = t.find(from); at != std::string::npos; at = t.find(from, at + to.size())) t.replace(at, from.size(), to);
  };
  replace_all("\"../", "\"" + testing::data_path(""));
  if (!plant.empty()) replace_all("\"schema\": \"hfc.scenario/1\",", "\"schema\": \"hfc.scenario/1\", \"plant\": " + plant + ",");
  const std::string f = testing::run_dir("plant_choice") + "/" + name + ".json";
  std::ofstream(f) << t;
  return f;
}

TEST(PlantChoice, TheScenarioSaysWhichPlantAndTheDefaultIsTheNonlinearOne) {
  EXPECT_EQ(load_scenario(scenario_with("", "default")).get().plant, PlantKind::Nonlinear);
  const Scenario lin = load_scenario(scenario_with(R"({"kind": "linear"})", "linear")).get();
  EXPECT_EQ(lin.plant, PlantKind::Linear);
  ASSERT_TRUE(lin.rigid_body.has_value());  // loaded anyway: --compare and --plant can fly it nonlinear
  const Scenario d = load_scenario(scenario_with(R"({"command_delay_s": 0.04, "sensor_delay_s": 0.02})", "delays")).get();
  EXPECT_DOUBLE_EQ(d.sil.command_delay_s, 0.04);
  EXPECT_DOUBLE_EQ(d.sil.sensor_delay_s, 0.02);
  const Scenario c = load_scenario(scenario_with(R"({"cross_coupling": {"bound": 0.05, "seed": 9}})", "coupling")).get();
  EXPECT_DOUBLE_EQ(c.sil.cross_coupling_bound, 0.05);
  EXPECT_EQ(c.sil.cross_coupling_seed, 9u);
}

TEST(PlantChoice, RefusesAPlantItCannotBuildNamingTheField) {
  const std::pair<std::string, std::string> cases[] = {
      {R"({"kind": "quadratic"})", "/plant/kind"},
      {R"({"kinds": "linear"})", "/plant/kinds: unknown field"},
      {R"({"command_delay_s": 0.0123})", "/plant/command_delay_s: expected whole integration steps"},
      {R"({"sensor_delay_s": 5})", "/plant/sensor_delay_s"},
      {R"({"sensor_delay_s": -0.005})", "/plant/sensor_delay_s"},
      {R"({"rigid_body": "no_such_file.json"})", "/plant: the nonlinear plant needs the airframe's rigid body"},
      {R"({"cross_coupling": {"bound": 2}})", "/plant/cross_coupling/bound"},
      {R"({"cross_coupling": {"bound": 0.1, "seed": 1.5}})", "/plant/cross_coupling/seed"},
      {R"({"cross_coupling": {"seed": 3}})", "/plant/cross_coupling/bound: missing"},
  };
  int i = 0;
  for (const auto& [plant, field] : cases) {
    const ScenarioLoad l = load_scenario(scenario_with(plant, "refused" + std::to_string(i++)));
    EXPECT_FALSE(l) << plant;
    EXPECT_NE(l.error.find(field), std::string::npos) << l.error;
  }
  // The linear plant does not need the rigid body.
  EXPECT_TRUE(load_scenario(scenario_with(R"({"kind": "linear", "rigid_body": "no_such_file.json"})", "linear_no_body")));
}

TEST(PlantComparison, ReportsEachFigureOnBothPlantsAndWhatFailsOnOneOnly) {
  const Scenario s = testing::scenario("section54_line");
  const GainSet& g = testing::loaded_gain_set("flight_test_2d");
  Scenario lin_s = s;
  lin_s.plant = PlantKind::Linear;
  const RunSummary lin = run_scenario(lin_s, g, testing::run_dir("cmp_linear"));
  RunSummary nl = run_scenario(s, g, testing::run_dir("cmp_nonlinear"));
  const auto doc = common::json::parse(plant_comparison_json(lin, nl));
  ASSERT_TRUE(doc.value) << doc.error;
  EXPECT_EQ(doc.value->find("schema")->as_string(), "hfc.plant_comparison/1");
  const auto& vs = doc.value->find("vehicles")->as_array();
  ASSERT_EQ(vs.size(), 2u);
  const auto& follower = vs[1];
  EXPECT_EQ(follower.find("id")->as_string(), "follower");
  bool ring1 = false;
  for (const auto& f : follower.find("figures")->as_array())
    if (f.find("name")->as_string() == "time_to_ring1_s") {
      ring1 = true;
      EXPECT_DOUBLE_EQ(f.find("linear")->as_double(), lin.vehicles[1].time_to_ring1_s);
      EXPECT_DOUBLE_EQ(f.find("nonlinear")->as_double(), nl.vehicles[1].time_to_ring1_s);
      EXPECT_DOUBLE_EQ(f.find("difference")->as_double(), nl.vehicles[1].time_to_ring1_s - lin.vehicles[1].time_to_ring1_s);
    }
  EXPECT_TRUE(ring1);
  EXPECT_TRUE(follower.find("failed_only_nonlinear")->as_array().empty());  // both plants fly it clean
  // A fault on the nonlinear plant only is reported as such, never hidden.
  nl.vehicles[1].fault = FaultCause::Angle;
  nl.vehicles[1].fault_time_s = 50;
  const auto doc2 = common::json::parse(plant_comparison_json(lin, nl));
  const auto& only = doc2.value->find("vehicles")->as_array()[1].find("failed_only_nonlinear")->as_array();
  ASSERT_EQ(only.size(), 1u);
  EXPECT_EQ(only[0].as_string(), "fault");
  EXPECT_NE(plant_comparison_text(lin, nl).find("fails only on the nonlinear plant: [\"fault\"]"), std::string::npos);
}

int fly(const std::string& args, std::string& out) {
  const std::string cmd = std::string(HFC_FLY_EXE) + " run " + args + " --development-keys 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  const int status = ::pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(PlantComparison, HfcFlyComparesThePlantsAndRefusesBadPlantOptions) {
  const std::string sc = testing::data_path("scenarios/section54_line.json"), gains = testing::exported_gain_set("flight_test_2d");
  const std::string dir = testing::run_dir("hfc_fly_compare");
  std::string out;
  EXPECT_EQ(fly(sc + " --gains " + gains + " --out " + dir + " --plant quadratic", out), 2) << out;
  EXPECT_EQ(fly(sc + " --gains " + gains + " --out " + dir + " --plant linear --compare", out), 2) << out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/summary.json"));
  out.clear();
  ASSERT_EQ(fly(sc + " --gains " + gains + " --out " + dir + " --compare", out), 0) << out;
  EXPECT_NE(out.find("linear (design model) vs nonlinear (rigid body) plant"), std::string::npos) << out;
  for (const char* f : {"/linear/summary.json", "/nonlinear/summary.json", "/comparison.json", "/linear/follower.log", "/nonlinear/follower.log"})
    EXPECT_TRUE(std::filesystem::exists(dir + f)) << f;
  const auto lin = common::json::parse(*common::read_file(dir + "/linear/summary.json"));
  const auto nl = common::json::parse(*common::read_file(dir + "/nonlinear/summary.json"));
  EXPECT_EQ(lin.value->find("plant")->as_string(), "linear");
  EXPECT_EQ(nl.value->find("plant")->as_string(), "nonlinear");
}

}  // namespace
}  // namespace hfc::flight
