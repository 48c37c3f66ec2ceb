// Flight-test figures from the logs of each Section 5.4 scenario: every figure
// is produced, decodes at the requested size, is not blank, shows the plotted
// series' colour where the data says and draws tick labels; CSV logs are
// accepted with a clear error naming a missing or malformed column; several
// logs overlay; the formation video is written and readable.
#include <gtest/gtest.h>

#include "image_checks.hpp"

#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "flight/telemetry_log.hpp"
#include "flight/vehicle_telemetry.hpp"
#include "flight_fixture.hpp"
#include "plots/flight_figures.hpp"

namespace hfc::plots {
namespace {

PartitionOverlay overlay(const flight::GainSet& g) { return partition_overlay(*g.vehicle("follower")->formation); }

using testing::colour_near;

struct Case {
  std::string scenario, gains;
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.scenario; }
class FlightFigures : public ::testing::TestWithParam<Case> {};

TEST_P(FlightFigures, EveryFigureIsDrawnWithItsDataWhereItBelongs) {
  const flight::GainSet& g = testing::loaded_gain_set(GetParam().gains);
  const std::string dir = testing::run_dir("figures_" + GetParam().scenario);
  const flight::RunSummary r = flight::run_scenario(testing::scenario(GetParam().scenario), g, dir);
  const FlightLog follower = read_flight_log(dir + "/follower.log");
  ASSERT_FALSE(follower.tick_us.empty());
  std::vector<FlightLog> logs = {follower};
  if (std::filesystem::exists(dir + "/leader.log")) logs.push_back(read_flight_log(dir + "/leader.log"));  // not for a virtual leader
  const PartitionOverlay part = overlay(g);
  const std::vector<FigureFile> files = flight_figures(logs, part, dir + "/fig", 1200, 800);
  // Every figure in the three formats, PNG first.
  std::vector<std::string> names;
  for (std::size_t i = 0; i < files.size(); ++i) {
    const std::filesystem::path p(files[i].path);
    EXPECT_EQ(p.extension(), i % 3 == 0 ? ".png" : i % 3 == 1 ? ".svg" : ".pdf") << p;
    EXPECT_TRUE(std::filesystem::exists(p)) << p;
    if (i % 3 == 0) names.push_back(p.filename().string());
  }
  std::vector<std::string> expected = {"states.png", "controls.png", "trajectory_xy.png", "distance.png"};
  if (part.spherical) expected.push_back("trajectory_3d.png");
  expected.push_back("tick_histogram.png");
  EXPECT_EQ(names, expected);
  const std::vector<FlightFigure> set = flight_figure_set(logs, part);
  for (const auto& f : files) {
    if (std::filesystem::path(f.path).extension() != ".png") continue;
    const cv::Mat img = cv::imread(f.path);
    ASSERT_FALSE(img.empty()) << f.path;
    const std::string name = std::filesystem::path(f.path).filename().string();
    const auto figure = std::find_if(set.begin(), set.end(), [&](const FlightFigure& x) { return x.file == name; });
    ASSERT_NE(figure, set.end()) << name;
    EXPECT_EQ(img.cols, 1200);
    EXPECT_EQ(img.rows, 800 * std::max(3, figure->rows) / 3) << name << ": 800 px, taller beyond three rows of panels";
    cv::Mat grey;
    cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
    // Not blank: its data add ink to the same figure drawn with every series in white (the same axes, bands and labels).
    std::vector<Panel> frames = figure->panels;
    for (Panel& p : frames)
      for (Series& x : p.series) x.colour = cv::Scalar(255, 255, 255);
    cv::Mat empty;
    cv::cvtColor(render(frames, figure->rows, figure->cols, img.cols, img.rows), empty, cv::COLOR_BGR2GRAY);
    EXPECT_GT(cv::countNonZero(grey < 250) - cv::countNonZero(empty < 250), 2000) << f.path << " looks blank";
    // Tick labels: dark pixels in the left margin of the first panel (x 5 to 65; its frame is at 70).
    EXPECT_GT(cv::countNonZero(grey(cv::Rect(5, 40, 60, 300)) < 100), 30) << f.path;
  }
  // The estimated distance series (colour 0) passes through its data points.
  const FlightFigure& d = *std::find_if(set.begin(), set.end(), [](const FlightFigure& f) { return f.file == "distance.png"; });
  const cv::Mat img = cv::imread(dir + "/fig/distance.png");
  const auto* t = follower.column("t");
  const auto* dist = follower.column("distance");
  const auto* active = follower.column("formation_active");
  int checked = 0;
  for (std::size_t i = 200; i < t->size(); i += t->size() / 7) {
    if ((*active)[i] == 0) continue;
    const cv::Point2d at = data_to_pixel(d.panels, d.rows, d.cols, 1200, 800, 0, (*t)[i], (*dist)[i]);
    EXPECT_TRUE(colour_near(img, at, log_colour(0), 3)) << "t = " << (*t)[i];
    ++checked;
  }
  EXPECT_GE(checked, 5);
  EXPECT_EQ(r.vehicles.size(), logs.size());
}

INSTANTIATE_TEST_SUITE_P(Section54, FlightFigures,
                         ::testing::Values(Case{"section54_fixed_leader", "flight_test_2d"}, Case{"section54_line", "flight_test_2d"},
                                           Case{"section54_circle", "flight_test_2d"}, Case{"section54_3d", "formation_3d"}),
                         [](const auto& info) { return info.param.scenario; });

TEST(FlightLogs, CsvIsAcceptedAndBadColumnsAreNamed) {
  const flight::GainSet& g = testing::loaded_gain_set("flight_test_2d");
  const std::string dir = testing::run_dir("csv");
  flight::run_scenario(testing::scenario("section54_line"), g, dir);
  const std::string csv = dir + "/follower.csv";
  std::ofstream(csv) << flight::telemetry_csv(flight::read_telemetry(dir + "/follower.log"));
  const FlightLog a = read_flight_log(dir + "/follower.log"), b = read_flight_log(csv);
  ASSERT_EQ(a.names, b.names);
  ASSERT_EQ(a.rows(), b.rows());
  EXPECT_EQ(*a.column("distance"), *b.column("distance"));  // shortest round-trip text: the same doubles
  // The binary log carries labels for people (the legend's series names), the CSV names only.
  const flight::NamedUnit& v = g.vehicle("follower")->subsystems[1].states[1];
  ASSERT_EQ(v.role, "v");
  EXPECT_EQ(a.label_of("est_" + v.name), "lateral body velocity " + v.name);
  EXPECT_EQ(b.label_of("est_" + v.name), "est_" + v.name);
  EXPECT_EQ(a.label_of("distance"), "distance");
  const flight::TelemetryRead bin = flight::read_telemetry(dir + "/follower.log");
  // References split into one unit per column (`hfc-fly csv`'s default): the same figures, the same series.
  const std::string split_csv = dir + "/split.csv";
  std::ofstream(split_csv) << flight::telemetry_csv(flight::split_reference_columns(bin));
  FlightLog split_log = read_flight_log(split_csv);
  split_log.tick_us = a.tick_us;  // the tick times come from the log's .ticks file, not its columns
  const auto from_log = flight_figure_set({a}, {}), from_split = flight_figure_set({split_log}, {});
  ASSERT_EQ(from_split.size(), from_log.size());
  for (std::size_t k = 0; k < from_log.size(); ++k) {
    EXPECT_EQ(from_split[k].file, from_log[k].file);
    ASSERT_EQ(from_split[k].panels.size(), from_log[k].panels.size()) << from_log[k].file;
    for (std::size_t i = 0; i < from_log[k].panels.size(); ++i)
      EXPECT_EQ(from_split[k].panels[i].series.size(), from_log[k].panels[i].series.size()) << from_log[k].file << " panel " << i;
  }
  // A header of identifiers with the legend beside it (`hfc-fly csv --header names --out`): the units and labels come from the legend.
  const std::string bare = dir + "/bare.csv";
  std::ofstream(bare) << flight::telemetry_csv(bin, false);
  const FlightLog no_units = read_flight_log(bare);
  EXPECT_EQ(no_units.units, std::vector<std::string>(a.names.size(), ""));
  std::ofstream(bare + ".json") << flight::telemetry_legend_json(bin.fields, {});
  const FlightLog c = read_flight_log(bare);
  EXPECT_EQ(c.names, a.names);
  EXPECT_EQ(c.units, a.units);
  EXPECT_EQ(c.label_of("est_" + v.name), "lateral body velocity " + v.name);
  EXPECT_EQ(*c.column("distance"), *a.column("distance"));
  // A legend that disagrees with its CSV is refused, naming the field.
  std::string legend = flight::telemetry_legend_json(bin.fields, {});
  legend.replace(legend.find("\"unit\":\"s\""), 10, "\"unit\":\"h\"");
  std::ofstream(csv + ".json") << legend;  // beside the CSV whose header says t [s]
  try {
    read_flight_log(csv);
    ADD_FAILURE() << "a legend giving t in h beside a header giving s was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("/columns/0/unit: \"h\", the CSV's header says \"s\""), std::string::npos) << e.what();
  }
  std::ofstream(bare + ".json") << flight::telemetry_legend_json({{"t", "s"}}, {});
  EXPECT_THROW(read_flight_log(bare), std::invalid_argument);
  std::ofstream(dir + "/no_t.csv") << "time [s],x [m]\n0,1\n";
  std::ofstream(dir + "/bad.csv") << "t [s],x [m]\n0,1\n0.02,abc\n";
  std::ofstream(dir + "/short.csv") << "t [s],x [m]\n0,1\n0.02\n";
  auto error = [](const std::string& f) {
    try {
      read_flight_log(f);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error(dir + "/no_t.csv").find("no column \"t\""), std::string::npos);
  EXPECT_NE(error(dir + "/bad.csv").find("row 3, column \"x\": not a number: \"abc\""), std::string::npos) << error(dir + "/bad.csv");
  EXPECT_NE(error(dir + "/short.csv").find("row 3 has 1 values"), std::string::npos);
}

TEST(FlightLogs, TwoRunsOverlayAndTheFormationVideoIsWritten) {
  const flight::GainSet& g = testing::loaded_gain_set("flight_test_2d");
  const std::string dir = testing::run_dir("overlay");
  flight::Scenario s = testing::scenario("section54_line");
  flight::run_scenario(s, g, dir + "/a");
  s.sil.seed = 7;
  flight::run_scenario(s, g, dir + "/b");
  FlightLog a = read_flight_log(dir + "/a/follower.log"), b = read_flight_log(dir + "/b/follower.log");
  a.label = "seed 1", b.label = "seed 7";
  const auto set = flight_figure_set({a, b}, overlay(g));
  const auto& d = *std::find_if(set.begin(), set.end(), [](const FlightFigure& f) { return f.file == "distance.png"; });
  ASSERT_EQ(d.panels[0].series.size(), 4u);  // estimated and true, per run
  EXPECT_EQ(d.panels[0].series[0].label, "seed 1: estimated");
  EXPECT_EQ(d.panels[0].series[2].label, "seed 7: estimated");
  const std::string video = dir + "/formation.avi";
  formation_video(a, overlay(g), video, 20, 10, 400);
  cv::VideoCapture cap(video);
  ASSERT_TRUE(cap.isOpened());
  int frames = 0;
  for (cv::Mat f; cap.read(f); ++frames) ASSERT_EQ(f.cols, 400);
  EXPECT_GE(frames, 55);  // 120 s at 20 x real time, 10 frames per second
  EXPECT_THROW(formation_video(read_flight_log(dir + "/a/leader.log"), overlay(g), dir + "/x.avi"), std::invalid_argument);
}

// hfc-fly run --compare's two logs of one vehicle overlay with the plant in their labels.
TEST(FlightLogs, TheSameVehicleOnBothPlantsOverlaysLabelledByPlant) {
  const flight::GainSet& g = testing::loaded_gain_set("flight_test_2d");
  const std::string dir = testing::run_dir("plants_overlay");
  flight::Scenario s = testing::scenario("section54_line");
  s.plant = flight::PlantKind::Linear;
  flight::run_scenario(s, g, dir + "/linear");
  s.plant = flight::PlantKind::Nonlinear;
  flight::run_scenario(s, g, dir + "/nonlinear");
  std::vector<FlightLog> logs{read_flight_log(dir + "/linear/follower.log"), read_flight_log(dir + "/nonlinear/follower.log"),
                              read_flight_log(dir + "/nonlinear/leader.log")};
  label_logs_apart(logs);
  EXPECT_EQ(logs[0].label, "linear/follower");
  EXPECT_EQ(logs[1].label, "nonlinear/follower");
  EXPECT_EQ(logs[2].label, "leader");  // not shared: left as it is
  const auto set = flight_figure_set({logs[0], logs[1]}, overlay(g));
  const auto& d = *std::find_if(set.begin(), set.end(), [](const FlightFigure& f) { return f.file == "distance.png"; });
  ASSERT_EQ(d.panels[0].series.size(), 4u);
  EXPECT_EQ(d.panels[0].series[0].label, "linear/follower: estimated");
  EXPECT_EQ(d.panels[0].series[2].label, "nonlinear/follower: estimated");
}

// Issue 18: N vehicles of one run. The formation seen from above and every
// pair's separation, recomputed from the logs, equal to what the run summary
// judged; the limit drawn where one is given; logs of another run never paired.
TEST(FlightFigures, SeveralVehiclesGetTheFormationFromAboveAndEveryPairsSeparation) {
  const std::string dir = testing::run_dir("figures_wedge");
  const flight::RunSummary r = flight::run_scenario(testing::scenario("wedge_4_line"), testing::loaded_gain_set("wedge_4"), dir);
  std::vector<FlightLog> logs;
  for (const char* id : {"leader", "f1", "f2", "f3", "f4"}) logs.push_back(read_flight_log(dir + "/" + id + ".log"));
  const std::vector<PairSeparationSeries> pairs = pair_separations(logs);
  ASSERT_EQ(pairs.size(), r.pairs.size());
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    EXPECT_EQ(pairs[i].a, r.pairs[i].a);
    EXPECT_EQ(pairs[i].b, r.pairs[i].b);
    EXPECT_NEAR(pairs[i].min_m, r.pairs[i].min_true_separation_m, 1e-9) << pairs[i].a << "-" << pairs[i].b;
    EXPECT_NEAR(pairs[i].t_min_s, r.pairs[i].t_s, 1e-9);
  }
  FlightFigureOptions o;
  o.separation_limit_m = 3;
  const auto set = flight_figure_set(logs, {}, o);
  auto figure = [&](const std::string& file) -> const FlightFigure* {
    const auto it = std::find_if(set.begin(), set.end(), [&](const FlightFigure& f) { return f.file == file; });
    return it == set.end() ? nullptr : &*it;
  };
  const FlightFigure* sep = figure("separation.png");
  ASSERT_NE(sep, nullptr);
  ASSERT_EQ(sep->panels.size(), 2u);
  const Series& least = sep->panels[0].series.at(0);
  const double least_min = *std::min_element(least.y.begin(), least.y.end());
  double summary_min = 1e300;
  for (const auto& p : r.pairs) summary_min = std::min(summary_min, p.min_true_separation_m);
  EXPECT_NEAR(least_min, summary_min, 1e-9);
  EXPECT_EQ(sep->panels[0].hlines, std::vector<double>{3});
  EXPECT_EQ(sep->panels[1].series.size(), kSeriesPerPanel);  // the four closest of ten
  EXPECT_NE(sep->panels[1].title.find("every other pair at least"), std::string::npos);
  const FlightFigure* top = figure("formation_top.png");
  ASSERT_NE(top, nullptr);
  // Five tracks, the final positions, and four slots: each follower's estimate less its relative position.
  ASSERT_EQ(top->panels[0].series.size(), 7u);
  EXPECT_EQ(top->panels[0].series[5].x.size(), 5u);
  ASSERT_EQ(top->panels[0].series[6].x.size(), 4u);
  const flight::GainSet& g = testing::loaded_gain_set("wedge_4");
  const FlightLog& f1 = logs[1];  // its view of the leader: the slot is the leader as received plus f1's offset
  const Eigen::Vector3d slot_offset = g.vehicle("f1")->formation->desired_offset_m;
  EXPECT_NEAR(top->panels[0].series[6].y[0] - f1.column("leader_x")->back(), slot_offset.x(), 1e-6);
  EXPECT_NEAR(top->panels[0].series[6].x[0] - f1.column("leader_y")->back(), slot_offset.y(), 1e-6);
  // A two-vehicle run without a limit: neither figure. Another run's log is never paired.
  const auto two = flight_figure_set({logs[0], logs[1]}, {});
  EXPECT_TRUE(std::none_of(two.begin(), two.end(), [](const FlightFigure& f) { return f.file == "separation.png"; }));
  // With a declared obstacle the two get the view from above, the obstacle's outline on its radius.
  FlightFigureOptions with_obstacle;
  with_obstacle.obstacles.push_back({"mast", 55, -15, 3});
  const auto two_obstacle = flight_figure_set({logs[0], logs[1]}, {}, with_obstacle);
  const auto top2 = std::find_if(two_obstacle.begin(), two_obstacle.end(), [](const FlightFigure& f) { return f.file == "formation_top.png"; });
  ASSERT_NE(top2, two_obstacle.end());
  const Series& outline = top2->panels[0].series.back();
  EXPECT_NE(outline.label.find("obstacle mast"), std::string::npos) << outline.label;
  ASSERT_GT(outline.x.size(), 8u);
  for (std::size_t i = 0; i < outline.x.size(); ++i) EXPECT_NEAR(std::hypot(outline.y[i] - 55, outline.x[i] + 15), 3, 1e-12) << i;
  const std::string other = testing::run_dir("figures_wedge_other");
  flight::run_scenario(testing::scenario("wedge_4_line"), testing::loaded_gain_set("wedge_4"), other);
  std::vector<FlightLog> mixed = {logs[0], logs[1], read_flight_log(other + "/f2.log")};
  EXPECT_EQ(pair_separations(mixed).size(), 1u);
}

// A reconfiguration seen in the leader's frame: every follower's track, and the
// slots it was given once a second, from the gain set's to the mission's last
// (data/scenarios/wedge_4_line_abreast.json: the wedge into a line abreast).
TEST(FlightFigures, TheLeadersFrameShowsTheSlotsAReconfigurationGave) {
  const std::string dir = testing::run_dir("figures_reconfigure");
  const flight::Scenario s = testing::scenario("wedge_4_line_abreast");
  const flight::GainSet& g = testing::loaded_gain_set("wedge_4");
  const flight::RunSummary r = flight::run_scenario(s, g, dir);
  std::vector<FlightLog> logs;
  for (const char* id : {"leader", "f1", "f2", "f3", "f4"}) logs.push_back(read_flight_log(dir + "/" + id + ".log"));
  const auto set = flight_figure_set(logs, {});
  const auto it = std::find_if(set.begin(), set.end(), [](const FlightFigure& f) { return f.file == "formation_relative.png"; });
  ASSERT_NE(it, set.end());
  const std::vector<Series>& series = it->panels.at(0).series;
  ASSERT_EQ(series.size(), 6u);  // four tracks, the slots given, the reference
  const Series& given = series[4];
  EXPECT_EQ(series[5].label, "reference");  // the leader here; in a chain the follower ahead
  // Every follower's first slot is its gain-set offset, its last the mission's final one (in-process, the
  // leader state flown is the one logged: exact to rounding).
  auto has = [&](const Eigen::Vector2d& p) {
    for (std::size_t i = 0; i < given.x.size(); ++i)
      if (std::hypot(given.y[i] - p.x(), given.x[i] - p.y()) < 1e-6) return true;
    return false;
  };
  for (const char* id : {"f1", "f2", "f3", "f4"}) {
    SCOPED_TRACE(id);
    EXPECT_TRUE(has(g.vehicle(id)->formation->desired_offset_m.head<2>()));
    const auto v = std::find_if(r.vehicles.begin(), r.vehicles.end(), [&](const auto& x) { return x.id == id; });
    ASSERT_NE(v, r.vehicles.end());
    ASSERT_FALSE(v->reconfigurations.empty());
    EXPECT_TRUE(has(v->reconfigurations.back().offset_m.head<2>()));
  }
  // Once a second while in formation (from the mission's start at 1 s) for each of four followers.
  EXPECT_NEAR(static_cast<double>(given.x.size()), 4 * (s.duration_s - 1), 8);
  // The tracks are the followers' estimates less the leader as received.
  const Series& f1 = series[0];
  const auto& ex = *logs[1].column("est_x");
  const auto& lx = *logs[1].column("leader_x");
  EXPECT_NEAR(f1.y.back(), ex.back() - lx.back(), 1e-12);
}

TEST(FlightFigures, EveryRingOfThePartitionIsLabelledWithItsRadiusOnIt) {
  PartitionOverlay o;
  o.present = true, o.R_m = 12, o.rings = 3, o.sectors = 8;
  const std::vector<Note> n = ring_labels(o);
  ASSERT_EQ(n.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(n[static_cast<std::size_t>(i)].text, std::to_string(4 * (i + 1)) + " m");
    EXPECT_NEAR(std::hypot(n[static_cast<std::size_t>(i)].x, n[static_cast<std::size_t>(i)].y), 4.0 * (i + 1), 1e-12);  // on its ring
    EXPECT_NEAR(std::atan2(n[static_cast<std::size_t>(i)].x, n[static_cast<std::size_t>(i)].y), 3.14159265358979 / 8, 1e-12);  // between rays
  }
  EXPECT_TRUE(ring_labels(PartitionOverlay{}).empty());
  // In the figure set: the relative-trajectory panel carries them.
  const std::string dir = testing::run_dir("ring_labels");
  flight::Scenario sc = testing::scenario("section54_line");
  sc.duration_s = 20;
  flight::run_scenario(sc, testing::loaded_gain_set("flight_test_2d"), dir);
  const PartitionOverlay part = partition_overlay(*testing::loaded_gain_set("flight_test_2d").vehicle("follower")->formation);
  bool found = false;
  for (const FlightFigure& f : flight_figure_set({read_flight_log(dir + "/follower.log")}, part))
    for (const Panel& p : f.panels)
      if (p.title.find("over the partition") != std::string::npos) found = p.notes.size() == static_cast<std::size_t>(part.rings);
  EXPECT_TRUE(found) << "no relative-trajectory panel with one label per ring";
}

// The line scenario's follower, 20 s, flown once for the naming tests.
const FlightLog& short_follower_log() {
  static const FlightLog log = [] {
    const std::string dir = testing::run_dir("series_names");
    flight::Scenario sc = testing::scenario("section54_line");
    sc.duration_s = 20;
    flight::run_scenario(sc, testing::loaded_gain_set("flight_test_2d"), dir);
    return read_flight_log(dir + "/follower.log");
  }();
  return log;
}

const FlightFigure& named(const std::vector<FlightFigure>& set, const std::string& file) {
  const auto at = std::find_if(set.begin(), set.end(), [&](const FlightFigure& f) { return f.file == file; });
  if (at == set.end()) throw std::runtime_error("no " + file);
  return *at;
}

TEST(FlightFigures, SeriesAreNamedForPeopleWithTheirUnitsAndAPanelHoldsAFew) {
  const FlightLog& log = short_follower_log();
  for (const std::size_t overlaid : {1, 2}) {
    const std::vector<FlightLog> logs(overlaid, log);
    const auto set = flight_figure_set(logs, {});
    const FlightFigure& states = named(set, "states.png");
    std::size_t series = 0;
    for (const Panel& p : states.panels) {
      EXPECT_LE(p.series.size(), kSeriesPerPanel) << p.title << " with " << logs.size() << " log(s)";
      for (const Series& s : p.series) {
        ++series;
        EXPECT_EQ(s.label.find("est_"), std::string::npos) << s.label;
        EXPECT_EQ(s.label.find("true_"), std::string::npos) << s.label;
        EXPECT_TRUE(!s.label.empty() && s.label.back() == ')') << s.label << ": no unit";
      }
    }
    // Every state of the model is drawn (3 positions x estimated and true, the heading, 11 model states), once per log.
    EXPECT_EQ(series, (3 * 2 + 1 + 11) * logs.size());
    EXPECT_EQ(states.rows, static_cast<int>((states.panels.size() + 1) / 2));
  }
  const auto single = flight_figure_set({log}, {});
  const FlightFigure& one = named(single, "states.png");
  std::vector<std::string> labels;
  for (const Panel& p : one.panels)
    for (const Series& s : p.series) labels.push_back(s.label);
  for (const std::string expected : {"north x, estimated (m)", "north x, true (m)", "heading psi, estimated (rad)",
                                     "lateral body velocity V_yb (m/s)"})
    EXPECT_NE(std::find(labels.begin(), labels.end(), expected), labels.end()) << expected;
  EXPECT_TRUE(std::any_of(one.panels.begin(), one.panels.end(), [](const Panel& p) { return p.title == "angular rates"; }));
}

TEST(FlightFigures, DegreesDrawAnglesRatesAndServoLimitsInDegrees) {
  const FlightLog& log = short_follower_log();
  const auto rad = flight_figure_set({log}, {}), deg = flight_figure_set({log}, {}, FlightFigureOptions{true});
  const double k = 180 / 3.14159265358979323846;
  const FlightFigure &sr = named(rad, "states.png"), &sd = named(deg, "states.png");
  ASSERT_EQ(sr.panels.size(), sd.panels.size());
  for (std::size_t i = 0; i < sr.panels.size(); ++i) {
    const Panel &a = sr.panels[i], &b = sd.panels[i];
    const bool angular = a.y.label.find("rad") != std::string::npos;
    EXPECT_EQ(b.y.label.find("rad"), std::string::npos) << b.y.label;
    ASSERT_EQ(a.series.size(), b.series.size());
    for (std::size_t j = 0; j < a.series.size(); ++j)
      for (std::size_t n = 0; n < a.series[j].y.size(); n += 97)
        EXPECT_DOUBLE_EQ(b.series[j].y[n], (angular ? k : 1.0) * a.series[j].y[n]) << a.series[j].label;
  }
  const FlightFigure& servos = named(deg, "controls.png");
  ASSERT_FALSE(servos.panels.empty());
  EXPECT_NEAR(servos.panels[0].hlines.at(1), 0.5 * k, 1e-12);
  EXPECT_NE(servos.panels[0].y.label.find("(deg)"), std::string::npos) << servos.panels[0].y.label;
}

TEST(FlightFigures, EveryVehiclesFlightModesShadeItsOwnStrip) {
  // Two vehicles, one hovering (mode 4) and one in velocity control (mode 5), overlaid.
  const std::string dir = testing::run_dir("mode_strips");
  for (const auto& [name, mode] : {std::pair<std::string, int>{"hovering", 4}, {"moving", 5}}) {
    std::ofstream f(dir + "/" + name + ".csv");
    f << "t [s],coordination_mode [enum],est_x [m],est_y [m],est_z [m]\n";
    for (int i = 0; i <= 100; ++i) f << 0.1 * i << "," << mode << "," << 0.01 * i << ",0,10\n";
  }
  const std::vector<FlightLog> logs{read_flight_log(dir + "/hovering.csv"), read_flight_log(dir + "/moving.csv")};
  const Panel* p = nullptr;
  const auto set = flight_figure_set(logs, {});
  for (const FlightFigure& f : set)
    for (const Panel& q : f.panels)
      if (!q.bands.empty() && !p) p = &q;
  ASSERT_NE(p, nullptr) << "no panel with mode bands";
  ASSERT_EQ(p->bands.size(), 2u);
  EXPECT_EQ(p->bands[0].top, 0.0);
  EXPECT_EQ(p->bands[0].bottom, 0.5);
  EXPECT_EQ(p->bands[1].top, 0.5);
  EXPECT_EQ(p->bands[1].bottom, 1.0);
  EXPECT_NE(p->bands[0].label.find("hovering"), std::string::npos) << p->bands[0].label;
  EXPECT_NE(p->bands[1].label.find("moving"), std::string::npos) << p->bands[1].label;
  EXPECT_NE(p->bands[0].colour, p->bands[1].colour);
  // Drawn so: the upper half in the first vehicle's shade, the lower in the second's.
  Panel bare = *p;
  bare.series.clear();
  bare.hlines.clear();
  for (Band& b : bare.bands) b.label.clear();
  bare.x.min = 0, bare.x.max = 10;  // the flight's 10 s (no series left to set the range)
  bare.y.min = 0, bare.y.max = 1;   // so that data y 0.75 is a quarter of the height from the top
  const cv::Mat img = render({bare}, 1, 1, 800, 600);
  EXPECT_TRUE(colour_near(img, data_to_pixel({bare}, 1, 1, 800, 600, 0, 3.3, 0.75), p->bands[0].colour, 1, 3));
  EXPECT_TRUE(colour_near(img, data_to_pixel({bare}, 1, 1, 800, 600, 0, 3.3, 0.25), p->bands[1].colour, 1, 3));
}

TEST(FlightFigures, TickTimesFallInLogBinsSoOneSlowTickCannotHideTheRest) {
  // 6000 ordinary ticks near 1 us and one of 1000 us: in 40 linear bins every
  // ordinary tick shares the first bar (the figure once showed one bar).
  std::vector<double> t;
  for (int i = 0; i < 6000; ++i) t.push_back(0.8 + 0.4 * (i % 100) / 100.0);
  t.push_back(1000);
  t.push_back(0);                                         // not counted
  t.push_back(std::numeric_limits<double>::quiet_NaN());  // not counted
  const Histogram h = log_histogram(t, 40);
  ASSERT_EQ(h.edges.size(), 41u);
  ASSERT_EQ(h.counts.size(), 40u);
  EXPECT_EQ(h.edges.front(), 0.8);
  EXPECT_EQ(h.edges.back(), 1000.0);
  for (std::size_t b = 1; b + 1 < h.edges.size(); ++b)  // geometric: equal ratios
    EXPECT_NEAR(h.edges[b + 1] / h.edges[b], h.edges[1] / h.edges[0], 1e-9);
  double total = 0, fullest = 0;
  int occupied = 0;
  for (double c : h.counts) total += c, fullest = std::max(fullest, c), occupied += c > 0;
  EXPECT_EQ(total, 6001.0);
  EXPECT_LT(fullest, 6000.0) << "the ordinary ticks spread over more than one bin";
  EXPECT_GE(occupied, 3);
  EXPECT_EQ(h.counts.back(), 1.0);  // the slow tick, alone in the last bin
  // Each value in the bin whose edges hold it.
  double in_first = 0;
  for (double x : t)
    if (x >= h.edges[0] && x < h.edges[1]) in_first += 1;
  EXPECT_EQ(h.counts[0], in_first);
  EXPECT_TRUE(log_histogram({}, 40).counts.empty());
  EXPECT_EQ(log_histogram({5, 5, 5}, 10).counts[0], 3.0);
}

}  // namespace
}  // namespace hfc::plots
