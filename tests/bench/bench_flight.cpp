// Google Benchmark (flight issue): the full onboard tick of a follower (formation
// interface + supervision + coordination + regulation + the telemetry record),
// 2-D (10 x 20) and 3-D (15 x 20 x 10), side by side with a leader's tick
// (no formation layer) and the regulation layer alone; allocations per tick are
// counted, the switching ticks (the field changes cell or label) timed apart;
// and a 300 s SIL mission end to end. Results: docs/benchmarks.md.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <deque>
#include <memory>
#include <filesystem>
#include <fstream>

#include "allocation_counter.hpp"
#include "design/gain_set_export.hpp"
#include "flight/link_auth.hpp"
#include "flight/linear_helicopter.hpp"
#include "flight/mission.hpp"
#include "flight/regulation_layer.hpp"
#include "flight/sil_scenario.hpp"
#include "flight/telemetry_log.hpp"
#include "flight/udp_link.hpp"
#include "flight/vehicle_telemetry.hpp"

namespace hfc::flight {
namespace {

std::string data(const std::string& rel) { return std::string(HFC_SOURCE_DIR) + "/data/" + rel; }

const GainSet& gain_set(const std::string& spec) {
  static std::map<std::string, GainSet> cache;
  auto it = cache.find(spec);
  if (it == cache.end()) {
    const GainSetSpec s = load_gain_set_spec(data("gainsets/" + spec + ".json"));
    const GainSetCandidate c = build_gain_set_candidate(s);
    ExportOptions o;
    o.created_utc = "2026-01-01T00:00:00Z";
    it = cache.emplace(spec, parse_gain_set(gain_set_document(s, c, check_gain_set_candidate(c, o), o), spec).get()).first;
  }
  return it->second;
}

// p50, p99 and max of the timed ticks as counters named prefix + "p50_us", ...
void tick_time_counters(benchmark::State& st, std::vector<double>& times, const std::string& prefix) {
  std::sort(times.begin(), times.end());
  st.counters[prefix + "p50_us"] = times[times.size() / 2];
  st.counters[prefix + "p99_us"] = times[static_cast<std::size_t>(0.99 * (times.size() - 1))];
  st.counters[prefix + "max_us"] = times.back();
}

// Replays a scenario's follower (or leader) tick by tick through the SIL so that the
// timed ticks see realistic inputs, timing each tick with its telemetry record.
void tick_benchmark(benchmark::State& st, const std::string& scenario, const std::string& gains, const std::string& id) {
  const ScenarioLoad sl = load_scenario(data("scenarios/" + scenario + ".json"));
  const Scenario& s = sl.get();
  const GainSet& g = gain_set(gains);
  const SilModelLoad model = load_sil_model(s.model_file);
  const ScenarioVehicle* me = nullptr;
  for (const auto& v : s.vehicles)
    if (v.id == id) me = &v;
  const std::string log = (std::filesystem::temp_directory_path() / ("bench_flight_" + id + ".log")).string();
  std::string error;
  const auto fields = telemetry_fields(*g.vehicle(id));
  auto writer = TelemetryWriter::open(log, fields, {}, error);
  std::vector<double> row(fields.size()), times, stack_times, telemetry_times, switch_times;
  long allocations = 0, ticks = 0, formation_ticks = 0, emergency_ticks = 0;
  for (auto _ : st) {
    st.PauseTiming();
    SilOptions o = s.sil;
    o.initial_position = me->initial_position;
    LinearHelicopter heli(*model, o);
    VehicleStack stack(g, id, me->mission, StackOptions{});
    // The scenario's leader, flying north at 1 m/s.
    const Eigen::Vector3d start = s.vehicles[0].initial_position;
    LeaderLink leader{true, 0, start, Eigen::Vector3d(1, 0, 0)};
    int cell = -1, label = -1;
    st.ResumeTiming();
    for (int k = 0; k < 3000; ++k) {  // 60 s of flight per iteration
      st.PauseTiming();
      const double t = 0.02 * k;
      heli.advance_to(t);
      TickInput in;
      in.t = t;
      in.estimate = heli.measurement();
      in.start_mission = k == 1;
      in.last_ground_message_s = t;
      leader.time_s = t;
      leader.position = start + Eigen::Vector3d(t, 0, 0);
      in.leader = leader;
      st.ResumeTiming();
      const long a0 = hfc::testing::allocations();
      const auto c0 = std::chrono::steady_clock::now();
      const TickOutput out = stack.tick(in);
      const auto cm = std::chrono::steady_clock::now();
      telemetry_row(in, out, heli.truth(), -1, leader.position, stack.signals(), row);
      writer->record(row);
      const auto c1 = std::chrono::steady_clock::now();
      allocations += hfc::testing::allocations() - a0;
      ++ticks;
      st.PauseTiming();
      formation_ticks += out.formation_active;
      emergency_ticks += out.coordination == CoordinationMode::Emergency;
      times.push_back(std::chrono::duration<double, std::micro>(c1 - c0).count());
      stack_times.push_back(std::chrono::duration<double, std::micro>(cm - c0).count());
      // A switching tick: the field changes cell or label (the blend rule of Theorem 9 runs there).
      if (out.formation_active && (out.formation.cell != cell || out.formation.label != label))
        switch_times.push_back(stack_times.back());
      cell = out.formation.cell, label = out.formation.label;
      telemetry_times.push_back(std::chrono::duration<double, std::micro>(c1 - cm).count());
      heli.command(out.servo);
      if (k % 25 == 0) writer->flush(t);
      st.ResumeTiming();
    }
  }
  tick_time_counters(st, times, "");
  tick_time_counters(st, stack_times, "stack_");
  tick_time_counters(st, telemetry_times, "telemetry_");
  if (!switch_times.empty()) tick_time_counters(st, switch_times, "switch_stack_");
  st.counters["switch_ticks"] = static_cast<double>(switch_times.size());
  st.counters["allocs_per_tick"] = static_cast<double>(allocations) / static_cast<double>(ticks);
  st.counters["formation_share"] = static_cast<double>(formation_ticks) / static_cast<double>(ticks);
  st.counters["emergency_share"] = static_cast<double>(emergency_ticks) / static_cast<double>(ticks);
}

void BM_FollowerTick2D(benchmark::State& st) { tick_benchmark(st, "section54_line", "flight_test_2d", "follower"); }
void BM_FollowerTick3D(benchmark::State& st) { tick_benchmark(st, "section54_3d", "formation_3d", "follower"); }
void BM_LeaderTick(benchmark::State& st) { tick_benchmark(st, "section54_line", "flight_test_2d", "leader"); }
BENCHMARK(BM_FollowerTick2D)->Iterations(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FollowerTick3D)->Iterations(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LeaderTick)->Iterations(3)->Unit(benchmark::kMillisecond);
// The second shipped airframe (one coupled subsystem, 8 states, 4 inputs) flying the leader's line.
// Issue 18: a follower's tick in an eight-follower formation (ring_8_line: the
// leader and eight followers, nine stacks ticking in turn against their linear
// plants, the leader's state passed on each tick as the in-process executive
// does); every follower tick timed, allocations counted.
void BM_FollowerTickAmongEight(benchmark::State& st) {
  const Scenario s = load_scenario(data("scenarios/ring_8_line.json")).get();
  const GainSet& g = gain_set("ring_8");
  const SilModelLoad model = load_sil_model(s.model_file);
  std::vector<double> times;
  long allocations = 0, ticks = 0;
  for (auto _ : st) {
    st.PauseTiming();
    std::vector<std::unique_ptr<LinearHelicopter>> helis;
    std::deque<VehicleStack> stacks;
    for (std::size_t i = 0; i < s.vehicles.size(); ++i) {
      helis.push_back(std::make_unique<LinearHelicopter>(*model, vehicle_sil_options(s, static_cast<int>(i))));
      stacks.emplace_back(g, s.vehicles[i].id, s.vehicles[i].mission, StackOptions{});
    }
    LeaderLink leader;
    st.ResumeTiming();
    for (int k = 0; k < 3000; ++k) {  // 60 s of flight per iteration
      const double t = 0.02 * k;
      for (std::size_t i = 0; i < stacks.size(); ++i) {
        st.PauseTiming();
        helis[i]->advance_to(t);
        TickInput in;
        in.t = in.last_ground_message_s = t;
        in.estimate = helis[i]->measurement();
        in.start_mission = k == 50;
        if (i > 0) in.leader = leader;
        st.ResumeTiming();
        const long a0 = hfc::testing::allocations();
        const auto c0 = std::chrono::steady_clock::now();
        const TickOutput out = stacks[i].tick(in);
        const auto c1 = std::chrono::steady_clock::now();
        st.PauseTiming();
        if (i > 0) {
          allocations += hfc::testing::allocations() - a0;
          ++ticks;
          times.push_back(std::chrono::duration<double, std::micro>(c1 - c0).count());
        } else {
          leader = {true, in.estimate.time_s, in.estimate.position, ground_velocity(in.estimate, stacks[0].signals())};
        }
        helis[i]->command(out.servo);
        st.ResumeTiming();
      }
    }
  }
  tick_time_counters(st, times, "follower_");
  st.counters["allocs_per_tick"] = static_cast<double>(allocations) / static_cast<double>(ticks);
}
BENCHMARK(BM_FollowerTickAmongEight)->Iterations(3)->Unit(benchmark::kMillisecond);

void BM_SyntheticAirframeTick(benchmark::State& st) { tick_benchmark(st, "synthetic_line", "synthetic_coupled", "synthetic"); }
BENCHMARK(BM_SyntheticAirframeTick)->Iterations(3)->Unit(benchmark::kMillisecond);
void BM_LynxTick(benchmark::State& st) { tick_benchmark(st, "lynx_line", "lynx", "lynx"); }
BENCHMARK(BM_LynxTick)->Iterations(3)->Unit(benchmark::kMillisecond);

void BM_RegulationLayerOnly(benchmark::State& st) {
  RegulationLayer r(*gain_set("flight_test_2d").vehicle("leader"));
  StateEstimate x;
  x.x.setConstant(r.signals().states, 0.01);
  RegulationCommand c;
  c.mode = RegulationMode::PositionControl;
  c.reference << 1, 2, 3, 0.1;
  ServoCommand out;  // written in place, as the tick does
  for (auto _ : st) {
    r.step(x, c, out);
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(BM_RegulationLayerOnly);

// The telemetry row alone (issue 13's attribution of the whole tick): the
// follower's row filled from a state estimate of the model's size.
void BM_TelemetryRowOnly(benchmark::State& st) {
  const VehicleGains& v = *gain_set("flight_test_2d").vehicle("follower");
  const SignalMap m = signal_map(v);
  const auto fields = telemetry_fields(v);
  std::vector<double> row(fields.size());
  TickInput in;
  in.estimate.x.setConstant(m.states, 0.01);
  TickOutput out;
  out.servo.u.setConstant(m.inputs, 0.02);
  StateEstimate truth = in.estimate;
  const Eigen::Vector3d leader(1, 2, 3);
  for (auto _ : st) {
    telemetry_row(in, out, truth, -1, leader, m, row);
    benchmark::DoNotOptimize(row.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_TelemetryRowOnly);

// The 300 s Chapter 3 mission with the full stack and telemetry, on each plant
// (side by side in one run: the linear plant is the peer).
void mission_300s(benchmark::State& st, PlantKind plant) {
  ScenarioLoad sl = load_scenario(data("scenarios/chapter3_mission.json"));
  sl.get().duration_s = 300;
  sl.get().plant = plant;
  const GainSet& g = gain_set("single_vehicle");
  const std::string dir = std::filesystem::temp_directory_path().string();
  double wall = 0;
  for (auto _ : st) wall = run_scenario(*sl, g, dir).wall_s;
  st.counters["x_real_time"] = 300 / wall;
}
void BM_Mission300sLinearPlant(benchmark::State& st) { mission_300s(st, PlantKind::Linear); }
void BM_Mission300sNonlinearPlant(benchmark::State& st) { mission_300s(st, PlantKind::Nonlinear); }
BENCHMARK(BM_Mission300sLinearPlant)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Mission300sNonlinearPlant)->Unit(benchmark::kMillisecond);

// The plant alone over 300 s (15 000 ticks of 4 RK4 steps and a sensor sample),
// under a fixed small command: its share of the mission's time.
void plant_300s(benchmark::State& st, PlantKind plant) {
  const ScenarioLoad sl = load_scenario(data("scenarios/chapter3_mission.json"));
  const SilModel model = load_sil_model(sl->model_file).get();
  ServoCommand c;
  c.u = InputVector::Constant(model.map.inputs, 0.01);
  for (auto _ : st) {
    const auto p = make_sil_plant(plant, model, sl->rigid_body ? &*sl->rigid_body : nullptr, sl->sil);
    p->command(c);
    for (int k = 1; k <= 15000; ++k) p->advance_to(0.02 * k);
    benchmark::DoNotOptimize(p->truth().position);
  }
}
void BM_Plant300sLinear(benchmark::State& st) { plant_300s(st, PlantKind::Linear); }
void BM_Plant300sNonlinear(benchmark::State& st) { plant_300s(st, PlantKind::Nonlinear); }
BENCHMARK(BM_Plant300sLinear)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Plant300sNonlinear)->Unit(benchmark::kMillisecond);

// Judging one received datagram (its HMAC-SHA-512-256 tag, counter, time and
// rate) against its peer, the CRC-32 the link computes anyway.
void BM_LinkJudgeDatagram(benchmark::State& st) {
  const LinkKeys keys = generate_link_keys({0, 1});
  const LinkAuthenticator tx(keys, 1);
  LinkPolicy open_rate;
  open_rate.rate_hz = 1e12, open_rate.burst = 1e12;  // measure the checks, not the bucket running dry
  LinkAuthenticator rx(keys, 0, open_rate);
  unsigned char body[UdpLink::kWireBytes - kLinkTagBytes] = {}, tag[kLinkTagBytes];
  tx.tag(body, sizeof body, tag);
  std::uint64_t counter = 1;
  for (auto _ : st) benchmark::DoNotOptimize(rx.judge(body, sizeof body, tag, 1, counter++, 1.0, true, 1.0));
}
BENCHMARK(BM_LinkJudgeDatagram);
void BM_LinkCrcPeer(benchmark::State& st) {
  unsigned char body[UdpLink::kWireBytes - kLinkTagBytes] = {};
  for (auto _ : st) {
    benchmark::DoNotOptimize(crc32(body, sizeof body));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_LinkCrcPeer);

// The stack's tick alone, on a steady hover estimate (the mission started, so
// the regulation layer runs in pc mode every tick): no SIL, no telemetry.
void BM_StackTickOnly(benchmark::State& st) {
  const GainSet& g = gain_set("single_vehicle");
  const MissionLoad m = load_mission(data("missions/chapter3.json"));
  VehicleStack stack(g, "helion", m.get(), StackOptions{});
  TickInput in;
  in.estimate.x.setZero(stack.signals().states);
  in.estimate.position.z() = 10;
  in.start_mission = true;
  double t = 0;
  for (auto _ : st) {
    in.t = in.estimate.time_s = in.last_ground_message_s = t;
    benchmark::DoNotOptimize(stack.tick(in));
    in.start_mission = false;
    t += 0.02;
  }
}
BENCHMARK(BM_StackTickOnly);

// Reading a telemetry log (issue 14: the red team's 15.9 MB damaged log took 21 s,
// the search for the next sync marker repeated for every damaged record). Logs of
// 60 fields (one follower's), intact or with every other record's payload damaged
// and no sync markers to jump to, at two sizes: linear reading takes twice the time
// for twice the bytes. Arg: records, in thousands.
void BM_ReadTelemetryLog(benchmark::State& st, bool damaged) {
  namespace fs = std::filesystem;
  const std::size_t records = static_cast<std::size_t>(st.range(0)) * 1000, fields = 60;
  const std::string path = (fs::temp_directory_path() / ("hfc_bench_log_" + std::to_string(records) + (damaged ? "_d" : "_i"))).string();
  std::vector<TelemetryField> f;
  for (std::size_t i = 0; i < fields; ++i) f.emplace_back("f" + std::to_string(i), "1");
  TelemetryOptions o;
  o.sync_every = damaged ? (1 << 30) : 50;
  {
    std::string error;
    auto w = TelemetryWriter::open(path, f, o, error);
    if (!w) return st.SkipWithError(error.c_str());
    std::vector<double> row(fields);
    for (std::size_t k = 0; k < records; ++k) {
      row[0] = static_cast<double>(k);
      w->record(row);
      if (k % 100 == 99) w->flush(0);
    }
  }
  if (damaged) {
    std::fstream io(path, std::ios::in | std::ios::out | std::ios::binary);
    const std::size_t record = 12 + fields * 8 + 4, size = fs::file_size(path), first = size - records * record;
    for (std::size_t k = 0; k < records; k += 2) {
      io.seekp(static_cast<std::streamoff>(first + k * record + 20));
      io.put('\x5a');
    }
  }
  std::size_t read = 0;
  for (auto _ : st) {
    const TelemetryRead r = read_telemetry(path);
    read = r.samples.size();
  }
  st.counters["MB"] = static_cast<double>(fs::file_size(path)) / 1e6;
  st.counters["records_read"] = static_cast<double>(read);
  fs::remove(path);
}
BENCHMARK_CAPTURE(BM_ReadTelemetryLog, intact, false)->Arg(32)->Arg(128)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ReadTelemetryLog, every_other_record_damaged_no_markers, true)->Arg(32)->Arg(128)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace hfc::flight

BENCHMARK_MAIN();
