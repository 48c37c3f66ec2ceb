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
#include "flight/telemetry_log.hpp"
#include "flight_fixture.hpp"

namespace hfc::flight {
namespace {

// The shipped section54_line scenario with `plant` (a JSON object's text, or
// "" for none) inserted, written to a temporary file with absolute paths.
std::string scenario_with(const std::string& plant, const std::string& name, const std::string& top = "") {
  std::string t = *common::read_file(testing::data_path("scenarios/section54_line.json"));
  auto replace_all = [&](const std::string& from, const std::string& to) {
    for (auto at = t.find(from); at != std::string::npos; at = t.find(from, at + to.size())) t.replace(at, from.size(), to);
  };
  replace_all("\"../", "\"" + testing::data_path(""));
  if (!plant.empty()) replace_all("\"schema\": \"hfc.scenario/1\",", "\"schema\": \"hfc.scenario/1\", \"plant\": " + plant + ",");
  if (!top.empty()) replace_all("\"schema\": \"hfc.scenario/1\",", "\"schema\": \"hfc.scenario/1\", " + top + ",");
  const std::string f = testing::run_dir("plant_choice") + "/" + name + ".json";
  std::ofstream(f) << t;
  return f;
}

// The scenario with `plant` (and a top-level field `top`) must be refused, naming `field`.
void expect_refused(const std::string& plant, const std::string& top, const std::string& name, const std::string& field) {
  const ScenarioLoad l = load_scenario(scenario_with(plant, name, top));
  EXPECT_FALSE(l) << plant << top;
  EXPECT_NE(l.error.find(field), std::string::npos) << l.error;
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
  for (const auto& [plant, field] : cases) expect_refused(plant, "", "refused" + std::to_string(i++), field);
  // The linear plant does not need the rigid body.
  EXPECT_TRUE(load_scenario(scenario_with(R"({"kind": "linear", "rigid_body": "no_such_file.json"})", "linear_no_body")));
}

// The uncertainties a campaign varies (docs/campaign.md), as scenario fields.
TEST(PlantChoice, RefusesCampaignUncertaintiesOutsideTheirRangeNamingTheField) {
  const std::pair<std::string, std::string> cases[] = {
      {R"({"model_perturbation": {"kind": "sideways", "bound": 0.1}})", "/plant/model_perturbation/kind"},
      {R"({"model_perturbation": {"kind": "additive", "bound": 1.5}})", "/plant/model_perturbation/bound"},
      {R"({"model_perturbation": {"kind": "additive"}})", "/plant/model_perturbation/bound: missing"},
      {R"({"airframe_scale": {"mass": 3}})", "/plant/airframe_scale/mass"},
      {R"({"airframe_scale": {"inertia": 0.1}})", "/plant/airframe_scale/inertia"},
      // The HeLion's rotor lifts 1.6 times its weight: 1.7 times the mass cannot hover.
      {R"({"airframe_scale": {"mass": 1.7}})", "/plant/airframe_scale: the scaled airframe is not possible"},
  };
  int i = 0;
  for (const auto& [plant, field] : cases) expect_refused(plant, "", "uncertain" + std::to_string(i++), field);
  for (const auto& [link, field] : {std::pair{R"("link": {"loss_probability": 1})", "/link/loss_probability"},
                                    std::pair{R"("link": {"latency_s": 0.03})", "/link/latency_s: expected whole control ticks"},
                                    std::pair{R"("link": {"jitter_s": 0.02})", "/link/jitter_s: unknown field"},
                                    std::pair{R"("ins": {"rate_noise_rad_s": 3})", "/ins/rate_noise_rad_s: expected 0 to 1"},
                                    std::pair{R"("ins": {"velocity_noise_m_s": -1})", "/ins/velocity_noise_m_s"}})
    expect_refused("", link, "link" + std::to_string(i++), field);
  const Scenario s = load_scenario(scenario_with(R"({"airframe_scale": {"mass": 1.2, "inertia": 0.8}})", "scaled")).get();
  const RigidBody b = load_rigid_body(testing::data_path("helion/rigid_body.json")).get();
  EXPECT_DOUBLE_EQ(s.rigid_body->mass_kg, 1.2 * b.mass_kg);
  EXPECT_TRUE(s.rigid_body->inertia_kg_m2.isApprox(0.8 * b.inertia_kg_m2, 1e-15));
}

// perturbed_model: within the bound, the same for the same seed, never on the
// kinematic rows or the gravity entries the rigid body supplies itself (at the
// Lynx's trim attitude five of them, level two).
TEST(PlantChoice, AModelPerturbationStaysInItsBoundAndOffTheKinematics) {
  for (const char* airframe : {"helion", "lynx"}) {
    SCOPED_TRACE(airframe);
    const SilModel m = load_sil_model(testing::data_path(std::string(airframe) + "/model.json")).get();
    const int iphi = m.map.state(Role::phi), itheta = m.map.state(Role::theta), iu = m.map.state(Role::u), iv = m.map.state(Role::v),
              iw = m.map.state(Role::w);
    const bool trimmed = m.trim_theta_rad != 0;
    EXPECT_EQ(trimmed, std::string(airframe) == "lynx");
    auto gravity = [&](int gi, int gj) {
      return (gi == iu && gj == itheta) || (gi == iv && gj == iphi) ||
             (trimmed && ((gi == iv && gj == itheta) || (gi == iw && (gj == iphi || gj == itheta))));
    };
    for (auto kind : {ModelPerturbation::Kind::Multiplicative, ModelPerturbation::Kind::Additive})
      for (unsigned seed : {1u, 2u, 77u}) {
        const ModelPerturbation p{kind, 0.2, seed};
        const SilModel a = perturbed_model(m, p), b = perturbed_model(m, p);
        double largest = 0;
        for (int k = 0; k < m.map.subsystems; ++k) {
          const int off = m.map.subsystem[static_cast<std::size_t>(k)].state_offset;
          const auto& q0 = m.subsystems[static_cast<std::size_t>(k)];
          const auto& q1 = a.subsystems[static_cast<std::size_t>(k)];
          EXPECT_EQ(q1.A, b.subsystems[static_cast<std::size_t>(k)].A) << "the same seed, the same perturbation";
          for (int i = 0; i < q0.A.rows(); ++i)
            for (int j = 0; j < q0.A.cols(); ++j) {
              const double d = q1.A(i, j) - q0.A(i, j), row = q0.A.row(i).cwiseAbs().maxCoeff();
              const int gi = off + i, gj = off + j;
              if (gi == iphi || gi == itheta || gravity(gi, gj)) EXPECT_EQ(d, 0) << gi << "," << gj;
              else if (kind == ModelPerturbation::Kind::Multiplicative) EXPECT_LE(std::abs(d), 0.2 * std::abs(q0.A(i, j)) + 1e-15);
              else EXPECT_LE(std::abs(d), 0.2 * row + 1e-15);
              largest = std::max(largest, std::abs(d));
            }
          EXPECT_EQ(q1.E, q0.E) << "disturbance inputs are not derivatives of the airframe";
        }
        EXPECT_GT(largest, 0) << "nothing was perturbed";
        EXPECT_NE(perturbed_model(m, {kind, 0.2, seed + 1000}).subsystems[0].A, a.subsystems[0].A);
      }
  }
}

// The link: a latency of L ticks shows the follower the leader's message of L
// ticks before; with a loss probability the follower holds older messages.
TEST(PlantChoice, TheLinkDelaysAndLosesLeaderMessages) {
  const GainSet& g = testing::loaded_gain_set("flight_test_2d");
  auto follower_sees = [&](const std::string& link, const std::string& name) {
    Scenario s = load_scenario(scenario_with("", name, link)).get();
    s.duration_s = 6;
    run_scenario(s, g, testing::run_dir(name));
    const TelemetryRead lr = read_telemetry(testing::run_dir(name) + "/leader.log"), fr = read_telemetry(testing::run_dir(name) + "/follower.log");
    EXPECT_TRUE(lr.error.empty() && fr.error.empty());
    return std::pair{lr, fr};
  };
  const auto [l0, f0] = follower_sees(R"("link": {"latency_s": 0})", "link_none");
  const auto [l3, f3] = follower_sees(R"("link": {"latency_s": 0.1})", "link_latency");
  auto column = [](const TelemetryRead& r, const std::string& n) {
    for (std::size_t i = 0; i < r.fields.size(); ++i)
      if (r.fields[i].name == n) return static_cast<int>(i);
    return -1;
  };
  const int lx = column(f0, "leader_x"), ex = column(l0, "est_x");
  ASSERT_GE(lx, 0);
  ASSERT_GE(ex, 0);
  // Without latency the follower sees the leader's estimate of the same tick; with 0.1 s (5 ticks), the one 5 ticks before.
  for (std::size_t k = 10; k < 250; k += 17) {
    EXPECT_EQ(f0.samples[k][static_cast<std::size_t>(lx)], l0.samples[k][static_cast<std::size_t>(ex)]) << k;
    EXPECT_EQ(f3.samples[k][static_cast<std::size_t>(lx)], l3.samples[k - 5][static_cast<std::size_t>(ex)]) << k;
  }
  const auto [ll, fl] = follower_sees(R"("link": {"loss_probability": 0.5})", "link_loss");
  int held = 0;
  for (std::size_t k = 10; k < 250; ++k) held += fl.samples[k][static_cast<std::size_t>(lx)] != ll.samples[k][static_cast<std::size_t>(ex)];
  EXPECT_GT(held, 60) << "about half the messages should be lost";
  EXPECT_LT(held, 180);
}

TEST(PlantChoice, ARunWithoutLogsWritesNothing) {
  const Scenario s = testing::scenario("section54_line");
  const std::string dir = testing::run_dir("no_logs") + "/inner";
  RunOptions o;
  o.write_logs = false;
  const RunSummary r = run_scenario(s, testing::loaded_gain_set("flight_test_2d"), dir, {}, o);
  EXPECT_FALSE(std::filesystem::exists(dir));
  EXPECT_GT(r.vehicles.at(1).min_true_separation_m, 0);
  EXPECT_TRUE(r.vehicles.at(1).log_file.empty());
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
  const std::string cmd = std::string(HFC_FLY_COMMAND) + " run " + args + " --development-keys 2>&1";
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
