#include "plots/design_figures.hpp"

#include <cmath>
#include <limits>

#include "analysis/frequency_response.hpp"

namespace hfc::plots {
namespace {
const cv::Scalar kColours[] = {cv::Scalar(200, 60, 0), cv::Scalar(0, 0, 200), cv::Scalar(0, 140, 0), cv::Scalar(150, 0, 150)};
}

Panel loci_panel(const CharacteristicLoci& loci, double k, double view, const std::string& title) {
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

}  // namespace hfc::plots
