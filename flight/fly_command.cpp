// The hfc-fly command line (fly_command.hpp); hfc_fly.cpp runs it on the SIL helicopter.
//
//   hfc-fly run SCENARIO --gains GAINSET --out DIR [--plant linear|nonlinear] [--compare]
//       flies the scenario (docs/flight.md) with the verified gain set: one
//       telemetry log per vehicle in DIR and DIR/summary.json. The plant is the
//       scenario's (nonlinear by default) unless --plant names one; --compare
//       flies both, into DIR/linear and DIR/nonlinear, and writes
//       DIR/comparison.json with the key figures side by side.
//   hfc-fly csv LOG... [--out FILE.csv] [--header units|names] [--references split|as-logged]
//       every complete record of a telemetry log as CSV (stdout by default);
//       several logs of one layout merged, a first column `vehicle`; with
//       --out also FILE.csv.json, the legend (units, enumeration codes);
//       --header names: identifiers alone in the header (the units in the legend);
//       ref_i split into ref_i_velocity and ref_i_position (one unit each) unless
//       --references as-logged.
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
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "flight/fly_command.hpp"

#include <CLI/CLI.hpp>

#include "common/atomic_write.hpp"
#include "flight/airframe.hpp"
#include "flight/gain_set.hpp"
#include "flight/gain_set_schema.hpp"
#include "flight/gain_set_signature.hpp"
#include "flight/link_keys.hpp"
#include "flight/sil_scenario.hpp"
#include "flight/telemetry_log.hpp"
#include "flight/plant_comparison.hpp"
#include "flight/vehicle_process.hpp"
#include "flight/vehicle_telemetry.hpp"

namespace {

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

void print(const hfc::flight::RunSummary& sum) {
  using namespace hfc::flight;
  for (const auto& v : sum.vehicles) {
    std::cout << v.id << ": " << SupervisionLayer::to_string(v.final_phase) << ", peak servo " << v.peak_servo_rad << " rad, invariant violations "
              << v.invariant_violation_ticks << " ticks, tick p99 " << v.tick_p99_us << " us";
    if (v.time_to_ring1_s >= 0) std::cout << ", ring 1 after " << v.time_to_ring1_s << " s, final distance " << v.final_distance_m << " m";
    for (const auto& c : v.reconfigurations) {
      std::cout << "; slot moved to (" << c.offset_m.x() << ", " << c.offset_m.y() << ", " << c.offset_m.z() << ") m at " << c.t_s << " s, ";
      if (c.time_to_ring1_s >= 0) std::cout << "its ring 1 after " << c.time_to_ring1_s << " s";
      else std::cout << "its ring 1 NOT REACHED";
    }
    if (v.detections > 0)
      std::cout << ", " << v.detections << " detections (" << v.resynchronisations << " off the supervisor's model, "
                << 100.0 * v.off_model_detection_share() << " %)";
    if (v.blend_cuts > 0) std::cout << ", " << v.blend_cuts << " switch blends cut (a vertex took its new value at once)";
    if (v.hold_reference_drag_m > 0) std::cout << ", hold reference dragged up to " << v.hold_reference_drag_m << " m off the commanded track";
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
  if (sum.pairs.size() > 1) {  // one pair is the leader and its follower, said above
    // A lost (NaN) distance is the worst a pair can do.
    const auto key = [](const PairSeparation& p) { return p.lost() ? -INFINITY : p.min_true_separation_m; };
    const auto closest = std::min_element(sum.pairs.begin(), sum.pairs.end(), [&](const auto& a, const auto& b) { return key(a) < key(b); });
    std::cout << sum.pairs.size() << " vehicle pairs: closest " << closest->a << " and " << closest->b << ", ";
    if (closest->lost()) std::cout << "distance LOST (not a number) from " << closest->t_s << " s";
    else std::cout << closest->min_true_separation_m << " m at " << closest->t_s << " s";
    if (sum.separation_m > 0)
      std::cout << "; " << sum.separation_violations() << " of them closer than the scenario's " << sum.separation_m << " m"
                << (sum.separation_violations() ? " (SEPARATION LOST)" : "");
    std::cout << "\n";
  }
  if (!sum.clearances.empty()) {
    const auto key = [](const ObstacleClearance& c) { return c.lost() ? -INFINITY : c.min_clearance_m; };
    const auto least = std::min_element(sum.clearances.begin(), sum.clearances.end(), [&](const auto& a, const auto& b) { return key(a) < key(b); });
    std::cout << "obstacles: least clearance " << least->vehicle << " to " << least->obstacle << ", ";
    if (least->lost()) std::cout << "LOST (not a number) from " << least->t_s << " s";
    else std::cout << least->min_clearance_m << " m at " << least->t_s << " s";
    std::cout << "; " << sum.obstacle_violations() << " of " << sum.clearances.size();
    // Without a separation the limit is contact: a clearance below 0 m is inside the obstacle.
    if (sum.separation_m > 0) std::cout << " below " << sum.separation_m << " m";
    else std::cout << " inside an obstacle (the scenario declares no separation)";
    std::cout << (sum.obstacle_violations() ? " (OBSTACLE CLEARANCE LOST)" : "") << "\n";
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

struct RunArgs {
  std::string scenario, gains, out, plant, gain_set_key;
  bool compare = false, development = false;
};

int run(const RunArgs& r) {
  const std::string &scenario = r.scenario, &gains = r.gains, &out = r.out, &plant = r.plant, &gain_set_key = r.gain_set_key;
  const bool compare = r.compare, development = r.development;
  hfc::flight::GainSetTrust trust;
  if (!trust_of(gain_set_key, development, trust)) return 2;
  hfc::flight::ScenarioLoad s = hfc::flight::load_scenario(scenario);
  if (!s.error.empty()) return std::cerr << "hfc-fly: error: " << s.error << "\n", 1;
  const std::optional<hfc::flight::GainSet> g = trusted_gain_set(gains, trust);
  if (!g) return 1;
  if (const std::string e = hfc::flight::check_flight_binding(*g, s->model_file); !e.empty())
    return std::cerr << "hfc-fly: refused the gain set: " << e << "\n", 1;
  if (const std::string e = hfc::flight::check_mission_offsets(*s); !e.empty())
    return std::cerr << "hfc-fly: refused the scenario: " << e << "\n", 1;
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
int csv(const std::vector<std::string>& logs, const std::string& out, bool with_units, bool split_references) {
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
    if (split_references) reads.back() = hfc::flight::split_reference_columns(reads.back());
  }
  // A vehicle is named by its log's file name; by the path as given where two logs share one.
  if (std::set<std::string>(vehicles.begin(), vehicles.end()).size() < vehicles.size()) vehicles = logs;
  std::string text;
  if (reads.size() == 1) {
    text = hfc::flight::telemetry_csv(reads[0], with_units);
    vehicles.clear();
  } else {
    std::vector<const hfc::flight::TelemetryRead*> all;
    for (const auto& r : reads) all.push_back(&r);
    try {
      text = hfc::flight::telemetry_csv(all, with_units);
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

struct ProcessArgs {
  std::string scenario, gains, gain_set_key, rt_policy = "other";
  bool development = false;
  hfc::flight::ProcessOptions o;
};

int process(ProcessArgs& p, bool ground, const hfc::flight::HardwareFactory& make_hardware) {
  const std::string &scenario = p.scenario, &gains = p.gains, &gain_set_key = p.gain_set_key;
  const bool development = p.development;
  hfc::flight::ProcessOptions& o = p.o;
  o.realtime.policy = *hfc::flight::policy_of(p.rt_policy);  // one of policy_of's names (the parser checked)
  if (!(o.time_scale > 0) || o.time_scale > 1000)
    return std::cerr << "hfc-fly: --time-scale " << o.time_scale << ": must lie in (0, 1000]\n", 2;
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
int keys(const std::string& scenario, const std::string& out) {
  const hfc::flight::ScenarioLoad s = hfc::flight::load_scenario(scenario);
  if (!s) return std::cerr << "hfc-fly: error: " << s.error << "\n", 1;
  std::vector<std::uint32_t> senders{0};
  for (std::size_t i = 0; i < s->vehicles.size(); ++i)
    if (!s->vehicles[i].virtual_fixed) senders.push_back(static_cast<std::uint32_t>(i + 1));
  std::string error;
  if (!hfc::flight::write_link_keys(out, hfc::flight::generate_link_keys(senders), error)) return std::cerr << "hfc-fly: error: " << error << "\n", 1;
  std::cout << "wrote " << out << " (mode 0600): keys for the ground station and " << senders.size() - 1
            << " vehicle(s); copy it to each of them over a trusted channel, never into the repository\n";
  return 0;
}

}  // namespace

// The command line (CLI11): every subcommand with its own --help on stdout
// (exit 0), --version, --opt=value; a malformed line is a usage error (exit 2).
int hfc::flight::fly_main(int argc, char** argv, const HardwareFactory& make_hardware) {
  // No exception leaves main: anything unexpected is exit 3 with its message (not abort's 134).
  try {
    CLI::App app{"hfc-fly: the onboard stack against SIL helicopters, and the onboard program (docs/flight.md)", "hfc-fly"};
    app.require_subcommand(1, 1);
    app.set_version_flag("--version", std::string("hfc-fly ") + HFC_GIT_COMMIT + "; gain sets " + kGainSetSchema +
                                          " (reads /1), telemetry hfc.telemetry/2, link keys hfc.link_keys/1, process summary hfc.process_summary/1");
    app.footer("Exit status: 0 success, 1 bad input (named), 2 usage, 3 internal error.");

    RunArgs r;
    CLI::App* run_cmd = app.add_subcommand("run", "fly a scenario in one process (every vehicle, simulated time)");
    run_cmd->add_option("scenario", r.scenario, "the scenario file (docs/flight.md)")->required();
    run_cmd->add_option("--gains", r.gains, "the gain set (verified by the loader)")->required();
    run_cmd->add_option("--out", r.out, "the output folder: logs and summary.json")->required();
    run_cmd->add_option("--gain-set-key", r.gain_set_key, "fly only sets signed by this station key (public key file)");
    run_cmd->add_flag("--development-keys", r.development, "accept unsigned gain sets");
    CLI::Option* plant = run_cmd->add_option("--plant", r.plant, "the plant flown instead of the scenario's")->check(CLI::IsMember({"linear", "nonlinear"}));
    run_cmd->add_flag("--compare", r.compare, "fly both plants into OUT/linear and OUT/nonlinear, compare")->excludes(plant);

    std::vector<std::string> logs;
    std::string csv_out, csv_header = "units", csv_references = "split";
    CLI::App* csv_cmd = app.add_subcommand("csv", "telemetry logs as CSV (several of one layout merged, a vehicle column)");
    csv_cmd->add_option("logs", logs, "telemetry logs")->required();
    csv_cmd->add_option("--out", csv_out, "write FILE.csv and its legend FILE.csv.json (default: the CSV on stdout)");
    csv_cmd->add_option("--header", csv_header, "units: 'name [unit]'; names: identifiers alone (the units in the legend)")
        ->capture_default_str()
        ->check(CLI::IsMember({"units", "names"}));
    csv_cmd->add_option("--references", csv_references,
                        "split: ref_i as ref_i_velocity and ref_i_position, one unit each; as-logged: one column whose unit follows regulation_mode")
        ->capture_default_str()
        ->check(CLI::IsMember({"split", "as-logged"}));

    std::string keys_scenario, keys_out;
    CLI::App* keys_cmd = app.add_subcommand("keys", "fresh link keys for the scenario's ground station and vehicles (mode 0600)");
    keys_cmd->add_option("scenario", keys_scenario, "the scenario file")->required();
    keys_cmd->add_option("--out", keys_out, "the key file")->required();

    ProcessArgs vehicle, ground;
    auto process_options = [](CLI::App* c, ProcessArgs& p) {
      c->add_option("scenario", p.scenario, "the scenario file")->required();
      c->add_option("--keys", p.o.keys_file, "the link keys (hfc-fly keys)")->required();
      c->add_option("--out", p.o.out_dir, "the output folder")->required();
      c->add_option("--port-base", p.o.port_base, "the ground station's UDP port; vehicle i listens on P + 1 + i")->capture_default_str();
      c->add_option("--time-scale", p.o.time_scale, "K times faster than real time, (0, 1000]")->capture_default_str();
      c->add_option("--start-at", p.o.start_at_ns, "the common start instant, CLOCK_REALTIME ns (0: now)");
    };
    CLI::App* vehicle_cmd = app.add_subcommand("vehicle", "one vehicle as its own process (its hardware: the SIL in hfc-fly)");
    process_options(vehicle_cmd, vehicle);
    vehicle_cmd->add_option("--id", vehicle.o.vehicle_id, "the vehicle's id in the scenario")->required();
    vehicle_cmd->add_option("--gains", vehicle.gains, "the gain set")->required();
    vehicle_cmd->add_option("--gain-set-key", vehicle.gain_set_key, "fly only sets signed by this station key (public key file)");
    vehicle_cmd->add_flag("--development-keys", vehicle.development, "accept unsigned gain sets");
    auto& rt = vehicle.o.realtime;
    vehicle_cmd->add_option("--rt-policy", vehicle.rt_policy, "scheduling policy (docs/flight.md, Real-time set-up)")
        ->check(CLI::IsMember({"fifo", "rr", "other"}));
    vehicle_cmd->add_option("--rt-priority", rt.priority, "SCHED_FIFO / SCHED_RR priority, 1..99");
    vehicle_cmd->add_option("--rt-cpu", rt.cpu, "pin the process to this CPU");
    vehicle_cmd->add_flag("--rt-lock-memory", rt.lock_memory, "mlockall(MCL_CURRENT | MCL_FUTURE)");
    vehicle_cmd->add_option("--rt-prefault-stack", rt.prefault_stack_bytes, "touch this much stack once");
    vehicle_cmd->add_flag("--rt-required", rt.required, "a failed real-time step refuses to fly");
    CLI::App* ground_cmd = app.add_subcommand("ground", "the ground station as its own process");
    process_options(ground_cmd, ground);

    if (argc > 1 && argv[1][0] != '-' && !std::set<std::string>{"run", "csv", "keys", "vehicle", "ground"}.count(argv[1]))
      return std::cerr << "hfc-fly: \"" << argv[1] << "\" is not a subcommand (run, csv, keys, vehicle, ground); see hfc-fly --help\n", 2;
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version: on stdout
      std::cerr << "hfc-fly: " << e.what() << "\nusage: hfc-fly SUBCOMMAND ...; see hfc-fly --help and hfc-fly SUBCOMMAND --help\n";
      return 2;
    }
    if (run_cmd->parsed()) return run(r);
    if (csv_cmd->parsed()) return csv(logs, csv_out, csv_header == "units", csv_references == "split");
    if (keys_cmd->parsed()) return keys(keys_scenario, keys_out);
    if (vehicle_cmd->parsed()) return process(vehicle, false, make_hardware);
    return process(ground, true, make_hardware);
  } catch (const std::bad_alloc&) {
    std::cerr << "hfc-fly: internal error: out of memory\n";
  } catch (const std::exception& e) {
    std::cerr << "hfc-fly: internal error: " << e.what() << "\n";
  }
  return 3;
}
