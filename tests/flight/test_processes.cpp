// Three processes on 127.0.0.1 (ground station, leader, follower; hfc-fly
// ground / vehicle) fly the Section 5.4 line-tracking scenario. Killing the
// leader process triggers the link-loss policy in the follower; then the
// follower is killed with SIGKILL, and its log keeps every complete record.
// Also `hfc-fly run` as a program: its printed obstacle verdict.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "flight/formation_interface.hpp"
#include "flight/link_keys.hpp"
#include "flight/telemetry_log.hpp"
#include "flight/udp_link.hpp"
#include "flight_fixture.hpp"

namespace hfc::flight {
namespace {

pid_t spawn(const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(HFC_FLY_EXE, argv.data());
    _exit(127);
  }
  return pid;
}

using testing::column;

// The shipped scenario `name` cut to `duration_s`, with absolute paths and
// `edit` applied, written into `dir` as `file`. Returns the scenario's path.
std::string scenario_copy(const std::string& name, double duration_s, const std::string& dir, const std::string& file,
                          const std::function<void(nlohmann::json&)>& edit = {}) {
  const std::string shipped = testing::data_path("scenarios/" + name + ".json");
  nlohmann::json sc = nlohmann::json::parse(std::ifstream(shipped));
  sc["duration_s"] = duration_s;
  const std::filesystem::path from = std::filesystem::path(shipped).parent_path();
  auto absolute = [&](const nlohmann::json& relative) { return (from / relative.get<std::string>()).lexically_normal().string(); };
  sc["model"] = absolute(sc["model"]);
  for (auto& v : sc["vehicles"]) v["mission"] = absolute(v["mission"]);
  if (edit) edit(sc);
  const std::string scenario = dir + "/" + file;
  std::ofstream(scenario) << sc.dump(1);
  return scenario;
}

// scenario_copy with link keys provisioned for it (never in the repository,
// mode 0600) as dir/keys.json.
std::string scenario_with_keys(const std::string& name, double duration_s, const std::string& dir, const std::string& file) {
  const std::string scenario = scenario_copy(name, duration_s, dir, file);
  int st = 0;
  const pid_t k = spawn({"hfc-fly", "keys", scenario, "--out", dir + "/keys.json"});
  waitpid(k, &st, 0);
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << "hfc-fly keys " << scenario;
  return scenario;
}

TEST(Processes, LeaderFollowerAndGroundStationOverUdpThenLinkLossThenKill9) {
  const std::string dir = testing::run_dir("processes");
  // The line scenario, 80 s long.
  const std::string scenario = scenario_with_keys("section54_line", 80, dir, "line.json"), keys = dir + "/keys.json";
  if (::testing::Test::HasFailure()) return;
  const std::string gains = testing::exported_gain_set("flight_test_2d");

  const double scale = 10;  // 10 x real time: 80 s of flight in 8 s
  const int port = 20000 + static_cast<int>(getpid() % 20000) * 2;
  const auto start = std::chrono::system_clock::now() + std::chrono::milliseconds(700);
  const std::string at = std::to_string(std::chrono::duration_cast<std::chrono::nanoseconds>(start.time_since_epoch()).count());
  auto common = [&](std::vector<std::string> a) {
    for (const std::string& x :
         std::vector<std::string>{"--out", dir, "--keys", keys, "--port-base", std::to_string(port), "--time-scale", std::to_string(scale), "--start-at", at})
      a.push_back(x);
    return a;
  };
  const pid_t ground = spawn(common({"hfc-fly", "ground", scenario}));
  const pid_t leader = spawn(common({"hfc-fly", "vehicle", scenario, "--id", "leader", "--gains", gains, "--development-keys"}));
  const pid_t follower = spawn(common({"hfc-fly", "vehicle", scenario, "--id", "follower", "--gains", gains, "--development-keys"}));
  ASSERT_GT(ground, 0);
  ASSERT_GT(leader, 0);
  ASSERT_GT(follower, 0);
  // An attacker without the keys, from 5 s to 15 s of flight: Fault commands "from the ground
  // station" to the follower, telemetry "from the leader" to the ground station. Neither may act.
  const LinkKeys stolen_ids = generate_link_keys({0, 1});
  std::string error;
  {
    auto as_ground = UdpLink::open(port + 10, LinkAuthenticator(stolen_ids, 0), error);
    auto as_leader = UdpLink::open(port + 11, LinkAuthenticator(stolen_ids, 1), error);
    ASSERT_TRUE(as_ground && as_leader) << error;
    std::this_thread::sleep_until(start + std::chrono::milliseconds(500));
    for (int i = 0; i < 100; ++i) {
      LinkMessage fault, tel;
      fault.kind = LinkMessage::Kind::GroundCommand;
      fault.command = LinkMessage::Command::Fault;
      fault.sequence = tel.sequence = std::uint64_t{1} << 62;  // far ahead of any genuine counter
      fault.time_s = tel.time_s = 5 + 0.1 * i;
      tel.kind = LinkMessage::Kind::Telemetry;
      tel.position[0] = 9999;
      as_ground->send(port + 2, fault);  // the follower (vehicle 1)
      as_leader->send(port, tel);        // the ground station
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  std::this_thread::sleep_until(start + std::chrono::milliseconds(3000));  // 30 s into the flight
  kill(leader, SIGKILL);
  // 65 s: the follower has been in Emergency for ~30 s (margin for a loaded machine falling behind its deadlines).
  std::this_thread::sleep_until(start + std::chrono::milliseconds(6500));
  kill(follower, SIGKILL);
  int status = 0;
  waitpid(leader, &status, 0);
  waitpid(follower, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status));
  waitpid(ground, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);

  // The leader's log (also killed) tells when it went silent.
  const TelemetryRead lead = read_telemetry(dir + "/leader.log");
  ASSERT_TRUE(lead.error.empty()) << lead.error;
  ASSERT_FALSE(lead.samples.empty());
  const double leader_died = lead.samples.back()[0];
  EXPECT_GT(leader_died, 20);
  EXPECT_LT(leader_died, 40);

  // The follower's log survived SIGKILL: every record readable, consecutive from the first tick.
  const TelemetryRead f = read_telemetry(dir + "/follower.log");
  ASSERT_TRUE(f.error.empty()) << f.error;
  ASSERT_GT(f.samples.size(), 2000u);
  for (std::size_t k = 1; k < f.samples.size(); ++k) ASSERT_GT(f.sample_sequence[k], f.sample_sequence[k - 1]);
  for (std::size_t k = 0; k < f.samples.size(); ++k) ASSERT_NEAR(f.samples[k][0], 0.02 * static_cast<double>(k), 1e-9);
  EXPECT_GT(f.samples.back()[0], leader_died + 10);  // it was still flying (in Emergency) when killed

  // Before the leader died the follower flew the formation on a fresh link; afterwards it held,
  // then went to Emergency link_lost_s after the leader's last state.
  const std::size_t t = column(f, "t"), link = column(f, "link"), mode = column(f, "coordination_mode"), fault = column(f, "fault");
  double emergency = -1;
  int fresh = 0, holding = 0;
  for (const auto& row : f.samples) {
    if (row[t] > 5 && row[t] < leader_died - 1) fresh += row[link] == static_cast<double>(LinkState::Fresh);
    if (row[t] > leader_died + 1.5 && row[t] < leader_died + 4.5) holding += row[link] == static_cast<double>(LinkState::Holding);
    if (emergency < 0 && row[mode] == static_cast<double>(CoordinationMode::Emergency)) {
      emergency = row[t];
      EXPECT_EQ(row[fault], static_cast<double>(FaultCause::LeaderLinkLost));
    }
  }
  const FormationOptions policy;
  EXPECT_GT(fresh, 0.9 * 50 * (leader_died - 6));
  EXPECT_GT(holding, 0.9 * 50 * 3);
  EXPECT_GE(emergency, leader_died + policy.link_lost_s - 0.1);
  EXPECT_LE(emergency, leader_died + policy.link_lost_s + 0.6);  // + the leader log's flush interval (0.5 s) and the playout (0.05 s)

  // The ground station heard both vehicles.
  std::ifstream g(dir + "/ground.csv");
  std::string line;
  int from_leader = 0, from_follower = 0;
  std::getline(g, line);
  while (std::getline(g, line)) {
    const auto c = line.find(',');
    const int sender = std::stoi(line.substr(c + 1));
    from_leader += sender == 1;
    from_follower += sender == 2;
  }
  EXPECT_GT(from_leader, 100);
  EXPECT_GT(from_follower, 100);
  // The spoofed telemetry was refused and counted, never recorded as real.
  std::ifstream all(dir + "/ground.csv");
  const std::string csv((std::istreambuf_iterator<char>(all)), std::istreambuf_iterator<char>());
  EXPECT_EQ(csv.find(",9999,"), std::string::npos);
  const nlohmann::json gs = nlohmann::json::parse(std::ifstream(dir + "/ground.summary.json"));
  EXPECT_EQ(gs["link_rejections"]["bad authentication tag"].get<int>(), 100) << gs.dump();
}

// The ground station and one process per vehicle `ids` fly `scenario` (its
// keys in dir/keys.json) with the exported set `gains` at 5 x real time; each
// must exit 0 without a fault. Returns the vehicles' logs, in `ids` order.
std::vector<TelemetryRead> fly_as_processes(const std::string& scenario, const std::string& dir, const std::string& gains,
                                            const std::vector<std::string>& ids, int port_salt) {
  const int port = 20000 + static_cast<int>((getpid() + port_salt) % 20000) * 2;
  const auto start = std::chrono::system_clock::now() + std::chrono::milliseconds(700);
  const std::string at = std::to_string(std::chrono::duration_cast<std::chrono::nanoseconds>(start.time_since_epoch()).count());
  auto common = [&](std::vector<std::string> a) {
    for (const std::string& x : std::vector<std::string>{"--out", dir, "--keys", dir + "/keys.json", "--port-base", std::to_string(port), "--time-scale", "5",
                                                         "--start-at", at})
      a.push_back(x);
    return a;
  };
  std::vector<pid_t> pids = {spawn(common({"hfc-fly", "ground", scenario}))};
  for (const auto& id : ids) pids.push_back(spawn(common({"hfc-fly", "vehicle", scenario, "--id", id, "--gains", gains, "--development-keys"})));
  for (const pid_t p : pids) {
    int status = 0;
    EXPECT_GT(p, 0);
    if (p <= 0) continue;
    waitpid(p, &status, 0);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  }
  std::vector<TelemetryRead> logs;
  for (const auto& id : ids) {
    logs.push_back(read_telemetry(dir + "/" + id + ".log"));
    EXPECT_TRUE(logs.back().error.empty()) << id << ": " << logs.back().error;
    EXPECT_EQ(logs.back().samples.size(), logs[0].samples.size()) << id;
    const nlohmann::json sum = nlohmann::json::parse(std::ifstream(dir + "/" + id + ".summary.json"));
    EXPECT_EQ(sum["fault"], "none") << id << ": " << sum.dump();
  }
  return logs;
}

// The shipped multi-follower scenario `name` (a leader and f1..f4), cut to 60 s
// with fresh keys in a run directory `dir_name`, flown as processes with the
// exported set `gains`. `logs` is empty when the set-up or a process failed
// (the test has failed then).
struct FlownFormation {
  std::string dir, scenario;
  std::vector<std::string> ids = {"leader", "f1", "f2", "f3", "f4"};
  std::vector<TelemetryRead> logs;
};
FlownFormation fly_formation_as_processes(const std::string& name, const std::string& dir_name, const std::string& gains, int port_salt) {
  FlownFormation f;
  f.dir = testing::run_dir(dir_name);
  f.scenario = scenario_with_keys(name, 60, f.dir, name + ".json");
  if (::testing::Test::HasFailure()) return f;
  std::vector<TelemetryRead> logs = fly_as_processes(f.scenario, f.dir, testing::exported_gain_set(gains), f.ids, port_salt);
  if (!::testing::Test::HasFailure()) f.logs = std::move(logs);
  return f;
}

// Every two vehicles at least `limit` apart at every row of their logs (the
// processes tick in lockstep with the scenario's clock: row k is t = k dt in
// each). Returns the least distance seen.
double expect_every_pair_apart(const std::vector<TelemetryRead>& logs, const std::vector<std::string>& ids, double limit) {
  double least = 1e300;
  for (std::size_t a = 0; a < logs.size(); ++a)
    for (std::size_t b = a + 1; b < logs.size(); ++b)
      for (std::size_t k = 0; k < logs[a].samples.size(); ++k) {
        double d2 = 0;
        for (const char* n : {"true_x", "true_y", "true_z"}) d2 += std::pow(logs[a].samples[k][column(logs[a], n)] - logs[b].samples[k][column(logs[b], n)], 2);
        least = std::min(least, std::sqrt(d2));
        if (std::sqrt(d2) < limit) {
          ADD_FAILURE() << ids[a] << "-" << ids[b] << " " << std::sqrt(d2) << " m apart at row " << k;
          return least;
        }
      }
  return least;
}

// Issue 18 over UDP: the leader, four followers and the ground station as six
// processes fly the wedge scenario; every follower takes its slot and every
// pair of vehicles stays above the scenario's separation, judged from the
// processes' own logs (true positions, tick by tick).
TEST(Processes, FourFollowersInAWedgeOverUdpKeepEveryPairApart) {
  const FlownFormation flown = fly_formation_as_processes("wedge_4_line", "processes_wedge", "wedge_4", 5000);
  if (flown.logs.empty()) return;
  const std::string& dir = flown.dir;
  const std::string& scenario = flown.scenario;
  const std::vector<std::string>& ids = flown.ids;
  const std::vector<TelemetryRead>& logs = flown.logs;
  // One mission clock: a reconfiguration's steps are certified for followers that step at once (docs/des.md
  // "Reconfiguration"), and over UDP each starts its mission when StartMission arrives. Measured here: the same
  // tick for all four; asserted within 5 ticks (a loaded machine may delay a datagram past a tick).
  std::vector<double> started;
  for (std::size_t v = 1; v < ids.size(); ++v) {
    const std::size_t phase = column(logs[v], "phase"), t = column(logs[v], "t");
    for (const auto& row : logs[v].samples)
      if (row[phase] != logs[v].samples.front()[phase]) {
        started.push_back(row[t]);
        break;
      }
  }
  ASSERT_EQ(started.size(), 4u);
  const auto [first, last] = std::minmax_element(started.begin(), started.end());
  EXPECT_LE(*last - *first, 5 * 0.02 + 1e-9) << "the followers' missions started " << *last - *first << " s apart";
  std::printf("followers' mission starts spread over %.2f s\n", *last - *first);
  // Every follower reaches ring 1 (its cell's ring, from the log) and ends there.
  for (std::size_t v = 1; v < ids.size(); ++v) {
    const std::size_t ring = column(logs[v], "ring");
    bool reached = false;
    for (const auto& row : logs[v].samples) reached = reached || row[ring] == 1;
    EXPECT_TRUE(reached) << ids[v];
    EXPECT_EQ(logs[v].samples.back()[ring], 1) << ids[v];
  }
  // Every pair apart at every tick.
  EXPECT_LT(expect_every_pair_apart(logs, ids, nlohmann::json::parse(std::ifstream(scenario))["separation_m"].get<double>()), 1e300);
  // One leader frame for every follower (flight/leader_playout.hpp): two followers fly different leader states
  // only at a tick one of them counts late. Measured before the playout, each flying its newest message: 18 % of
  // the follower pairs' rows differed; with it, none in five runs here (no late ticks).
  const double rate = nlohmann::json::parse(std::ifstream(scenario))["control_rate_hz"].get<double>();
  std::vector<long> late(ids.size(), 0);
  for (std::size_t v = 1; v < ids.size(); ++v) {
    const nlohmann::json sum = nlohmann::json::parse(std::ifstream(dir + "/" + ids[v] + ".summary.json"));
    ASSERT_TRUE(sum.contains("leader_frame")) << ids[v];
    EXPECT_NEAR(sum["leader_frame"]["playout_s"].get<double>(), 2.5 / rate, 1e-9) << "no sensor delay in the scenario";
    late[v] = sum["leader_frame"]["late_ticks"].get<long>();
  }
  for (std::size_t a = 1; a < ids.size(); ++a)
    for (std::size_t b = a + 1; b < ids.size(); ++b) {
      long differing = 0;
      for (std::size_t k = 0; k < logs[a].samples.size(); ++k)
        for (const char* n : {"leader_x", "leader_y", "leader_z"})
          if (logs[a].samples[k][column(logs[a], n)] != logs[b].samples[k][column(logs[b], n)]) {
            ++differing;
            break;
          }
      EXPECT_LE(differing, late[a] + late[b]) << ids[a] << "-" << ids[b];
    }
}

// A chain over UDP (data/gainsets/column_4_chain.json): each follower's
// process flies against the state its reference's process sends it (f1 the
// leader's, f2 f1's, ...), taken from that sender only. Every follower reaches
// and ends in ring 1, every pair stays apart, and what each logs as its
// reference is the follower ahead (about 40 m astern of it), not the leader.
TEST(Processes, AChainOfFourFollowersOverUdpFliesEachAgainstTheOneAhead) {
  const FlownFormation flown = fly_formation_as_processes("column_4_chain_line", "processes_chain", "column_4_chain", 11000);
  if (flown.logs.empty()) return;
  const std::vector<std::string>& ids = flown.ids;
  const std::vector<TelemetryRead>& logs = flown.logs;
  const double limit = nlohmann::json::parse(std::ifstream(flown.scenario))["separation_m"].get<double>();
  for (std::size_t v = 1; v < ids.size(); ++v) {
    SCOPED_TRACE(ids[v]);
    const std::size_t ring = column(logs[v], "ring");
    bool reached = false;
    for (const auto& row : logs[v].samples) reached = reached || row[ring] == 1;
    EXPECT_TRUE(reached);
    EXPECT_EQ(logs[v].samples.back()[ring], 1);
    // Its reference, as it flew it, is the vehicle ahead: at the end within a few metres of that one's own
    // estimate (the playout's few ticks at up to 3 m/s, and ring 1), and 40 m from the leader's when v > 1.
    const auto& mine = logs[v].samples.back();
    const auto& ahead = logs[v - 1].samples.back();
    const double to_ahead = std::hypot(mine[column(logs[v], "leader_x")] - ahead[column(logs[v - 1], "est_x")],
                                       mine[column(logs[v], "leader_y")] - ahead[column(logs[v - 1], "est_y")]);
    EXPECT_LT(to_ahead, 1.0);
    if (v > 1) {
      const auto& lead = logs[0].samples.back();
      EXPECT_GT(std::hypot(mine[column(logs[v], "leader_x")] - lead[column(logs[0], "est_x")],
                           mine[column(logs[v], "leader_y")] - lead[column(logs[0], "est_y")]),
                30.0);
    }
  }
  expect_every_pair_apart(logs, ids, limit);
}

// `hfc-fly run` prints the least obstacle clearance against the limit the
// summary judges it by: the scenario's separation, or contact without one.
TEST(HfcFlyRun, PrintsTheLeastObstacleClearanceAgainstItsLimit) {
  const std::string dir = testing::run_dir("fly_run_obstacle"), gains = testing::exported_gain_set("flight_test_2d");
  auto run = [&](const std::string& scenario) {
    std::string out;
    FILE* p = ::popen((std::string(HFC_FLY_EXE) + " run " + scenario + " --gains " + gains + " --development-keys --out " + dir + " 2>&1").c_str(), "r");
    if (!p) return out;
    char buf[4096];
    while (const std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
    const int st = ::pclose(p);
    EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << out;
    return out;
  };
  const std::string with = run(scenario_copy("section54_line_obstacle", 40, dir, "with.json"));
  EXPECT_NE(with.find("obstacles: least clearance"), std::string::npos) << with;
  EXPECT_NE(with.find("0 of 2 below 3 m"), std::string::npos) << with;
  const std::string without = run(scenario_copy("section54_line_obstacle", 40, dir, "without.json", [](nlohmann::json& s) { s.erase("separation_m"); }));
  EXPECT_NE(without.find("0 of 2 inside an obstacle (the scenario declares no separation)"), std::string::npos) << without;
  EXPECT_EQ(without.find("below 0 m"), std::string::npos) << without;
}

}  // namespace
}  // namespace hfc::flight
