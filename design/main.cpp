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
//   hfc-design supervisors [SPEC] [--out PREFIX] [--json]
//       the DES plant and supervisors for SPEC's partition: verification verdicts,
//       PREFIX.closed_loop.json, PREFIX.decision_table.json (and PREFIX.dot when small).
//   hfc-design figures [SPEC] [--out-dir DIR] [--formats png,svg,pdf]
//       the Chapter 2 design figures (characteristic loci, sigma(G22) with
//       ||G22|| marked, Bode magnitude of G_in entries) as PNG, SVG and PDF files.
//   hfc-design followers [SPEC] [--obstacles SCENARIO [--out DIR]] [--json]
//       the supervisors of N followers (shape, separation, policy from SPEC,
//       hfc.multi_follower_spec/1) and their nonconflict, decided twice, with
//       --obstacles every vehicle's obstacle clearance (exit 1 when not
//       certified) and with --out the leader's mission, its hold drag limited
//       to the certificate's tolerance (DIR/LEADER.json); docs/des.md
//   hfc-design reconfigure SPEC [--out DIR] [--obstacles SCENARIO] [--json]
//       a shape switch for a flown formation (hfc.reconfiguration_spec/1): the
//       slot assignment whose paths keep the clearance, the steps, each step
//       certified by the followers' own supervisors, with --obstacles every
//       vehicle's clearance to the scenario's obstacles (the scenario flying
//       the plan's missions), and with --out one mission per follower
//       (DIR/ID.json), with --obstacles the leader's too, its hold drag
//       limited to the certificate's tolerance (none, and exit 1, when a step
//       or an obstacle clearance is not certified); docs/des.md
//   hfc-design automaton FILE [--json]
//       reads an automaton file (docs/des.md) and reports its size and whether
//       it is nonblocking; a malformed file is an error naming the item.
//   hfc-design gains export [GAINSET_SPEC] --out FILE [--override-kp-box]
//       builds a gain set (docs/gain-set.md) and writes it only if every export
//       check passes; otherwise lists the failed checks and writes nothing (exit 1).
//   hfc-design report [SPEC | GAINSET_SPEC | GAINSET] [--out-dir DIR] [--campaign CAMPAIGN_DIR] [--pdf]
//       the stability-margin report: DIR/report.html (figures embedded as SVG) and
//       its PNGs and SVGs; for a gain-set file, the report on what it would fly
//       (verified first), with a finished hfc-campaign's section when --campaign
//       names its folder; --pdf also DIR/report.pdf, printed by headless Chromium.
//   hfc-design plot LOG... [--gains GAINSET] [--out-dir DIR] [--formats png,svg,pdf] [--degrees] [--separation M] [--obstacle ID:N,E,R]... [--video]
//       the flight-test figure set from telemetry logs or CSV files (several
//       overlay), the partition drawn from GAINSET's follower; --video also
//       writes formation.avi from the first follower log.
//   hfc-design mat FILE... --out FILE.mat
//       telemetry logs, gain sets and JSON documents (the margin report) as one
//       MATLAB/Octave MAT-file (design/mat_export.hpp).
//   hfc-design gains verify FILE [--airframe MODEL] [--json] | show FILE [--json] | diff A B [--json]
//   hfc-design gains keygen --out PREFIX       (PREFIX.secret.json, PREFIX.public.json)
//   hfc-design gains sign FILE --key PREFIX.secret.json --out SIGNED
//       the flight loader's verdict with the validation summary; a readable
//       summary; what changed between two gain sets.
#include <cmath>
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

#include <CLI/CLI.hpp>

#include "analysis/des_verification.hpp"
#include "common/json.hpp"
#include "common/read_file.hpp"
#include "design/formation_design.hpp"
#include "design/gain_set_export.hpp"
#include "design/gain_set_signing.hpp"
#include "design/gain_set_tools.hpp"
#include "design/html_page.hpp"
#include "design/html_report.hpp"
#include "design/json_io.hpp"
#include "design/margin_report.hpp"
#include "design/mat_export.hpp"
#include "flight/airframe.hpp"
#include "flight/gain_set.hpp"
#include "plots/flight_figures.hpp"
#include "synthesis/des/decision_table.hpp"
#include "synthesis/des/export.hpp"
#include "design/multi_follower_design.hpp"
#include "design/obstacle_certificate.hpp"
#include "design/reconfiguration_design.hpp"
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

// A usage error: what is wrong, and where the help is (exit 2).
int usage_error(const std::string& what, const std::string& command = "") {
  std::cerr << "hfc-design: " << what << "\nusage: hfc-design " << (command.empty() ? "" : command + " ") << "...; see hfc-design "
            << (command.empty() ? "" : command + " ") << "--help\n";
  return 2;
}

// The file given, or `default_spec` under the data folder (data_dir) when none is.
std::string or_default(const std::string& file, const std::string& default_spec) {
  return file.empty() ? data_dir() + "/" + default_spec : file;
}

int run(const std::string& spec_arg, const std::string& out, bool quiet) {
  const std::string spec_file = or_default(spec_arg, "helion/design_spec.json");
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

int calibrate(const std::string& key, const std::string& spec_arg, const std::vector<std::string>& free_e_args, const std::string& out) {
  const std::string spec_file = or_default(spec_arg, "helion/design_spec.json");
  std::vector<std::pair<int, int>> free_e;
  for (const std::string& rc : free_e_args) {
    int r = 0, c = 0;
    char end = 0;
    if (std::sscanf(rc.c_str(), "%d,%d%c", &r, &c, &end) != 2) return usage_error("--free-E takes ROW,COL, got \"" + rc + "\"", "calibrate");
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

int formation(const std::string& spec_arg, const std::string& out, const std::string& solver) {
  const std::string spec_file = or_default(spec_arg, "formation/flight_test_2d.json");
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

int supervisors(const std::string& spec_arg, const std::string& prefix, bool json) {
  const std::string spec_file = or_default(spec_arg, "formation/flight_test_2d.json");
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
  if (!json)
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
  std::vector<std::string> written = {prefix + ".closed_loop.json", prefix + ".decision_table.json"};
  hfc::io::write_file_atomically(written[0], hfc::des::to_json(cl).dump() + "\n");
  hfc::io::write_file_atomically(written[1], dt.dump() + "\n");
  if (cl.states() <= 2000) {
    written.push_back(prefix + ".dot");
    hfc::io::write_file_atomically(written.back(), hfc::des::to_dot(cl, "G||S_F||S_C"));
  }
  if (json) {
    std::cout << hfc::io::json{{"schema", "hfc.supervisors_verdict/1"},
                               {"spec", spec_file},
                               {"plant_states", g.states()},
                               {"plant_transitions", g.transitions()},
                               {"S_F_controllable", vf.controllable},
                               {"S_C_controllable", vc.controllable},
                               {"closed_loop_states", cl.states()},
                               {"nonblocking", nonblocking},
                               {"written", written}}
                     .dump(2)
              << "\n";
    return 0;
  }
  std::cout << "wrote " << written[0];
  for (std::size_t i = 1; i < written.size(); ++i) std::cout << ", " << written[i];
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

int figures(const std::string& spec_arg, const std::string& out_dir, const hfc::plots::FigureFormats& formats) {
  const std::string spec_file = or_default(spec_arg, "helion/design_spec.json");
  const std::string dir = usable_out_dir(out_dir);
  const hfc::DesignSpec spec = hfc::load_design_spec(spec_file);
  const hfc::PlantModel model = hfc::load_plant_model(spec.model_file);
  for (const auto& f : hfc::design_figure_files(hfc::run_design(spec, model), model, dir, formats)) std::cout << "wrote " << f << "\n";
  return 0;
}

// The report's files as written, then report.pdf where asked.
int report_written(const hfc::ReportFiles& r, bool pdf) {
  for (const auto& f : r.figures) std::cout << "wrote " << f << "\n";
  std::cout << "wrote " << r.html << "\n";
  if (pdf) {
    const std::string file = (std::filesystem::path(r.html).parent_path() / "report.pdf").string();
    std::cerr << "[report] printing " << file << " with headless Chromium\n";
    hfc::html::print_to_pdf(r.html, file);
    std::cout << "wrote " << file << "\n";
  }
  return 0;
}

int report(const std::string& file_arg, const std::string& out_dir, const std::string& campaign, bool pdf) {
  const std::string file = or_default(file_arg, "gainsets/flight_test_2d.json");
  const std::string dir = usable_out_dir(out_dir);
  const hfc::io::json j = hfc::io::read_json_file(file);
  const std::string schema = j.value("schema", std::string());
  hfc::GainSetSpec spec;
  const bool gain_set_file = schema.rfind("hfc.gain_set/", 0) == 0;  // the loader says which versions it reads
  if (!campaign.empty() && !gain_set_file)
    throw hfc::DesignError("--campaign: a campaign flies an exported gain set; report that file (" + std::string(hfc::flight::kGainSetSchema) + "), not " + file);
  if (gain_set_file) {  // a file as it would fly
    return report_written(hfc::write_gain_set_file_report(file, dir, campaign), pdf);
  }
  if (schema == "hfc.gain_set_spec/1") {
    spec = hfc::load_gain_set_spec(file);
  } else if (schema == "hfc.design_spec/1") {  // the Chapter 2 design alone
    spec.file = spec.design_spec_file = file;
    spec.vehicles = {{"vehicle", "leader"}};
  } else {
    throw hfc::DesignError(file + ": /schema: report takes a design spec (hfc.design_spec/1) a gain-set spec (hfc.gain_set_spec/1) or a gain set (" + std::string(hfc::flight::kGainSetSchema) + "), found \"" +
                           schema + "\"");
  }
  const hfc::GainSetCandidate c = hfc::build_gain_set_candidate(spec, [](const std::string& m) { std::cerr << "[report] " << m << "\n"; });
  const auto checks = hfc::check_gain_set_candidate(c, {});
  return report_written(hfc::write_html_report(spec, c, checks, dir), pdf);
}

int followers(const std::string& spec_arg, const std::string& obstacles, const std::string& out_dir, bool json) {
  if (!out_dir.empty() && obstacles.empty()) throw hfc::DesignError("--out: only with --obstacles (it is where the leader's mission is written)");
  const hfc::MultiFollowerSpec spec = hfc::load_multi_follower_spec(or_default(spec_arg, "formation/column_8.json"));
  const hfc::MultiFollowerReport r = hfc::run_multi_follower_design(spec);
  std::optional<hfc::ObstacleCertificate> clear;
  if (!obstacles.empty()) clear = hfc::certify_obstacle_clearance(r, obstacles);
  std::string written;
  if (clear && !out_dir.empty()) written = hfc::write_leader_mission(*clear, usable_out_dir(out_dir));
  if (json) {
    hfc::io::json j = hfc::to_json(r);
    j["obstacles"] = clear ? hfc::to_json(*clear) : hfc::io::json(nullptr);
    j["leader_mission_file"] = written.empty() ? hfc::io::json(nullptr) : hfc::io::json(written);
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << hfc::to_text(r);
    if (clear) std::cout << hfc::to_text(*clear);
    if (!written.empty()) std::cout << "wrote " << written << "\n";
    if (clear && !clear->certified && !out_dir.empty()) std::cout << "no mission written: the obstacle clearance is not certified\n";
  }
  if (clear && !clear->certified) return 1;
  // A flown formation whose own supervisors (or, in a chain, whose horizons) do not keep every pair apart is a verdict, and a failing one.
  if (spec.flight && spec.flight->chain) return r.chain_separate ? 0 : 1;
  return r.own_separation && !r.own_separation->separated ? 1 : 0;
}

int reconfigure(const std::string& spec_file, const std::string& out_dir, const std::string& obstacles, bool json) {
  const hfc::ReconfigurationReport r = hfc::run_reconfiguration_design(hfc::load_reconfiguration_spec(spec_file));
  std::optional<hfc::ObstacleCertificate> clear;
  if (!obstacles.empty()) {
    std::cerr << "[reconfigure] every vehicle's clearance to the obstacles of " << obstacles << "\n";
    clear = hfc::certify_obstacle_clearance(r, obstacles);
  }
  const bool certified = r.certified && (!clear || clear->certified);
  std::vector<std::string> written;
  // Nothing uncertified reaches a vehicle: the verdict is printed, no mission written, exit 1.
  if (!out_dir.empty() && certified) {
    written = hfc::write_reconfiguration_missions(r, usable_out_dir(out_dir));
    try {  // with the obstacles, the leader's too (its hold drag limited to the certificate's tolerance); all or none
      if (clear) written.push_back(hfc::write_leader_mission(*clear, out_dir));
    } catch (const std::exception&) {
      for (const std::string& w : written) std::filesystem::remove(w);
      throw;
    }
  }
  if (json) {
    hfc::io::json j = hfc::to_json(r);
    j["obstacles"] = clear ? hfc::to_json(*clear) : hfc::io::json(nullptr);
    j["certified"] = certified;
    j["missions"] = written;
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << hfc::to_text(r);
    if (clear) std::cout << hfc::to_text(*clear);
    for (const std::string& w : written) std::cout << "wrote " << w << "\n";
    if (!certified && !out_dir.empty()) std::cout << "no mission written: the plan is not certified\n";
  }
  return certified ? 0 : 1;
}

int automaton(const std::string& file, bool json) {
  const hfc::io::json j = hfc::io::read_json_file(file);
  hfc::des::Automaton g;
  try {
    g = hfc::des::automaton_from_json(j);
  } catch (const std::invalid_argument& e) {
    throw hfc::DesignError(file + ": " + e.what());
  }
  if (json) {
    std::cout << hfc::io::json{{"schema", "hfc.automaton_summary/1"}, {"file", file},          {"states", g.states()},
                               {"events", g.events()},               {"transitions", g.transitions()},
                               {"nonblocking", hfc::des::is_nonblocking(g)}}
                     .dump(2)
              << "\n";
    return 0;
  }
  std::cout << file << ": " << g.states() << " states, " << g.events() << " events, " << g.transitions()
            << " transitions, nonblocking: " << (hfc::des::is_nonblocking(g) ? "yes" : "no") << "\n";
  return 0;
}

int plot(const std::vector<std::string>& files, const std::string& gains, const std::string& out_dir, const hfc::plots::FigureFormats& formats,
         const hfc::plots::FlightFigureOptions& options, bool video) {
  const std::string dir = usable_out_dir(out_dir);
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
  for (const auto& f : hfc::plots::flight_figures(logs, part, dir, 1200, 800, formats, options)) std::cout << "wrote " << f.path << " (" << f.what << ")\n";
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

int gains_export(const std::string& spec_arg, const std::string& out, bool override_kp_box) {
  const std::string spec_file = or_default(spec_arg, "gainsets/flight_test_2d.json");
  hfc::ExportOptions options;
  options.kp_override = override_kp_box;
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

// As the flight loader judges `file`; with an airframe, as a vehicle flying that model would (loaded, then bound).
int gains_verify(const std::string& file, const std::string& airframe, bool json) {
  const hfc::flight::GainSetLoad load = hfc::flight::load_gain_set(file);
  // The export's time-to-ring-1 verdict re-derived from the file: a second computation, refused on disagreement.
  const std::optional<hfc::ReachTimeRecheck> rederived = load ? std::optional(hfc::recheck_reach_time(*load)) : std::nullopt;
  const bool agrees = !rederived || rederived->agrees;
  if (json) {
    const std::string e = load && !airframe.empty() ? hfc::flight::check_flight_binding(*load, airframe) : "";
    std::cout << hfc::gain_set_verify_json(file, load, load ? airframe : "", e, rederived ? &*rederived : nullptr).dump(2) << "\n";
    return load && e.empty() && agrees ? 0 : 1;
  }
  std::cout << hfc::gain_set_verify_text(file, load, rederived ? &*rederived : nullptr);
  if (!load) return 1;
  if (!agrees) {
    std::cout << "REFUSED: the time-to-ring-1 bound re-derived from this file disagrees with the sealed figure\n";
    return 1;
  }
  if (airframe.empty()) return 0;
  if (const std::string e = hfc::flight::check_flight_binding(*load, airframe); !e.empty()) {
    std::cout << "REFUSED for this airframe: " << e << "\n";
    return 1;
  }
  std::cout << "BOUND to airframe " << airframe << ": model digest, subsystems, dimensions, names, units and roles match\n";
  return 0;
}

int gains_show(const std::string& file, bool json) {
  const hfc::flight::GainSetLoad load = hfc::flight::load_gain_set(file);
  if (!load) {
    std::cout << (json ? hfc::gain_set_verify_json(file, load).dump(2) + "\n" : hfc::gain_set_verify_text(file, load));
    return 1;
  }
  std::cout << (json ? hfc::gain_set_show_json(*load).dump(2) + "\n" : hfc::gain_set_show_text(*load));
  return 0;
}

int gains_keygen(const std::string& prefix) {
  hfc::write_signing_key_pair(prefix);
  std::cout << "wrote " << prefix << ".secret.json (mode 0600: keep it on the design station) and " << prefix
            << ".public.json (provision it to every vehicle)\n";
  return 0;
}

int gains_sign(const std::string& file, const std::string& key, const std::string& out) {
  hfc::sign_gain_set(file, key, out);
  std::cout << "signed " << file << " -> " << out << "\n";
  return 0;
}

int gains_diff(const std::string& file_a, const std::string& file_b, bool json) {
  const hfc::flight::GainSetLoad a = hfc::flight::load_gain_set(file_a), b = hfc::flight::load_gain_set(file_b);
  for (const auto& [l, f] : {std::pair{&a, &file_a}, std::pair{&b, &file_b}})
    if (!*l) {
      std::cout << (json ? hfc::gain_set_verify_json(*f, *l).dump(2) + "\n" : hfc::gain_set_verify_text("", *l));
      return 1;
    }
  // Both files loaded, so both parse: the diff walks their content trees.
  auto content = [](const std::string& path) {
    const auto bytes = hfc::common::read_file(path);
    hfc::common::json::ParseResult p = hfc::common::json::parse(bytes ? *bytes : std::string());
    if (!p.value || !p.value->find("content")) throw hfc::DesignError(path + ": changed while being read");
    return *p.value->find("content");
  };
  const hfc::GainSetDiff d = hfc::gain_set_diff(*a, *b, content(file_a), content(file_b));
  std::cout << (json ? hfc::gain_set_diff_json(d).dump(2) + "\n" : hfc::gain_set_diff_text(d));
  return 0;
}

// Logs, gain sets and JSON documents as one MAT-file (mat_export.hpp).
int mat(const std::vector<std::string>& files, const std::string& out) {
  for (const std::string& line : hfc::mat::write_mat(files, out)) std::cout << line << "\n";
  std::cout << "wrote " << out << "\n";
  return 0;
}

}  // namespace

// The command line (CLI11): help on stdout with exit 0 for the program and
// every subcommand, --version, --opt=value; a malformed line is a usage error
// (exit 2) naming what is wrong; no exception leaves main (exit 1 for bad
// input, named; 3 for an internal error).
int main(int argc, char** argv) {
  try {
    CLI::App app{"hfc-design: the Chapter 2 design workflow, the formation abstraction, gain sets, reports and figures (README.md)", "hfc-design"};
    app.require_subcommand(0, 1);
    app.set_version_flag("--version", std::string("hfc-design ") + HFC_GIT_COMMIT + "; design specs hfc.design_spec/1, gain-set specs hfc.gain_set_spec/1, gain sets " +
                                          hfc::flight::kGainSetSchema + ", margin reports hfc.margin_report/1");
    app.footer("Without a subcommand: the design in SPEC (default: the thesis's HeLion design in the data folder), its margin report printed and\n"
               "written as JSON. A SPEC not given is read from $HFC_DATA_DIR, ./data, or the installed data folder.\n"
               "Exit status: 0 success, 1 bad input (named; nothing written), 2 usage, 3 internal error.");
    std::string spec, out = "margin_report.json";
    bool quiet = false;
    app.add_option("spec", spec, "the design spec (docs/model-format.md)");
    app.add_option("--out", out, "the margin report (JSON)")->capture_default_str();
    app.add_flag("--quiet", quiet, "no progress, no printed report");

    std::string cal_key, cal_spec, cal_out;
    std::vector<std::string> cal_free_e;
    CLI::App* cal = app.add_subcommand("calibrate", "weight calibration of one subsystem against the spec's reference F and gamma_star");
    cal->add_option("subsystem", cal_key, "the subsystem's key")->required();
    cal->add_option("spec", cal_spec, "the design spec");
    cal->add_option("--free-E", cal_free_e, "also fit E(ROW,COL) (repeatable)");
    cal->add_option("--out", cal_out, "the calibration result (JSON)");

    std::string form_spec, form_out = "vertex_table.json", form_solver;
    CLI::App* form = app.add_subcommand("formation", "the formation abstraction: optimised vertex table, validation, simulation check");
    form->add_option("spec", form_spec, "the formation spec (docs/formation.md)");
    form->add_option("--out", form_out, "the vertex table")->capture_default_str();
    form->add_option("--solver", form_solver, "the vertex optimiser (default: the spec's)")->check(CLI::IsMember({"ipopt", "nlopt"}));

    std::string sup_spec, sup_out = "supervisor";
    CLI::App* sup = app.add_subcommand("supervisors", "the DES plant and supervisors for the spec's partition, verified and exported");
    sup->add_option("spec", sup_spec, "the formation spec");
    sup->add_option("--out", sup_out, "prefix of PREFIX.closed_loop.json, PREFIX.decision_table.json (and PREFIX.dot)")->capture_default_str();
    bool sup_json = false;
    sup->add_flag("--json", sup_json, "the verdicts as JSON (hfc.supervisors_verdict/1, docs/des.md)");

    // --formats: a comma-separated list, checked as it is parsed (a bad one is a usage error naming it).
    const CLI::Validator figure_formats(
        [](std::string& v) {
          try {
            hfc::plots::parse_formats(v);
            return std::string();
          } catch (const std::invalid_argument& e) {
            return std::string(e.what());
          }
        },
        "png,svg,pdf");
    std::string fig_spec, fig_dir = ".", fig_formats = "png,svg,pdf";
    CLI::App* fig = app.add_subcommand("figures", "the Chapter 2 design figures as PNG, SVG and PDF");
    fig->add_option("spec", fig_spec, "the design spec");
    fig->add_option("--out-dir", fig_dir, "the output folder")->capture_default_str();
    fig->add_option("--formats", fig_formats, "the figure formats, comma-separated")->capture_default_str()->check(figure_formats);

    std::string aut_file;
    bool aut_json = false, ver_json = false;
    std::string fol_spec, fol_obstacles, fol_out;
    bool fol_json = false;
    CLI::App* fol = app.add_subcommand("followers", "the supervisors of N followers and their nonconflict, decided twice (docs/des.md)");
    fol->add_option("spec", fol_spec, "the multi-follower spec (hfc.multi_follower_spec/1)");
    fol->add_option("--obstacles", fol_obstacles, "a scenario flying the formation: certify every vehicle's clearance to its obstacles");
    fol->add_option("--out", fol_out, "with --obstacles: the folder the leader's mission (LEADER.json, its hold drag limited) is written to when certified");
    fol->add_flag("--json", fol_json, "the verdict as JSON (hfc.multi_follower_verdict/1, docs/des.md)");
    std::string rec_spec, rec_out, rec_obstacles;
    bool rec_json = false;
    CLI::App* rec = app.add_subcommand("reconfigure", "a shape switch for a flown formation: slot assignment, steps, one mission per follower (docs/des.md)");
    rec->add_option("spec", rec_spec, "the reconfiguration spec (hfc.reconfiguration_spec/1)")->required();
    rec->add_option("--out", rec_out, "the folder the followers' missions (ID.json), with --obstacles the leader's too, are written to");
    rec->add_option("--obstacles", rec_obstacles, "a scenario flying the plan's missions: certify every vehicle's clearance to its obstacles");
    rec->add_flag("--json", rec_json, "the plan as JSON (hfc.reconfiguration_plan/1, docs/des.md)");
    CLI::App* aut = app.add_subcommand("automaton", "an automaton file's size and whether it is nonblocking (docs/des.md)");
    aut->add_option("file", aut_file, "the automaton (JSON)")->required();
    aut->add_flag("--json", aut_json, "the summary as JSON (hfc.automaton_summary/1, docs/des.md)");

    std::vector<std::string> plot_files;
    std::string plot_gains, plot_dir = ".", plot_formats = "png,svg,pdf";
    bool plot_video = false, plot_degrees = false;
    double plot_separation = 0;
    std::vector<std::string> plot_obstacles;
    CLI::App* plt = app.add_subcommand("plot", "the flight-test figures from telemetry logs or CSV files (docs/plots.md)");
    plt->add_option("logs", plot_files, "telemetry logs or CSV files (several overlay)")->required();
    plt->add_option("--gains", plot_gains, "the gain set whose follower's partition is drawn");
    plt->add_option("--out-dir", plot_dir, "the output folder")->capture_default_str();
    plt->add_option("--formats", plot_formats, "the figure formats, comma-separated")->capture_default_str()->check(figure_formats);
    plt->add_flag("--degrees", plot_degrees, "angles and rates in deg and deg/s (the logs keep rad)");
    plt->add_flag("--video", plot_video, "also formation.avi from the first follower log");
    plt->add_option("--separation", plot_separation, "the least distance two vehicles may come to (m), drawn on the separation figure")
        ->check(CLI::PositiveNumber);
    plt->add_option("--obstacle", plot_obstacles, "a declared obstacle, ID:NORTH,EAST,RADIUS in m (as the scenario's obstacles), drawn on the formation seen from above; repeatable");

    std::string rep_file, rep_dir = ".", rep_campaign;
    bool rep_pdf = false;
    CLI::App* rep = app.add_subcommand("report", "the stability-margin report (HTML) of a design spec, a gain-set spec or a gain set");
    rep->add_option("file", rep_file, "SPEC, GAINSET_SPEC or GAINSET (default: the thesis's flight-test gain-set spec)");
    rep->add_option("--out-dir", rep_dir, "the output folder")->capture_default_str();
    rep->add_option("--campaign", rep_campaign, "a finished hfc-campaign's folder, embedded (gain sets only)");
    rep->add_flag("--pdf", rep_pdf, "also report.pdf: the whole page printed by headless Chromium");

    std::vector<std::string> mat_files;
    std::string mat_out;
    CLI::App* mt = app.add_subcommand("mat", "telemetry logs, gain sets and JSON documents as one MAT-file (docs/plots.md)");
    mt->add_option("files", mat_files, "logs, gain sets, JSON documents")->required();
    mt->add_option("--out", mat_out, "the MAT-file")->required();

    CLI::App* gains = app.add_subcommand("gains", "the design-to-flight gain set: export, verify, show, diff, keygen, sign (docs/gain-set.md)");
    gains->require_subcommand(1, 1);
    std::string ex_spec, ex_out, ver_file, ver_airframe, show_file, diff_a, diff_b, key_out, sign_file, sign_key, sign_out;
    bool ex_override = false;
    CLI::App* ex = gains->add_subcommand("export", "build a gain set; written only if every export check passes");
    ex->add_option("spec", ex_spec, "the gain-set spec (default: the thesis's flight-test set)");
    ex->add_option("--out", ex_out, "the gain set")->required();
    ex->add_flag("--override-kp-box", ex_override, "export a K_p outside the ||G22|| box (marked in the file)");
    CLI::App* ver = gains->add_subcommand("verify", "the flight loader's verdict, with the validation summary");
    ver->add_option("file", ver_file, "the gain set")->required();
    ver->add_option("--airframe", ver_airframe, "also bind it to this airframe model, as that vehicle would");
    ver->add_flag("--json", ver_json, "the verdict as JSON (hfc.gain_set_verdict/1, docs/gain-set.md)");
    bool show_json = false, diff_json = false;
    CLI::App* show = gains->add_subcommand("show", "a readable summary");
    show->add_option("file", show_file, "the gain set")->required();
    show->add_flag("--json", show_json, "the summary as JSON (hfc.gain_set_summary/1, docs/gain-set.md)");
    CLI::App* dif = gains->add_subcommand("diff", "what changed between two gain sets");
    dif->add_option("a", diff_a, "the first gain set")->required();
    dif->add_option("b", diff_b, "the second gain set")->required();
    dif->add_flag("--json", diff_json, "the changes as JSON (hfc.gain_set_diff/1, docs/gain-set.md)");
    CLI::App* kg = gains->add_subcommand("keygen", "the design station's signing key pair: PREFIX.secret.json, PREFIX.public.json");
    kg->add_option("--out", key_out, "the prefix")->required();
    CLI::App* sg = gains->add_subcommand("sign", "sign a gain set with the station's secret key");
    sg->add_option("file", sign_file, "the gain set")->required();
    sg->add_option("--key", sign_key, "PREFIX.secret.json")->required();
    sg->add_option("--out", sign_out, "the signed gain set")->required();

    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version: on stdout
      return usage_error(e.what());
    }
    // A bare word that is neither a subcommand nor a file: a mistyped subcommand, not a spec to open.
    if (app.get_subcommands().empty() && !spec.empty() && !std::filesystem::exists(spec) && spec.find('/') == std::string::npos &&
        spec.find('.') == std::string::npos)
      return usage_error("\"" + spec + "\" is not a subcommand (calibrate, formation, supervisors, followers, reconfigure, figures, automaton, plot, report, mat, gains) nor a spec file");
    if (cal->parsed()) return calibrate(cal_key, cal_spec, cal_free_e, cal_out);
    if (form->parsed()) return formation(form_spec, form_out, form_solver);
    if (sup->parsed()) return supervisors(sup_spec, sup_out, sup_json);
    if (fig->parsed()) return figures(fig_spec, fig_dir, hfc::plots::parse_formats(fig_formats));
    if (fol->parsed()) return followers(fol_spec, fol_obstacles, fol_out, fol_json);
    if (aut->parsed()) return automaton(aut_file, aut_json);
    if (rec->parsed()) return reconfigure(rec_spec, rec_out, rec_obstacles, rec_json);
    if (plt->parsed()) {
      hfc::plots::FlightFigureOptions fo{plot_degrees, plot_separation, {}};
      for (const std::string& text : plot_obstacles) {
        hfc::plots::FlightFigureOptions::Obstacle ob;
        const std::size_t colon = text.find(':');
        char tail = 0;
        if (colon == 0 || colon == std::string::npos ||
            std::sscanf(text.c_str() + colon + 1, "%lf,%lf,%lf%c", &ob.north_m, &ob.east_m, &ob.radius_m, &tail) != 3 ||
            !std::isfinite(ob.north_m) || !std::isfinite(ob.east_m) || !(ob.radius_m > 0) || ob.radius_m > 1000) {
          std::cerr << "hfc-design plot: --obstacle " << text << ": expected ID:NORTH,EAST,RADIUS (m; 0 < RADIUS <= 1000)\n";
          return 2;
        }
        ob.id = text.substr(0, colon);
        fo.obstacles.push_back(ob);
      }
      return plot(plot_files, plot_gains, plot_dir, hfc::plots::parse_formats(plot_formats), fo, plot_video);
    }
    if (rep->parsed()) return report(rep_file, rep_dir, rep_campaign, rep_pdf);
    if (mt->parsed()) return mat(mat_files, mat_out);
    if (ex->parsed()) return gains_export(ex_spec, ex_out, ex_override);
    if (ver->parsed()) return gains_verify(ver_file, ver_airframe, ver_json);
    if (show->parsed()) return gains_show(show_file, show_json);
    if (dif->parsed()) return gains_diff(diff_a, diff_b, diff_json);
    if (kg->parsed()) return gains_keygen(key_out);
    if (sg->parsed()) return gains_sign(sign_file, sign_key, sign_out);
    return run(spec, out, quiet);
  } catch (const hfc::DesignError& e) {
    std::cerr << "hfc-design: error: " << e.what() << "\nnothing was written.\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "hfc-design: internal error: " << e.what() << "\nnothing was written.\n";
    return 3;
  }
}
