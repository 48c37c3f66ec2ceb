#include "plots/design_figures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "analysis/frequency_response.hpp"

namespace hfc::plots {
namespace {
const cv::Scalar kColours[] = {cv::Scalar(200, 60, 0), cv::Scalar(0, 0, 200), cv::Scalar(0, 140, 0), cv::Scalar(150, 0, 150)};
}

SignalLabels signal_labels(const std::vector<flight::NamedUnit>& signals, bool integral) {
  SignalLabels out;
  std::vector<std::string> units;
  for (const flight::NamedUnit& x : signals) {
    std::string unit = x.unit;
    if (integral && !unit.empty())
      unit = unit.size() > 2 && unit.compare(unit.size() - 2, 2, "/s") == 0 ? unit.substr(0, unit.size() - 2) : unit + " s";
    const std::string name = integral ? "integral of " + x.name : x.name;
    out.series.push_back(unit.empty() ? name : name + " (" + unit + ")");
    if (!unit.empty() && std::find(units.begin(), units.end(), unit) == units.end()) units.push_back(unit);
  }
  out.axis = integral ? "position" : "output";
  for (std::size_t i = 0; i < units.size(); ++i) out.axis += (i ? ", " : " (") + units[i] + (i + 1 == units.size() ? ")" : "");
  return out;
}

Panel loci_panel(const CharacteristicLoci& loci, double k, double view, const std::string& title) {
  // The critical point the loci are judged against is always in the window
  // (Subsystem 2's -1/k = -3.33 once fell outside a 2-wide view while its legend showed it).
  if (std::isfinite(k) && k != 0) view = std::max(view, 1.25 / std::abs(k));
  Panel p;
  p.title = title;
  p.x.label = "Re";
  p.y.label = "Im";
  p.x.min = p.y.min = -view;
  p.x.max = p.y.max = view;
  p.equal_aspect = true;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (Eigen::Index i = 0; i < loci.lambda.rows(); ++i) {
    Series s{"locus " + std::to_string(i + 1), {}, {}, kColours[i % 4], 2, true};
    for (Eigen::Index j = 0; j < loci.lambda.cols(); ++j) {
      const auto z = loci.lambda(i, j);
      const bool in = std::abs(z.real()) <= 1.5 * view && std::abs(z.imag()) <= 1.5 * view;
      s.x.push_back(in ? z.real() : nan);
      s.y.push_back(in ? z.imag() : nan);
    }
    p.series.push_back(std::move(s));
  }
  p.series.push_back({"-1/k", {-1.0 / k}, {0.0}, cv::Scalar(0, 0, 0), 3, false});
  return p;
}

std::vector<Panel> contour_panels(const CharacteristicLoci& loci, const std::string& title) {
  Panel c, images;
  c.title = title + ": contour near s = 0";
  c.x.label = "Re s";
  c.y.label = "Im s";
  const double e = loci.indentation_radius > 0 ? loci.indentation_radius : 1e-6;
  c.x.min = -3 * e, c.x.max = 3 * e, c.y.min = -3 * e, c.y.max = 3 * e;
  c.equal_aspect = true;
  Series path{"D-contour", {}, {}, cv::Scalar(0, 0, 0), 2, true};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t j = 0; j < loci.s.size(); ++j) {
    const bool near = std::abs(loci.s[j]) <= 4 * e;
    path.x.push_back(near ? loci.s[j].real() : nan);
    path.y.push_back(near ? loci.s[j].imag() : nan);
  }
  c.series.push_back(std::move(path));
  Series poles{"axis poles", {}, {}, cv::Scalar(30, 30, 200), 3, false};
  for (const auto& p : loci.axis_poles) poles.x.push_back(p.real()), poles.y.push_back(p.imag());
  c.series.push_back(std::move(poles));
  images.title = title + ": loci along the indentation";
  images.x.label = "Re";
  images.y.label = "Im";
  images.equal_aspect = true;
  for (Eigen::Index i = 0; i < loci.lambda.rows(); ++i) {
    Series s{"locus " + std::to_string(i + 1), {}, {}, kColours[i % 4], 2, true};
    for (Eigen::Index j = 0; j < loci.lambda.cols(); ++j) {
      const bool on = loci.piece[static_cast<std::size_t>(j)] == ContourPiece::Indentation;
      s.x.push_back(on ? loci.lambda(i, j).real() : nan);
      s.y.push_back(on ? loci.lambda(i, j).imag() : nan);
    }
    images.series.push_back(std::move(s));
  }
  return {c, images};
}

Panel singular_value_panel(const StateSpace& G, const HinfNorm& norm, double w_min, double w_max,
                           const std::string& title) {
  Panel p;
  p.title = title;
  p.x.label = "frequency (rad/s)";
  p.y.label = "singular value";
  p.x.log = true;
  const std::vector<double> w = log_frequencies(w_min, w_max, 400);
  const Eigen::Index m = std::min(G.inputs(), G.outputs());
  for (Eigen::Index i = 0; i < m; ++i) p.series.push_back({"sigma " + std::to_string(i + 1), {}, {}, kColours[i % 4], 2, true});
  for (double x : w) {
    const Eigen::VectorXd sv = singular_values(G, x);
    for (Eigen::Index i = 0; i < m; ++i) {
      p.series[i].x.push_back(x);
      p.series[i].y.push_back(sv[i]);
    }
  }
  p.hlines.push_back(norm.value());
  return p;
}

std::vector<Panel> bode_panels(const StateSpace& G, double w_min, double w_max, const std::string& name) {
  std::vector<Panel> out;
  const std::vector<double> w = log_frequencies(w_min, w_max, 400);
  for (Eigen::Index i = 0; i < G.outputs(); ++i)
    for (Eigen::Index j = 0; j < G.inputs(); ++j) {
      Panel p;
      p.title = "|" + name + "(" + std::to_string(i + 1) + "," + std::to_string(j + 1) + ")|";
      p.x.label = "frequency (rad/s)";
      p.y.label = "dB";
      p.x.log = true;
      Series s{"", {}, {}, kColours[(i * G.inputs() + j) % 4], 2, true};
      for (double x : w) {
        s.x.push_back(x);
        s.y.push_back(20 * std::log10(std::max(std::abs(evaluate(G, {0.0, x})(i, j)), 1e-12)));
      }
      p.series.push_back(std::move(s));
      out.push_back(std::move(p));
    }
  return out;
}

std::vector<Panel> loop_bode_panels(const StateSpace& l, const LoopMargins& m, double w_min, double w_max,
                                    const std::string& title) {
  if (l.inputs() != 1 || l.outputs() != 1) throw std::invalid_argument("loop_bode_panels: the loop must be SISO");
  constexpr double kPi = 3.14159265358979323846;
  Panel mag, ph;
  mag.title = title + ": |l(jw)|";
  ph.title = title + ": phase of l(jw)";
  mag.x.label = ph.x.label = "frequency (rad/s)";
  mag.x.log = ph.x.log = true;
  mag.y.label = "magnitude (dB)";
  ph.y.label = "phase (deg)";
  mag.hlines = {0.0};
  ph.hlines = {-180.0};
  Series sm{"", {}, {}, kColours[0], 2, true}, sp{"", {}, {}, kColours[0], 2, true};
  double last = 0;
  bool first = true;
  auto phase_at = [&](double w) {
    double p = std::arg(evaluate(l, {0.0, w})(0, 0)) * 180 / kPi;
    if (!first) {  // unwrap against the previous point
      while (p - last > 180) p -= 360;
      while (p - last < -180) p += 360;
    }
    first = false;
    last = p;
    return p;
  };
  std::vector<double> w = log_frequencies(w_min, w_max, 600);
  for (double x : {m.phase_crossover_frequency, m.gain_margin_up_frequency, m.gain_margin_down_frequency})
    if (x > w_min && x < w_max) w.push_back(x);
  std::sort(w.begin(), w.end());
  double pc_phase = NAN;
  for (double x : w) {
    sm.x.push_back(x);
    sm.y.push_back(20 * std::log10(std::max(std::abs(evaluate(l, {0.0, x})(0, 0)), 1e-12)));
    sp.x.push_back(x);
    sp.y.push_back(phase_at(x));
    if (x == m.phase_crossover_frequency) pc_phase = sp.y.back();
  }
  mag.series.push_back(std::move(sm));
  ph.series.push_back(std::move(sp));
  char text[96];
  if (std::isfinite(m.phase_margin_deg) && m.phase_crossover_frequency > 0) {
    // The margin drawn from the -180 line (shifted by the unwrapping's turns) to the curve.
    const double ref = std::isfinite(pc_phase) ? pc_phase - m.phase_margin_deg : -180.0;
    mag.series.push_back({"gain crossover", {m.phase_crossover_frequency}, {0.0}, kColours[1], 8, false});
    ph.series.push_back({"phase margin", {m.phase_crossover_frequency, m.phase_crossover_frequency},
                         {ref, ref + m.phase_margin_deg}, kColours[1], 3, true});
    std::snprintf(text, sizeof text, "PM %.1f deg at %.3g rad/s", m.phase_margin_deg, m.phase_crossover_frequency);
    ph.notes.push_back({m.phase_crossover_frequency, ref + 0.5 * m.phase_margin_deg, text});
  }
  if (std::isfinite(m.gain_margin_up_db) && m.gain_margin_up_frequency > 0) {
    mag.series.push_back({"gain margin", {m.gain_margin_up_frequency, m.gain_margin_up_frequency}, {-m.gain_margin_up_db, 0.0},
                          kColours[2], 3, true});
    std::snprintf(text, sizeof text, "GM %.1f dB at %.3g rad/s", m.gain_margin_up_db, m.gain_margin_up_frequency);
    mag.notes.push_back({m.gain_margin_up_frequency, -0.5 * m.gain_margin_up_db, text});
  }
  return {mag, ph};
}

}  // namespace hfc::plots
