// hfc-design: the Chapter 2 design workflow on the command line.
//
//   hfc-design [SPEC] [--out REPORT.json] [--quiet]
//       runs the design in SPEC (default: the thesis's HeLion design in data/),
//       prints the stability-margin report and writes it as JSON.
//   hfc-design calibrate SUBSYSTEM [SPEC] [--free-E ROW,COL]... [--out FILE.json]
//       weight calibration: fits the diagonal weights of C12/D12 (and the named
//       entries of E) so that the gamma iteration reproduces the reference F and
//       gamma_star of the spec's reference file.
//   hfc-design formation [SPEC] [--out TABLE.json] [--solver ipopt|nlopt]
//       the formation abstraction: optimised vertex-control table, validation
//       and simulation check (default: the thesis's 2-D flight-test partition).
//   hfc-design supervisors [SPEC] [--out PREFIX]
//       the DES plant and supervisors for SPEC's partition: verification verdicts,
//       PREFIX.closed_loop.json, PREFIX.decision_table.json (and PREFIX.dot when small).
//   hfc-design figures [SPEC] [--out-dir DIR]
//       the Chapter 2 design figures (characteristic loci, sigma(G22) with
//       ||G22|| marked, Bode magnitude of G_in entries) as PNG files.
//   hfc-design automaton FILE
//       reads an automaton file (docs/des.md) and reports its size and whether
//       it is nonblocking; a malformed file is an error naming the item.
//   hfc-design gains export [GAINSET_SPEC] --out FILE [--override-kp-box]
//       builds a gain set (docs/gain-set.md) and writes it only if every export
//       check passes; otherwise lists the failed checks and writes nothing (exit 1).
//   hfc-design report [SPEC | GAINSET_SPEC | GAINSET] [--out-dir DIR] [--campaign CAMPAIGN_DIR]
//       the stability-margin report: DIR/report.html (figures embedded) and its
//       PNGs; for a gain-set file, the report on what it would fly (verified first),
//       with a finished hfc-campaign's section when --campaign names its folder.
//   hfc-design plot LOG... [--gains GAINSET] [--out-dir DIR] [--video]
//       the flight-test figure set from telemetry logs or CSV files (several
//       overlay), the partition drawn from GAINSET's follower; --video also
//       writes formation.avi from the first follower log.
//   hfc-design mat FILE... --out FILE.mat
//       telemetry logs, gain sets and JSON documents (the margin report) as one
//       MATLAB/Octave MAT-file (design/mat_export.hpp).
//   hfc-design gains verify FILE [--airframe MODEL] | show FILE | diff A B
//   hfc-design gains keygen --out PREFIX       (PREFIX.secret.json, PREFIX.public.json)
//   hfc-design gains sign FILE --key PREFIX.secret.json --out SIGNED
//       the flight loader's verdict with the validation summary; a readable
//       summary; what changed between two gain sets.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <set>
#include <optional>
#include <map>
#include <string>
#include <vector>

#include "analysis/des_verification.hpp"
#include "common/json.hpp"
#include "common/read_file.hpp"
#include "design/formation_design.hpp"
#include "design/gain_set_export.hpp"
#include "design/gain_set_signing.hpp"
#include "design/gain_set_tools.hpp"
#include "design/html_report.hpp"
#include "design/json_io.hpp"
#include "design/margin_report.hpp"
#include "design/mat_export.hpp"
#include "flight/airframe.hpp"
#include "plots/flight_figures.hpp"
#include "synthesis/des/decision_table.hpp"
#include "synthesis/des/export.hpp"
#include "synthesis/des/formation_supervisors.hpp"
#include "synthesis/weight_calibration.hpp"

#ifndef HFC_INSTALLED_DATA_DIR
#define HFC_INSTALLED_DATA_DIR "/usr/local/share/hfc"
#endif

namespace {

// Where a default spec (no SPEC given) is read from: $HFC_DATA_DIR, else
// ./data of the current directory (a checkout, or a copy of one), else the
// installed data folder. Never the source tree the binary was built from: run
// from a copy, the copy's data is what its user edits (issue 13).
std::string data_dir() {
  if (const char* e = std::getenv("HFC_DATA_DIR"); e && *e) return e;
  if (std::filesystem::is_directory("data/helion")) return "data";
  if (std::filesystem::is_directory(HFC_INSTALLED_DATA_DIR "/helion")) return HFC_INSTALLED_DATA_DIR;
  throw hfc::DesignError(std::string("no SPEC given and no default data: run from a checkout (./data), set HFC_DATA_DIR, "
                                     "or install hfc (") + HFC_INSTALLED_DATA_DIR + ")");
}

int usage() {
  std::cerr << "usage: hfc-design [SPEC] [--out REPORT.json] [--quiet]\n"
               "       hfc-design calibrate SUBSYSTEM [SPEC] [--free-E ROW,COL]... [--out FILE.json]\n"
               "       hfc-design formation [SPEC] [--out TABLE.json] [--solver ipopt|nlopt]\n"
               "       hfc-design supervisors [SPEC] [--out PREFIX]\n"
               "       hfc-design figures [SPEC] [--out-dir DIR]\n"
               "       hfc-design automaton FILE\n"
               "       hfc-design gains export [GAINSET_SPEC] --out FILE [--override-kp-box]\n"
               "       hfc-design gains verify FILE [--airframe MODEL] | gains show FILE | gains diff A B\n"
               "       hfc-design gains keygen --out PREFIX | gains sign FILE --key SECRET --out SIGNED\n"
               "       hfc-design plot LOG... [--gains GAINSET] [--out-dir DIR] [--video]\n"
               "       hfc-design report [SPEC | GAINSET_SPEC | GAINSET] [--out-dir DIR] [--campaign CAMPAIGN_DIR]\n"
               "       hfc-design mat FILE... --out FILE.mat   (logs, gain sets, JSON reports for MATLAB/Octave)\n";
  return 2;
}

// A command's words: options that take a value (--out FILE, repeatable),
// switches (--quiet), and the positional words, in order.
struct Words {
  std::vector<std::string> positional;
  std::map<std::string, std::vector<std::string>> values;
  std::set<std::string> switches;
  std::string value(const std::string& option, const std::string& fallback) const {
    const auto it = values.find(option);
    return it == values.end() ? fallback : it->second.back();
  }
};

/// std::nullopt on an unknown option or an option missing its value.
std::optional<Words> parse_words(const std::vector<std::string>& args, const std::set<std::string>& valued,
                                 const std::set<std::string>& switches = {}) {
  Words w;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (valued.count(a)) {
      if (i + 1 == args.size()) return std::nullopt;
      w.values[a].push_back(args[++i]);
    } else if (switches.count(a)) {
      w.switches.insert(a);
    } else if (!a.empty() && a[0] == '-') {
      return std::nullopt;
    } else {
      w.positional.push_back(a);
    }
  }
  return w;
}

/// The usual shape: options and at most one file, `default_file` when none is
/// given (then positional = {file}).
// `default_spec`: under the data folder (data_dir), used when no file is given.
std::optional<Words> parse_one_file(const std::vector<std::string>& args, const std::string& default_spec,
                                    const std::set<std::string>& valued, const std::set<std::string>& switches = {}) {
  auto w = parse_words(args, valued, switches);
  if (!w || w->positional.size() > 1) return std::nullopt;
  if (w->positional.empty()) w->positional.push_back(data_dir() + "/" + default_spec);
  return w;
}

int run(const std::vector<std::string>& args) {
  const auto w = parse_one_file(args, "helion/design_spec.json", {"--out"}, {"--quiet"});
  if (!w) return usage();
  const std::string& spec_file = w->positional[0];
  const std::string out = w->value("--out", "margin_report.json");
  const bool quiet = w->switches.count("--quiet") > 0;
  const hfc::DesignSpec spec = hfc::load_design_spec(spec_file);
  const hfc::PlantModel model = hfc::load_plant_model(spec.model_file);
  // Before hours of design: the onboard stack must be able to fly this model
  // (the roles it reads, its capacity), or export would refuse the result.
  if (const hfc::flight::AirframeLoad a = hfc::flight::load_airframe(spec.model_file); !a)
    throw hfc::DesignError(a.error);
  else if (const std::string why = hfc::flight::check_airframe_fits_stack(*a); !why.empty())
    throw hfc::DesignError("the onboard stack cannot fly this model (docs/model-format.md, Roles): " + why);
  const hfc::MarginReport rep = hfc::run_design(spec, model, [&](const std::string& m) {
    if (!quiet) std::cerr << "[design] " << m << "\n";
  });
  hfc::io::write_file_atomically(out, hfc::to_json(rep).dump(2) + "\n");
  if (!quiet) std::cout << hfc::to_text(rep);
  std::cout << "wrote " << out << "\n";
  return 0;
}

int calibrate(const std::vector<std::string>& args) {
  if (args.empty()) return usage();
  const std::string key = args[0];
  const auto w = parse_one_file({args.begin() + 1, args.end()}, "helion/design_spec.json", {"--out", "--free-E"});
  if (!w) return usage();
  const std::string& spec_file = w->positional[0];
  const std::string out = w->value("--out", "");
  std::vector<std::pair<int, int>> free_e;
  if (const auto it = w->values.find("--free-E"); it != w->values.end())
    for (const std::string& rc : it->second) {
      int r = 0, c = 0;
      if (std::sscanf(rc.c_str(), "%d,%d", &r, &c) != 2) return usage();
      free_e.emplace_back(r, c);
    }
  const hfc::DesignSpec spec = hfc::load_design_spec(spec_file);
  const hfc::PlantModel model = hfc::load_plant_model(spec.model_file);
  hfc::check_against_model(spec, model);
  if (spec.reference_file.empty()) throw hfc::DesignError(spec_file + ": calibration needs a \"reference\" file");
  const hfc::SubsystemSpec* s = nullptr;
  for (const auto& x : spec.subsystems)
    if (x.key == key) s = &x;
  if (!s) throw hfc::DesignError(spec_file + ": no subsystem \"" + key + "\"");
  const hfc::PlantSubsystem& p = model.subsystem(key);
  const hfc::io::json ref = hfc::io::read_json_file(spec.reference_file);
  const hfc::io::Where at{spec.reference_file, "/" + key};
  const hfc::io::json& q = hfc::io::member(ref, {spec.reference_file, ""}, key);

  hfc::CalibrationProblem cp;
  cp.start = {p.A, p.B, p.E, s->C12, s->D12};
  cp.F_reference = hfc::io::matrix(hfc::io::member(hfc::io::member(q, at, "F"), at / "F", "value"), at / "F" / "value",
                                   p.B.cols(), p.A.rows());
  cp.F_resolution = hfc::io::positive_number(q["F"]["resolution"], at / "F" / "resolution");
  cp.gamma_star_reference =
      hfc::io::positive_number(hfc::io::member(hfc::io::member(q, at, "gamma_star"), at / "gamma_star", "value"),
                               at / "gamma_star" / "value");
  cp.gamma_resolution = hfc::io::positive_number(q["gamma_star"]["resolution"], at / "gamma_star" / "resolution");
  cp.gamma_margin = s->gamma_search.margin;
  using M = hfc::CalibrationParameter::Matrix;
  for (Eigen::Index i = 0; i < s->C12.rows(); ++i)
    for (Eigen::Index j = 0; j < s->C12.cols(); ++j)
      if (s->C12(i, j) != 0) cp.free.push_back({M::C, i, j, true});
  for (Eigen::Index i = 0; i < s->D12.rows(); ++i)
    for (Eigen::Index j = 0; j < s->D12.cols(); ++j)
      if (s->D12(i, j) != 0) cp.free.push_back({M::D, i, j, true});
  for (auto [r, c] : free_e) {
    if (r < 0 || c < 0 || r >= p.E.rows() || c >= p.E.cols()) throw hfc::DesignError("--free-E entry out of range");
    cp.free.push_back({M::E, r, c, false});
  }
  cp.progress = [](int n, double best) { std::cerr << "[calibrate] " << n << " evaluations, objective " << best << "\n"; };
  const hfc::CalibrationResult r = hfc::calibrate_weights(cp);
  std::cout.precision(6);
  std::cout << "calibrated " << key << " (" << r.evaluations << " evaluations)\n"
            << "C12 =\n" << r.calibrated.C << "\nD12 =\n" << r.calibrated.D << "\nE =\n" << r.calibrated.E
            << "\ngamma* = " << r.gamma_star << " (reference " << cp.gamma_star_reference << ", error "
            << r.gamma_star_error << ")\nF =\n" << r.F << "\nF - F_reference =\n" << r.F_error
            << "\nworst error: " << r.worst_error_in_resolution_units << " printed units -> "
            << (r.reproduces_printed_digits() ? "every printed digit reproduced" : "NOT reproduced to the printed digits")
            << "\n";
  if (!out.empty()) {
    hfc::io::json j = {{"subsystem", key},
                       {"C12", hfc::io::to_json(r.calibrated.C)},
                       {"D12", hfc::io::to_json(r.calibrated.D)},
                       {"E", hfc::io::to_json(r.calibrated.E)},
                       {"gamma_star", r.gamma_star},
                       {"F", hfc::io::to_json(r.F)},
                       {"F_error", hfc::io::to_json(r.F_error)},
                       {"gamma_star_error", r.gamma_star_error},
                       {"worst_error_in_printed_units", r.worst_error_in_resolution_units},
                       {"evaluations", r.evaluations}};
    hfc::io::write_file_atomically(out, j.dump(2) + "\n");
    std::cout << "wrote " << out << "\n";
  }
  return 0;
}

int formation(const std::vector<std::string>& args) {
  const auto w = parse_one_file(args, "formation/flight_test_2d.json", {"--out", "--solver"});
  if (!w) return usage();
  const std::string& spec_file = w->positional[0];
  const std::string out = w->value("--out", "vertex_table.json"), solver = w->value("--solver", "");
  hfc::FormationSpec spec = hfc::load_formation_spec(spec_file);
  if (solver == "ipopt") spec.options.solver = hfc::formation::Solver::Ipopt;
  else if (solver == "nlopt") spec.options.solver = hfc::formation::Solver::NLopt;
  else if (!solver.empty()) throw hfc::DesignError("--solver must be ipopt or nlopt, got \"" + solver + "\"");
  std::cerr << "[formation] optimising, validating and simulating every cell and label\n";
  const hfc::FormationReport r = hfc::run_formation_design(spec);
  hfc::io::write_file_atomically(out, hfc::to_json(r).dump(1) + "\n");
  std::cout << hfc::to_text(r) << "wrote " << out << "\n";
  return 0;
}

int supervisors(const std::vector<std::string>& args) {
  const auto w = parse_one_file(args, "formation/flight_test_2d.json", {"--out"});
  if (!w) return usage();
  const std::string& spec_file = w->positional[0];
  const std::string prefix = w->value("--out", "supervisor");
  const hfc::FormationSpec spec = hfc::load_formation_spec(spec_file);
  const hfc::des::CellGraph cg =
      spec.spherical ? hfc::des::cell_graph(hfc::formation::SphericalPartition(spec.R_m, spec.n_r, spec.n_theta, spec.n_phi, spec.convention))
                     : hfc::des::cell_graph(hfc::formation::PolarPartition(spec.R_m, spec.n_r, spec.n_theta, spec.convention));
  const hfc::des::Automaton g = hfc::des::formation_plant(cg), sf = hfc::des::reach_keep_supervisor(cg),
                            sc = hfc::des::collision_supervisor(cg);
  const auto vf = hfc::des::check_controllability(g, sf, hfc::des::region_coupling(g, sf, "S_F:"));
  const auto vc = hfc::des::check_controllability(g, sc, hfc::des::region_coupling(g, sc, "S_C:"));
  const hfc::des::Automaton cl = hfc::des::formation_closed_loop(cg);
  const bool nonblocking = hfc::des::is_nonblocking(cl);
  std::cout << "plant: " << g.states() << " states, " << g.transitions() << " transitions\n"
            << "S_F controllable: " << (vf.controllable ? "yes" : "NO") << "\nS_C controllable: "
            << (vc.controllable ? "yes" : "NO") << "\nclosed loop: " << cl.states() << " states, nonblocking: "
            << (nonblocking ? "yes" : "NO") << "\n";
  if (!vf.controllable || !vc.controllable || !nonblocking)
    throw hfc::DesignError("the supervisors fail verification" +
                           (vf.violations.empty() ? std::string() : ": " + vf.violations[0]) +
                           (vc.violations.empty() ? std::string() : ": " + vc.violations[0]));
  const hfc::des::DecisionTable t = hfc::des::decision_table(cl);
  hfc::io::json dt = {{"states", t.state_names}, {"events", t.event_names}, {"controllable", t.controllable},
                      {"initial", t.initial}, {"command", t.command}, {"offset", t.offset},
                      {"edge_event", t.edge_event}, {"edge_next", t.edge_next}};
  hfc::io::write_file_atomically(prefix + ".closed_loop.json", hfc::des::to_json(cl).dump() + "\n");
  hfc::io::write_file_atomically(prefix + ".decision_table.json", dt.dump() + "\n");
  std::cout << "wrote " << prefix << ".closed_loop.json, " << prefix << ".decision_table.json";
  if (cl.states() <= 2000) {
    hfc::io::write_file_atomically(prefix + ".dot", hfc::des::to_dot(cl, "G||S_F||S_C"));
    std::cout << ", " << prefix << ".dot";
  }
  std::cout << "\n";
  return 0;
}

// An --out-dir is made (with its parents) and proved writable before any work,
// so a long design never ends in an internal error at its first file.
std::string usable_out_dir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw hfc::DesignError("--out-dir " + dir + ": not a folder that can be made" + (ec ? ": " + ec.message() : std::string()));
  const std::string probe = dir + "/.hfc-write-probe";
  std::FILE* f = std::fopen(probe.c_str(), "wb");
  if (!f) throw hfc::DesignError("--out-dir " + dir + ": cannot write there: " + std::strerror(errno));
  std::fclose(f);
  std::filesystem::remove(probe, ec);
  return dir;
}

int figures(const std::vector<std::string>& args) {
  const auto w = parse_one_file(args, "helion/design_spec.json", {"--out-dir"});
  if (!w) return usage();
  const std::string& spec_file = w->positional[0];
  const std::string dir = usable_out_dir(w->value("--out-dir", "."));
  const hfc::DesignSpec spec = hfc::load_design_spec(spec_file);
  const hfc::PlantModel model = hfc::load_plant_model(spec.model_file);
  for (const auto& f : hfc::design_figure_files(hfc::run_design(spec, model), model, dir)) std::cout << "wrote " << f << "\n";
  return 0;
}

int report(const std::vector<std::string>& args) {
  const auto w = parse_one_file(args, "gainsets/flight_test_2d.json", {"--out-dir", "--campaign"});
  if (!w) return usage();
  const std::string& file = w->positional[0];
  const std::string dir = usable_out_dir(w->value("--out-dir", "."));
  const hfc::io::json j = hfc::io::read_json_file(file);
  const std::string schema = j.value("schema", std::string());
  hfc::GainSetSpec spec;
  const std::string campaign = w->value("--campaign", "");
  if (!campaign.empty() && schema != hfc::flight::kGainSetSchema)
    throw hfc::DesignError("--campaign: a campaign flies an exported gain set; report that file (hfc.gain_set/1), not " + file);
  if (schema == hfc::flight::kGainSetSchema) {  // a file as it would fly
    const hfc::ReportFiles r = hfc::write_gain_set_file_report(file, dir, campaign);
    for (const auto& f : r.figures) std::cout << "wrote " << f << "\n";
    std::cout << "wrote " << r.html << "\n";
    return 0;
  }
  if (schema == "hfc.gain_set_spec/1") {
    spec = hfc::load_gain_set_spec(file);
  } else if (schema == "hfc.design_spec/1") {  // the Chapter 2 design alone
    spec.file = spec.design_spec_file = file;
    spec.vehicles = {{"vehicle", "leader"}};
  } else {
    throw hfc::DesignError(file + ": /schema: report takes a design spec (hfc.design_spec/1) a gain-set spec (hfc.gain_set_spec/1) or a gain set (hfc.gain_set/1), found \"" +
                           schema + "\"");
  }
  const hfc::GainSetCandidate c = hfc::build_gain_set_candidate(spec, [](const std::string& m) { std::cerr << "[report] " << m << "\n"; });
  const auto checks = hfc::check_gain_set_candidate(c, {});
  const hfc::ReportFiles r = hfc::write_html_report(spec, c, checks, dir);
  for (const auto& f : r.figures) std::cout << "wrote " << f << "\n";
  std::cout << "wrote " << r.html << "\n";
  return 0;
}

int automaton(const std::vector<std::string>& args) {
  if (args.size() != 1) return usage();
  const hfc::io::json j = hfc::io::read_json_file(args[0]);
  hfc::des::Automaton g;
  try {
    g = hfc::des::automaton_from_json(j);
  } catch (const std::invalid_argument& e) {
    throw hfc::DesignError(args[0] + ": " + e.what());
  }
  std::cout << args[0] << ": " << g.states() << " states, " << g.events() << " events, " << g.transitions()
            << " transitions, nonblocking: " << (hfc::des::is_nonblocking(g) ? "yes" : "no") << "\n";
  return 0;
}

int plot(const std::vector<std::string>& args) {
  const auto w = parse_words(args, {"--gains", "--out-dir"}, {"--video"});
  if (!w || w->positional.empty()) return usage();
  const std::vector<std::string>& files = w->positional;
  const std::string gains = w->value("--gains", ""), dir = usable_out_dir(w->value("--out-dir", "."));
  const bool video = w->switches.count("--video") > 0;
  hfc::plots::PartitionOverlay part;
  if (!gains.empty()) {
    const hfc::flight::GainSetLoad g = hfc::flight::load_gain_set(gains);
    if (!g) throw hfc::DesignError("refused the gain set: " + g.error);
    for (const auto& v : g->vehicles)
      if (v.formation) {
        part = hfc::plots::partition_overlay(*v.formation);
        break;
      }
  }
  std::vector<hfc::plots::FlightLog> logs;
  try {
    for (const auto& f : files) logs.push_back(hfc::plots::read_flight_log(f));
  } catch (const std::invalid_argument& e) {
    throw hfc::DesignError(e.what());
  }
  hfc::plots::label_logs_apart(logs);  // e.g. linear/follower and nonlinear/follower from `hfc-fly run --compare`
  std::cerr << "[plot] " << logs.size() << " log(s), " << logs[0].rows() << " records in the first\n";
  for (const auto& f : hfc::plots::flight_figures(logs, part, dir)) std::cout << "wrote " << f.path << " (" << f.what << ")\n";
  if (video) {
    for (const auto& l : logs)
      if (l.column("formation_active")) {
        try {
          hfc::plots::formation_video(l, part, dir + "/formation.avi");
          std::cout << "wrote " << dir << "/formation.avi (the formation from " << l.source << ")\n";
          break;
        } catch (const std::invalid_argument&) {
        }
      }
  }
  return 0;
}

int gains(const std::vector<std::string>& args) {
  if (args.empty()) return usage();
  const std::string& what = args[0];
  if (what == "export") {
    const auto w = parse_one_file({args.begin() + 1, args.end()}, "gainsets/flight_test_2d.json", {"--out"}, {"--override-kp-box"});
    if (!w || !w->values.count("--out")) return usage();
    const std::string& spec_file = w->positional[0];
    const std::string out = w->value("--out", "");
    hfc::ExportOptions options;
    options.kp_override = w->switches.count("--override-kp-box") > 0;
    options.progress = [](const std::string& m) { std::cerr << "[campaign] " << m << "\n"; };
    const hfc::GainSetSpec spec = hfc::load_gain_set_spec(spec_file);
    const hfc::GainSetCandidate c = hfc::build_gain_set_candidate(spec, [](const std::string& m) { std::cerr << "[gains] " << m << "\n"; });
    const hfc::ExportResult r = hfc::export_gain_set(spec, c, out, options);
    for (const auto& ch : r.checks) std::cout << "[" << (ch.passed ? "pass" : "FAIL") << "] " << ch.check << ": " << ch.figure << "\n";
    if (!r.written) {
      std::cerr << "hfc-design: refused: the checks marked FAIL did not pass; nothing was written.\n";
      return 1;
    }
    std::cout << "wrote " << out << " (sha256 " << r.digest << ")\n";
    return 0;
  }
  if (what == "verify" && args.size() == 4 && args[2] == "--airframe") {
    // As a vehicle flying args[3] would judge it: loaded, then bound to the airframe.
    const hfc::flight::GainSetLoad load = hfc::flight::load_gain_set(args[1]);
    std::cout << hfc::gain_set_verify_text(args[1], load);
    if (!load) return 1;
    if (const std::string e = hfc::flight::check_flight_binding(*load, args[3]); !e.empty()) {
      std::cout << "REFUSED for this airframe: " << e << "\n";
      return 1;
    }
    std::cout << "BOUND to airframe " << args[3] << ": model digest, subsystems, dimensions, names, units and roles match\n";
    return 0;
  }
  if ((what == "verify" || what == "show") && args.size() == 2) {
    const hfc::flight::GainSetLoad load = hfc::flight::load_gain_set(args[1]);
    if (what == "verify" || !load) {
      std::cout << hfc::gain_set_verify_text(args[1], load);
      return load ? 0 : 1;
    }
    std::cout << hfc::gain_set_show_text(*load);
    return 0;
  }
  if (what == "keygen" && args.size() == 3 && args[1] == "--out") {
    hfc::write_signing_key_pair(args[2]);
    std::cout << "wrote " << args[2] << ".secret.json (mode 0600: keep it on the design station) and " << args[2]
              << ".public.json (provision it to every vehicle)\n";
    return 0;
  }
  if (what == "sign" && args.size() == 6 && args[2] == "--key" && args[4] == "--out") {
    hfc::sign_gain_set(args[1], args[3], args[5]);
    std::cout << "signed " << args[1] << " -> " << args[5] << "\n";
    return 0;
  }
  if (what == "diff" && args.size() == 3) {
    const hfc::flight::GainSetLoad a = hfc::flight::load_gain_set(args[1]), b = hfc::flight::load_gain_set(args[2]);
    for (const auto* l : {&a, &b})
      if (!*l) {
        std::cout << hfc::gain_set_verify_text("", *l);
        return 1;
      }
    // Both files loaded, so both parse: the diff walks their content trees.
    auto content = [](const std::string& path) {
      const auto bytes = hfc::common::read_file(path);
      hfc::common::json::ParseResult p = hfc::common::json::parse(bytes ? *bytes : std::string());
      if (!p.value || !p.value->find("content")) throw hfc::DesignError(path + ": changed while being read");
      return *p.value->find("content");
    };
    std::cout << hfc::gain_set_diff_text(*a, *b, content(args[1]), content(args[2]));
    return 0;
  }
  return usage();
}

}  // namespace

// Logs, gain sets and JSON documents as one MAT-file (mat_export.hpp).
int mat(const std::vector<std::string>& args) {
  const auto w = parse_words(args, {"--out"});
  if (!w || w->positional.empty() || !w->values.count("--out")) return usage();
  for (const std::string& line : hfc::mat::write_mat(w->positional, w->value("--out", ""))) std::cout << line << "\n";
  std::cout << "wrote " << w->value("--out", "") << "\n";
  return 0;
}

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  try {
    if (!args.empty() && (args[0] == "--help" || args[0] == "-h")) return usage(), 0;
    if (!args.empty() && args[0] == "calibrate") return calibrate({args.begin() + 1, args.end()});
    if (!args.empty() && args[0] == "formation") return formation({args.begin() + 1, args.end()});
    if (!args.empty() && args[0] == "supervisors") return supervisors({args.begin() + 1, args.end()});
    if (!args.empty() && args[0] == "automaton") return automaton({args.begin() + 1, args.end()});
    if (!args.empty() && args[0] == "figures") return figures({args.begin() + 1, args.end()});
    if (!args.empty() && args[0] == "gains") return gains({args.begin() + 1, args.end()});
    if (!args.empty() && args[0] == "plot") return plot({args.begin() + 1, args.end()});
    if (!args.empty() && args[0] == "report") return report({args.begin() + 1, args.end()});
    if (!args.empty() && args[0] == "mat") return mat({args.begin() + 1, args.end()});
    return run(args);
  } catch (const hfc::DesignError& e) {
    std::cerr << "hfc-design: error: " << e.what() << "\nnothing was written.\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "hfc-design: internal error: " << e.what() << "\nnothing was written.\n";
    return 3;
  }
}
