// The hfc-fly command line (fly_command.hpp); hfc_fly.cpp runs it on the SIL helicopter.
//
//   hfc-fly run SCENARIO --gains GAINSET --out DIR [--plant linear|nonlinear] [--compare]
//       flies the scenario (docs/flight.md) with the verified gain set: one
//       telemetry log per vehicle in DIR and DIR/summary.json. The plant is the
//       scenario's (nonlinear by default) unless --plant names one; --compare
//       flies both, into DIR/linear and DIR/nonlinear, and writes
//       DIR/comparison.json with the key figures side by side.
//   hfc-fly csv LOG... [--out FILE.csv]
//       every complete record of a telemetry log as CSV (stdout by default);
//       several logs of one layout merged, a first column `vehicle`; with
//       --out also FILE.csv.json, the legend (units, enumeration codes).
//   hfc-fly keys SCENARIO --out FILE
//       provisions fresh link keys for the scenario's ground station and vehicles
//       (mode 0600; docs/flight.md "Link authentication").
//   hfc-fly vehicle SCENARIO --id ID --gains GAINSET --keys FILE --out DIR [--port-base P] [--time-scale K] [--start-at NS]
//   hfc-fly ground SCENARIO --keys FILE --out DIR [--port-base P] [--time-scale K] [--start-at NS]
//       one vehicle, or the ground station, as its own process on 127.0.0.1
//       (flight/vehicle_process.hpp), paced in real time (K times faster with
//       --time-scale), starting at the CLOCK_REALTIME instant NS (ns since the epoch).
//
// Exit status: 0 success, 1 bad input (named), 2 usage, 3 internal error (with its message).
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "flight/fly_command.hpp"

#include "common/atomic_write.hpp"
#include "flight/airframe.hpp"
#include "flight/gain_set.hpp"
#include "flight/gain_set_signature.hpp"
#include "flight/link_keys.hpp"
#include "flight/sil_scenario.hpp"
#include "flight/telemetry_log.hpp"
#include "flight/plant_comparison.hpp"
#include "flight/vehicle_process.hpp"
#include "flight/vehicle_telemetry.hpp"

namespace {

// A whole-string number (std::stoi reads "47a00" as 47): throws std::invalid_argument otherwise.
template <class T>
T whole(const std::string& s) {
  T x{};
  const auto r = std::from_chars(s.data(), s.data() + s.size(), x);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) throw std::invalid_argument(s);
  return x;
}

// Which gain sets this vehicle flies (docs/gain-set.md "Signatures"): one of
// --gain-set-key FILE (signed by the design station) or --development-keys
// (unsigned accepted) must be given; false with the reason printed.
bool trust_of(const std::string& key_file, bool development, hfc::flight::GainSetTrust& t) {
  if (key_file.empty() && !development) {
    std::cerr << "hfc-fly: say which gain sets this vehicle flies: --gain-set-key PUBLIC_KEY_FILE (sets signed by the design station) "
                 "or --development-keys (unsigned sets accepted)\n";
    return false;
  }
  t.development = development;
  if (!key_file.empty()) {
    const auto k = hfc::flight::load_signing_public_key(key_file);
    if (!k) return std::cerr << "hfc-fly: error: " << k.error << "\n", false;
    t.public_key = *k;
  }
  return true;
}

// The set at `path`, loaded and its signature judged; nullopt with the reason printed.
std::optional<hfc::flight::GainSet> trusted_gain_set(const std::string& path, const hfc::flight::GainSetTrust& t) {
  hfc::flight::GainSetLoad g = hfc::flight::load_gain_set(path);
  if (!g) return std::cerr << "hfc-fly: refused the gain set: " << g.error << "\n", std::nullopt;
  if (const std::string e = hfc::flight::check_gain_set_signature(*g, t); !e.empty())
    return std::cerr << "hfc-fly: refused the gain set: " << path << ": " << e << "\n", std::nullopt;
  if (g->signature.empty()) std::cerr << "hfc-fly: warning: " << path << " is not signed (accepted: development keys)\n";
  return std::move(*g);
}

int usage() {
  std::cerr << "usage: hfc-fly run SCENARIO --gains GAINSET (--gain-set-key PUB | --development-keys) --out DIR [--plant linear|nonlinear] [--compare]\n"
               "       hfc-fly csv LOG... [--out FILE.csv]\n"
               "       hfc-fly keys SCENARIO --out FILE\n"
               "       hfc-fly vehicle SCENARIO --id ID --gains GAINSET (--gain-set-key PUB | --development-keys) --keys FILE --out DIR\n"
               "               [--port-base P] [--time-scale K] [--start-at NS]\n"
               "               [--rt-policy fifo|rr|other] [--rt-priority 1..99] [--rt-cpu N] [--rt-lock-memory]\n"
               "               [--rt-prefault-stack BYTES] [--rt-required]   (docs/flight.md, Real-time set-up)\n"
               "       hfc-fly ground SCENARIO --keys FILE --out DIR [--port-base P] [--time-scale K] [--start-at NS]\n";
  return 2;
}

void print(const hfc::flight::RunSummary& sum) {
  using namespace hfc::flight;
  for (const auto& v : sum.vehicles) {
    std::cout << v.id << ": " << SupervisionLayer::to_string(v.final_phase) << ", peak servo " << v.peak_servo_rad << " rad, invariant violations "
              << v.invariant_violation_ticks << " ticks, tick p99 " << v.tick_p99_us << " us";
    if (v.time_to_ring1_s >= 0) std::cout << ", ring 1 after " << v.time_to_ring1_s << " s, final distance " << v.final_distance_m << " m";
    if (v.fault_time_s >= 0) std::cout << ", fault at " << v.fault_time_s << " s: " << to_string(v.fault);
    std::cout << "\n  modes:";
    for (const auto& [t, m] : v.mode_timeline) std::cout << " " << t << " s " << to_string(m) << ";";
    const PlantExcursions& x = v.excursions;
    std::cout << "\n  " << to_string(sum.plant) << " plant: largest tilt " << x.max_tilt_rad * 180 / 3.14159265358979 << " deg, body speed "
              << x.max_body_speed_m_s << " m/s, body rate " << x.max_rate_rad_s << " rad/s";
    if (sum.plant == PlantKind::Nonlinear) {
      std::cout << "; the linear model misses up to " << 100 * x.max_linearisation_error << " % of the plant's derivative";
      if (x.first_linearisation_error_above_10pct_s >= 0)
        std::cout << " (over 10 % for " << x.time_linearisation_error_above_10pct_s << " s, first at " << x.first_linearisation_error_above_10pct_s << " s)";
      if (x.thrust_limited_samples > 0) std::cout << "; rotor thrust at its limit in " << x.thrust_limited_samples << " samples";
    }
    std::cout << "\n  log: " << v.log_file << "\n";
  }
  std::cout << "simulated " << sum.duration_s << " s in " << sum.wall_s << " s wall\n";
}

// Flies one plant into `out`; 0, or 1 with the reason printed.
// The output folder, made if missing; false with the reason printed (a file, /proc, no permission).
bool output_folder(const std::string& out) {
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec || !std::filesystem::is_directory(out)) {
    std::cerr << "hfc-fly: error: --out " << out << ": cannot use it as the output folder" << (ec ? " (" + ec.message() + ")" : std::string()) << "\n";
    return false;
  }
  return true;
}

int fly(const hfc::flight::Scenario& s, const hfc::flight::GainSet& g, const std::string& out, hfc::flight::RunSummary& sum) {
  if (!output_folder(out)) return 1;
  try {
    sum = hfc::flight::run_scenario(s, g, out, [](const std::string& m) { std::cerr << "[fly] " << m << "\n"; });
  } catch (const std::invalid_argument& e) {
    return std::cerr << "hfc-fly: error: " << e.what() << "\n", 1;
  }
  const std::string summary = out + "/summary.json";
  if (std::string error; !hfc::common::write_file_atomically(summary, sum.json(), error)) return std::cerr << "hfc-fly: error: " << error << "\n", 1;
  print(sum);
  std::cout << "wrote " << summary << "\n";
  return 0;
}

int run(const std::vector<std::string>& a) {
  std::string scenario, gains, out, plant, gain_set_key;
  bool compare = false, development = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i] == "--gains" && i + 1 < a.size()) gains = a[++i];
    else if (a[i] == "--gain-set-key" && i + 1 < a.size()) gain_set_key = a[++i];
    else if (a[i] == "--development-keys") development = true;
    else if (a[i] == "--out" && i + 1 < a.size()) out = a[++i];
    else if (a[i] == "--plant" && i + 1 < a.size()) plant = a[++i];
    else if (a[i] == "--compare") compare = true;
    else if (scenario.empty() && !a[i].empty() && a[i][0] != '-') scenario = a[i];
    else return usage();
  }
  if (scenario.empty() || gains.empty() || out.empty() || (!plant.empty() && plant != "linear" && plant != "nonlinear") ||
      (compare && !plant.empty()))
    return usage();
  hfc::flight::GainSetTrust trust;
  if (!trust_of(gain_set_key, development, trust)) return 2;
  hfc::flight::ScenarioLoad s = hfc::flight::load_scenario(scenario);
  if (!s.error.empty()) return std::cerr << "hfc-fly: error: " << s.error << "\n", 1;
  const std::optional<hfc::flight::GainSet> g = trusted_gain_set(gains, trust);
  if (!g) return 1;
  if (const std::string e = hfc::flight::check_flight_binding(*g, s->model_file); !e.empty())
    return std::cerr << "hfc-fly: refused the gain set: " << e << "\n", 1;
  using hfc::flight::PlantKind;
  if (!plant.empty()) s->plant = plant == "linear" ? PlantKind::Linear : PlantKind::Nonlinear;
  if ((compare || s->plant == PlantKind::Nonlinear) && !s->rigid_body)
    return std::cerr << "hfc-fly: error: " << scenario << ": the nonlinear plant needs the airframe's rigid body (rigid_body.json beside the model)\n", 1;
  if (!compare) {
    hfc::flight::RunSummary sum;
    return fly(*s, *g, out, sum);
  }
  hfc::flight::RunSummary lin, nl;
  s->plant = PlantKind::Linear;
  if (const int rc = fly(*s, *g, out + "/linear", lin); rc != 0) return rc;
  s->plant = PlantKind::Nonlinear;
  if (const int rc = fly(*s, *g, out + "/nonlinear", nl); rc != 0) return rc;
  const std::string c = out + "/comparison.json";
  if (std::string error; !hfc::common::write_file_atomically(c, hfc::flight::plant_comparison_json(lin, nl), error))
    return std::cerr << "hfc-fly: error: " << error << "\n", 1;
  std::cout << hfc::flight::plant_comparison_text(lin, nl) << "wrote " << c << "\n";
  return 0;
}

// One log, or several merged (a first column `vehicle`); with --out, the legend FILE.json beside it.
int csv(const std::vector<std::string>& a) {
  std::vector<std::string> logs;
  std::string out;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i] == "--out" && i + 1 < a.size()) out = a[++i];
    else if (!a[i].empty() && a[i][0] != '-') logs.push_back(a[i]);
    else return usage();
  }
  if (logs.empty()) return usage();
  std::vector<hfc::flight::TelemetryRead> reads;
  std::vector<std::string> vehicles;
  for (const std::string& log : logs) {
    reads.push_back(hfc::flight::read_telemetry(log));
    const hfc::flight::TelemetryRead& r = reads.back();
    if (!r.error.empty()) return std::cerr << "hfc-fly: error: " << r.error << "\n", 1;
    std::cerr << log << ": " << r.samples.size() << " records, " << r.dropped_samples << " dropped by the writer, "
              << r.skipped_bytes << " bytes skipped" << (r.header_from_copy ? "; the primary header was damaged, the layout came from its copy" : "")
              << "\n";
    vehicles.push_back(std::filesystem::path(log).stem().string());
  }
  // A vehicle is named by its log's file name; by the path as given where two logs share one.
  if (std::set<std::string>(vehicles.begin(), vehicles.end()).size() < vehicles.size()) vehicles = logs;
  std::string text;
  if (reads.size() == 1) {
    text = hfc::flight::telemetry_csv(reads[0]);
    vehicles.clear();
  } else {
    std::vector<const hfc::flight::TelemetryRead*> all;
    for (const auto& r : reads) all.push_back(&r);
    try {
      text = hfc::flight::telemetry_csv(all);
    } catch (const std::invalid_argument& e) {
      return std::cerr << "hfc-fly: error: " << e.what() << " (" << logs[0] << " and the log named)\n", 1;
    }
  }
  if (out.empty()) {
    std::cout << text;
    return 0;
  }
  std::string error;
  if (!hfc::common::write_file_atomically(out + ".json", hfc::flight::telemetry_legend_json(reads[0].fields, vehicles), error) ||
      !hfc::common::write_file_atomically(out, text, error))
    return std::cerr << "hfc-fly: error: " << error << "\n", 1;
  std::cerr << "wrote " << out << " and its legend " << out << ".json (units, enumeration codes)\n";
  return 0;
}

int process(const std::vector<std::string>& a, bool ground, const hfc::flight::HardwareFactory& make_hardware) {
  std::string scenario, gains, gain_set_key;
  bool development = false;
  hfc::flight::ProcessOptions o;
  try {
    for (std::size_t i = 0; i < a.size(); ++i) {
      const bool more = i + 1 < a.size();
      if (a[i] == "--id" && more) o.vehicle_id = a[++i];
      else if (a[i] == "--gains" && more) gains = a[++i];
      else if (a[i] == "--out" && more) o.out_dir = a[++i];
      else if (a[i] == "--keys" && more) o.keys_file = a[++i];
      else if (a[i] == "--gain-set-key" && more) gain_set_key = a[++i];
      else if (a[i] == "--development-keys") development = true;
      else if (a[i] == "--port-base" && more) o.port_base = whole<int>(a[++i]);
      else if (a[i] == "--time-scale" && more) o.time_scale = whole<double>(a[++i]);
      else if (a[i] == "--start-at" && more) o.start_at_ns = whole<std::int64_t>(a[++i]);
      else if (a[i] == "--rt-policy" && more) {
        const auto p = hfc::flight::policy_of(a[++i]);
        if (!p) return usage();
        o.realtime.policy = *p;
      } else if (a[i] == "--rt-priority" && more) o.realtime.priority = whole<int>(a[++i]);
      else if (a[i] == "--rt-cpu" && more) o.realtime.cpu = whole<int>(a[++i]);
      else if (a[i] == "--rt-prefault-stack" && more) o.realtime.prefault_stack_bytes = whole<std::size_t>(a[++i]);
      else if (a[i] == "--rt-lock-memory") o.realtime.lock_memory = true;
      else if (a[i] == "--rt-required") o.realtime.required = true;
      else if (scenario.empty() && !a[i].empty() && a[i][0] != '-') scenario = a[i];
      else return usage();
    }
  } catch (const std::exception&) {
    return usage();
  }
  if (scenario.empty() || o.keys_file.empty() || (!ground && (o.vehicle_id.empty() || gains.empty())) || !(o.time_scale > 0) ||
      o.time_scale > 1000)
    return usage();
  const hfc::flight::ScenarioLoad s = hfc::flight::load_scenario(scenario);
  if (!s.error.empty()) return std::cerr << "hfc-fly: error: " << s.error << "\n", 1;
  if (!output_folder(o.out_dir)) return 1;
  // Ports: the ground station's and one per vehicle, all unprivileged and below 65536.
  if (o.port_base < 1024 || o.port_base + static_cast<long>(s->vehicles.size()) > 65535)
    return std::cerr << "hfc-fly: error: --port-base " << o.port_base << ": the ports " << o.port_base << " to " << o.port_base + static_cast<long>(s->vehicles.size())
                     << " must lie in 1024..65535\n",
           1;
  std::string error;
  int rc = 0;
  if (ground) {
    rc = hfc::flight::run_ground_station(*s, o, error);
  } else {
    hfc::flight::GainSetTrust trust;
    if (!trust_of(gain_set_key, development, trust)) return 2;
    const std::optional<hfc::flight::GainSet> g = trusted_gain_set(gains, trust);
    if (!g) return 1;
    int index = -1;
    for (std::size_t i = 0; i < s->vehicles.size(); ++i)
      if (s->vehicles[i].id == o.vehicle_id) index = static_cast<int>(i);
    if (index < 0) return std::cerr << "hfc-fly: error: " << scenario << ": no vehicle \"" << o.vehicle_id << "\" in the scenario\n", 1;
    std::unique_ptr<hfc::flight::VehicleHardware> hw;
    try {
      hw = make_hardware(*s, index);
    } catch (const std::invalid_argument& e) {
      return std::cerr << "hfc-fly: error: the vehicle's hardware: " << e.what() << "\n", 1;
    }
    if (!hw) return std::cerr << "hfc-fly: error: no hardware for vehicle \"" << o.vehicle_id << "\"\n", 1;
    rc = hfc::flight::run_vehicle_process(*s, *g, *hw, o, error);
  }
  if (rc != 0) std::cerr << "hfc-fly: error: " << error << "\n";
  return rc;
}

// Fresh keys for the ground station (sender 0) and each vehicle with a process (i + 1).
int keys(const std::vector<std::string>& a) {
  if (a.size() != 3 || a[1] != "--out") return usage();
  const hfc::flight::ScenarioLoad s = hfc::flight::load_scenario(a[0]);
  if (!s) return std::cerr << "hfc-fly: error: " << s.error << "\n", 1;
  std::vector<std::uint32_t> senders{0};
  for (std::size_t i = 0; i < s->vehicles.size(); ++i)
    if (!s->vehicles[i].virtual_fixed) senders.push_back(static_cast<std::uint32_t>(i + 1));
  std::string error;
  if (!hfc::flight::write_link_keys(a[2], hfc::flight::generate_link_keys(senders), error)) return std::cerr << "hfc-fly: error: " << error << "\n", 1;
  std::cout << "wrote " << a[2] << " (mode 0600): keys for the ground station and " << senders.size() - 1
            << " vehicle(s); copy it to each of them over a trusted channel, never into the repository\n";
  return 0;
}

}  // namespace

int hfc::flight::fly_main(int argc, char** argv, const HardwareFactory& make_hardware) {
  // No exception leaves main: anything unexpected is exit 3 with its message (not abort's 134).
  try {
    std::vector<std::string> a(argv + 1, argv + argc);
    if (a.empty()) return usage();
    const std::string cmd = a[0];
    a.erase(a.begin());
    if (cmd == "run") return run(a);
    if (cmd == "csv") return csv(a);
    if (cmd == "keys") return keys(a);
    if (cmd == "vehicle") return process(a, false, make_hardware);
    if (cmd == "ground") return process(a, true, make_hardware);
    return usage();
  } catch (const std::bad_alloc&) {
    std::cerr << "hfc-fly: internal error: out of memory\n";
  } catch (const std::exception& e) {
    std::cerr << "hfc-fly: internal error: " << e.what() << "\n";
  }
  return 3;
}
