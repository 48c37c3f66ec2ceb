#include "design/html_report.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "analysis/loops.hpp"
#include "design/json_io.hpp"
#include "flight/packed_array.hpp"
#include "plots/design_figures.hpp"
#include "plots/flight_figures.hpp"

namespace hfc {

namespace {

std::string escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

std::string num(double x, int p = 5) {
  std::ostringstream s;
  s << std::setprecision(p) << x;
  return s.str();
}

std::string base64_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string d((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return flight::base64(d.data(), d.size());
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

std::string figure(const std::string& path, const std::string& caption) {
  return "<figure><img alt=\"" + escape(caption) + "\" src=\"data:image/png;base64," + base64_file(path) + "\"><figcaption>" +
         escape(caption) + "</figcaption></figure>\n";
}

}  // namespace

std::vector<std::string> design_figure_files(const MarginReport& rep, const PlantModel& model, const std::string& dir) {
  std::filesystem::create_directories(dir);
  std::vector<std::string> files;
  for (const SubsystemReport& r : rep.subsystems) {
    const PlantSubsystem& p = model.subsystem(r.key);
    const StateSpace velocity = closed_inner_loop(p.A, p.B, p.C, r.hinf.F, r.G);
    const StateSpace g_in = append_integrator(velocity);
    const auto loci = characteristic_loci(g_in);
    const auto n = static_cast<Eigen::Index>(g_in.outputs());
    const StateSpace g22 = deviation_loop_g22(g_in, r.margin.k_p * Eigen::MatrixXd::Identity(n, n));
    const std::string base = dir + "/" + r.key;
    plots::save_png(base + "_loci.png", {plots::loci_panel(loci, r.margin.k_p, 2.0, "Characteristic loci of G_in (" + r.key + ")")}, 1, 1, 800, 700);
    plots::save_png(base + "_g22_sigma.png", {plots::singular_value_panel(g22, r.margin.g22, 1e-3, 1e3, "sigma(G22(jw)), ||G22|| dashed")}, 1, 1, 800, 500);
    plots::save_png(base + "_bode.png", plots::bode_panels(velocity, 1e-2, 1e3, "G_in"), 2, 2, 1000, 700);
    plots::save_png(base + "_nyquist_contour.png", plots::contour_panels(loci, "G_in (" + r.key + ")"), 1, 2, 1200, 600);
    files.insert(files.end(), {base + "_loci.png", base + "_g22_sigma.png", base + "_bode.png", base + "_nyquist_contour.png"});
    // Section 2.4's time responses (Figs. 2.5, 2.11, 2.12, 2.16) with the servo limit.
    auto response = [&](const Trajectory& tr, const std::string& what, const std::vector<Signal>& outputs, const std::string& file) {
      plots::Panel y, u;
      y.title = what + ": outputs";
      y.x.label = u.x.label = "time (s)";
      y.y.label = "output";
      u.title = what + ": servo commands";
      u.y.label = "u (rad)";
      u.hlines = {-model.servo_limit_rad, model.servo_limit_rad};
      const auto ny = static_cast<Eigen::Index>(outputs.size());
      for (Eigen::Index i = 0; i < tr.y.rows(); ++i) {
        plots::Series s;
        s.x = tr.t;
        for (Eigen::Index k = 0; k < tr.y.cols(); ++k) s.y.push_back(tr.y(i, k));
        s.colour = plots::log_colour(static_cast<std::size_t>(i));
        s.thickness = 1;
        if (i < ny) s.label = outputs[static_cast<std::size_t>(i)].name;
        else s.label = p.inputs[static_cast<std::size_t>(i - ny)].name;
        (i < ny ? y : u).series.push_back(std::move(s));
      }
      plots::save_png(file, {y, u}, 2, 1, 900, 700);
      files.push_back(file);
    };
    response(r.inner.trace, "inner loop, initial deviation and gust", p.outputs, base + "_inner_response.png");
    std::vector<Signal> positions;
    for (const Signal& s : p.outputs) positions.push_back({"integral of " + s.name, ""});
    response(r.outer.trace, "outer loop, reference step", positions, base + "_outer_response.png");
  }
  return files;
}

ReportFiles write_html_report(const GainSetSpec& spec, const GainSetCandidate& c, const std::vector<flight::ValidationItem>& checks,
                              const std::string& dir) {
  ReportFiles out;
  out.figures = design_figure_files(c.design, c.model, dir);
  const bool all = std::all_of(checks.begin(), checks.end(), [](const auto& ch) { return ch.passed; });
  std::string h = R"(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>hfc stability-margin report</title>
<style>
body{font-family:sans-serif;max-width:1100px;margin:auto;padding:1em;color:#222}
table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:.2em .5em;text-align:left}
table.m td{text-align:right;font-family:monospace}
.pass{color:#176117}.fail{color:#a11;font-weight:bold}
figure{display:inline-block;margin:.5em}figure img{max-width:520px}
</style>
<script>window.hfcErrors=[];window.addEventListener('error',function(e){window.hfcErrors.push(String(e.message||e))});</script>
</head><body>
)";
  h += "<h1>Stability-margin report</h1>\n<p>Gain-set spec <code>" + escape(spec.file) + "</code>; design spec <code>" +
       escape(c.design_spec.file) + "</code>; model <code>" + escape(c.model.name) + "</code>; workbench " +
       escape(c.design.workbench_commit) + ".</p>\n";
  h += std::string("<h2>Summary: ") + (all ? "<span class=\"pass\">every check passes</span>" : "<span class=\"fail\">checks fail</span>") +
       "</h2>\n<table><tr><th>check</th><th>figure</th><th>verdict</th></tr>\n";
  for (const auto& ch : checks)
    h += "<tr><td>" + escape(ch.check) + "</td><td>" + escape(ch.figure) + "</td><td class=\"" + (ch.passed ? "pass\">pass" : "fail\">FAIL") +
         "</td></tr>\n";
  h += "</table>\n";
  for (std::size_t k = 0; k < c.design.subsystems.size(); ++k) {
    const SubsystemReport& r = c.design.subsystems[k];
    h += "<h2>" + escape(r.title.empty() ? r.key : r.title) + "</h2>\n";
    h += "<p>gamma* = " + num(r.hinf.gamma_star, 6) + ", design gamma = " + num(r.hinf.gamma, 6) + ", ||T_hw||&infin; = " +
         num(r.closed_loop_tzw.value(), 6) + " (must not exceed gamma), Riccati residual " + num(r.hinf.relative_residual, 3) + ".</p>\n";
    h += "<h3>Gains</h3><p>F (u = F x):</p>" + matrix_table(r.hinf.F) + "<p>G (feedforward):</p>" + matrix_table(r.G) +
         "<p>K_p = diag(" + [&] {
           std::string s;
           for (Eigen::Index i = 0; i < c.subsystems[k].K_p.size(); ++i) s += (i ? ", " : "") + num(c.subsystems[k].K_p(i));
           return s;
         }() + ")</p>\n";
    h += "<h3>Closed-loop poles of A + B F</h3><p>";
    for (Eigen::Index i = 0; i < r.hinf.closed_loop_poles.size(); ++i)
      h += (i ? ", " : "") + num(r.hinf.closed_loop_poles(i).real(), 4) +
           (r.hinf.closed_loop_poles(i).imag() != 0 ? (r.hinf.closed_loop_poles(i).imag() > 0 ? " + " : " − ") +
                                                          num(std::abs(r.hinf.closed_loop_poles(i).imag()), 4) + "j"
                                                    : std::string());
    h += " (largest real part " + num(r.hinf.spectral_abscissa, 4) + ")</p>\n";
    h += "<h3>Loci, norms and margins</h3><p>Stabilising k for K = k I (generalised Nyquist): " + escape(r.k_range.stabilising_set()) +
         ". At k_p = " + num(r.margin.k_p) + ": ||G22||&infin; = " + num(r.margin.g22.value(), 6) + " at " +
         num(r.margin.g22.peak_frequency, 4) + " rad/s, so every diagonal K_p with ||K_p − k_p I||&infin; &lt; " +
         num(r.margin.admissible_delta, 5) + " is guaranteed stable.</p>\n<table><tr><th>K_p</th><th>verdict</th></tr>";
    h += "<tr><td>proposed</td><td>" + escape(r.proposed.verdict) + "</td></tr>";
    for (const auto& pr : r.probes) h += "<tr><td>probe</td><td>" + escape(pr.verdict) + "</td></tr>";
    h += "</table>\n<h3>Time responses and servo checks (Section 2.4)</h3><table><tr><th>response</th><th>settling (s)</th><th>peak servo (rad)</th><th>within " +
         num(c.model.servo_limit_rad) + " rad</th></tr>";
    h += "<tr><td>inner loop, initial deviation and gust</td><td>" + num(r.inner.settling_time_s, 4) + "</td><td>" + num(r.inner.peak_servo_rad, 4) +
         "</td><td class=\"" + (r.inner.within_servo_limit ? "pass\">yes" : "fail\">NO") + "</td></tr>";
    h += "<tr><td>outer loop, reference step</td><td>" + num(r.outer.settling_time_s, 4) + "</td><td>" + num(r.outer.peak_servo_rad, 4) +
         "</td><td class=\"" + (r.outer.within_servo_limit ? "pass\">yes" : "fail\">NO") + "</td></tr></table>\n";
    const std::string base = dir + "/" + r.key;
    h += figure(base + "_loci.png", "characteristic loci of G_in (" + r.key + ") with the critical point -1/k");
    h += figure(base + "_g22_sigma.png", "singular values of G22 (" + r.key + "), ||G22|| dashed");
    h += figure(base + "_bode.png", "Bode magnitude of every entry of G_in (" + r.key + ")");
    h += figure(base + "_nyquist_contour.png", "the generalised-Nyquist contour's indentation around the integrators, and the loci along it (" + r.key + ")");
    h += figure(base + "_inner_response.png", "inner loop (" + r.key + "): initial deviation and gust, servo limit dashed");
    h += figure(base + "_outer_response.png", "outer loop (" + r.key + "): reference step, servo limit dashed");
  }
  if (c.formation_spec) {
    h += "<h2>Formation and supervisor</h2>\n";
    const FormationSpec& f = *c.formation_spec;
    h += "<p>" + std::string(f.spherical ? "Spherical" : "Polar") + " partition R_m = " + num(f.R_m) + " m, n_r = " + std::to_string(f.n_r) +
         ", n_theta = " + std::to_string(f.n_theta) + (f.spherical ? ", n_phi = " + std::to_string(f.n_phi) : std::string()) +
         "; |u| &le; " + num(f.bound.v_max) + " m/s; tau_d = " + num(spec.tau_d_s) + " s, Delta t = " + num(spec.smoothing_s) + " s.</p>\n";
    if (c.formation && c.formation->table) {
      // The partition, and for one cell every label's vertex vectors and multi-affine field (Figs. 4.5-4.9).
      const formation::VertexTable& t = *c.formation->table;
      const formation::PolarPartition& p = t.partition;
      const formation::CellIndex cell{std::min(2, p.rings()), 1};
      std::vector<plots::Panel> panels;
      plots::Panel whole;
      whole.title = "polar partition, R_m = " + num(p.horizon_radius()) + " m";
      whole.x.label = whole.y.label = "(m)";
      whole.equal_aspect = true;
      for (int i = 2; i <= p.rings() + 1; ++i) {
        plots::Series ring;
        for (int k = 0; k <= 120; ++k) ring.x.push_back(p.r(i) * std::cos(2 * M_PI * k / 120)), ring.y.push_back(p.r(i) * std::sin(2 * M_PI * k / 120));
        ring.colour = cv::Scalar(150, 150, 150);
        ring.thickness = 1;
        whole.series.push_back(std::move(ring));
      }
      for (int j = 1; j <= p.sectors(); ++j) {
        plots::Series ray;
        ray.x = {0, p.horizon_radius() * std::cos(p.theta(j))};
        ray.y = {0, p.horizon_radius() * std::sin(p.theta(j))};
        ray.colour = cv::Scalar(150, 150, 150);
        ray.thickness = 1;
        whole.series.push_back(std::move(ray));
      }
      panels.push_back(std::move(whole));
      for (formation::ControlLabel l : formation::kAllLabels) {
        if (!formation::label_allowed(p, cell, l)) continue;
        const formation::CellLabelEntry& e = t.at(cell, l);
        plots::Panel q;
        q.title = "R(" + std::to_string(cell.ring) + "," + std::to_string(cell.sector) + ") " + formation::to_string(l) +
                  (e.feasible ? ", margin " + num(e.margin, 3) : ", infeasible");
        q.x.label = q.y.label = "(m)";
        q.equal_aspect = true;
        plots::Series outline;
        for (const auto& [lr, lt] : {std::pair{0.0, 0.0}, {1.0, 0.0}, {1.0, 0.5}, {1.0, 1.0}, {0.0, 1.0}, {0.0, 0.5}, {0.0, 0.0}}) {
          const double r = p.r(cell.ring) + lr * p.ring_width(), th = p.theta(cell.sector) + lt * p.sector_width();
          outline.x.push_back(r * std::cos(th));
          outline.y.push_back(r * std::sin(th));
        }
        outline.colour = cv::Scalar(0, 0, 0);
        outline.thickness = 1;
        q.series.push_back(std::move(outline));
        if (e.feasible) {
          const double scale = 0.15 * p.ring_width() / t.bound.v_max;  // arrows shorter than the grid spacing
          plots::Series field, vertices;
          field.line = vertices.line = false;
          field.thickness = 0;
          vertices.thickness = 1;
          field.colour = cv::Scalar(180, 60, 20);
          vertices.colour = cv::Scalar(30, 30, 200);
          for (int a = 1; a <= 4; ++a)
            for (int b = 1; b <= 4; ++b) {
              const double r = p.r(cell.ring) + a / 5.0 * p.ring_width(), th = p.theta(cell.sector) + b / 5.0 * p.sector_width();
              const Eigen::Vector2d x(r * std::cos(th), r * std::sin(th));
              const Eigen::Vector2d u = formation::interpolate(p, cell, e.u, x);
              field.x.push_back(x.x()), field.y.push_back(x.y()), field.u.push_back(scale * u.x()), field.v.push_back(scale * u.y());
            }
          for (int m = 0; m < 4; ++m) {
            const Eigen::Vector2d v = p.vertex(cell, m);
            vertices.x.push_back(v.x()), vertices.y.push_back(v.y());
            vertices.u.push_back(scale * e.u[m].x()), vertices.v.push_back(scale * e.u[m].y());
          }
          field.label = "u(x)";
          vertices.label = "u(v_m)";
          q.series.push_back(std::move(field));
          q.series.push_back(std::move(vertices));
        }
        panels.push_back(std::move(q));
      }
      const std::string file = dir + "/formation_cell_fields.png";
      plots::save_png(file, panels, 2, 3, 1200, 800);
      out.figures.push_back(file);
      h += figure(file, "the partition, and in R(" + std::to_string(cell.ring) + "," + std::to_string(cell.sector) +
                            ") every label's vertex values (red) and multi-affine field (blue)");
    }
    if (c.formation) {
      h += "<table><tr><th>label</th><th>feasible cells</th><th>smallest margin</th></tr>";
      const auto row = [&](const std::string& label, int n, double m) {
        h += "<tr><td>" + escape(label) + "</td><td>" + std::to_string(n) + "</td><td>" + (n ? num(m, 4) : std::string("—")) + "</td></tr>";
      };
      for (const std::string& label : c.cells.labels) {
        int n = 0;
        double m = INFINITY;
        if (c.formation->table)
          for (const auto& e : c.formation->table->entries)
            if (e.feasible && formation::to_string(e.label) == label) ++n, m = std::min(m, e.margin);
        if (c.formation->table3)
          for (const auto& e : c.formation->table3->entries)
            if (e.feasible && formation::to_string(e.label) == label) ++n, m = std::min(m, e.margin);
        row(label, n, m);
      }
      h += "</table>\n";
    } else {
      h += "<p class=\"fail\">The formation design failed: " + escape(c.formation_error) + "</p>\n";
    }
    h += "<p>Closed loop G || S_F || S_C: " + std::to_string(c.closed_loop.states()) + " states, " +
         std::to_string(c.closed_loop.transitions()) + " transitions; plant " + std::to_string(c.plant.states()) +
         " states (the summary above gives its controllability and nonblocking verdicts).</p>\n";
  }
  h += R"(<script>window.addEventListener('load',function(){var imgs=Array.prototype.slice.call(document.images);
var broken=imgs.filter(function(i){return !i.complete||i.naturalWidth===0}).length;
document.body.setAttribute('data-images',imgs.length);document.body.setAttribute('data-broken',broken);
document.body.setAttribute('data-errors',window.hfcErrors.length);});</script>
</body></html>
)";
  out.html = dir + "/report.html";
  io::write_file_atomically(out.html, h);
  return out;
}

}  // namespace hfc
