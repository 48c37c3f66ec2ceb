#include "design/html_report.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <set>
#include <sstream>

#include "analysis/loops.hpp"
#include "analysis/time_response.hpp"
#include "analysis/tuning_margin.hpp"
#include "design/campaign_report.hpp"
#include "design/html_page.hpp"
#include "design/json_io.hpp"
#include "plots/automaton_figures.hpp"
#include "plots/design_figures.hpp"
#include "plots/flight_figures.hpp"
#include "plots/formation_figures.hpp"
#include "synthesis/des/export.hpp"
#include "synthesis/des/formation_supervisors.hpp"

namespace hfc {

using html::escape;
using html::figure;
using html::page_begin;
using html::page_end;

namespace {

std::string num(double x, int p = 5) {
  std::ostringstream s;
  s << std::setprecision(p) << x;
  return s.str();
}

// Loop-at-a-time and multiloop margins at one break point, as a table.
std::string margins_html(const BreakPointMargins& b) {
  auto db = [](double v) { return std::isinf(v) ? std::string(v > 0 ? "&infin;" : "&minus;&infin;") : num(v, 4); };
  std::string h = "<h3>Margins at the " + escape(b.where) + "</h3>\n<p>One channel broken, the others closed; disk skew " + num(b.skew) +
                  ". Gain margins certified by the phase crossovers and by the closed-loop eigenvalues: " +
                  (b.certified() ? "<span class=\"pass\">yes</span>" : "<span class=\"fail\">NO</span>") + ".</p>\n"
                  "<table><tr><th>channel</th><th>GM up (dB)</th><th>GM down (dB)</th><th>PM (deg) at rad/s</th><th>delay margin (s)</th>"
                  "<th>disk margin &alpha;</th><th>disk gain range</th><th>disk PM (deg)</th></tr>";
  for (const LoopMargins& l : b.loops)
    h += "<tr><td>" + escape(l.channel) + "</td><td>" + db(l.gain_margin_up_db) + "</td><td>" + db(l.gain_margin_down_db) + "</td><td>" +
         num(l.phase_margin_deg, 4) + " at " + num(l.phase_crossover_frequency, 4) + "</td><td>" + num(l.delay_margin_s, 4) + "</td><td>" +
         num(l.disk_alpha, 4) + "</td><td>[" + num(l.disk_gain_low, 3) + ", " + (std::isinf(l.disk_gain_high) ? std::string("&infin;") : num(l.disk_gain_high, 3)) +
         "]</td><td>" + num(l.disk_phase_margin_deg, 4) + "</td></tr>";
  h += "<tr><td><b>multiloop</b> (all at once)</td><td colspan=\"4\">guaranteed lower bound (full complex &Delta;) " +
       num(b.multiloop.alpha_lower_bound, 4) + "</td><td>" + num(b.multiloop.alpha, 4) + "</td><td>[" + num(b.multiloop.gain_low, 3) + ", " +
       (std::isinf(b.multiloop.gain_high) ? std::string("&infin;") : num(b.multiloop.gain_high, 3)) + "]</td><td>" +
       num(b.multiloop.phase_margin_deg, 4) + "</td></tr></table>\n";
  return h;
}


std::string matrix_table(const Eigen::MatrixXd& m) {
  std::string o = "<table class=\"m\">";
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    o += "<tr>";
    for (Eigen::Index j = 0; j < m.cols(); ++j) o += "<td>" + num(m(i, j)) + "</td>";
    o += "</tr>";
  }
  return o + "</table>";
}

// One subsystem's loops as the figures need them, from a design or a gain-set file.
struct SubsystemLoops {
  std::string key;
  std::vector<std::string> input_names, output_names;  ///< inputs with units, "delta_col (rad)"
  StateSpace velocity;  ///< closed inner loop, reference to velocity
  double k_p = 0;       ///< the nominal k of K = k I
  HinfNorm g22;
  struct Response {
    const Trajectory* trace;
    std::string what, file_suffix;
    std::vector<std::string> output_names;  ///< with units: "V_zb (m/s)"
    std::string y_label;                    ///< the quantity and its units: "output (m/s, rad/s)"
  };
  std::vector<Response> responses;
};

struct FigureRef {
  std::string file, caption;       ///< file: the PNG's name (the report embeds its SVG sibling where written)
  std::vector<std::string> written;  ///< every format written
};

// The report's own figures: PNG (for other documents) and SVG (embedded, sharp at any zoom).
const plots::FigureFormats kReportFormats{true, true, false};

// Writes the figure meant for `png_file` in `formats`; returns the files written.
std::vector<std::string> save(const plots::FigureFormats& formats, const std::string& png_file, const std::vector<plots::Panel>& panels,
                              int rows, int cols, int width, int height) {
  return plots::save_figure(plots::figure_stem(png_file), panels, rows, cols, width, height, formats);
}

// The Chapter 2 figures of one subsystem (loci with -1/k, sigma(G22), Bode,
// the Nyquist contour's indentation, the time responses with the servo limit).
std::vector<FigureRef> subsystem_figures(const SubsystemLoops& s, double servo_limit, const std::string& dir,
                                         const plots::FigureFormats& formats) {
  std::filesystem::create_directories(dir);
  const StateSpace g_in = append_integrator(s.velocity);
  const auto loci = characteristic_loci(g_in);
  const auto n = static_cast<Eigen::Index>(g_in.outputs());
  const StateSpace g22 = deviation_loop_g22(g_in, s.k_p * Eigen::MatrixXd::Identity(n, n));
  const std::string base = dir + "/" + s.key;
  std::vector<FigureRef> out;
  out.push_back({base + "_loci.png", "characteristic loci of G_in (" + s.key + ") with the critical point -1/k, k = " + num(s.k_p),
                 save(formats, base + "_loci.png", {plots::loci_panel(loci, s.k_p, 2.0, "Characteristic loci of G_in (" + s.key + ")")}, 1, 1,
                      800, 700)});
  out.push_back({base + "_g22_sigma.png", "singular values of G22 (" + s.key + "), ||G22|| dashed",
                 save(formats, base + "_g22_sigma.png", {plots::singular_value_panel(g22, s.g22, 1e-3, 1e3, "sigma(G22(jw)), ||G22|| dashed")},
                      1, 1, 800, 500)});
  // One panel per G_in entry: outputs x inputs, whatever the subsystem's size.
  const int bode_rows = static_cast<int>(s.velocity.outputs()), bode_cols = static_cast<int>(s.velocity.inputs());
  out.push_back({base + "_bode.png", "Bode magnitude of every entry of G_in (" + s.key + ")",
                 save(formats, base + "_bode.png", plots::bode_panels(s.velocity, 1e-2, 1e3, "G_in"), bode_rows, bode_cols,
                      500 * bode_cols, 350 * bode_rows)});
  out.push_back({base + "_nyquist_contour.png",
                 "the generalised-Nyquist contour's indentation around the integrators, and the loci along it (" + s.key + ")",
                 save(formats, base + "_nyquist_contour.png", plots::contour_panels(loci, "G_in (" + s.key + ")"), 1, 2, 1200, 600)});
  for (const SubsystemLoops::Response& r : s.responses) {
    plots::Panel y, u;
    y.title = r.what + ": outputs";
    y.x.label = u.x.label = "time (s)";
    y.y.label = r.y_label;
    u.title = r.what + ": servo commands";
    u.y.label = "u (rad)";
    u.hlines = {-servo_limit, servo_limit};
    const auto ny = static_cast<Eigen::Index>(r.output_names.size());
    for (Eigen::Index i = 0; i < r.trace->y.rows(); ++i) {
      plots::Series line;
      line.x = r.trace->t;
      for (Eigen::Index k = 0; k < r.trace->y.cols(); ++k) line.y.push_back(r.trace->y(i, k));
      line.colour = plots::log_colour(static_cast<std::size_t>(i));
      line.thickness = 1;
      line.label = i < ny ? r.output_names[static_cast<std::size_t>(i)] : s.input_names.at(static_cast<std::size_t>(i - ny));
      (i < ny ? y : u).series.push_back(std::move(line));
    }
    const std::string file = base + "_" + r.file_suffix + ".png";
    out.push_back({file, r.what + " (" + s.key + "), servo limit dashed", save(formats, file, {y, u}, 2, 1, 900, 700)});
  }
  return out;
}

std::vector<std::string> names_of(const std::vector<Signal>& s) {
  std::vector<std::string> o;
  for (const auto& x : s) o.push_back(x.name);
  return o;
}



// Bode magnitude and phase of every loop-at-a-time loop at one break point,
// margins marked; the loops are rebuilt as loop_margins built them.
FigureRef margin_bode_figure(const StateSpace& L, const BreakPointMargins& b, const std::string& file, const std::string& key,
                             const plots::FigureFormats& formats) {
  std::vector<plots::Panel> panels;
  for (std::size_t i = 0; i < b.loops.size(); ++i)
    for (plots::Panel& p : plots::loop_bode_panels(loop_at_a_time(L, static_cast<Eigen::Index>(i)), b.loops[i], 1e-3, 1e3, b.loops[i].channel))
      panels.push_back(std::move(p));
  return {file, "Bode magnitude and phase, one channel broken at the " + b.where + " with the others closed, margins marked (" + key + ")",
          save(formats, file, panels, static_cast<int>(b.loops.size()), 2, 1200, 380 * static_cast<int>(b.loops.size()))};
}

std::vector<FigureRef> design_subsystem_figures(const SubsystemReport& r, const PlantModel& model, const std::string& dir,
                                                const plots::FigureFormats& formats) {
  const PlantSubsystem& p = model.subsystem(r.key);
  SubsystemLoops s{r.key, plots::signal_labels(p.inputs, false).series, names_of(p.outputs), closed_inner_loop(p.A, p.B, p.C, r.hinf.F, r.G), r.margin.k_p, r.margin.g22, {}};
  const plots::SignalLabels outputs = plots::signal_labels(p.outputs, false), positions = plots::signal_labels(p.outputs, true);
  // Section 2.4's time responses (Figs. 2.5, 2.11, 2.12, 2.16).
  s.responses = {{&r.inner.trace, "inner loop, initial deviation and gust", "inner_response", outputs.series, outputs.axis},
                 {&r.outer.trace, "outer loop, reference step", "outer_response", positions.series, positions.axis}};
  std::vector<FigureRef> out = subsystem_figures(s, model.servo_limit_rad, dir, formats);
  const Eigen::VectorXd K_p = r.proposed.diagonal;
  const StateSpace g_in = append_integrator(s.velocity);
  out.push_back(margin_bode_figure(plant_input_loop(p.A, p.B, p.C, r.hinf.F, r.G, K_p), r.margins_input,
                                   dir + "/" + r.key + "_bode_margins_input.png", r.key, formats));
  out.push_back(margin_bode_figure(outer_output_loop(g_in, K_p), r.margins_output, dir + "/" + r.key + "_bode_margins_output.png", r.key, formats));
  return out;
}

}  // namespace

std::vector<std::string> design_figure_files(const MarginReport& rep, const PlantModel& model, const std::string& dir,
                                             const plots::FigureFormats& formats) {
  std::vector<std::string> files;
  for (const SubsystemReport& r : rep.subsystems)
    for (const FigureRef& f : design_subsystem_figures(r, model, dir, formats))
      for (const std::string& file : f.written) files.push_back(file);
  return files;
}

namespace {

std::string checks_table(const std::vector<flight::ValidationItem>& checks) {
  std::string h = "<table><tr><th>check</th><th>figure</th><th>verdict</th></tr>\n";
  for (const auto& ch : checks)
    h += "<tr><td>" + escape(ch.check) + "</td><td>" + escape(ch.figure) + "</td><td class=\"" + (ch.passed ? "pass\">pass" : "fail\">FAIL") +
         "</td></tr>\n";
  return h + "</table>\n";
}

std::string vector_text(const Eigen::VectorXd& v) {
  std::string s;
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v(i));
  return s;
}

std::string poles_text(const Eigen::VectorXcd& poles) {
  std::string h;
  for (Eigen::Index i = 0; i < poles.size(); ++i)
    h += (i ? ", " : "") + num(poles(i).real(), 4) +
         (poles(i).imag() != 0 ? (poles(i).imag() > 0 ? " + " : " − ") + num(std::abs(poles(i).imag()), 4) + "j" : std::string());
  return h;
}

std::string figures_html(const std::vector<FigureRef>& figs, std::vector<std::string>& files) {
  std::string h;
  for (const FigureRef& f : figs) {
    h += figure(f.file, f.caption);
    files.insert(files.end(), f.written.begin(), f.written.end());
  }
  return h;
}

// The cells around R(2,1) (2-D) or R(2,1,k) at the horizon cone (3-D): the
// block one cell either side in every coordinate, as "i,j[,k]" for region_neighbourhood.
std::set<std::string> neighbourhood_cells(const flight::FormationGains& f) {
  std::set<std::string> cells;
  const auto conv = formation::parse_count_convention(f.convention);
  if (!f.spherical) {
    const formation::PolarPartition p(f.R_m, f.n_r, f.n_theta, conv);
    for (int i = 1; i <= std::min(3, p.rings()); ++i)
      for (int j : {p.sectors(), 1, 2}) cells.insert(std::to_string(i) + "," + std::to_string(j));
  } else {
    const formation::SphericalPartition p(f.R_m, f.n_r, f.n_theta, f.n_phi, conv);
    const int k0 = (p.cones() + 1) / 2;
    for (int i = 1; i <= std::min(3, p.rings()); ++i)
      for (int j : {p.sectors(), 1, 2})
        for (int k = std::max(1, k0 - 1); k <= std::min(p.cones(), k0 + 1); ++k)
          cells.insert(std::to_string(i) + "," + std::to_string(j) + "," + std::to_string(k));
  }
  return cells;
}

// Automata through Graphviz: the part of each around a few cells.
std::string automata_section(const std::vector<std::pair<std::string, const des::Automaton*>>& automata, const flight::FormationGains& f,
                             const std::string& dir, std::vector<std::string>& files) {
  const std::set<std::string> cells = neighbourhood_cells(f);
  std::string list;
  for (const auto& c : cells) list += (list.empty() ? "" : " ") + std::string("R(") + c + ")";
  std::string h = "<h3>Automata</h3><p>Each automaton restricted to the states whose regions lie in " + escape(list) +
                  " (a whole automaton of this partition has too many states to read); the DOT files beside the figures hold the same parts.</p>\n";
  if (!plots::graphviz_available())
    h += "<p class=\"fail\">Graphviz is not installed (Debian package graphviz), so the automata are written as DOT files only.</p>\n";
  for (const auto& [name, g] : automata) {
    const des::Automaton part = plots::region_neighbourhood(*g, cells);
    const std::string stem = dir + "/automaton_" + name;
    io::write_file_atomically(stem + ".dot", des::to_dot(part, name));
    files.push_back(stem + ".dot");
    const std::string caption = name + ": " + std::to_string(part.states()) + " of " + std::to_string(g->states()) + " states, " +
                                std::to_string(part.transitions()) + " of " + std::to_string(g->transitions()) +
                                " transitions (double outlines marked, dashed edges uncontrollable events)";
    if (!plots::graphviz_available()) {
      h += "<p>" + escape(caption) + ": <code>" + escape(stem) + ".dot</code></p>\n";
      continue;
    }
    for (const char* format : {".png", ".svg"})
      if (const std::string why = plots::render_dot(des::to_dot(part, name), stem + format); !why.empty())
        throw DesignError(stem + format + ": Graphviz failed: " + why);
    h += figures_html({{stem + ".png", caption, {stem + ".png", stem + ".svg"}}}, files);
  }
  return h;
}

// Partition, fields and the per-label table of a formation vertex table.
std::string formation_section(const flight::FormationGains& f, const std::string& dir, std::vector<std::string>& files) {
  std::string h = "<p>" + std::string(f.spherical ? "Spherical" : "Polar") + " partition R_m = " + num(f.R_m) + " m, n_r = " + std::to_string(f.n_r) +
                  ", n_theta = " + std::to_string(f.n_theta) + (f.spherical ? ", n_phi = " + std::to_string(f.n_phi) : std::string()) +
                  " (counted as " + escape(f.convention) + "); " + escape(f.bound_kind) + " bound |u| &le; " + num(f.v_max_m_s) + " m/s.</p>\n";
  h += "<table><tr><th>label</th><th>cells with a validated entry</th><th>smallest margin</th></tr>";
  for (std::size_t l = 0; l < f.labels.size(); ++l) {
    int n = 0;
    double m = INFINITY;
    for (int c = 0; c < f.cells; ++c)
      if (const int e = f.entry_of[static_cast<std::size_t>(c) * f.labels.size() + l]; e >= 0) ++n, m = std::min(m, f.margin[static_cast<std::size_t>(e)]);
    h += "<tr><td>" + escape(f.labels[l]) + "</td><td>" + std::to_string(n) + " of " + std::to_string(f.cells) + "</td><td>" +
         (n ? num(m, 4) : std::string("—")) + "</td></tr>";
  }
  h += "</table>\n";
  std::vector<FigureRef> figs;
  for (const plots::FigureFile& ff : plots::formation_figures(f, dir, kReportFormats))
    if (std::filesystem::path(ff.path).extension() == ".png") figs.push_back({ff.path, ff.what, {ff.path, plots::figure_stem(ff.path) + ".svg"}});
  return h + figures_html(figs, files);
}

// Position hold (docs/gain-set.md): its axes and bands, and the steady wind it
// rejects without dragging its reference; nothing without hold.
std::string position_hold_section(const GainSetCandidate& c) {
  const flight::CoordinationParameters& p = c.coordination;
  if (!p.hold_axes) return "";
  std::string h = "<h2>Position hold</h2>\n<p>Axes " + escape(flight::hold_axes_text(p.hold_axes)) + ", band " + num(p.hold_band_m) + " m";
  if (p.emergency_hold_band_m > 0) h += ", Emergency band " + num(p.emergency_hold_band_m) + " m";
  h += " (the export's check of its loops is in the summary above).</p>\n";
  try {
    const analysis::HoldWindAuthority a = position_hold_wind_authority(c);
    if (!a.held_horizontal) return h + "<p>No horizontal hold: no wind figure.</p>\n";
    h += "<p>Steady horizontal wind rejected without dragging the reference, in every heading and direction (settled, linear model; a "
         "wind's onset, turbulence and the GPS error's drift are not in it): <b>" +
         (std::isfinite(a.steady_wind_m_s) ? num(a.steady_wind_m_s, 3) + " m/s" : std::string("any (no wind reaches the held outputs)")) +
         "</b>, at the Vel command's " + num(a.command_speed_m_s) + " m/s (settled error " + num(a.command_gain, 3) + " s per m/s of command and " +
         num(a.wind_gain, 3) + " s per m/s of wind, against the band).</p>\n";
  } catch (const DesignError& e) {
    h += "<p class=\"fail\">The steady wind figure could not be computed: " + escape(e.what()) + "</p>\n";
  }
  return h;
}

}  // namespace

ReportFiles write_html_report(const GainSetSpec& spec, const GainSetCandidate& c, const std::vector<flight::ValidationItem>& checks,
                              const std::string& dir) {
  std::filesystem::create_directories(dir);
  ReportFiles out;
  const bool all = std::all_of(checks.begin(), checks.end(), [](const auto& ch) { return ch.passed; });
  std::string h = page_begin("hfc stability-margin report");
  h += "<h1>Stability-margin report</h1>\n<p>Gain-set spec <code>" + escape(spec.file) + "</code>; design spec <code>" +
       escape(c.design_spec.file) + "</code>; model <code>" + escape(c.model.name) + "</code>; workbench " +
       escape(c.design.workbench_commit) + ".</p>\n";
  h += std::string("<h2>Summary: ") + (all ? "<span class=\"pass\">every check passes</span>" : "<span class=\"fail\">checks fail</span>") +
       "</h2>\n" + checks_table(checks);
  for (std::size_t k = 0; k < c.design.subsystems.size(); ++k) {
    const SubsystemReport& r = c.design.subsystems[k];
    h += "<h2>" + escape(r.title.empty() ? r.key : r.title) + "</h2>\n";
    h += "<p>gamma* = " + num(r.hinf.gamma_star, 6) + ", design gamma = " + num(r.hinf.gamma, 6) + ", ||T_hw||&infin; = " +
         num(r.closed_loop_tzw.value(), 6) + " (must not exceed gamma), Riccati residual " + num(r.hinf.relative_residual, 3) + ".</p>\n";
    h += "<h3>Gains</h3><p>F (u = F x):</p>" + matrix_table(r.hinf.F) + "<p>G (feedforward):</p>" + matrix_table(r.G) + "<p>K_p = diag(" +
         vector_text(c.subsystems[k].K_p) + ")</p>\n";
    h += "<h3>Closed-loop poles of A + B F</h3><p>" + poles_text(r.hinf.closed_loop_poles) + " (largest real part " +
         num(r.hinf.spectral_abscissa, 4) + ")</p>\n";
    h += "<h3>Loci, norms and margins</h3><p>Stabilising k for K = k I (generalised Nyquist): " + escape(r.k_range.stabilising_set()) +
         ". At k_p = " + num(r.margin.k_p) + ": ||G22||&infin; = " + num(r.margin.g22.value(), 6) + " at " +
         num(r.margin.g22.peak_frequency, 4) + " rad/s, so every diagonal K_p with ||K_p − k_p I||&infin; &lt; " +
         num(r.margin.admissible_delta, 5) + " is guaranteed stable.</p>\n<table><tr><th>K_p</th><th>verdict</th></tr>";
    h += "<tr><td>proposed</td><td>" + escape(r.proposed.verdict) + "</td></tr>";
    for (const auto& pr : r.probes) h += "<tr><td>probe</td><td>" + escape(pr.verdict) + "</td></tr>";
    h += "</table>\n" + margins_html(r.margins_input) + margins_html(r.margins_output);
    h += "<h3>Time responses and servo checks (Section 2.4)</h3><table><tr><th>response</th><th>settling (s)</th><th>peak servo (rad)</th><th>within " +
         num(c.model.servo_limit_rad) + " rad</th></tr>";
    h += "<tr><td>inner loop, initial deviation and gust</td><td>" + num(r.inner.settling_time_s, 4) + "</td><td>" + num(r.inner.peak_servo_rad, 4) +
         "</td><td class=\"" + (r.inner.within_servo_limit ? "pass\">yes" : "fail\">NO") + "</td></tr>";
    h += "<tr><td>outer loop, reference step</td><td>" + num(r.outer.settling_time_s, 4) + "</td><td>" + num(r.outer.peak_servo_rad, 4) +
         "</td><td class=\"" + (r.outer.within_servo_limit ? "pass\">yes" : "fail\">NO") + "</td></tr></table>\n";
    h += figures_html(design_subsystem_figures(r, c.model, dir, kReportFormats), out.figures);
  }
  h += position_hold_section(c);
  if (c.formation_spec) {
    h += "<h2>Formation and supervisor</h2>\n<p>tau_d = " + num(spec.tau_d_s) + " s, Delta t = " + num(spec.smoothing_s) + " s.</p>\n";
    if (c.formation) {
      const flight::FormationGains f = formation_gains(c);
      h += formation_section(f, dir, out.figures);
      if (c.supervisor_error.empty()) {
        h += "<p>Closed loop G || S_F || S_C: " + std::to_string(c.closed_loop.states()) + " states, " +
             std::to_string(c.closed_loop.transitions()) + " transitions; plant " + std::to_string(c.plant.states()) +
             " states (the summary above gives its controllability and nonblocking verdicts).</p>\n";
        const des::Automaton s_f = des::reach_keep_supervisor(c.cells), s_c = des::collision_supervisor(c.cells);
        h += automata_section({{"plant_G", &c.plant}, {"S_F", &s_f}, {"S_C", &s_c}, {"closed_loop", &c.closed_loop}}, f, dir, out.figures);
      } else {
        h += "<p class=\"fail\">The DES model could not be built: " + escape(c.supervisor_error) + "</p>\n";
      }
    } else {
      h += "<p class=\"fail\">The formation design failed: " + escape(c.formation_error) + "</p>\n";
    }
  }
  out.html = dir + "/report.html";
  io::write_file_atomically(out.html, h + page_end());
  return out;
}

namespace {

// The closed loop G || S_F || S_C of a gain-set file as an automaton (for its figure).
des::Automaton automaton_of(const flight::SupervisorTable& t) {
  des::Automaton g;
  for (int e = 0; e < t.events(); ++e) g.add_event(t.event_names[e], t.event_kind[e] == flight::SupervisorTable::EventKind::Command);
  std::vector<bool> initial(static_cast<std::size_t>(t.states()));
  for (int x : t.initial_by_cell)
    if (x >= 0) initial[static_cast<std::size_t>(x)] = true;
  for (int x = 0; x < t.states(); ++x) g.add_state(t.state_names[x], initial[static_cast<std::size_t>(x)], t.marked[x] != 0);
  for (int x = 0; x < t.states(); ++x)
    for (int k = t.offset[x]; k < t.offset[x + 1]; ++k) g.add_transition(x, t.edge_event[k], t.edge_next[k]);
  return g;
}

bool same_gains(const flight::SubsystemGains& a, const flight::SubsystemGains& b) {
  return a.key == b.key && a.A == b.A && a.B == b.B && a.C == b.C && a.F == b.F && a.G == b.G && a.K_p == b.K_p;
}

// What the file's gains give, recomputed: poles, k range, ||G22|| at the centre
// of K_p, the K_p verdict, a unit reference step of the outer loop, figures.
std::string file_subsystem_section(const flight::SubsystemGains& g, double servo_limit, const std::string& id, const std::string& dir,
                                   std::vector<std::string>& files) {
  std::string h = "<h3>" + escape(id) + ": " + escape(g.key) + "</h3>\n";
  h += "<p>gamma* = " + num(g.gamma_star, 6) + ", design gamma = " + num(g.gamma, 6) + (g.kp_override ? "; K_p accepted by override" : "") +
       ".</p><p>F (u = F x):</p>" + matrix_table(g.F) + "<p>G (feedforward):</p>" + matrix_table(g.G) + "<p>K_p = diag(" + vector_text(g.K_p) + ")</p>\n";
  const Eigen::VectorXcd poles = (g.A + g.B * g.F).eigenvalues();
  h += "<p>Poles of A + B F: " + poles_text(poles) + " (largest real part " + num(poles.real().maxCoeff(), 4) + ")</p>\n";
  const StateSpace velocity = closed_inner_loop(g.A, g.B, g.C, g.F, g.G);
  const StateSpace g_in = append_integrator(velocity);
  constexpr double kMax = 1000;
  const NyquistGainRange range = stabilising_gain_range(g_in, kMax);
  require_verified(range, id + ": " + g.key);
  // The box is centred where it needs the smallest radius to hold K_p.
  const double k_c = 0.5 * (g.K_p.maxCoeff() + g.K_p.minCoeff());
  const TuningMargin tm = tuning_margin(g_in, k_c);
  const KpVerdict v = assess_kp(g_in, tm, g.K_p);
  h += "<p>Stabilising k for K = k I (generalised Nyquist, k &le; " + num(kMax) + "): " + escape(range.stabilising_set()) +
       ". Centre of K_p k_c = " + num(k_c) + ": ||G22||&infin; = " + num(tm.g22.value(), 6) + " at " + num(tm.g22.peak_frequency, 4) +
       " rad/s, admissible ||Delta||&infin; &lt; " + num(tm.admissible_delta, 5) + ". K_p: <span class=\"" +
       (v.inside_guaranteed_box ? "pass" : (v.stable ? "" : "fail")) + "\">" + escape(v.verdict) + "</span></p>\n";
  const StateSpace outer = closed_outer_loop(g.A, g.B, g.C, g.F, g.G, g.K_p);
  const Trajectory step = simulate(outer, Eigen::VectorXd::Zero(outer.states()), [&](double) { return Eigen::VectorXd::Ones(g.C.rows()).eval(); },
                                   0.01, 20.0);
  const double peak = step.y.bottomRows(g.B.cols()).cwiseAbs().maxCoeff();
  h += "<p>Outer loop, unit reference step in every channel: peak servo " + num(peak, 4) + " rad per unit (so steps up to " +
       num(servo_limit / peak, 4) + " units stay within the " + num(servo_limit) + " rad limit).</p>\n";
  const plots::SignalLabels positions = plots::signal_labels(g.outputs, true);
  SubsystemLoops s{id + "_" + g.key, plots::signal_labels(g.inputs, false).series, names_of(g.outputs), velocity, k_c, tm.g22,
                   {{&step, "outer loop, unit reference step", "outer_response", positions.series, positions.axis}}};
  return h + figures_html(subsystem_figures(s, servo_limit, dir, kReportFormats), files);
}

}  // namespace

ReportFiles write_gain_set_file_report(const std::string& gain_set_file, const std::string& dir, const std::string& campaign_dir) {
  const flight::GainSetLoad load = flight::load_gain_set(gain_set_file);
  if (!load) throw DesignError(load.error + " (the report describes only gain sets the flight loader accepts)");
  const flight::GainSet& set = *load;
  const std::string campaign = campaign_dir.empty() ? std::string() : campaign::campaign_section_html(campaign_dir, set);  // refused before anything is written
  std::filesystem::create_directories(dir);
  ReportFiles out;
  std::string h = page_begin("hfc gain-set report");
  h += "<h1>Gain-set report</h1>\n<p>File <code>" + escape(gain_set_file) + "</code>, digest <code>" + escape(set.digest) + "</code>, created " +
       escape(set.created_utc) + " by workbench " + escape(set.workbench_commit) +
       ". <span class=\"pass\">ACCEPTED</span> by the flight loader (digests, dimensions and its own re-checks).</p>\n";
  // Provenance: one row per source file (canonical JSON in the set).
  h += "<table><tr><th>source</th><th>file</th><th>SHA-256</th></tr>";
  const io::json prov = io::json::parse(set.provenance, nullptr, false);
  if (prov.is_object())
    for (const auto& [what, v] : prov.items())
      if (v.is_object())
        h += "<tr><td>" + escape(what) + "</td><td><code>" + escape(v.value("file", std::string())) + "</code>" +
             (v.contains("name") ? " (" + escape(v.value("name", std::string())) + ")" : std::string()) + "</td><td><code>" +
             escape(v.value("sha256", std::string())) + "</code></td></tr>";
  h += "</table>\n";
  const bool all = std::all_of(set.validation.begin(), set.validation.end(), [](const auto& ch) { return ch.passed; });
  h += std::string("<h2>Summary: the export checks embedded in the file ") +
       (all ? "<span class=\"pass\">all pass</span>" : "<span class=\"fail\">do not all pass</span>") + "</h2>\n" + checks_table(set.validation);
  h += "<h2>Inner and outer loops, recomputed from the file's model and gains</h2>\n";
  std::vector<const flight::VehicleGains*> analysed;
  for (const flight::VehicleGains& v : set.vehicles) {
    h += "<h3>Vehicle " + escape(v.id) + " (" + escape(v.role) + ")</h3>\n";
    const auto same = std::find_if(analysed.begin(), analysed.end(), [&](const flight::VehicleGains* a) {
      return a->subsystems.size() == v.subsystems.size() &&
             std::equal(v.subsystems.begin(), v.subsystems.end(), a->subsystems.begin(), same_gains) && a->servo_limit_rad == v.servo_limit_rad;
    });
    if (same != analysed.end()) {
      h += "<p>The same model, gains and servo limit as vehicle " + escape((*same)->id) + ".</p>\n";
      continue;
    }
    analysed.push_back(&v);
    for (const flight::SubsystemGains& g : v.subsystems) h += file_subsystem_section(g, v.servo_limit_rad, v.id, dir, out.figures);
  }
  for (const flight::VehicleGains& v : set.vehicles) {
    if (!v.formation) continue;
    const flight::FormationGains& f = *v.formation;
    h += "<h2>Formation and supervisor of " + escape(v.id) + "</h2>\n<p>tau_d = " + num(f.tau_d_s) + " s, Delta t = " + num(f.smoothing_s) +
         " s; desired offset (" + num(f.desired_offset_m.x()) + ", " + num(f.desired_offset_m.y()) + ", " + num(f.desired_offset_m.z()) + ") m from " +
         (f.reference == flight::kLeaderReference ? std::string("the leader") : "its reference " + escape(f.reference) + " (a chain)") + ".</p>\n";
    h += formation_section(f, dir + "/" + v.id, out.figures);
    const des::Automaton closed = automaton_of(f.supervisor);
    h += "<p>Supervisor G || S_F || S_C: " + std::to_string(closed.states()) + " states, " + std::to_string(closed.transitions()) +
         " transitions.</p>\n";
    h += automata_section({{"closed_loop", &closed}}, f, dir + "/" + v.id, out.figures);
  }
  out.html = dir + "/report.html";
  io::write_file_atomically(out.html, h + campaign + page_end());
  return out;
}

}  // namespace hfc
