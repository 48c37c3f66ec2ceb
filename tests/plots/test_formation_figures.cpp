// Formation-design figures and automata through Graphviz: each label's field
// is drawn in the cells that have an entry, pointing the way the vertex values
// say, and nowhere else; cell labels are written where they fit; the spherical
// partition's two projections show the projected field; bad tables are refused
// by name; region_neighbourhood keeps exactly the states of the chosen cells;
// Graphviz renders a decodable PNG or says why not, leaving no file.
#include <gtest/gtest.h>

#include "image_checks.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "plots/automaton_figures.hpp"
#include "plots/formation_figures.hpp"
#include "synthesis/des/export.hpp"
#include "synthesis/des/formation_supervisors.hpp"
#include "synthesis/formation/polar_partition.hpp"

namespace hfc::plots {
namespace {

using testing::colour_near;

// A 2-D table on R_m = 20 m, 3 rings x 4 sectors: C0 everywhere with every
// vertex value (0.5, 0) m/s, Cr+ only in R(1,1) with (0, 0.5) m/s.
flight::FormationGains polar_table() {
  flight::FormationGains f;
  f.R_m = 20, f.n_r = 3, f.n_theta = 4, f.convention = "cells", f.bound_kind = "ball", f.v_max_m_s = 1;
  f.labels = {"C0", "Cr+"};
  f.cells = 12, f.vertices = 4, f.dim = 2;
  f.entry_of.assign(24, -1);
  for (int c = 0; c < 12; ++c) {
    f.entry_of[static_cast<std::size_t>(2 * c)] = c;
    for (int m = 0; m < 4; ++m) f.values.insert(f.values.end(), {0.5, 0.0});
    f.margin.push_back(0.2);
  }
  f.entry_of[1] = 12;
  for (int m = 0; m < 4; ++m) f.values.insert(f.values.end(), {0.0, 0.5});
  f.margin.push_back(0.1);
  return f;
}

const FlightFigure& figure_named(const std::vector<FlightFigure>& set, const std::string& file) {
  for (const auto& f : set)
    if (f.file == file) return f;
  throw std::runtime_error("no figure " + file);
}

TEST(FormationFigures, EachLabelsFieldIsDrawnInTheCellsWithAnEntryPointingAsTheValuesSay) {
  const flight::FormationGains f = polar_table();
  const auto set = formation_figure_set(f);
  ASSERT_EQ(set.size(), 4u);  // partition, one figure per label, one cell
  const formation::PolarPartition p(20, 3, 4, formation::CountConvention::Cells);
  const double sector = p.sector_width(), width = p.ring_width();
  // A cell centre in plot coordinates: east to the right, north up (theta runs from north towards east).
  auto centre = [&](int i, int j) {
    const double r = p.r(i) + 0.5 * width, th = p.theta(j) + 0.5 * sector;
    return Eigen::Vector2d(r * std::sin(th), r * std::cos(th));
  };
  auto scale = [&](int i) { return 0.4 * std::min(width, (p.r(i) + 0.5 * width) * sector); };  // the title's convention, v_max = 1

  const FlightFigure& c0 = figure_named(set, "formation_field_0.png");
  EXPECT_NE(c0.panels[0].title.find("C0: 12 cells, smallest margin 0.2"), std::string::npos) << c0.panels[0].title;
  const cv::Mat img = render(c0.panels, 1, 1, 1000, 1000);
  for (int i = 1; i <= 3; ++i)
    for (int j = 1; j <= 4; ++j) {
      const Eigen::Vector2d x = centre(i, j);
      const double s = scale(i);
      // The values point north (0.5 m/s along x of NED): the arrow goes up.
      auto px = [&](double dn) { return data_to_pixel(c0.panels, 1, 1, 1000, 1000, 0, x.x(), x.y() + dn); };
      EXPECT_TRUE(colour_near(img, px(0), kFieldArrowColour)) << i << "," << j;
      EXPECT_TRUE(colour_near(img, px(0.5 * 0.5 * s), kFieldArrowColour)) << "northwards in " << i << "," << j;
      EXPECT_FALSE(colour_near(img, px(-0.5 * 0.5 * s), kFieldArrowColour, 1)) << "no arrow southwards in " << i << "," << j;
    }

  const FlightFigure& crp = figure_named(set, "formation_field_1.png");
  const cv::Mat img1 = render(crp.panels, 1, 1, 1000, 1000);
  const Eigen::Vector2d a = centre(1, 1), b = centre(3, 2);
  EXPECT_TRUE(colour_near(img1, data_to_pixel(crp.panels, 1, 1, 1000, 1000, 0, a.x(), a.y()), kFieldArrowColour));
  EXPECT_FALSE(colour_near(img1, data_to_pixel(crp.panels, 1, 1, 1000, 1000, 0, b.x(), b.y()), kFieldArrowColour, 4))
      << "R(3,2) has no Cr+ entry";
}

TEST(FormationFigures, CellLabelsAreWrittenWhereTheyFit) {
  const auto set = formation_figure_set(polar_table());
  const Panel& part = figure_named(set, "formation_partition.png").panels[0];
  bool outer = false;
  for (const Note& n : part.notes) {
    outer = outer || n.text == "3,1";
    // As the flight figures draw the partition: east to the right, north up,
    // theta from north towards east, so sector 2 (90-180 deg) lies south-east.
    if (n.text == "3,2") { EXPECT_TRUE(n.x > 0 && n.y < 0) << n.x << ", " << n.y; }
    if (n.text == "3,4") { EXPECT_TRUE(n.x < 0 && n.y > 0) << n.x << ", " << n.y; }
  }
  EXPECT_TRUE(outer);
  const cv::Mat img = render({part}, 1, 1, 1000, 1000);
  for (const Note& n : part.notes) EXPECT_TRUE(colour_near(img, data_to_pixel({part}, 1, 1, 1000, 1000, 0, n.x, n.y), {0, 0, 0}, 4, 80)) << n.text;
}

// The partition overlay of every x-y figure: n_r, n_theta read with the count
// convention, and the rays where theta (from north towards east) puts them.
TEST(FormationFigures, ThePartitionOverlayFollowsTheConventionAndThePlotAxes) {
  flight::FormationGains f = polar_table();
  f.n_r = 6, f.n_theta = 14, f.convention = "curves";  // 5 rings, 13 sectors
  const PartitionOverlay o = partition_overlay(f);
  EXPECT_EQ(o.rings, 5);
  EXPECT_EQ(o.sectors, 13);
  const std::vector<Series> lines = partition_lines(o, true);
  ASSERT_EQ(lines.size(), 5u + 13u);
  const Series& ray = lines[5 + 1];  // the ray at theta = 2 pi / 13
  EXPECT_NEAR(ray.x[1], 20 * std::sin(2 * M_PI / 13), 1e-12);  // east
  EXPECT_NEAR(ray.y[1], 20 * std::cos(2 * M_PI / 13), 1e-12);  // north
}

TEST(FormationFigures, TheSphericalPartitionIsDrawnInTwoProjectionsWithTheProjectedField) {
  flight::FormationGains f;
  f.spherical = true;
  f.R_m = 20, f.n_r = 2, f.n_theta = 4, f.n_phi = 4, f.convention = "cells", f.bound_kind = "ball", f.v_max_m_s = 1;
  f.labels = {"Cphi+"};
  f.cells = 32, f.vertices = 8, f.dim = 3;
  for (int c = 0; c < 32; ++c) {
    f.entry_of.push_back(c);
    for (int m = 0; m < 8; ++m) f.values.insert(f.values.end(), {0.0, 0.0, 0.5});  // NED: 0.5 m/s down
    f.margin.push_back(0.3);
  }
  const auto set = formation_figure_set(f);
  ASSERT_EQ(set.size(), 2u);
  const FlightFigure& field = figure_named(set, "formation_field_0.png");
  ASSERT_EQ(field.panels.size(), 2u);
  const cv::Mat img = render(field.panels, 1, 2, 1500, 750);
  // Side view of sector 1: the cell R(2,1,2) (phi 45-90 deg) at its centre,
  // and its arrow points down: 0.8 x ring width x 0.5 m/s long.
  const double r = 15, ph = 67.5 * M_PI / 180, len = 0.8 * 10 * 0.5;
  const double rho = r * std::sin(ph), up = r * std::cos(ph);
  EXPECT_TRUE(colour_near(img, data_to_pixel(field.panels, 1, 2, 1500, 750, 1, rho, up), kFieldArrowColour));
  EXPECT_TRUE(colour_near(img, data_to_pixel(field.panels, 1, 2, 1500, 750, 1, rho, up - 0.6 * len), kFieldArrowColour));
  EXPECT_FALSE(colour_near(img, data_to_pixel(field.panels, 1, 2, 1500, 750, 1, rho, up + 0.6 * len), kFieldArrowColour, 1));
  // Top view of the horizon cone: no horizontal component, a marker at the centre only.
  const double th = M_PI / 4, ph_top = 67.5 * M_PI / 180;
  const double y = r * std::sin(ph_top) * std::cos(th), x = r * std::sin(ph_top) * std::sin(th);  // plot: (east, north)
  EXPECT_TRUE(colour_near(img, data_to_pixel(field.panels, 1, 2, 1500, 750, 0, x, y), kFieldArrowColour));
  EXPECT_FALSE(colour_near(img, data_to_pixel(field.panels, 1, 2, 1500, 750, 0, x + 2, y), kFieldArrowColour, 1));
}

// The refusal's message, or "accepted".
std::string refusal(const flight::FormationGains& f) {
  try {
    formation_figure_set(f);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "accepted";
}

TEST(FormationFigures, ATableThatDoesNotFitItsPartitionIsRefusedByName) {
  flight::FormationGains f = polar_table();
  f.entry_of.pop_back();
  EXPECT_NE(refusal(f).find("entry_of"), std::string::npos) << refusal(f);
  f = polar_table();
  f.n_theta = 5;
  EXPECT_NE(refusal(f).find("15 cells, the vertex table 12"), std::string::npos) << refusal(f);
}

TEST(AutomatonFigures, TheNeighbourhoodKeepsExactlyTheStatesOfTheChosenCells) {
  const des::Automaton g = des::formation_plant(formation::PolarPartition(20, 3, 4, formation::CountConvention::Cells));
  const des::Automaton part = region_neighbourhood(g, {"1,1", "1,2"});
  std::set<std::string> names;
  for (int x = 0; x < part.states(); ++x) names.insert(part.state_name(x));
  // The two regions and the detection elements between them, nothing else.
  EXPECT_EQ(names, (std::set<std::string>{"R(1,1)", "R(1,2)", "d(1,1>1,2)", "d(1,2>1,1)"}));
  // Every transition of g between kept states is kept.
  std::size_t between = 0;
  for (int x = 0; x < g.states(); ++x)
    for (const auto& [e, y] : g.out(x)) between += names.count(g.state_name(x)) && names.count(g.state_name(y));
  EXPECT_EQ(part.transitions(), between);
  EXPECT_GT(between, 0u);
}

TEST(AutomatonFigures, GraphvizRendersAPngOrAnSvgOrSaysWhyNotLeavingNoFile) {
  ASSERT_TRUE(graphviz_available()) << "Graphviz is not installed (scripts/install-deps.sh installs graphviz)";
  const auto dir = std::filesystem::temp_directory_path() / "hfc_test_automaton_figures";
  std::filesystem::create_directories(dir);
  const des::Automaton g = des::formation_plant(formation::PolarPartition(20, 2, 3, formation::CountConvention::Cells));
  const std::string png = (dir / "plant.png").string();
  std::filesystem::remove(png);
  EXPECT_EQ(render_dot(des::to_dot(g, "G"), png), "");
  const cv::Mat img = cv::imread(png);
  ASSERT_FALSE(img.empty());
  EXPECT_GT(img.cols, 100);
  cv::Mat grey;
  cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
  EXPECT_GT(cv::countNonZero(grey < 128), 500) << "the drawing is blank";
  // The same as SVG (what the report embeds): well-formed, one node per state (to_dot names them s0, s1, ...;
  // the initial-state arrows start at point nodes i0, i1, ...).
  const std::string svg = (dir / "plant.svg").string();
  EXPECT_EQ(render_dot(des::to_dot(g, "G"), svg), "");
  ASSERT_EQ(std::system(("xmllint --noout '" + svg + "'").c_str()), 0) << svg << " is not well-formed XML";
  std::ifstream in(svg);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::size_t nodes = 0;
  const std::string state_node = "class=\"node\">\n<title>s";
  for (std::size_t at = text.find(state_node); at != std::string::npos; at = text.find(state_node, at + 1)) ++nodes;
  EXPECT_EQ(nodes, static_cast<std::size_t>(g.states()));
  EXPECT_NE(render_dot("digraph { a }", (dir / "plant.jpeg").string()).find("not a figure format"), std::string::npos);

  const std::string bad = (dir / "bad.png").string();
  const std::string why = render_dot("digraph { a -> ", bad);
  EXPECT_NE(why.find("dot exited with status"), std::string::npos) << why;
  EXPECT_FALSE(std::filesystem::exists(bad));

  const std::string path = std::getenv("PATH");
  setenv("PATH", "/nonexistent", 1);
  const std::string missing = render_dot("digraph { a }", bad);
  setenv("PATH", path.c_str(), 1);
  EXPECT_NE(missing.find("Graphviz is not installed"), std::string::npos) << missing;
  EXPECT_FALSE(std::filesystem::exists(bad));
}

}  // namespace
}  // namespace hfc::plots
