#include "design/margin_report.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <iomanip>
#include <sstream>

#include "analysis/loops.hpp"
#include "analysis/time_response.hpp"
#include "design/json_io.hpp"
#include "synthesis/feedforward.hpp"
#include "synthesis/lapack.hpp"

#ifndef HFC_GIT_COMMIT
#define HFC_GIT_COMMIT "unknown"
#endif

namespace hfc {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::VectorXd gust_at(const GustSpec& g, double t) {
  if (t < g.start_s || t > g.start_s + g.duration_s) return Eigen::VectorXd::Zero(g.amplitude.size());
  return g.amplitude * 0.5 * (1 - std::cos(2 * kPi * (t - g.start_s) / g.duration_s));
}

InnerLoopResponse inner_response(const PlantSubsystem& p, const SubsystemSpec& s, const Eigen::MatrixXd& F,
                                 double dt, double band, double servo_limit) {
  const Eigen::Index n = p.A.rows(), y = p.C.rows(), m = p.B.cols();
  StateSpace cl{p.A + p.B * F, p.E, Eigen::MatrixXd(y + m, n), Eigen::MatrixXd::Zero(y + m, p.E.cols())};
  cl.C << p.C, F;
  const auto no_gust = [&](double) { return Eigen::VectorXd::Zero(p.E.cols()).eval(); };
  const auto gust = [&](double t) { return gust_at(s.gust, t); };
  InnerLoopResponse r;
  const Trajectory free = simulate(cl, s.x0, no_gust, dt, s.inner_duration_s);
  const double scale = std::max((p.C * s.x0).cwiseAbs().maxCoeff(), 1e-12);
  for (Eigen::Index i = 0; i < y; ++i)
    r.settling_time_s = std::max(r.settling_time_s, settling_time(free.t, free.y.row(i), 0.0, band * scale));
  const Trajectory forced = simulate(cl, Eigen::VectorXd::Zero(n), gust, dt, s.inner_duration_s);
  r.gust_peak_output = forced.y.topRows(y).cwiseAbs().maxCoeff();
  r.gust_attenuation = r.gust_peak_output / s.gust.amplitude.cwiseAbs().maxCoeff();
  if (is_hurwitz(p.A)) {
    StateSpace ol{p.A, p.E, p.C, Eigen::MatrixXd::Zero(y, p.E.cols())};
    r.open_loop_gust_peak = simulate(ol, Eigen::VectorXd::Zero(n), gust, dt, s.inner_duration_s).y.cwiseAbs().maxCoeff();
  }
  const Trajectory both = simulate(cl, s.x0, gust, dt, s.inner_duration_s);
  r.peak_servo_rad = both.y.bottomRows(m).cwiseAbs().maxCoeff();
  r.within_servo_limit = r.peak_servo_rad <= servo_limit;
  r.trace = both;
  return r;
}

OuterLoopResponse outer_response(const PlantSubsystem& p, const SubsystemSpec& s, const Eigen::MatrixXd& F,
                                 const Eigen::MatrixXd& G, double dt, double band, double servo_limit) {
  const Eigen::Index n = p.A.rows(), y = p.C.rows();
  const StateSpace cl = closed_outer_loop(p.A, p.B, p.C, F, G, s.K_p);
  const Eigen::VectorXd r_step = s.reference_step;
  const Trajectory tr = simulate(cl, Eigen::VectorXd::Zero(n + y), [&](double) { return r_step; }, dt,
                                 s.outer_duration_s);
  OuterLoopResponse r;
  for (Eigen::Index i = 0; i < y; ++i) {
    if (r_step[i] == 0) continue;
    r.settling_time_s =
        std::max(r.settling_time_s, settling_time(tr.t, tr.y.row(i), r_step[i], band * std::abs(r_step[i])));
    r.overshoot = std::max(r.overshoot, (tr.y.row(i) / r_step[i]).maxCoeff() - 1.0);
  }
  r.final_output = tr.y.col(tr.y.cols() - 1).head(y);
  r.peak_servo_rad = tr.y.bottomRows(p.B.cols()).cwiseAbs().maxCoeff();
  r.within_servo_limit = r.peak_servo_rad <= servo_limit;
  r.trace = tr;
  return r;
}

double min_damping_ratio(const Eigen::MatrixXd& A) {
  double z = 1;
  const Eigen::VectorXcd ev = eigenvalues(A);
  for (Eigen::Index i = 0; i < ev.size(); ++i)
    z = std::min(z, std::abs(ev[i]) > 0 ? -ev[i].real() / std::abs(ev[i]) : 0.0);
  return z;
}

std::string db_text(double v) {
  std::ostringstream o;
  o << std::setprecision(4);
  if (std::isinf(v)) o << (v > 0 ? "inf" : "-inf");
  else o << v;
  o << " dB";
  return o.str();
}

std::vector<GateResult> judge_gates(const DesignGates& g, const SubsystemReport& r, const SubsystemSpec& s) {
  std::vector<GateResult> out;
  auto add = [&](const std::string& gate, const std::string& figure, double value, double limit, bool passed) {
    out.push_back({gate, figure, value, limit, passed});
  };
  for (const BreakPointMargins* b : {&r.margins_input, &r.margins_output}) {
    for (const LoopMargins& l : b->loops) {
      const std::string at = " (" + l.channel + " broken at the " + b->where + ")";
      const double gm = std::min(l.gain_margin_up_db, -l.gain_margin_down_db);
      add("min_gain_margin_db", "gain margin " + db_text(l.gain_margin_up_db) + " / " + db_text(l.gain_margin_down_db) + at, gm,
          g.min_gain_margin_db, gm >= g.min_gain_margin_db);
      std::ostringstream pm;
      pm << "phase margin " << l.phase_margin_deg << " deg at " << l.phase_crossover_frequency << " rad/s" << at;
      add("min_phase_margin_deg", pm.str(), l.phase_margin_deg, g.min_phase_margin_deg, l.phase_margin_deg >= g.min_phase_margin_deg);
      std::ostringstream dm;
      dm << "disk margin " << l.disk_alpha << at;
      add("min_disk_margin", dm.str(), l.disk_alpha, g.min_disk_margin, l.disk_alpha >= g.min_disk_margin);
    }
    std::ostringstream dm;
    dm << "multiloop disk margin " << b->multiloop.alpha << " at the " << b->where;
    add("min_disk_margin", dm.str(), b->multiloop.alpha, g.min_disk_margin, b->multiloop.alpha >= g.min_disk_margin);
  }
  std::ostringstream os;
  os << "outer-loop overshoot " << 100 * r.outer.overshoot << " %";
  add("max_overshoot", os.str(), r.outer.overshoot, g.max_overshoot, r.outer.overshoot <= g.max_overshoot);
  // A response that never settles reports the run length: the gate asks for
  // the band to be reached before the given fraction of the simulated time.
  std::ostringstream si, so;
  si << "inner loop settles at " << r.inner.settling_time_s << " s of " << s.inner_duration_s << " s simulated";
  add("settled_within_fraction", si.str(), r.inner.settling_time_s / s.inner_duration_s, g.settled_within_fraction,
      r.inner.settling_time_s < g.settled_within_fraction * s.inner_duration_s);
  so << "outer loop settles at " << r.outer.settling_time_s << " s of " << s.outer_duration_s << " s simulated";
  add("settled_within_fraction", so.str(), r.outer.settling_time_s / s.outer_duration_s, g.settled_within_fraction,
      r.outer.settling_time_s < g.settled_within_fraction * s.outer_duration_s);
  std::ostringstream ga;
  ga << "gust attenuation " << r.inner.gust_attenuation << " (peak |C x| over peak gust)";
  add("max_gust_attenuation", ga.str(), r.inner.gust_attenuation, g.max_gust_attenuation,
      r.inner.gust_attenuation < g.max_gust_attenuation);
  std::ostringstream dr;
  dr << "smallest closed-loop damping ratio " << r.min_damping_ratio;
  add("min_damping_ratio", dr.str(), r.min_damping_ratio, g.min_damping_ratio, r.min_damping_ratio >= g.min_damping_ratio);
  return out;
}

io::json margins_json(const BreakPointMargins& b) {
  auto num = [](double v) { return std::isfinite(v) ? io::json(v) : io::json(nullptr); };
  io::json loops = io::json::array();
  for (const LoopMargins& l : b.loops)
    loops.push_back({{"channel", l.channel},
                     {"gain_margin_up_db", num(l.gain_margin_up_db)},
                     {"gain_margin_up_frequency_rad_s", l.gain_margin_up_frequency},
                     {"gain_margin_down_db", num(l.gain_margin_down_db)},
                     {"gain_margin_down_frequency_rad_s", l.gain_margin_down_frequency},
                     {"phase_margin_deg", num(l.phase_margin_deg)},
                     {"phase_margin_frequency_rad_s", l.phase_crossover_frequency},
                     {"delay_margin_s", num(l.delay_margin_s)},
                     {"delay_margin_frequency_rad_s", l.delay_margin_frequency},
                     {"disk_margin", l.disk_alpha},
                     {"disk_gain_range", {l.disk_gain_low, num(l.disk_gain_high)}},
                     {"disk_phase_margin_deg", l.disk_phase_margin_deg},
                     {"disk_peak_frequency_rad_s", l.disk_peak_frequency},
                     {"gain_margins_certified", l.certified}});
  return {{"where", b.where},
          {"skew", b.skew},
          {"loop_at_a_time", loops},
          {"multiloop", {{"disk_margin", b.multiloop.alpha},
                         {"disk_margin_lower_bound", b.multiloop.alpha_lower_bound},
                         {"peak_frequency_rad_s", b.multiloop.peak_frequency},
                         {"disk_gain_range", {b.multiloop.gain_low, num(b.multiloop.gain_high)}},
                         {"disk_phase_margin_deg", b.multiloop.phase_margin_deg}}}};
}

io::json certificate_json(const GainCertificate& c) {
  io::json pieces = io::json::array();
  for (const CertifiedPiece& p : c.pieces)
    pieces.push_back({{"low", p.low}, {"high", p.high}, {"sample_k", p.sample_k}, {"closed_loop_max_real_part", p.closed_loop_abscissa},
                      {"closed_loop_rhp_poles", p.closed_loop_rhp}, {"stable", p.stable}});
  return {{"method", "axis-crossing gains of det(A - k B C) and the bialternate product 2 A(k) (.) I, pieces judged by eigenvalues"},
          {"valid", c.valid},
          {"stabilising_set", c.stabilising_set()},
          {"candidate_gains", c.candidate_gains},
          {"boundaries", c.boundaries},
          {"singular_pencil", c.singular_pencil},
          {"pieces", pieces}};
}

io::json verdict_json(const KpVerdict& v) {
  return {{"diagonal", io::to_json(v.diagonal)},
          {"max_deviation", v.max_deviation},
          {"inside_guaranteed_box", v.inside_guaranteed_box},
          {"closed_loop_max_real_part", v.closed_loop_abscissa},
          {"nyquist_closed_loop_rhp_poles", v.nyquist_closed_loop_rhp},
          {"stable", v.stable},
          {"verdict", v.verdict}};
}

// Published numbers (docs: data/reference/README.md) against ours.
io::json compare_with_reference(const std::string& file, const MarginReport& r) {
  const io::json ref = io::read_json_file(file);
  io::json out = {{"file", file}};
  for (const SubsystemReport& s : r.subsystems) {
    if (!ref.contains(s.key)) continue;
    const io::json& q = ref[s.key];
    io::json c;
    const io::Where at{file, "/" + s.key};
    auto scalar = [&](const char* name, double ours) {
      if (!q.contains(name)) return;
      const double pub = io::number(q[name]["value"], at / name / "value");
      c[name] = {{"published", pub}, {"computed", ours}, {"relative_error", (ours - pub) / pub}};
    };
    auto matrix = [&](const char* name, const Eigen::MatrixXd& ours) {
      if (!q.contains(name)) return;
      const Eigen::MatrixXd pub = io::matrix(q[name]["value"], at / name / "value", ours.rows(), ours.cols());
      const double res = io::positive_number(q[name]["resolution"], at / name / "resolution");
      const double worst = (ours - pub).cwiseAbs().maxCoeff();
      c[name] = {{"published", io::to_json(pub)},
                 {"computed", io::to_json(ours)},
                 {"max_abs_error", worst},
                 {"max_error_in_printed_units", worst / res},
                 {"reproduces_printed_digits", worst <= 0.5 * res + 1e-12}};
    };
    scalar("gamma_star", s.hinf.gamma_star);
    matrix("F", s.hinf.F);
    matrix("G", s.G);
    scalar("g22_norm", s.margin.g22.value());
    scalar("admissible_delta", s.margin.admissible_delta);
    scalar("outer_loop_settling_time_s", s.outer.settling_time_s);
    scalar("inner_loop_settling_time_s", s.inner.settling_time_s);
    out[s.key] = c;
  }
  return out;
}

}  // namespace

MarginReport run_design(const DesignSpec& spec, const PlantModel& model,
                        const std::function<void(const std::string&)>& progress) {
  check_against_model(spec, model);
  auto say = [&](const std::string& m) {
    if (progress) progress(m);
  };
  MarginReport rep;
  rep.spec_file = spec.file;
  rep.model_file = model.file;
  rep.model_name = model.name;
  rep.workbench_commit = HFC_GIT_COMMIT;
  rep.servo_limit_rad = model.servo_limit_rad;
  for (const SubsystemSpec& s : spec.subsystems) {
    const PlantSubsystem& p = model.subsystem(s.key);
    SubsystemReport r;
    r.key = s.key;
    r.title = p.title;
    const HinfProblem problem{p.A, p.B, p.E, s.C12, s.D12};
    r.regularity = check_regular_problem(problem);
    if (!r.regularity.regular()) {
      std::string m = spec.file + ": /subsystems/" + s.key + ": the H-infinity problem is not regular:";
      for (const auto& v : r.regularity.violations) m += "\n  - " + v;
      throw DesignError(m);
    }
    say(s.key + ": gamma iteration");
    try {
      r.hinf = design_hinf_state_feedback(problem, s.gamma_search);
    } catch (const DesignError& e) {
      throw DesignError(spec.file + ": /subsystems/" + s.key + ": " + e.what());
    }
    {
      std::ostringstream m;
      m << s.key << ": gamma* in [" << r.hinf.gamma_low << ", " << r.hinf.gamma_high << "] after "
        << r.hinf.iterations << " bisections; gain at gamma = " << r.hinf.gamma;
      say(m.str());
    }
    const StateSpace tzw{p.A + p.B * r.hinf.F, p.E, s.C12 + s.D12 * r.hinf.F,
                         Eigen::MatrixXd::Zero(s.C12.rows(), p.E.cols())};
    r.inner_hurwitz = certify_hurwitz(tzw.A);
    if (!r.inner_hurwitz.agree())
      throw DesignError(spec.file + ": /subsystems/" + s.key + ": the inner loop A + B F is judged twice and the verdicts disagree, " +
                        r.inner_hurwitz.text());
    r.closed_loop_tzw = hinf_norm(tzw);
    r.G = feedforward_gain(p.A, p.B, p.C, r.hinf.F);

    say(s.key + ": characteristic loci and generalised Nyquist test");
    const StateSpace g_in = append_integrator(closed_inner_loop(p.A, p.B, p.C, r.hinf.F, r.G));
    r.k_range = stabilising_gain_range(g_in, s.k_max);
    require_verified(r.k_range, spec.file + ": /subsystems/" + s.key);
    say(s.key + ": ||G22|| tuning margin");
    try {
      r.margin = tuning_margin(g_in, s.k_p_nominal);
      r.proposed = assess_kp(g_in, r.margin, s.K_p);
      for (const auto& probe : s.K_p_probes) r.probes.push_back(assess_kp(g_in, r.margin, probe));
    } catch (const DesignError& e) {
      // The numbers for the next try, not only "not stable".
      std::ostringstream m;
      m << spec.file << ": /subsystems/" << s.key << "/outer_loop: " << e.what() << " [certified stabilising k set "
        << r.k_range.stabilising_set() << "; gamma* = " << r.hinf.gamma_star << ", gamma = " << r.hinf.gamma << "]";
      throw DesignError(m.str());
    }
    say(s.key + ": stability margins at the plant input and the outer-loop output");
    try {
      std::vector<std::string> in_names, out_names;
      for (const auto& u : p.inputs) in_names.push_back(u.name);
      for (const auto& y : p.outputs) out_names.push_back("integral of " + y.name);
      r.margins_input = loop_margins(plant_input_loop(p.A, p.B, p.C, r.hinf.F, r.G, s.K_p), in_names,
                                     "plant input (servo commands)", spec.disk_margin_skew);
      r.margins_output = loop_margins(outer_output_loop(g_in, s.K_p), out_names, "outer-loop output (position / heading)",
                                      spec.disk_margin_skew);
    } catch (const DesignError& e) {
      throw DesignError(spec.file + ": /subsystems/" + s.key + ": " + e.what() + " (k set " + r.k_range.stabilising_set() +
                        ", K_p verdict: " + r.proposed.verdict + ")");
    }
    for (const BreakPointMargins* b : {&r.margins_input, &r.margins_output})
      if (!b->certified())
        throw DesignError(spec.file + ": /subsystems/" + s.key + ": the gain margins at the " + b->where +
                          " from the frequency response and from the closed-loop eigenvalues disagree; refusing to report them");
    say(s.key + ": time responses");
    r.inner = inner_response(p, s, r.hinf.F, spec.simulation_step_s, spec.settling_band, model.servo_limit_rad);
    r.outer = outer_response(p, s, r.hinf.F, r.G, spec.simulation_step_s, spec.settling_band,
                             model.servo_limit_rad);
    r.min_damping_ratio = min_damping_ratio(closed_outer_loop(p.A, p.B, p.C, r.hinf.F, r.G, s.K_p).A);
    r.gates = judge_gates(spec.gates, r, s);
    rep.subsystems.push_back(std::move(r));
  }
  if (!spec.reference_file.empty()) rep.reference_comparison = compare_with_reference(spec.reference_file, rep);
  return rep;
}

bool SubsystemReport::gates_passed() const {
  return std::all_of(gates.begin(), gates.end(), [](const GateResult& g) { return g.passed; });
}

std::string SubsystemReport::guide() const {
  std::ostringstream o;
  o << std::setprecision(5) << key << ": gamma* = " << hinf.gamma_star << " (gamma = " << hinf.gamma << "), k set "
    << k_range.stabilising_set() << ", K_p = diag(";
  for (Eigen::Index i = 0; i < proposed.diagonal.size(); ++i) o << (i ? ", " : "") << proposed.diagonal[i];
  o << ")";
  for (const BreakPointMargins* b : {&margins_input, &margins_output}) {
    double gm = std::numeric_limits<double>::infinity(), pm = gm, disk = gm;
    for (const LoopMargins& l : b->loops) {
      gm = std::min({gm, l.gain_margin_up_db, -l.gain_margin_down_db});
      pm = std::min(pm, l.phase_margin_deg);
      disk = std::min(disk, l.disk_alpha);
    }
    o << "; at the " << b->where << ": GM " << db_text(gm) << ", PM " << pm << " deg, disk " << disk << " (multiloop "
      << b->multiloop.alpha << ")";
  }
  o << "; damping " << min_damping_ratio << ", overshoot " << 100 * outer.overshoot << " %";
  return o.str();
}

nlohmann::json to_json(const MarginReport& rep) {
  io::json j;
  j["schema"] = "hfc.margin_report/1";
  j["spec"] = rep.spec_file;
  j["model"] = {{"file", rep.model_file}, {"name", rep.model_name}};
  j["workbench_commit"] = rep.workbench_commit;
  j["servo_limit_rad"] = rep.servo_limit_rad;
  for (const SubsystemReport& s : rep.subsystems) {
    io::json k;
    k["title"] = s.title;
    k["regular_problem"] = {{"regular", s.regularity.regular()},
                            {"dtd_reciprocal_condition", s.regularity.dtd_rcond},
                            {"stabilisable", s.regularity.stabilisable},
                            {"no_imaginary_axis_zeros", s.regularity.no_imaginary_axis_zeros}};
    k["hinf"] = {{"gamma_star", s.hinf.gamma_star},
                 {"gamma_bracket", {s.hinf.gamma_low, s.hinf.gamma_high}},
                 {"bisections", s.hinf.iterations},
                 {"gamma", s.hinf.gamma},
                 {"F", io::to_json(s.hinf.F)},
                 {"P", io::to_json(s.hinf.P)},
                 {"riccati_relative_residual", s.hinf.relative_residual},
                 {"P_min_eigenvalue", s.hinf.min_eigenvalue_P},
                 {"closed_loop_poles", io::to_json(s.hinf.closed_loop_poles)},
                 {"closed_loop_max_real_part", s.hinf.spectral_abscissa},
                 {"closed_loop_hurwitz", {{"by_eigenvalues", s.inner_hurwitz.by_eigenvalues},
                                          {"by_lyapunov", s.inner_hurwitz.by_lyapunov},
                                          {"lyapunov_min_eigenvalue", s.inner_hurwitz.lyapunov_min_eigenvalue}}},
                 {"closed_loop_hinf_norm", s.closed_loop_tzw.value()},
                 {"closed_loop_hinf_norm_upper", s.closed_loop_tzw.upper},
                 {"closed_loop_hinf_peak_frequency_rad_s", s.closed_loop_tzw.peak_frequency},
                 {"norm_within_gamma", s.closed_loop_tzw.upper <= s.hinf.gamma}};
    k["G"] = io::to_json(s.G);
    io::json intervals = io::json::array();
    for (const GainInterval& g : s.k_range.intervals)
      intervals.push_back({{"low", g.low},
                           {"high", g.high},
                           {"representative_k", g.representative},
                           {"closed_loop_rhp_poles_nyquist", g.nyquist_closed_loop_rhp},
                           {"closed_loop_rhp_poles_loci", g.loci_closed_loop_rhp},
                           {"closed_loop_max_real_part", g.closed_loop_abscissa},
                           {"stable", g.stable},
                           {"consistent", g.consistent}});
    io::json crossings = io::json::array();
    for (const LociCrossing& x : s.k_range.crossings)
      crossings.push_back({{"k", x.k}, {"frequency_rad_s", x.w}, {"closed_loop_eigenvalue_at_jw", x.confirmed}});
    k["k_range"] = {{"k_max", s.k_range.k_max},
                    {"open_loop_rhp_poles", s.k_range.open_loop_rhp_poles},
                    {"open_loop_imaginary_axis_poles", s.k_range.open_loop_axis_poles},
                    {"critical_gains", s.k_range.critical_gains},
                    {"stabilising_set", s.k_range.stabilising_set()},
                    {"all_stable", s.k_range.all_stable()},
                    {"verified_by_eigenvalues", s.k_range.consistent()},
                    {"certified", s.k_range.verified()},
                    {"k_resolution", s.k_range.k_resolution},
                    {"below_resolution_by_certificate_only", s.k_range.below_resolution_set()},
                    {"certificate", certificate_json(s.k_range.certificate)},
                    {"crossings", crossings},
                    {"intervals", intervals}};
    io::json probes = io::json::array();
    for (const auto& v : s.probes) probes.push_back(verdict_json(v));
    k["tuning_margin"] = {{"k_p_nominal", s.margin.k_p},
                          {"g22_hinf_norm", s.margin.g22.value()},
                          {"g22_hinf_norm_upper", s.margin.g22.upper},
                          {"g22_peak_frequency_rad_s", s.margin.g22.peak_frequency},
                          {"admissible_delta", s.margin.admissible_delta},
                          {"K_p", verdict_json(s.proposed)},
                          {"K_p_probes", probes}};
    k["inner_loop_response"] = {{"settling_time_s", s.inner.settling_time_s},
                                {"gust_peak_output", s.inner.gust_peak_output},
                                {"gust_attenuation", s.inner.gust_attenuation},
                                {"open_loop_gust_peak", s.inner.open_loop_gust_peak < 0
                                                            ? io::json(nullptr)
                                                            : io::json(s.inner.open_loop_gust_peak)},
                                {"peak_servo_rad", s.inner.peak_servo_rad},
                                {"within_servo_limit", s.inner.within_servo_limit}};
    k["margins"] = {{"plant_input", margins_json(s.margins_input)}, {"outer_loop_output", margins_json(s.margins_output)}};
    k["min_closed_loop_damping_ratio"] = s.min_damping_ratio;
    io::json gates = io::json::array();
    for (const GateResult& g : s.gates)
      gates.push_back({{"gate", g.gate}, {"figure", g.figure}, {"value", g.value}, {"limit", g.limit}, {"passed", g.passed}});
    k["gates"] = gates;
    k["gates_passed"] = s.gates_passed();
    k["outer_loop_response"] = {{"settling_time_s", s.outer.settling_time_s},
                                {"overshoot", s.outer.overshoot},
                                {"final_output", io::to_json(s.outer.final_output)},
                                {"peak_servo_rad", s.outer.peak_servo_rad},
                                {"within_servo_limit", s.outer.within_servo_limit}};
    j["subsystems"][s.key] = k;
  }
  j["reference_comparison"] = rep.reference_comparison;
  return j;
}

std::string to_text(const MarginReport& rep) {
  std::ostringstream o;
  o << std::setprecision(5);
  auto yes = [](bool b) { return b ? "ok" : "FAIL"; };
  o << "hfc stability margin report\n  model: " << rep.model_name << " (" << rep.model_file << ")\n  spec:  "
    << rep.spec_file << "\n  servo limit: " << rep.servo_limit_rad << " rad\n";
  for (const SubsystemReport& s : rep.subsystems) {
    o << "\n== " << s.key << ": " << s.title << " ==\n";
    o << "  H-infinity inner loop: gamma* = " << s.hinf.gamma_star << "  (bracket [" << s.hinf.gamma_low << ", "
      << s.hinf.gamma_high << "], " << s.hinf.iterations << " bisections), gamma = " << s.hinf.gamma << "\n";
    o << "    Riccati relative residual " << s.hinf.relative_residual << ", lambda_min(P) = "
      << s.hinf.min_eigenvalue_P << "\n";
    o << "    closed loop max Re(pole) = " << s.hinf.spectral_abscissa << " [" << yes(s.inner_hurwitz.hurwitz())
      << "], ||T_hw||_inf = " << s.closed_loop_tzw.value() << " <= gamma [" << yes(s.closed_loop_tzw.upper <= s.hinf.gamma)
      << "]\n";
    o << "    F =\n" << s.hinf.F << "\n    G =\n" << s.G << "\n";
    if (s.k_range.k_resolution > 0)
      o << "  below k = " << s.k_range.k_resolution << " the contour cannot resolve the loop; the eigenvalue certificate alone says "
        << s.k_range.below_resolution_set() << " there\n";
    o << "  K = k I on G_in: stabilising for k in " << s.k_range.stabilising_set() << " (checked to k = "
      << s.k_range.k_max << "; " << s.k_range.open_loop_axis_poles << " open-loop poles on the axis, "
      << s.k_range.open_loop_rhp_poles << " in the RHP; certified by the closed-loop eigenvalue certificate "
      << s.k_range.certificate.stabilising_set() << ": " << yes(s.k_range.verified()) << ")\n";
    o << "  tuning margin at k_p = " << s.margin.k_p << ": ||G22||_inf = " << s.margin.g22.value() << " at "
      << s.margin.g22.peak_frequency << " rad/s, admissible ||Delta||_inf < " << s.margin.admissible_delta << "\n";
    o << "    proposed " << s.proposed.verdict << "\n";
    for (const auto& v : s.probes) o << "    probe    " << v.verdict << "\n";
    o << "  inner loop: settles in " << s.inner.settling_time_s << " s, gust attenuation "
      << s.inner.gust_attenuation;
    if (s.inner.open_loop_gust_peak >= 0)
      o << " (open loop peak " << s.inner.open_loop_gust_peak << ", closed " << s.inner.gust_peak_output << ")";
    o << ", peak servo " << s.inner.peak_servo_rad << " rad [" << yes(s.inner.within_servo_limit) << "]\n";
    o << "  outer loop: settles in " << s.outer.settling_time_s << " s, overshoot " << 100 * s.outer.overshoot
      << " %, peak servo " << s.outer.peak_servo_rad << " rad [" << yes(s.outer.within_servo_limit) << "]\n";
    for (const BreakPointMargins* b : {&s.margins_input, &s.margins_output}) {
      o << "  margins at the " << b->where << " (loop at a time; disk skew " << b->skew << "):\n";
      for (const LoopMargins& l : b->loops)
        o << "    " << std::left << std::setw(34) << l.channel << std::right << " GM " << db_text(l.gain_margin_up_db) << " / "
          << db_text(l.gain_margin_down_db) << ", PM " << l.phase_margin_deg << " deg at " << l.phase_crossover_frequency
          << " rad/s, delay " << l.delay_margin_s << " s, disk " << l.disk_alpha << " (+-" << l.disk_phase_margin_deg
          << " deg)\n";
      o << "    multiloop disk margin " << b->multiloop.alpha << " (full-complex lower bound " << b->multiloop.alpha_lower_bound
        << "), +-" << b->multiloop.phase_margin_deg << " deg\n";
    }
    o << "  export gates:";
    bool all = true;
    for (const GateResult& g : s.gates)
      if (!g.passed) {
        o << "\n    FAIL " << g.gate << " = " << g.limit << ": " << g.figure;
        all = false;
      }
    o << (all ? " all " + std::to_string(s.gates.size()) + " pass\n" : "\n");
    if (!rep.reference_comparison.is_null() && rep.reference_comparison.contains(s.key)) {
      o << "  against the thesis:\n";
      for (const auto& [name, c] : rep.reference_comparison[s.key].items()) {
        if (c.contains("relative_error"))
          o << "    " << std::left << std::setw(28) << name << " published " << c["published"].get<double>()
            << ", computed " << c["computed"].get<double>() << " (" << 100 * c["relative_error"].get<double>()
            << " %)\n";
        else
          o << "    " << std::left << std::setw(28) << name << " max |error| " << c["max_abs_error"].get<double>()
            << " = " << c["max_error_in_printed_units"].get<double>() << " printed units"
            << (c["reproduces_printed_digits"].get<bool>() ? " (every printed digit reproduced)" : "") << "\n";
      }
    }
  }
  return o.str();
}

}  // namespace hfc
