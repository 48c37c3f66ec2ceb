// The design command end to end: the default design, its JSON report, and bad
// input (clear error naming the field or assumption, non-zero exit, no file).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <tuple>

#include "design/margin_report.hpp"
#include "command_runner.hpp"
#include "helion_fixture.hpp"

namespace hfc {
namespace {

namespace fs = std::filesystem;

using testing::CommandResult;
using testing::run_command;
using testing::run_command_in;

fs::path scratch(const std::string& name) { return testing::scratch("hfc_test_design", name); }

// Writes the default spec (model path made absolute), edited by `edit`.
std::string edited_spec(const std::string& name, const std::function<void(io::json&)>& edit) {
  io::json spec = io::read_json_file(testing::data_path("helion/design_spec.json"));
  spec["model"] = testing::data_path("helion/model.json");
  spec.erase("reference");
  edit(spec);
  const fs::path f = scratch(name) / "spec.json";
  std::ofstream(f) << spec.dump(1);
  return f.string();
}

TEST(DesignCommand, DefaultDesignWritesTheReport) {
  const fs::path out = scratch("default") / "report.json";
  const CommandResult r = run_command("--out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("gamma* = 1.4516"), std::string::npos) << r.output;
  const io::json j = io::read_json_file(out.string());
  EXPECT_EQ(j["schema"], "hfc.margin_report/1");
  const io::json& s1 = j["subsystems"]["subsystem_1"];
  EXPECT_NEAR(s1["hinf"]["gamma_star"].get<double>(), 1.4516, 0.5e-4);
  EXPECT_TRUE(s1["hinf"]["norm_within_gamma"].get<bool>());
  EXPECT_EQ(s1["k_range"]["stabilising_set"], "(0, 10000]");
  EXPECT_TRUE(s1["tuning_margin"]["K_p"]["inside_guaranteed_box"].get<bool>());
  EXPECT_FALSE(s1["tuning_margin"]["K_p_probes"][0]["inside_guaranteed_box"].get<bool>());
  EXPECT_TRUE(s1["inner_loop_response"]["within_servo_limit"].get<bool>());
  EXPECT_TRUE(j["reference_comparison"]["subsystem_1"]["F"]["reproduces_printed_digits"].get<bool>());
  EXPECT_TRUE(j["reference_comparison"]["subsystem_1"]["G"]["reproduces_printed_digits"].get<bool>());
  // Subsystem 2's residual against the thesis is stated, not hidden.
  EXPECT_FALSE(j["reference_comparison"]["subsystem_2"]["F"]["reproduces_printed_digits"].get<bool>());
}

// Every subcommand reads its words the same way: an unknown option, an option
// without its value, or a second file where one is expected is a usage error
// (exit 2), not silently resolved.
// Default specs come from ./data of the folder it runs in (or HFC_DATA_DIR, or
// the installed data), never from the source tree it was built from: run from
// a copy, the copy is what it reads.
TEST(DesignCommand, DefaultSpecsResolveFromTheCurrentDirectoryNotTheSourceTree) {
  const fs::path copy = scratch("copy_of_data");
  fs::copy(testing::data_path(""), copy / "data", fs::copy_options::recursive);
  const CommandResult r = run_command_in(copy, "--quiet --out report.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(copy / "report.json"));
  const std::string text = [&] {
    std::ifstream in(copy / "report.json");
    return std::string((std::istreambuf_iterator<char>(in)), {});
  }();
  EXPECT_NE(text.find("data/helion/design_spec.json"), std::string::npos);
  EXPECT_EQ(text.find(HFC_SOURCE_DIR), std::string::npos) << "the report read the source tree's spec";
  const fs::path empty = scratch("no_data");
  const CommandResult none = run_command_in(empty, "--quiet --out report.json");
  EXPECT_NE(none.exit_code, 0);
  EXPECT_NE(none.output.find("no SPEC given and no default data"), std::string::npos) << none.output;
  EXPECT_FALSE(fs::exists(empty / "report.json"));
}

TEST(DesignCommand, MalformedCommandLinesAreUsageErrors) {
  for (const std::string line : {"--bogus", "--out", "a.json b.json", "formation a.json b.json", "supervisors --out",
                                 "figures x y", "report --out-dir", "report a b", "plot", "plot --video",
                                 "gains export spec.json", "calibrate subsystem_1 --free-E 1", "calibrate subsystem_1 a b"}) {
    const CommandResult r = run_command(line);
    EXPECT_EQ(r.exit_code, 2) << line << "\n" << r.output;
    EXPECT_NE(r.output.find("usage: hfc-design"), std::string::npos) << line;
  }
}

TEST(DesignCommand, APlotObstacleIsReadWhole) {
  for (const std::string bad : {"mast:55,-15", ":55,-15,3", "mast:55,-15,0", "mast:55,-15,3x", "mast:nan,0,3", "mast55,-15,3"}) {
    const CommandResult r = run_command("plot no_such.log --obstacle " + bad);
    EXPECT_EQ(r.exit_code, 2) << bad << "\n" << r.output;
    EXPECT_NE(r.output.find("--obstacle " + bad + ": expected ID:NORTH,EAST,RADIUS"), std::string::npos) << r.output;
  }
}

TEST(DesignCommand, EverySubcommandHasItsHelpOnStdoutAndAMistypedOneIsAUsageError) {
  for (const std::string sub : {"", "calibrate", "formation", "supervisors", "followers", "figures", "automaton", "plot", "report", "mat", "gains",
                                "gains export", "gains verify", "gains show", "gains diff", "gains keygen", "gains sign"}) {
    // stdout alone (stderr dropped; the '#' comments out run_command's own 2>&1).
    const CommandResult r = run_command(sub + " --help 2>/dev/null #");
    EXPECT_EQ(r.exit_code, 0) << sub << ": " << r.output;
    EXPECT_NE(r.output.find("Usage: hfc-design" + (sub.empty() ? std::string() : " " + sub)), std::string::npos) << sub << ": " << r.output;
  }
  const CommandResult v = run_command("--version");
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_EQ(v.output.rfind("hfc-design ", 0), 0u) << v.output;
  EXPECT_NE(v.output.find("hfc.gain_set/4"), std::string::npos) << v.output;
  // `hfc-design bogus` once tried to open a spec called "bogus" (exit 1).
  const CommandResult b = run_command("bogus");
  EXPECT_EQ(b.exit_code, 2) << b.output;
  EXPECT_NE(b.output.find("\"bogus\" is not a subcommand"), std::string::npos) << b.output;
  const CommandResult s = run_command("gains bogus");
  EXPECT_EQ(s.exit_code, 2) << s.output;
  // --opt=value
  const fs::path out = scratch("equals") / "keys";
  const CommandResult k = run_command("gains keygen --out=" + out.string());
  EXPECT_EQ(k.exit_code, 0) << k.output;
  EXPECT_TRUE(fs::exists(out.string() + ".public.json"));
}

// The multi-follower spec, edited by `edit`.
std::string edited_followers_spec(const std::string& name, const std::function<void(io::json&)>& edit) {
  io::json spec = io::read_json_file(testing::data_path("formation/column_8.json"));
  edit(spec);
  const fs::path f = scratch(name) / "followers.json";
  std::ofstream(f) << spec.dump(1);
  return f.string();
}

TEST(DesignCommand, FollowersDecidesNonconflictTwiceAndSaysSo) {
  const CommandResult t = run_command("followers");
  ASSERT_EQ(t.exit_code, 0) << t.output;
  EXPECT_NE(t.output.find("nonconflicting: yes (priority certificate"), std::string::npos) << t.output;
  EXPECT_NE(t.output.find("confirmed by the priority strategy replayed on the whole product"), std::string::npos) << t.output;
  const CommandResult j = run_command("followers --json 2>/dev/null #");
  ASSERT_EQ(j.exit_code, 0) << j.output;
  const io::json v = io::json::parse(j.output);
  EXPECT_EQ(v["schema"], "hfc.multi_follower_verdict/1");
  EXPECT_EQ(v["followers"].size(), 8u);
  EXPECT_EQ(v["pairs"].size(), 7u);
  EXPECT_EQ(v["apart"].size(), 21u);
  EXPECT_TRUE(v["nonconflicting"].get<bool>());
  for (const auto& p : v["pairs"]) EXPECT_GT(p["start_pairs"].get<int>(), 0);
  // Three followers, symmetric: the exact check in both orders.
  const CommandResult s = run_command("followers " + edited_followers_spec("sym3", [](io::json& j) {
    j["policy"] = "symmetric";
    j["shape"]["followers"] = 2;
  }));
  EXPECT_EQ(s.exit_code, 0) << s.output;
  EXPECT_NE(s.output.find("confirmed by exact compositional verification, the other composition order"), std::string::npos) << s.output;
}

TEST(DesignCommand, FollowersRefusesWhatItCannotDecideAndBadSpecs) {
  // Eight symmetric supervisors: their exact check does not fit a small budget; no verdict is printed.
  const CommandResult big = run_command("followers " + edited_followers_spec("sym8", [](io::json& j) {
    j["policy"] = "symmetric";
    j["state_budget"] = 20000;
  }));
  EXPECT_EQ(big.exit_code, 1) << big.output;
  EXPECT_NE(big.output.find("not decided within the state budget"), std::string::npos) << big.output;
  EXPECT_EQ(big.output.find("nonconflicting: yes"), std::string::npos) << big.output;
  const std::vector<std::pair<std::function<void(io::json&)>, std::string>> bad = {
      {[](io::json& j) { j["shape"]["kind"] = "diamond"; }, "/shape/kind"},
      {[](io::json& j) { j["shape"]["followers"] = 0; }, "/shape/followers"},
      {[](io::json& j) { j["position_uncertainty_m"].erase("provenance"); }, "/position_uncertainty_m"},
      {[](io::json& j) { j["position_uncertainty_m"]["value"] = -1; }, "/position_uncertainty_m/value"},
      {[](io::json& j) { j["partition"]["kind"] = "spherical"; j["partition"]["n_phi"] = 4; }, "polar (2-D) partition"},
      {[](io::json& j) { j["policy"] = "first come"; }, "/policy"},
      {[](io::json& j) { j["shape"]["spacing_m"] = 2; }, "followers 1 and 2"},
      {[](io::json& j) { j["separation"] = 3; }, "separation"},
  };
  for (std::size_t i = 0; i < bad.size(); ++i) {
    const CommandResult r = run_command("followers " + edited_followers_spec("bad" + std::to_string(i), bad[i].first));
    EXPECT_EQ(r.exit_code, 1) << i << ": " << r.output;
    EXPECT_NE(r.output.find(bad[i].second), std::string::npos) << i << ": " << r.output;
  }
}

// The flight form (data/formation/wedge_4_flight.json): the problem derived
// from the gain-set spec and the scenario four followers fly (tests/flight:
// MultiFollower), and whether their own supervisors keep every pair apart.
// `edit_scenario` changes a copy of the scenario the spec then names.
std::string flight_followers_spec(const std::string& name, const std::function<void(io::json&)>& edit_spec,
                                  const std::function<void(io::json&)>& edit_scenario = {}) {
  io::json spec = io::read_json_file(testing::data_path("formation/wedge_4_flight.json"));
  io::json scenario = io::read_json_file(testing::data_path("scenarios/wedge_4_line.json"));
  if (edit_scenario) edit_scenario(scenario);
  const fs::path dir = scratch(name);
  scenario["model"] = testing::data_path("helion/model.json");
  for (auto& v : scenario["vehicles"]) v["mission"] = testing::data_path("missions/" + fs::path(v["mission"].get<std::string>()).filename().string());
  std::ofstream(dir / "scenario.json") << scenario.dump(1);
  spec["flight"]["gain_set_spec"] = testing::data_path("gainsets/wedge_4.json");
  spec["flight"]["scenario"] = (dir / "scenario.json").string();
  edit_spec(spec);
  std::ofstream(dir / "followers.json") << spec.dump(1);
  return (dir / "followers.json").string();
}

TEST(DesignCommand, FollowersOfAFlownFormationAreProvedApartFromTheScenariosStarts) {
  const CommandResult r = run_command("followers " + testing::data_path("formation/wedge_4_flight.json") + " --json 2>/dev/null #");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const io::json v = io::json::parse(r.output);
  const io::json& f = v["flight"];
  ASSERT_TRUE(f.is_object()) << r.output;
  EXPECT_TRUE(f["own_supervisors_separate"].get<bool>());
  EXPECT_TRUE(f["refused_starts"].empty());
  // The verdict says what it takes as given, the single leader state among it (over UDP, the playout's; late ticks not covered).
  ASSERT_EQ(f["assumptions"].size(), 3u);
  EXPECT_NE(f["assumptions"][1].get<std::string>().find("same leader state"), std::string::npos);
  EXPECT_NE(f["assumptions"][1].get<std::string>().find("leader_frame.late_ticks"), std::string::npos);
  // 3 sigma of each receiver's own 1 m GPS error in the plane, the gain set's band, v_max tau_d.
  const double band = f["uncertainty"]["detection_band_m"].get<double>();
  EXPECT_NEAR(band, 3 * 1.41 * std::sqrt(2 * (1 - std::exp(-0.5 / 60))), 1e-12);
  EXPECT_NEAR(v["position_uncertainty_m"].get<double>(), 3 * std::sqrt(2.0) * 1.0 + band + 1.0 * 0.5, 1e-12);
  EXPECT_EQ(v["separation_m"], 3);  // the scenario's
  ASSERT_EQ(f["starts"].size(), 4u);
  EXPECT_EQ(f["uncertainty"]["start_error_m"], 6);  // 2 x 3 sigma of the own 1 m errors of follower and leader
  for (const auto& st : f["starts"]) {
    EXPECT_EQ(st["region"].get<std::string>().substr(0, 4), "R(2,") << st;
    EXPECT_GT(st["regions"].size(), 1u) << st;  // the estimate may start it in any of these
    EXPECT_NE(std::find(st["regions"].begin(), st["regions"].end(), st["region"]), st["regions"].end()) << st;
  }
  ASSERT_EQ(f["pairs"].size(), 2u);  // the wedge's neighbours 1-3, 2-4; the rest (1-2, 56.6 m) are apart
  EXPECT_EQ(v["apart"].size(), 4u);
  for (const auto& p : f["pairs"]) {
    EXPECT_TRUE(p["separated"].get<bool>()) << p;
    EXPECT_GT(p["product_states"].get<int>(), 1);
    // The third computation: the flyable pair supervisor (forced commands, given starts) is certified too.
    const io::json& fp = p["flyable_pair_supervisor"];
    EXPECT_TRUE(fp["certified"].get<bool>()) << p;
    EXPECT_TRUE(fp["certified_free_turn"].get<bool>()) << p;
    EXPECT_GT(fp["choice_states"].get<int>(), 0) << p;  // the free turn gives follower l choices ...
    EXPECT_TRUE(fp["own_state_policy"].get<bool>()) << p;  // ... and its own state suffices to choose
  }

  // f1 starting 9 m out towards f3 (ring 3): the two may meet, the command says so and fails.
  const CommandResult near = run_command("followers " + flight_followers_spec("near", [](io::json&) {}, [](io::json& s) {
    for (auto& veh : s["vehicles"])
      if (veh["id"] == "f1") veh["initial_position_m"] = {-28.2843 - 6.364, 28.2843 + 6.364, 10};
  }));
  EXPECT_EQ(near.exit_code, 1) << near.output;
  EXPECT_NE(near.output.find("f1 (follower 1) starts in R(3,"), std::string::npos) << near.output;
  EXPECT_NE(near.output.find("pair 1-3: NOT kept apart: R("), std::string::npos) << near.output;
  EXPECT_NE(near.output.find("own supervisors keep every pair separated from these starts: NO"), std::string::npos) << near.output;
  // Nothing flyable would do better: the pair supervisor that must command in every region is not certified, free turn or not.
  EXPECT_NE(near.output.find("pair 1-3: NOT kept apart: R("), std::string::npos) << near.output;
  EXPECT_NE(near.output.find("flyable pair supervisor: not certified; with a free turn: not certified"), std::string::npos) << near.output;
  EXPECT_NE(near.output.find("no flyable pair supervisor would keep them apart either"), std::string::npos) << near.output;
}

// Eight followers on a ring: each follower 8 has two neighbours with way
// (1 and 7), the priority certificate's local product outgrows its budget, so
// the pair supervisors' nonconflict is not proved; they are not flown, and the
// own supervisors' verdict, which is what flies, still stands.
// A chain (data/formation/column_4_chain_flight.json): each follower flies
// relative to the one ahead, so the pairs are judged by the horizons along the
// chain: every pair's slots apart by more than the deviations of the followers
// on one chain and not the other. Closer slots are refused, naming the pair.
TEST(DesignCommand, AChainsPairsAreJudgedByTheirHorizonsAlongTheChain) {
  const CommandResult r = run_command("followers " + testing::data_path("formation/column_4_chain_flight.json") + " --json 2>/dev/null #");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const io::json v = io::json::parse(r.output);
  const io::json& f = v["flight"];
  EXPECT_EQ(f["references"], "chain");
  EXPECT_TRUE(f["chain_separate"].get<bool>());
  EXPECT_TRUE(f["own_supervisors_separate"].is_null());  // no DES verdict for a chain
  ASSERT_EQ(f["assumptions"].size(), 4u);  // what the verdict takes as given, the horizon among it
  EXPECT_NE(f["assumptions"][1].get<std::string>().find("within its partition's horizon"), std::string::npos);
  ASSERT_EQ(f["starts"].size(), 4u);
  EXPECT_EQ(f["starts"][0]["reference"], "leader");
  EXPECT_EQ(f["starts"][3]["reference"], "f3");
  for (const auto& st : f["starts"]) {  // 6 m east of where the reference's start puts the slot
    EXPECT_NEAR(st["from_slot_m"][0].get<double>(), 0, 1e-9) << st;
    EXPECT_NEAR(st["from_slot_m"][1].get<double>(), 6, 1e-9) << st;
  }
  const double u = f["uncertainty"]["position_uncertainty_m"].get<double>(), R = f["uncertainty"]["horizon_m"].get<double>();
  const double lag = f["uncertainty"]["reference_lag_s"].get<double>(), vl = f["uncertainty"]["leader_speed_m_s"].get<double>(),
               vm = f["uncertainty"]["v_max_m_s"].get<double>();
  EXPECT_NEAR(lag, 3.0 / 50, 1e-12);  // no sensor delay in this scenario: three periods
  ASSERT_EQ(f["chain_pairs"].size(), 6u);
  for (const auto& q : f["chain_pairs"]) {
    const int a = q["followers"][0], b = q["followers"][1];
    // The deviating followers: a + 1 .. b (b's chain passes through a).
    ASSERT_EQ(q["deviating"].size(), static_cast<std::size_t>(b - a)) << q;
    double want = 40.0 * (b - a);
    for (int j = a + 1; j <= b; ++j) want -= R + u + (vl + (j - 1) * vm) * lag;
    EXPECT_NEAR(q["clearance_m"].get<double>(), want, 1e-9) << q;
    EXPECT_TRUE(q["apart"].get<bool>()) << q;
  }
  // 25 m between neighbours: 25 - (20 + 5 + ...) < 3 m, refused with the pair named.
  const fs::path dir = scratch("chain25");
  io::json g = io::read_json_file(testing::data_path("gainsets/column_4_chain.json"));
  g["design"] = testing::data_path("helion/design_spec.json");
  g["formation"] = testing::data_path("formation/chain_2d.json");
  g["interface"]["shape"]["spacing_m"] = 25;
  std::ofstream(dir / "gains.json") << g.dump(1);
  io::json sc = io::read_json_file(testing::data_path("scenarios/column_4_chain_line.json"));
  sc["model"] = testing::data_path("helion/model.json");
  for (auto& veh : sc["vehicles"]) {
    veh["mission"] = testing::data_path("missions/" + fs::path(veh["mission"].get<std::string>()).filename().string());
    const std::string id = veh["id"];
    if (id != "leader") veh["initial_position_m"] = {-25.0 * (id[1] - '0'), 6.0 * (id[1] - '0'), 10};
  }
  std::ofstream(dir / "scenario.json") << sc.dump(1);
  io::json spec = io::read_json_file(testing::data_path("formation/column_4_chain_flight.json"));
  spec["flight"]["gain_set_spec"] = (dir / "gains.json").string();
  spec["flight"]["scenario"] = (dir / "scenario.json").string();
  std::ofstream(dir / "followers.json") << spec.dump(1);
  const CommandResult near = run_command("followers " + (dir / "followers.json").string());
  EXPECT_EQ(near.exit_code, 1) << near.output;
  EXPECT_NE(near.output.find("pair 1-2: slots 25 m apart, deviating f2: clearance"), std::string::npos) << near.output;
  EXPECT_NE(near.output.find("(NOT apart: not judged further)"), std::string::npos) << near.output;
  EXPECT_NE(near.output.find("every pair of the chain kept apart: NO"), std::string::npos) << near.output;
  // A reconfiguration is planned for followers of the leader only: a chain is refused by name.
  io::json re = io::read_json_file(testing::data_path("reconfiguration/wedge_4_line_abreast.json"));
  re["followers"] = testing::data_path("formation/column_4_chain_flight.json");
  std::ofstream(dir / "reconfigure.json") << re.dump(1);
  const CommandResult rc = run_command("reconfigure " + (dir / "reconfigure.json").string() + " --out " + (dir / "missions").string());
  EXPECT_EQ(rc.exit_code, 1) << rc.output;
  EXPECT_NE(rc.output.find("a chain (interface.references \"chain\")"), std::string::npos) << rc.output;
}

TEST(DesignCommand, EightFollowersOnARingAreProvedApartWhileThePairSupervisorsAreNotProved) {
  const CommandResult r = run_command("followers " + testing::data_path("formation/ring_8_flight.json") + " --json 2>/dev/null #");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const io::json v = io::json::parse(r.output);
  EXPECT_TRUE(v["nonconflicting"].is_null());
  EXPECT_NE(v["nonconflict_not_proved"].get<std::string>().find("(c) follower 8"), std::string::npos) << v["nonconflict_not_proved"];
  EXPECT_TRUE(v["flight"]["own_supervisors_separate"].get<bool>());
  EXPECT_EQ(v["flight"]["pairs"].size(), 8u);  // the ring's neighbours
  EXPECT_EQ(v["apart"].size(), 20u);
  // Without a flight binding the same unproved nonconflict is the command's error.
  const CommandResult plain = run_command("followers " + edited_followers_spec("ring8", [](io::json& j) {
    j["shape"] = {{"kind", "ring"}, {"followers", 8}, {"spacing_m", 14}};
    j["partition"] = {{"kind", "polar"}, {"R_m_m", 12}, {"n_r", 3}, {"n_theta", 8}, {"count_convention", "cells"}};
    j["state_budget"] = 2000;
  }));
  EXPECT_EQ(plain.exit_code, 1) << plain.output;
  EXPECT_NE(plain.output.find("the priority certificate does not hold"), std::string::npos) << plain.output;
}

TEST(DesignCommand, FollowersFlightFormRefusesWhatItCannotDerive) {
  const std::vector<std::tuple<std::function<void(io::json&)>, std::function<void(io::json&)>, std::string>> bad = {
      {[](io::json& j) { j["separation_m"] = 3; }, {}, "/separation_m: derived from \"flight\""},
      {[](io::json& j) { j["flight"]["sigmas"] = -1; }, {}, "/flight/sigmas"},
      {[](io::json& j) { j["flight"]["gain_set_spec"] = testing::data_path("gainsets/flight_test_2d.json"); }, {}, "interface.shape is missing"},
      {[](io::json&) {}, [](io::json& s) { s.erase("separation_m"); }, "declares no separation"},
      {[](io::json&) {}, [](io::json& s) { s["vehicles"][2]["initial_position_m"] = {-28.3, -28.3 - 15, 10}; }, "follower \"f2\" starts 15"},
      {[](io::json&) {}, [](io::json& s) { s["vehicles"][4]["id"] = "f9"; }, "no flying vehicle \"f4\""},
  };
  for (std::size_t i = 0; i < bad.size(); ++i) {
    const auto& [spec, scenario, expected] = bad[i];
    const CommandResult r = run_command("followers " + flight_followers_spec("flightbad" + std::to_string(i), spec, scenario));
    EXPECT_EQ(r.exit_code, 1) << i << ": " << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << i << ": " << r.output;
  }
}

TEST(DesignCommand, ReportIsDeterministic) {
  const fs::path a = scratch("det") / "a.json", b = scratch("det") / "b.json";
  ASSERT_EQ(run_command("--quiet --out " + a.string()).exit_code, 0);
  ASSERT_EQ(run_command("--quiet --out " + b.string()).exit_code, 0);
  EXPECT_EQ(io::read_json_file(a.string()), io::read_json_file(b.string()));
}

struct BadCase {
  const char* name;
  std::function<void(io::json&)> edit;
  const char* expected;  // must appear in the error
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

class BadSpec : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadSpec, IsRejectedClearlyAndWritesNothing) {
  const BadCase& c = GetParam();
  const std::string spec = edited_spec(c.name, c.edit);
  const fs::path out = fs::path(spec).parent_path() / "report.json";
  const CommandResult r = run_command(spec + " --quiet --out " + out.string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find(c.expected), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("nothing was written"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(fs::path(spec).parent_path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << "temporary file left behind";
}

io::json& sub1(io::json& s) { return s["subsystems"]["subsystem_1"]; }

INSTANTIATE_TEST_SUITE_P(
    Cases, BadSpec,
    ::testing::Values(
        BadCase{"wrong_size", [](io::json& s) { for (auto& row : sub1(s)["C12"]) row.erase(row.size() - 1); },
                "/subsystems/subsystem_1/C12: is 5x2, the model needs anyx3"},
        BadCase{"ragged", [](io::json& s) { sub1(s)["D12"][1] = {1.0}; },
                "/subsystems/subsystem_1/D12/1: row has 1 entries, expected 2"},
        BadCase{"non_numeric", [](io::json& s) { sub1(s)["D12"][0][0] = "44.4"; },
                "/subsystems/subsystem_1/D12/0/0: expected a number"},
        BadCase{"null_number", [](io::json& s) { sub1(s)["outer_loop"]["k_max"] = nullptr; },
                "/subsystems/subsystem_1/outer_loop/k_max: expected a number, got null"},
        BadCase{"negative_margin", [](io::json& s) { sub1(s)["gamma_search"]["margin"] = -0.01; },
                "/subsystems/subsystem_1/gamma_search/margin: must be > 0"},
        BadCase{"relative_margin_too_large", [](io::json& s) { sub1(s)["gamma_search"]["relative_margin"] = 1.5; },
                "/subsystems/subsystem_1/gamma_search/relative_margin: must be a fraction below 1"},
        BadCase{"skew_out_of_range", [](io::json& s) { s["disk_margin_skew"] = 1.0; }, "/disk_margin_skew: must be in (-1, 1)"},
        BadCase{"unknown_gate", [](io::json& s) { s["gates"] = {{"min_gain_margin", 6}}; }, "/gates/min_gain_margin: unknown field"},
        BadCase{"bad_damping_gate", [](io::json& s) { s["gates"] = {{"min_damping_ratio", 1.2}}; },
                "/gates/min_damping_ratio: must be in [0, 1)"},
        BadCase{"unknown_field", [](io::json& s) { sub1(s)["gama_search"] = 1; },
                "/subsystems/subsystem_1/gama_search: unknown field"},
        BadCase{"singular_dtd", [](io::json& s) { for (auto& row : sub1(s)["D12"]) row[1] = 0.0; },
                "D_12'D_12 is singular"},
        BadCase{"no_feasible_gamma", [](io::json& s) { sub1(s)["gamma_search"]["upper_bound"] = 1.0; },
                "no feasible gamma below the search bound"},
        BadCase{"missing_field", [](io::json& s) { sub1(s).erase("outer_loop"); },
                "/subsystems/subsystem_1: missing required field \"outer_loop\""}),
    [](const ::testing::TestParamInfo<BadCase>& i) { return std::string(i.param.name); });

// The main job on the default spec pointed at an edited copy of the HeLion
// model (written to scratch folder `name`, beside the report it would write).
CommandResult design_with_model(const std::string& name, const io::json& model, fs::path& dir) {
  dir = scratch(name);
  std::ofstream(dir / "model.json") << model.dump(1);
  const std::string spec = edited_spec(name, [&](io::json& s) { s["model"] = (dir / "model.json").string(); });
  return run_command(spec + " --quiet --out " + (dir / "report.json").string());
}

TEST(DesignCommand, NonStabilisablePlantIsRejected) {
  // Subsystem 2's open loop is unstable; with its servos disconnected it cannot be stabilised.
  io::json model = io::read_json_file(testing::data_path("helion/model.json"));
  for (auto& row : model["subsystems"]["subsystem_2"]["B"]) row = {0.0, 0.0};
  fs::path dir;
  const CommandResult r = design_with_model("unstabilisable", model, dir);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("subsystem_2"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("is not stabilisable"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "report.json"));
}

// The main job checks, before designing, that the onboard stack can fly the
// model: a model whose roll angle lost its role is refused naming the role.
TEST(DesignCommand, AModelTheStackCannotFlyIsRefusedNamingTheMissingRole) {
  io::json model = io::read_json_file(testing::data_path("helion/model.json"));
  bool removed = false;
  for (auto& [key, sub] : model["subsystems"].items())
    for (auto& x : sub["states"])
      if (x.value("role", "") == "phi") x.erase("role"), removed = true;
  ASSERT_TRUE(removed);
  fs::path dir;
  const CommandResult r = design_with_model("no_phi_role", model, dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("the onboard stack cannot fly this model"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("no state has the role \"phi\""), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "report.json"));
}

TEST(DesignCommand, NonFiniteNumbersAreRejected) {
  // JSON has no NaN or Inf; the ways they arrive are overflowing literals and bare words.
  for (const char* bad : {"1e999", "NaN", "-Infinity"}) {
    std::string text = io::read_json_file(edited_spec("nonfinite", [](io::json&) {})).dump(1);
    const std::string key = "\"k_max\": 10000";
    const auto at = text.find(key);
    ASSERT_NE(at, std::string::npos);
    text.replace(at, key.size(), std::string("\"k_max\": ") + bad);
    const fs::path f = scratch("nonfinite") / "spec.json";
    std::ofstream(f) << text;
    const CommandResult r = run_command(f.string() + " --quiet --out " + (f.parent_path() / "r.json").string());
    EXPECT_EQ(r.exit_code, 1) << bad;
    EXPECT_NE(r.output.find(f.string() + ": not valid JSON"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(f.parent_path() / "r.json"));
  }
}

std::string edited_formation_spec(const std::string& name, const std::function<void(io::json&)>& edit);

// Found by a red-team pass: each of these ended in "internal error" (exit 3)
// or ran until killed. Each is now refused before work starts, exit 1, naming the field.
TEST(DesignCommand, BoundedInputsAreRefusedBeforeWorkStarts) {
  struct Case {
    std::string name, args, expected;
  };
  const fs::path dir = scratch("bounded");
  const std::string spec = edited_spec("bounded_ok", [](io::json&) {});
  const std::string tiny = edited_spec("bounded_tiny", [](io::json& j) { j["simulation_step_s"] = 1e-9; });
  const std::string longer = edited_spec("bounded_long", [](io::json& j) {
    j["subsystems"].begin().value()["outer_loop_response"]["duration_s"] = 1e7;
  });
  auto formation = [&](const std::string& name, const std::function<void(io::json&)>& e) { return edited_formation_spec(name, e); };
  const std::string million = formation("million", [](io::json& j) { j["partition"]["n_r"] = 1000, j["partition"]["n_theta"] = 1000; });
  const std::string huge_int = formation("huge_int", [](io::json& j) { j["partition"]["n_r"] = 1e15; });
  const std::string samples = formation("samples", [](io::json& j) { j["simulation"]["samples_per_axis"] = 1000000; });
  const std::string step = formation("step", [](io::json& j) { j["simulation"]["dt_s"] = 1e-9; });
  // A duplicate key: nlohmann would keep the last silently.
  const fs::path dup = dir / "duplicate.json";
  {
    std::string text = io::read_json_file(spec).dump(1);
    text.insert(text.find('{') + 1, "\"settling_band\": 0.5,");
    std::ofstream(dup) << text;
  }
  // A gain-set spec with more vehicles than a scenario may fly.
  const fs::path many = dir / "many_vehicles.json";
  {
    io::json g = io::read_json_file(testing::data_path("gainsets/flight_test_2d.json"));
    g["design"] = testing::data_path("helion/design_spec.json");
    g["formation"] = testing::data_path("formation/flight_test_2d.json");
    g["vehicles"] = io::json::array();
    for (int k = 0; k < 17; ++k) g["vehicles"].push_back({{"id", "v" + std::to_string(k)}, {"role", k ? "follower" : "leader"}});
    std::ofstream(many) << g.dump(1);
  }
  const fs::path file_as_dir = dir / "a_file";
  std::ofstream(file_as_dir) << "x";
  const std::vector<Case> cases = {
      {"tiny simulation step", tiny + " --quiet --out " + (dir / "r.json").string(), "/simulation_step_s: 1e-09 s makes"},
      {"response of 1e7 s", longer + " --quiet --out " + (dir / "r.json").string(), "/duration_s: 10000000.0 s, more than the 3600.0 s"},
      {"duplicate key", dup.string() + " --quiet --out " + (dir / "r.json").string(), "/settling_band: the key appears twice"},
      {"10^6 cells", "formation " + million + " --out " + (dir / "t.json").string(), "1000000 cells, more than the 20000"},
      {"n_r = 1e15", "formation " + huge_int + " --out " + (dir / "t.json").string(), "/partition/n_r: expected an integer of at most 1e9"},
      {"10^6 samples per axis", "formation " + samples + " --out " + (dir / "t.json").string(), "/simulation/samples_per_axis: must lie in 1..20"},
      {"tiny formation step", "formation " + step + " --out " + (dir / "t.json").string(), "/simulation/dt_s: must lie in [1e-3, 0.5]"},
      {"17 vehicles", "gains export " + many.string() + " --out " + (dir / "g.json").string(), "/vehicles: 17 vehicles, more than the 16"},
      {"--out-dir is a file", "figures " + spec + " --out-dir " + file_as_dir.string(), "--out-dir " + file_as_dir.string() + ": not a folder"},
      {"--out-dir unwritable", "figures " + spec + " --out-dir /proc/hfc", "--out-dir /proc/hfc: "},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const CommandResult r = run_command(c.args);
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find(c.expected), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("internal error"), std::string::npos) << r.output;
  }
  EXPECT_FALSE(fs::exists(dir / "r.json"));
  EXPECT_FALSE(fs::exists(dir / "t.json"));
  EXPECT_FALSE(fs::exists(dir / "g.json"));
}

TEST(DesignCommand, MalformedJsonNamesTheFile) {
  const fs::path f = scratch("malformed") / "spec.json";
  std::ofstream(f) << "{ \"schema\": \"hfc.design_spec/1\", ";
  const CommandResult r = run_command(f.string() + " --quiet --out " + (f.parent_path() / "r.json").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find(f.string() + ": not valid JSON"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace hfc

namespace hfc {
namespace {

std::string edited_formation_spec(const std::string& name, const std::function<void(io::json&)>& edit) {
  io::json spec = io::read_json_file(testing::data_path("formation/simulation_2d.json"));
  edit(spec);
  const fs::path f = scratch("formation_" + name) / "spec.json";
  std::ofstream(f) << spec.dump(1);
  return f.string();
}

TEST(FormationCommand, ThesisSimulationPartitionIsFeasibleEverywhere) {
  const fs::path out = scratch("formation_ok") / "table.json";
  const CommandResult r = run_command("formation " + testing::data_path("formation/simulation_2d.json") + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const io::json j = io::read_json_file(out.string());
  EXPECT_EQ(j["schema"], "hfc.vertex_table/1");
  EXPECT_EQ(j["partition"]["rings"], 5);
  EXPECT_EQ(j["partition"]["sectors"], 13);
  for (const auto& e : j["entries"]) EXPECT_TRUE(e["holds"].get<bool>()) << e.dump();
  EXPECT_EQ(j["simulation_check"]["Cr-"]["samples"], j["simulation_check"]["Cr-"]["passed"]);
}

// Issue 18, item 4: the Section 4.5 partition designed to an in-cell command
// rate of 0.2 m/s^2 (unbounded it commands up to about 0.8): every entry holds,
// the report states the bound, the largest bound found and, independently,
// the largest sampled rate below it.
TEST(FormationCommand, AnAccelerationBoundIsMetAndReported) {
  const std::string spec = edited_formation_spec("acceleration", [](io::json& s) {
    s["acceleration_bound"] = {{"a_max_m_s2", 0.2}};
    s["solver"] = "nlopt";
  });
  const fs::path out = fs::path(spec).parent_path() / "table.json";
  const CommandResult r = run_command("formation " + spec + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("designed to at most 0.2 m/s^2"), std::string::npos) << r.output;
  const io::json j = io::read_json_file(out.string());
  EXPECT_EQ(j["acceleration_bound"]["a_max_m_s2"], 0.2);
  EXPECT_LE(j["acceleration_bound"]["worst_bound_m_s2"].get<double>(), 0.2);
  EXPECT_GT(j["acceleration_bound"]["worst_sampled_m_s2"].get<double>(), 0.0);
  EXPECT_LE(j["acceleration_bound"]["worst_sampled_m_s2"].get<double>(), j["acceleration_bound"]["worst_bound_m_s2"].get<double>());
  for (const auto& e : j["entries"]) {
    ASSERT_TRUE(e["holds"].get<bool>()) << e.dump();
    EXPECT_LE(e["acceleration_m_s2"]["bound"].get<double>(), 0.2);
  }
}

// A turn-rate bound of 0.3 rad/s for a leader at 2 m/s or faster becomes a
// command-rate bound of 0.3 x (2 - 1) = 0.3 m/s^2 (|u| <= 1 m/s); with an
// acceleration bound beside it the tighter one is designed to.
TEST(FormationCommand, ATurnRateBoundIsDesignedToThroughTheAccelerationItImplies) {
  for (const double a_max : {0.0, 0.2, 0.5}) {
    SCOPED_TRACE(a_max);
    const std::string spec = edited_formation_spec("turn_rate_" + std::to_string(a_max), [&](io::json& s) {
      s["turn_rate_bound"] = {{"omega_max_rad_s", 0.3}, {"leader_speed_min_m_s", 2.0}};
      if (a_max > 0) s["acceleration_bound"] = {{"a_max_m_s2", a_max}};
      s["solver"] = "nlopt";
    });
    const fs::path out = fs::path(spec).parent_path() / "table.json";
    const CommandResult r = run_command("formation " + spec + " --out " + out.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const io::json j = io::read_json_file(out.string())["acceleration_bound"];
    const double designed = a_max > 0 ? std::min(a_max, 0.3) : 0.3;
    EXPECT_NEAR(j["a_max_m_s2"].get<double>(), designed, 1e-12);
    EXPECT_NEAR(j["turn_rate"]["implied_a_max_m_s2"].get<double>(), 0.3, 1e-12);
    EXPECT_LE(j["worst_bound_m_s2"].get<double>(), designed);
    EXPECT_LE(j["turn_rate"]["worst_turn_rate_rad_s"].get<double>(), 0.3 * designed / 0.3 + 1e-12);
    EXPECT_NE(r.output.find("turn rate at most"), std::string::npos) << r.output;
  }
}

std::string spherical_formation_spec(const std::string& name, const std::function<void(io::json&)>& edit) {
  return edited_formation_spec(name, [&](io::json& s) {
    s["partition"] = {{"kind", "spherical"}, {"R_m_m", 50}, {"n_r", 5}, {"n_theta", 8}, {"n_phi", 4}, {"count_convention", "cells"}};
    s["required_labels"] = {{{"label", "C0"}, {"rings", {1}}}, {{"label", "Cr-"}}};
    s["solver"] = "nlopt";
    s["simulation"] = {{"samples_per_axis", 3}, {"dt_s", 0.1}};
    edit(s);
  });
}

// The same in 3-D: a spherical partition designed to 0.05 m/s^2 (entries over
// it scaled down): every entry holds within it, each entry states its bound and
// the rate sampled from its field, and the report says so.
TEST(FormationCommand, AnAccelerationBoundIsMetAndReportedIn3D) {
  const std::string spec = spherical_formation_spec("acceleration_3d", [](io::json& s) { s["acceleration_bound"] = {{"a_max_m_s2", 0.05}}; });
  const fs::path out = fs::path(spec).parent_path() / "table.json";
  const CommandResult r = run_command("formation " + spec + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("designed to at most 0.05 m/s^2 (entries over it scaled down)"), std::string::npos) << r.output;
  const io::json j = io::read_json_file(out.string());
  EXPECT_EQ(j["partition"]["kind"], "spherical");
  EXPECT_EQ(j["acceleration_bound"]["a_max_m_s2"], 0.05);
  EXPECT_LE(j["acceleration_bound"]["worst_bound_m_s2"].get<double>(), 0.05 * (1 + 1e-9));
  EXPECT_GT(j["acceleration_bound"]["worst_sampled_m_s2"].get<double>(), 0.0);
  EXPECT_LE(j["acceleration_bound"]["worst_sampled_m_s2"].get<double>(), j["acceleration_bound"]["worst_bound_m_s2"].get<double>());
  for (const auto& e : j["entries"]) {
    ASSERT_TRUE(e["feasible"].get<bool>()) << e.dump();
    EXPECT_LE(e["acceleration_m_s2"]["bound"].get<double>(), 0.05 * (1 + 1e-9));
    EXPECT_LE(e["acceleration_m_s2"]["sampled"].get<double>(), e["acceleration_m_s2"]["bound"].get<double>() * (1 + 1e-6));
  }
}

// In 3-D a turn-rate bound bounds the heading rate of the horizontal ground
// velocity with the leader at a horizontal speed of 2 m/s or more: 0.3 x (2 - 1)
// = 0.3 m/s^2 designed to, and the implied heading rate reported.
TEST(FormationCommand, ATurnRateBoundIsDesignedToIn3D) {
  const std::string spec = spherical_formation_spec("turn_rate_3d", [](io::json& s) {
    s["turn_rate_bound"] = {{"omega_max_rad_s", 0.3}, {"leader_speed_min_m_s", 2.0}};
  });
  const fs::path out = fs::path(spec).parent_path() / "table.json";
  const CommandResult r = run_command("formation " + spec + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("m/s or faster horizontally"), std::string::npos) << r.output;
  const io::json j = io::read_json_file(out.string())["acceleration_bound"];
  EXPECT_NEAR(j["a_max_m_s2"].get<double>(), 0.3, 1e-12);
  EXPECT_LE(j["worst_bound_m_s2"].get<double>(), 0.3 * (1 + 1e-9));
  EXPECT_LE(j["turn_rate"]["worst_turn_rate_rad_s"].get<double>(), 0.3 * (1 + 1e-9));
  EXPECT_GT(j["worst_sampled_m_s2"].get<double>(), 0.0);
}

TEST(FormationCommand, ThesisSphericalPartitionIsFeasibleEverywhere) {
  const fs::path out = scratch("formation_3d") / "table.json";
  const CommandResult r = run_command("formation " + testing::data_path("formation/simulation_3d.json") + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const io::json j = io::read_json_file(out.string());
  EXPECT_EQ(j["partition"]["cones"], 10);
  EXPECT_EQ(j["entries"].size(), 3000u * 7 - 2 * 200 - 2 * 300);  // alpha removes Cr-/Cr+ and Cphi-/Cphi+ at the ends
  for (const auto& e : j["entries"]) {
    EXPECT_TRUE(e["feasible"].get<bool>()) << e.dump();
    EXPECT_EQ(e["u_m_s"].size(), 8u);
  }
  for (const auto& [label, s] : j["simulation_check"].items()) EXPECT_EQ(s["samples"], s["passed"]) << label;
  // The supervisor's labels are simulated in every cell (C0: ring 1).
  // The supervisor's labels in every cell where alpha allows them (C0: ring 1, plus sector 1 elsewhere).
  EXPECT_EQ(j["simulation_check"]["Cr-"]["cells"], (15 - 1) * 20 * 10);
  EXPECT_EQ(j["simulation_check"]["Ctheta+"]["cells"], 15 * 20 * 10);
  EXPECT_EQ(j["simulation_check"]["C0"]["cells"], 20 * 10 + (15 - 1) * 10);
  // Joint optimisation in 3-D: the centre, and per ring curve two axis points
  // and n_theta (n_phi - 1) others; none continuous.
  const int rings = j["partition"]["rings"], sectors = j["partition"]["sectors"], cones = j["partition"]["cones"];
  const int vertices = 1 + rings * (2 + sectors * (cones - 1));
  EXPECT_EQ(j["continuity"]["vertices"], vertices);
  EXPECT_EQ(j["continuity"]["continuous_at"], 0);
  EXPECT_EQ(j["continuity"]["not_continuous_at"].size(), static_cast<std::size_t>(vertices));
}

TEST(SupervisorsCommand, VerifiesAndExports) {
  const fs::path dir = scratch("supervisors");
  const CommandResult r =
      run_command("supervisors " + testing::data_path("formation/simulation_2d.json") + " --out " + (dir / "sup").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // The thesis model's 221 states and the 13 keep elements of ring 1 (docs/des.md).
  EXPECT_NE(r.output.find("closed loop: 234 states, nonblocking: yes"), std::string::npos) << r.output;
  const io::json t = io::read_json_file((dir / "sup.decision_table.json").string());
  EXPECT_EQ(t["states"].size(), 234u);
  ASSERT_EQ(t["offset"].size(), t["states"].size() + 1);
  EXPECT_EQ(t["edge_event"].size(), t["offset"].back().get<std::size_t>());
  EXPECT_EQ(t["edge_next"].size(), t["edge_event"].size());
  EXPECT_TRUE(fs::exists(dir / "sup.dot"));
  // The exported closed loop read back by `automaton`, as a program reads it.
  const CommandResult a = run_command("automaton --json " + (dir / "sup.closed_loop.json").string());
  ASSERT_EQ(a.exit_code, 0) << a.output;
  const io::json s = io::json::parse(a.output);
  EXPECT_EQ(s["schema"], "hfc.automaton_summary/1");
  EXPECT_EQ(s["states"], 234);
  EXPECT_EQ(s["nonblocking"], true);
  EXPECT_GT(s["transitions"].get<int>(), 221);
  // The verdicts for programs (stdout alone).
  const CommandResult js = run_command("supervisors " + testing::data_path("formation/simulation_2d.json") + " --out " +
                                       (dir / "sup2").string() + " --json 2>/dev/null #");
  ASSERT_EQ(js.exit_code, 0) << js.output;
  const io::json v = io::json::parse(js.output);
  EXPECT_EQ(v["schema"], "hfc.supervisors_verdict/1");
  EXPECT_EQ(v["closed_loop_states"], 234);
  EXPECT_TRUE(v["S_F_controllable"].get<bool>() && v["S_C_controllable"].get<bool>() && v["nonblocking"].get<bool>());
  ASSERT_EQ(v["written"].size(), 3u);
  for (const auto& f : v["written"]) EXPECT_TRUE(fs::exists(f.get<std::string>())) << f;
}

TEST(AutomatonCommand, BadFilesAreRejectedNamingTheItem) {
  const fs::path dir = scratch("automaton");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"events":[{"name":"a","controllable":true}],"states":[{"name":"x"}],"transitions":[]})", "initial set is empty"},
      {R"({"events":[{"name":"a","controllable":true}],"states":[{"name":"x","initial":true},{"name":"x"}],"transitions":[]})",
       "state \"x\" defined twice"},
      {R"({"events":[{"name":"a","controllable":true}],"states":[{"name":"x","initial":true}],"transitions":[[0,1,0]]})",
       "unknown event"},
      {R"({"events":[{"name":"a","controllable":true}],"states":[{"name":"x","initial":true},{"name":"y"}],"transitions":[[0,0,0],[0,0,1]]})",
       "nondeterminism"},
      // A state index past 2^32 is unknown, not state 0 after wrapping; a string is not a boolean.
      {R"({"events":[{"name":"a","controllable":true}],"states":[{"name":"x","initial":true}],"transitions":[[4294967296,0,0]]})",
       "names an unknown state"},
      {R"({"events":[{"name":"a","controllable":true}],"states":[{"name":"x","initial":"yes"}],"transitions":[]})",
       "\"initial\" must be true or false"},
      {R"({"events":[{"name":"a","controllable":true}],"states":[{"name":"x","initial":true},{"name":"y","marked":1}],"transitions":[]})",
       "\"marked\" must be true or false"}};
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const fs::path f = dir / ("bad" + std::to_string(k) + ".json");
    std::ofstream(f) << cases[k].first;
    const CommandResult r = run_command("automaton " + f.string());
    EXPECT_EQ(r.exit_code, 1) << cases[k].first;
    EXPECT_NE(r.output.find("error: " + f.string() + ": "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(cases[k].second), std::string::npos) << r.output;
  }
}

// Width and height from a PNG header (bytes 16-23, big-endian).
std::pair<int, int> png_size(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  unsigned char hdr[24] = {};
  in.read(reinterpret_cast<char*>(hdr), 24);
  return {(hdr[16] << 24) | (hdr[17] << 16) | (hdr[18] << 8) | hdr[19], (hdr[20] << 24) | (hdr[21] << 16) | (hdr[22] << 8) | hdr[23]};
}

// Other airframes (one coupled subsystem, 4 inputs, 4 outputs: the synthetic model
// and the published Westland Lynx): the design, its figures (a Bode panel per G_in
// entry: 4 x 4) and its report, where the two-subsystem HeLion layout used to stop
// them ("render: bad grid or size").
TEST(OtherAirframes, TheCoupledModelsDesignDrawAndReport) {
  for (const std::string airframe : {"synthetic_coupled", "lynx"}) {
    SCOPED_TRACE(airframe);
    const std::string spec = testing::data_path(airframe + "/design_spec.json");
    const fs::path dir = scratch(airframe);
    const CommandResult d = run_command(spec + " --out " + (dir / "margins.json").string());
    ASSERT_EQ(d.exit_code, 0) << d.output;
    EXPECT_NE(d.output.find("export gates: all"), std::string::npos) << d.output;
    const CommandResult f = run_command("figures " + spec + " --out-dir " + (dir / "figures").string());
    ASSERT_EQ(f.exit_code, 0) << f.output;
    EXPECT_EQ(png_size(dir / "figures" / "coupled_bode.png"), (std::pair{2000, 1400}));
    const CommandResult r = run_command("report " + testing::data_path("gainsets/" + airframe + ".json") + " --out-dir " + (dir / "report").string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_TRUE(fs::exists(dir / "report" / "report.html"));
  }
}

TEST(FiguresCommand, WritesEveryDesignFigure) {
  const fs::path dir = scratch("figures");
  const CommandResult r = run_command("figures --out-dir " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* key : {"subsystem_1", "subsystem_2"})
    for (const auto& [name, w, h] : {std::tuple{"_loci.png", 800, 700}, {"_g22_sigma.png", 800, 500}, {"_bode.png", 1000, 700}}) {
      const fs::path f = dir / (std::string(key) + name);
      ASSERT_TRUE(fs::exists(f)) << f;
      EXPECT_NE(r.output.find(f.string()), std::string::npos) << "the command says where it wrote";
      // Size and content are checked by decoding in tests/plots; here the PNG header's.
      EXPECT_EQ(png_size(f), (std::pair{w, h})) << f;
      EXPECT_GT(fs::file_size(f), 5000u) << f;  // anti-aliased curves, ticks and labels, not a blank page
      // The vector formats beside it by default (their content: tests/plots/test_vector_figures.cpp).
      for (const char* ext : {".svg", ".pdf"}) EXPECT_TRUE(fs::exists(fs::path(f).replace_extension(ext))) << f << ext;
    }
}

TEST(FiguresCommand, FormatsChoosesTheFilesAndABadFormatIsAUsageError) {
  const fs::path dir = scratch("figures_formats");
  const CommandResult r = run_command("figures --formats=svg --out-dir " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::size_t svgs = 0, others = 0;
  for (const auto& e : fs::directory_iterator(dir)) (e.path().extension() == ".svg" ? svgs : others) += 1;
  EXPECT_GE(svgs, 6u);
  EXPECT_EQ(others, 0u);
  const fs::path bad = scratch("figures_bad_format");
  const CommandResult b = run_command("figures --formats png,jpeg --out-dir " + bad.string());
  EXPECT_EQ(b.exit_code, 2) << b.output;
  EXPECT_NE(b.output.find("\"jpeg\" is not a figure format"), std::string::npos) << b.output;
  EXPECT_TRUE(fs::is_empty(bad));
}

struct BadFormation {
  const char* name;
  std::function<void(io::json&)> edit;
  const char* expected;
};
void PrintTo(const BadFormation& c, std::ostream* os) { *os << c.name; }
class BadFormationSpec : public ::testing::TestWithParam<BadFormation> {};

TEST_P(BadFormationSpec, IsRejectedClearlyAndWritesNothing) {
  const BadFormation& c = GetParam();
  const std::string spec = edited_formation_spec(c.name, c.edit);
  const fs::path out = fs::path(spec).parent_path() / "table.json";
  const CommandResult r = run_command("formation " + spec + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find(c.expected), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadFormationSpec,
    ::testing::Values(
        BadFormation{"radius", [](io::json& s) { s["partition"]["R_m_m"] = 0; }, "/partition: R_m must be a positive"},
        BadFormation{"rings", [](io::json& s) { s["partition"]["n_r"] = 0; }, "/partition: n_r = 0 gives no ring"},
        BadFormation{"speed", [](io::json& s) { s["velocity_bound"]["v_max_m_s"] = -1; }, "/velocity_bound/v_max_m_s: must be > 0"},
        BadFormation{"label", [](io::json& s) { s["required_labels"][0]["label"] = "Cz+"; }, "unknown label \"Cz+\""},
        BadFormation{"forbidden", [](io::json& s) { s["required_labels"].push_back({{"label", "Cr-"}, {"rings", {1}}}); },
                     "required label Cr- in R_{1,1}: not allowed by the plant"},
        // Two sectors made the required labels infeasible (the sector is pi wide) and the DES model's detection
        // events coincide; the spec is refused at load now.
        BadFormation{"two_sectors", [](io::json& s) { s["partition"]["n_theta"] = 2; }, "/partition/n_theta: at least 3 sectors"},
        BadFormation{"acceleration_zero", [](io::json& s) { s["acceleration_bound"] = {{"a_max_m_s2", 0}}; },
                     "/acceleration_bound/a_max_m_s2: must be > 0"},
        BadFormation{"acceleration_huge", [](io::json& s) { s["acceleration_bound"] = {{"a_max_m_s2", 1e3}}; },
                     "/acceleration_bound/a_max_m_s2: at most 50 m/s^2"},
        BadFormation{"acceleration_key", [](io::json& s) { s["acceleration_bound"] = {{"a_max", 0.2}}; }, "/acceleration_bound"},
        BadFormation{"turn_rate_slow_leader", [](io::json& s) { s["turn_rate_bound"] = {{"omega_max_rad_s", 0.3}, {"leader_speed_min_m_s", 1.0}}; },
                     "/turn_rate_bound/leader_speed_min_m_s: must exceed the largest relative speed 1.0 m/s"},
        BadFormation{"turn_rate_huge", [](io::json& s) { s["turn_rate_bound"] = {{"omega_max_rad_s", 100}, {"leader_speed_min_m_s", 3.0}}; },
                     "/turn_rate_bound/omega_max_rad_s: at most 10 rad/s"},
        BadFormation{"turn_rate_missing", [](io::json& s) { s["turn_rate_bound"] = {{"omega_max_rad_s", 0.3}}; },
                     "/turn_rate_bound"},
        BadFormation{"turn_rate_3d_slow_leader",
                     [](io::json& s) {
                       s["partition"]["kind"] = "spherical";
                       s["partition"]["n_phi"] = 6;
                       s["velocity_bound"]["kind"] = "box";
                       s["turn_rate_bound"] = {{"omega_max_rad_s", 0.3}, {"leader_speed_min_m_s", 1.4}};
                     },
                     "/turn_rate_bound/leader_speed_min_m_s: must exceed the largest relative speed 1.4142"}),
    [](const ::testing::TestParamInfo<BadFormation>& i) { return std::string(i.param.name); });

}  // namespace
}  // namespace hfc
