// The plotting component: ticks, and rendered content (not just existence).
#include <gtest/gtest.h>

#include "image_checks.hpp"
#include "sample_panels.hpp"

#include <filesystem>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "plots/design_figures.hpp"
#include "plots/figure.hpp"

namespace hfc::plots {
namespace {

TEST(Ticks, NiceLinearAndDecadeSteps) {
  EXPECT_EQ(ticks(0, 10, false), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  EXPECT_EQ(ticks(-0.3, 0.7, false), (std::vector<double>{-0.2, 0, 0.2, 0.4, 0.6}));
  EXPECT_EQ(ticks(0.01, 1000, true), (std::vector<double>{0.01, 0.1, 1, 10, 100, 1000}));
  EXPECT_EQ(tick_label(0.5), "0.5");
  EXPECT_EQ(tick_label(1e-4), "0.0001");
}

using testing::colour_near;

TEST(Figure, SeriesLandWhereTheDataSayAndTicksAreDrawn) {
  const Panel a = testing::ramp_panel("ramp");
  const Series& red = a.series[0];
  Panel b;
  b.title = "log";
  b.x.log = b.y.log = true;
  Series blue{"", {0.01, 1, 100}, {1e-3, 1e-1, 10}, cv::Scalar(220, 0, 0), 2, false};
  b.series.push_back(blue);
  const std::vector<Panel> panels{a, b};
  const cv::Mat img = render(panels, 1, 2, 1000, 400);
  ASSERT_EQ(img.cols, 1000);
  ASSERT_EQ(img.rows, 400);
  // Not blank.
  cv::Mat grey;
  cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
  EXPECT_GT(cv::countNonZero(grey < 250), 2000);
  // The series' colour where the data say, and not far away from it.
  for (double v : {1.0, 5.0, 9.0}) EXPECT_TRUE(colour_near(img, data_to_pixel(panels, 1, 2, 1000, 400, 0, v, v), red.colour));
  EXPECT_FALSE(colour_near(img, data_to_pixel(panels, 1, 2, 1000, 400, 0, 9.0, 1.0), red.colour, 1));
  for (std::size_t i = 0; i < blue.x.size(); ++i)
    EXPECT_TRUE(colour_near(img, data_to_pixel(panels, 1, 2, 1000, 400, 1, blue.x[i], blue.y[i]), blue.colour));
  // Tick labels: dark text pixels in the band under the first panel's x axis.
  const cv::Point2d origin = data_to_pixel(panels, 1, 2, 1000, 400, 0, 0.0, 0.0);
  const cv::Rect band(int(origin.x) - 20, int(origin.y) + 6, 440, 14);
  EXPECT_GT(cv::countNonZero(grey(band & cv::Rect(0, 0, 1000, 400)) < 128), 30);
  // Deterministic.
  EXPECT_EQ(cv::norm(img, render(panels, 1, 2, 1000, 400), cv::NORM_L1), 0.0);
}

TEST(Figure, NanBreaksTheLine) {
  Panel p;
  p.x.min = 0, p.x.max = 10, p.y.min = 0, p.y.max = 10;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  p.series.push_back({"", {1, 3, nan, 7, 9}, {5, 5, nan, 5, 5}, cv::Scalar(0, 150, 0), 2, true});
  const cv::Mat img = render({p}, 1, 1, 600, 400);
  EXPECT_TRUE(colour_near(img, data_to_pixel({p}, 1, 1, 600, 400, 0, 2, 5), p.series[0].colour));
  EXPECT_TRUE(colour_near(img, data_to_pixel({p}, 1, 1, 600, 400, 0, 8, 5), p.series[0].colour));
  EXPECT_FALSE(colour_near(img, data_to_pixel({p}, 1, 1, 600, 400, 0, 5, 5), p.series[0].colour));
}

// The legend sits in the corner that hides the fewest data points, on an
// opaque box, and a label too long for the plot is shortened, never drawn
// past the frame: data only in the top-right and bottom-left quarters puts
// it top left or bottom right, and every data point stays visible.
TEST(Figure, TheLegendHidesNoDataAndStaysInsideTheFrame) {
  Panel p;
  p.x.min = 0, p.x.max = 10, p.y.min = 0, p.y.max = 10;
  Series a{std::string(200, 'w') + " a very long label", {}, {}, cv::Scalar(0, 0, 220), 2, false};
  Series b{"short", {}, {}, cv::Scalar(220, 0, 0), 2, false};
  for (int i = 0; i <= 20; ++i) {
    a.x.push_back(7 + 0.15 * i), a.y.push_back(8.6 + 0.2 * (i % 7));  // top right, up to the frame
    b.x.push_back(0.5 + 0.15 * i), b.y.push_back(0.5 + 0.15 * (i % 7));  // bottom left
  }
  p.series = {a, b};
  const cv::Mat img = render({p}, 1, 1, 800, 500);
  for (const Series* s : {&p.series[0], &p.series[1]})
    for (std::size_t i = 0; i < s->x.size(); ++i)
      EXPECT_TRUE(colour_near(img, data_to_pixel({p}, 1, 1, 800, 500, 0, s->x[i], s->y[i]), s->colour)) << s->label.substr(200) << " point " << i;
  // The legend's swatch of series a is inside the plot area, and nothing is
  // drawn right of the frame (without the shortening, the label ran ~1000 px past it).
  const cv::Point2d lo = data_to_pixel({p}, 1, 1, 800, 500, 0, 0, 0), hi = data_to_pixel({p}, 1, 1, 800, 500, 0, 10, 10);
  const cv::Rect area(cv::Point(int(lo.x), int(hi.y)), cv::Point(int(hi.x), int(lo.y)));
  cv::Mat red_mask;
  cv::inRange(img, cv::Scalar(0, 0, 180), cv::Scalar(60, 60, 255), red_mask);
  EXPECT_GT(cv::countNonZero(red_mask(area)), 0);
  const cv::Rect right_of_frame(int(hi.x) + 2, area.y, 800 - int(hi.x) - 2, area.height);  // beside the plot (the x ticks' "10" is below it)
  cv::Mat grey;
  cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
  EXPECT_EQ(cv::countNonZero(grey(right_of_frame) < 128), 0);
}

TEST(DesignFigures, SingularValuePlotMarksTheNormWhereThePeakIs) {
  // sigma of 1/(s^2 + 0.2 s + 1): peak 1/(2*0.1*sqrt(1-0.01)) = 5.025 at ~1 rad/s.
  StateSpace g{Eigen::MatrixXd(2, 2), Eigen::MatrixXd(2, 1), Eigen::MatrixXd(1, 2), Eigen::MatrixXd::Zero(1, 1)};
  g.A << 0, 1, -1, -0.2;
  g.B << 0, 1;
  g.C << 1, 0;
  const HinfNorm n = hinf_norm(g);
  const std::vector<Panel> panels{singular_value_panel(g, n, 1e-2, 1e2, "sigma")};
  const cv::Mat img = render(panels, 1, 1, 800, 500);
  // The curve's colour near the peak, and the dashed norm line through it.
  EXPECT_TRUE(colour_near(img, data_to_pixel(panels, 1, 1, 800, 500, 0, n.peak_frequency, n.value()), panels[0].series[0].colour));
  const cv::Point2d left = data_to_pixel(panels, 1, 1, 800, 500, 0, 1.5e-2, n.value());
  EXPECT_TRUE(colour_near(img, left, cv::Scalar(0, 0, 0), 6));
}

TEST(DesignFigures, TheContourIndentsAroundTheIntegratorAndItsImageIsTheArcAtInfinity) {
  // G = 1/s: the contour's semicircle s = e exp(j t), t in [-pi/2, pi/2], maps to
  // lambda = (1/e) exp(-j t), a right half circle of radius 1/e.
  StateSpace g{Eigen::MatrixXd::Zero(1, 1), Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Zero(1, 1)};
  ContourOptions o;
  o.indentation_radius = 1e-3;
  const CharacteristicLoci loci = characteristic_loci(g, o);
  const std::vector<Panel> panels = contour_panels(loci, "1/s");
  ASSERT_EQ(panels.size(), 2u);
  const cv::Mat img = render(panels, 1, 2, 1200, 600);
  const double e = loci.indentation_radius;
  EXPECT_TRUE(colour_near(img, data_to_pixel(panels, 1, 2, 1200, 600, 0, e, 0), cv::Scalar(0, 0, 0)));  // the detour's rightmost point
  EXPECT_TRUE(colour_near(img, data_to_pixel(panels, 1, 2, 1200, 600, 0, e / std::sqrt(2), e / std::sqrt(2)), cv::Scalar(0, 0, 0)));
  EXPECT_FALSE(colour_near(img, data_to_pixel(panels, 1, 2, 1200, 600, 0, -e / 2, e / 2), cv::Scalar(0, 0, 0)));  // left of the axis: no contour
  EXPECT_TRUE(colour_near(img, data_to_pixel(panels, 1, 2, 1200, 600, 1, 1 / e, 0), panels[1].series[0].colour));
  EXPECT_TRUE(colour_near(img, data_to_pixel(panels, 1, 2, 1200, 600, 1, 0.7071 / e, -0.7071 / e), panels[1].series[0].colour));
}

TEST(DesignFigures, SignalsAreNamedWithTheirUnitsAndAxesWithTheQuantityAndEveryUnit) {
  const std::vector<flight::NamedUnit> out{{"V_zb", "m/s", ""}, {"omega_zb", "rad/s", ""}, {"V_xb", "m/s", ""}, {"n", "", ""}};
  const SignalLabels v = signal_labels(out, false);
  EXPECT_EQ(v.series, (std::vector<std::string>{"V_zb (m/s)", "omega_zb (rad/s)", "V_xb (m/s)", "n"}));
  EXPECT_EQ(v.axis, "output (m/s, rad/s)");
  const SignalLabels p = signal_labels(out, true);
  EXPECT_EQ(p.series, (std::vector<std::string>{"integral of V_zb (m)", "integral of omega_zb (rad)", "integral of V_xb (m)", "integral of n"}));
  EXPECT_EQ(p.axis, "position (m, rad)");
  EXPECT_EQ(signal_labels({{"x", "m", ""}}, true).series[0], "integral of x (m s)");
  EXPECT_EQ(signal_labels({}, false).axis, "output");
}

TEST(DesignFigures, TheLociWindowAlwaysHoldsTheCriticalPoint) {
  StateSpace g{Eigen::MatrixXd::Constant(1, 1, -1), Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Zero(1, 1)};
  const CharacteristicLoci loci = characteristic_loci(g, ContourOptions{});
  for (const double k : {0.3, 0.5, 2.0, 10.0}) {
    const Panel p = loci_panel(loci, k, 2.0, "1/(s+1)");
    EXPECT_LT(p.x.min, -1 / k) << k;  // strictly inside, not on the frame
    EXPECT_GT(p.x.max, 1 / k) << k;
    EXPECT_LE(p.x.min, -2.0) << "never narrower than the view asked for";
    // And drawn there: the marker's colour at -1/k.
    const cv::Mat img = render({p}, 1, 1, 700, 700);
    EXPECT_TRUE(colour_near(img, data_to_pixel({p}, 1, 1, 700, 700, 0, -1 / k, 0.0), p.series.back().colour)) << k;
  }
}

TEST(DesignFigures, LoopBodeMarksThePhaseAndGainMarginsWhereTheyAre) {
  // l = 1 / (s (s+1) (s+2)): GM 20 log10 6 at sqrt 2, PM ~53.4 deg at ~0.446 rad/s.
  StateSpace l{Eigen::MatrixXd::Zero(3, 3), Eigen::MatrixXd::Zero(3, 1), Eigen::MatrixXd::Zero(1, 3), Eigen::MatrixXd::Zero(1, 1)};
  l.A << 0, 1, 0, 0, 0, 1, 0, -2, -3;
  l.B << 0, 0, 1;
  l.C << 1, 0, 0;
  const LoopMargins m = loop_margins(l, {"u"}, "test").loops[0];
  const std::vector<Panel> panels = loop_bode_panels(l, m, 1e-2, 1e2, "l");
  ASSERT_EQ(panels.size(), 2u);
  const cv::Mat img = render(panels, 1, 2, 1200, 500);
  // The magnitude curve through 0 dB at the gain crossover, the phase curve at
  // -180 + PM there (an integrator: the phase starts at -90 and needs no turn).
  EXPECT_TRUE(colour_near(img, data_to_pixel(panels, 1, 2, 1200, 500, 0, m.phase_crossover_frequency, 0.0), panels[0].series[1].colour));
  EXPECT_TRUE(colour_near(img, data_to_pixel(panels, 1, 2, 1200, 500, 1, m.phase_crossover_frequency, -180 + m.phase_margin_deg),
                          panels[1].series[0].colour));
  // The gain-margin bar at sqrt 2 from -GM dB to 0 dB, and the PM bar from -180.
  EXPECT_TRUE(colour_near(img, data_to_pixel(panels, 1, 2, 1200, 500, 0, std::sqrt(2.0), -0.5 * m.gain_margin_up_db),
                          panels[0].series[2].colour));
  EXPECT_TRUE(colour_near(img, data_to_pixel(panels, 1, 2, 1200, 500, 1, m.phase_crossover_frequency, -180 + 0.3 * m.phase_margin_deg),
                          panels[1].series[1].colour));
  // The phase curve is continuous: it reaches -270 at high frequency, not +90.
  EXPECT_LT(panels[1].series[0].y.back(), -260.0);
}

TEST(Figure, SavesADecodablePngAtomically) {
  Panel p;
  p.series.push_back({"", {0, 1}, {0, 1}, cv::Scalar(0, 120, 0), 2, true});
  const std::string f = (std::filesystem::temp_directory_path() / "hfc_plot_test.png").string();
  save_png(f, {p}, 1, 1, 640, 480);
  const cv::Mat back = cv::imread(f);
  ASSERT_FALSE(back.empty());
  EXPECT_EQ(back.cols, 640);
  EXPECT_EQ(back.rows, 480);
  EXPECT_FALSE(std::filesystem::exists(f + ".tmp.png"));
  EXPECT_THROW(save_png("/nonexistent-dir/x.png", {p}, 1, 1, 640, 480), std::runtime_error);
}

}  // namespace
}  // namespace hfc::plots
