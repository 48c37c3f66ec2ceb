// The vector back end (issue 17): the same figure description drawn as SVG and
// PDF. Each is checked by a tool that did not write it: xmllint parses the SVG
// and counts its parts, headless Chromium rasterises it, poppler's pdfinfo /
// pdftotext / pdftoppm read the PDF; both rasterisations are compared with
// render()'s own raster pixel by pixel.
#include <gtest/gtest.h>

#include "image_checks.hpp"
#include "sample_panels.hpp"
#include "tool_output.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <iterator>
#include <random>
#include <regex>
#include <string>

#include "plots/figure.hpp"

namespace hfc::plots {
namespace {

namespace fs = std::filesystem;
using testing::colour_near;

using testing::poppler_field;
using testing::shell_output;

std::string without_spaces(std::string s) {
  s.erase(std::remove_if(s.begin(), s.end(), [](char c) { return c == ' ' || c == '\n'; }), s.end());
  return s;
}

fs::path scratch() {
  const fs::path d = fs::temp_directory_path() / ("hfc_vector_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

// A figure with every kind of mark: two panels, a log axis, a band, a dashed
// line, markers, arrows, a note and a legend.
std::vector<Panel> sample_figure() {
  Panel a = testing::ramp_panel("ramp and band");
  a.bands.push_back({2, 4, "hover", cv::Scalar(200, 235, 200)});
  a.notes.push_back({7, 2, "note", 0.4});
  Panel b;
  b.title = "log";
  b.x.log = b.y.log = true;
  b.series.push_back({"markers", {0.01, 1, 100}, {1e-3, 1e-1, 10}, cv::Scalar(220, 0, 0), 3, false});
  Series quiver{"", {0.1}, {1}, cv::Scalar(20, 140, 20), 2, false};
  quiver.u = {0.5};
  quiver.v = {0.5};
  b.series.push_back(quiver);
  return {a, b};
}

constexpr int kW = 1000, kH = 400;

// How two rasterisations of a figure differ: the mean absolute difference per
// channel, and the pixels of solid differences, those differing by more than 64
// grey levels whose 3 x 3 neighbourhood does too. Two rasterisers differ in
// anti-aliased edges and glyph hinting, one or two pixels wide, which the
// neighbourhood test removes; a missing mark (a marker, a glyph's body, a line
// two pixels wide) stays.
struct Difference {
  double mean;
  int solid;
};
Difference difference(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  const cv::Scalar m = cv::mean(d);
  cv::Mat big;
  cv::cvtColor(d, big, cv::COLOR_BGR2GRAY);
  cv::threshold(big, big, 64, 255, cv::THRESH_BINARY);
  cv::erode(big, big, cv::Mat::ones(3, 3, CV_8U));
  return {(m[0] + m[1] + m[2]) / 3, cv::countNonZero(big)};
}

TEST(VectorFigures, SvgIsAWellFormedDocumentWithTheSeriesColoursAndTheTextAsGlyphs) {
  ASSERT_EQ(std::system("command -v xmllint > /dev/null"), 0) << "xmllint is not installed (scripts/install-deps.sh: libxml2-utils)";
  const auto panels = sample_figure();
  const std::string f = (scratch() / "sample.svg").string();
  save_svg(f, panels, 1, 2, kW, kH);
  EXPECT_FALSE(fs::exists(f + ".tmp"));
  EXPECT_EQ(shell_output("xmllint --noout '" + f + "' && echo well-formed"), "well-formed\n");
  auto xpath = [&](const std::string& q) { return shell_output("xmllint --xpath '" + q + "' '" + f + "'"); };
  EXPECT_EQ(xpath("string(/*[local-name()=\"svg\"]/@width)"), std::to_string(kW) + "px\n");
  EXPECT_EQ(xpath("string(/*[local-name()=\"svg\"]/@height)"), std::to_string(kH) + "px\n");
  // The red series is a stroked path in its own colour (cairo writes percentages of 255).
  const std::string styles = xpath("//*[local-name()=\"path\"]/@style");
  EXPECT_NE(styles.find("stroke:rgb(86.27451%,0%,0%)"), std::string::npos) << styles.substr(0, 400);
  // The markers: filled in theirs.
  EXPECT_NE(styles.find("fill:rgb(0%,0%,86.27451%)"), std::string::npos);
  // Text is drawn with the font's glyphs: one <use> per character drawn, so at
  // least the titles, axis labels, legend and note, without their spaces.
  std::size_t characters = 0;
  for (const std::string s : {"rampandband", "time(s)", "value(m)", "log", "y=x", "markers", "note", "hover"}) characters += s.size();
  const int uses = std::atoi(xpath("count(//*[local-name()=\"use\"])").c_str());
  EXPECT_GE(uses, static_cast<int>(characters));
  // Deterministic: the same figure, the same bytes but for the id cairo numbers its surfaces with (a process-wide count).
  const std::string again = (scratch() / "again.svg").string();
  save_svg(again, panels, 1, 2, kW, kH);
  auto without_surface_ids = [](const std::string& file) {
    std::ifstream in(file);
    const std::string svg((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return std::regex_replace(svg, std::regex("surface[0-9]+"), "surface");
  };
  EXPECT_EQ(without_surface_ids(f), without_surface_ids(again));
  EXPECT_THROW(save_svg("/nonexistent-dir/x.svg", panels, 1, 2, kW, kH), std::runtime_error);
}

TEST(VectorFigures, SvgRasterisedByChromiumLooksLikeTheRaster) {
  ASSERT_EQ(std::system("command -v chromium > /dev/null"), 0) << "chromium is not installed (scripts/install-deps.sh installs it)";
  const auto panels = sample_figure();
  const fs::path dir = scratch();
  const std::string svg = (dir / "look.svg").string(), shot = (dir / "look_chromium.png").string();
  save_svg(svg, panels, 1, 2, kW, kH);
  // The SVG as the only content of a page of its size.
  const std::string page = (dir / "look.html").string();
  std::ofstream(page) << "<!DOCTYPE html><html><body style=\"margin:0\"><img src=\"look.svg\" style=\"display:block\"></body></html>";
  shell_output("chromium --headless --no-sandbox --disable-gpu --hide-scrollbars --force-device-scale-factor=1 --window-size=" +
        std::to_string(kW) + "," + std::to_string(kH) + " --screenshot='" + shot + "' 'file://" + page + "'");
  const cv::Mat chromium = cv::imread(shot);
  ASSERT_FALSE(chromium.empty()) << "no screenshot from chromium";
  ASSERT_EQ(chromium.cols, kW);
  ASSERT_EQ(chromium.rows, kH);
  const cv::Mat raster = render(panels, 1, 2, kW, kH);
  // The same marks in the same places: the two rasterisers differ only in
  // anti-aliased edges (measured: mean 0.39 grey levels, no solid difference;
  // pdftoppm below 0.49 and none). Three markers and a note missing make 37
  // solid pixels; the figure one pixel to the right, a mean of 3.5.
  const Difference seen = difference(raster, chromium);
  EXPECT_LT(seen.mean, 1.5) << "mean absolute difference per channel";
  EXPECT_LT(seen.solid, 10) << "pixels of solid differences";
  // The bounds tell figures apart: the figure without its markers and its note,
  // or shifted by a pixel, is outside them.
  auto fewer = panels;
  fewer[1].series.erase(fewer[1].series.begin());
  fewer[0].notes.clear();
  const Difference without = difference(raster, render(fewer, 1, 2, kW, kH));
  cv::Mat shifted;
  cv::warpAffine(raster, shifted, cv::Mat(cv::Matx23d(1, 0, 1, 0, 1, 0)), raster.size(), cv::INTER_NEAREST, cv::BORDER_REPLICATE);
  const Difference moved = difference(raster, shifted);
  std::printf("raster vs chromium: mean %.3f, %d solid; without markers and note: %.3f, %d; shifted 1 px: %.3f, %d\n", seen.mean,
              seen.solid, without.mean, without.solid, moved.mean, moved.solid);
  EXPECT_TRUE(without.mean >= 1.5 || without.solid >= 10);
  EXPECT_TRUE(moved.mean >= 1.5 || moved.solid >= 10);
  for (double v : {1.0, 5.0, 9.0}) EXPECT_TRUE(colour_near(chromium, data_to_pixel(panels, 1, 2, kW, kH, 0, v, v), panels[0].series[0].colour));
}

TEST(VectorFigures, PdfIsOnePageWithTheTextExtractableAndRendersLikeTheRaster) {
  for (const char* tool : {"pdfinfo", "pdftotext", "pdftoppm"})
    ASSERT_EQ(std::system((std::string("command -v ") + tool + " > /dev/null").c_str()), 0)
        << tool << " is not installed (scripts/install-deps.sh: poppler-utils)";
  const auto panels = sample_figure();
  const fs::path dir = scratch();
  const std::string pdf = (dir / "sample.pdf").string();
  save_pdf(pdf, panels, 1, 2, kW, kH);
  EXPECT_FALSE(fs::exists(pdf + ".tmp"));
  const std::string info = shell_output("pdfinfo '" + pdf + "'");
  EXPECT_EQ(poppler_field(info, "Pages"), "1") << info;
  EXPECT_EQ(poppler_field(info, "Page size"), "750 x 300 pts") << info;  // 96 px per inch
  const std::string fonts = shell_output("pdffonts '" + pdf + "'");
  EXPECT_NE(fonts.find("DejaVuSans"), std::string::npos) << fonts;
  // pdftotext's word spacing is a guess from glyph gaps ("y = x" comes back as "y=x"): compare without spaces.
  const std::string text = without_spaces(shell_output("pdftotext '" + pdf + "' -"));
  for (const char* s : {"ramp and band", "time (s)", "value (m)", "y = x", "markers", "hover", "note"})
    EXPECT_NE(text.find(without_spaces(s)), std::string::npos) << s << " not in:\n" << text;
  shell_output("pdftoppm -r 96 -png -singlefile '" + pdf + "' '" + (dir / "sample_page").string() + "'");
  const cv::Mat page = cv::imread((dir / "sample_page.png").string());
  ASSERT_FALSE(page.empty()) << "pdftoppm rendered nothing";
  ASSERT_EQ(page.cols, kW);
  ASSERT_EQ(page.rows, kH);
  const Difference seen = difference(render(panels, 1, 2, kW, kH), page);
  std::printf("raster vs pdftoppm: mean %.3f, %d solid\n", seen.mean, seen.solid);
  EXPECT_LT(seen.mean, 1.5);
  EXPECT_LT(seen.solid, 10);
}

// Lines through thousands of points are drawn through a few per pixel column:
// over random walks (time series and x-y tracks, thin and thick), the raster
// equals the one drawn through every point up to anti-aliasing.
TEST(VectorFigures, ReducedLinesDrawTheSamePixelsAsEveryPoint) {
  std::mt19937 rng(20261217);
  std::normal_distribution<double> step(0, 1);
  for (int trial = 0; trial < 6; ++trial) {
    Panel p;
    Series s{"walk", {}, {}, cv::Scalar(200, 30, 30), trial % 2 ? 2 : 1, true};
    double x = 0, y = 0;
    for (int i = 0; i < 15001; ++i) {
      x = trial < 3 ? 0.02 * i : x + step(rng);  // a time series, then an x-y track
      y += step(rng);
      s.x.push_back(x), s.y.push_back(y);
    }
    p.series.push_back(s);
    Panel every = p;
    every.series[0].reduce = false;
    const cv::Mat reduced = render({p}, 1, 1, kW, kH), full = render({every}, 1, 1, kW, kH);
    const Difference d = difference(reduced, full);
    EXPECT_LT(d.mean, 0.5) << "trial " << trial;
    EXPECT_EQ(d.solid, 0) << "trial " << trial;
  }
  // The reduction itself: per column the first, lowest, highest and last, in order.
  const std::vector<cv::Point2d> column = {{3.1, 5}, {3.2, 9}, {3.5, 1}, {3.9, 4}, {4.2, 4}};
  const std::vector<cv::Point2d> kept = pixel_column_reduce(column);
  ASSERT_EQ(kept.size(), 5u);  // 3.1 first, 3.2 highest, 3.5 lowest, 3.9 last; then column 4
  EXPECT_EQ(pixel_column_reduce({{3.1, 5}, {3.2, 6}, {3.3, 7}, {3.4, 8}, {3.5, 9}, {3.6, 10}}).size(), 2u);  // first and last
}

// Data everywhere in the plot: no place inside covers none, so the plot
// narrows and the legend stands right of it; every data point stays visible.
TEST(VectorFigures, ALegendThatWouldCoverDataAnywhereStandsBesideThePlot) {
  Panel p;
  Series grid{"a grid of markers over the whole plot", {}, {}, cv::Scalar(30, 140, 30), 2, false};
  for (int i = 0; i <= 40; ++i)
    for (int j = 0; j <= 20; ++j) grid.x.push_back(i), grid.y.push_back(j);
  p.series.push_back(grid);
  const cv::Mat img = render({p}, 1, 1, kW, kH);
  for (double x : {0.0, 20.0, 40.0})
    for (double y : {0.0, 10.0, 20.0}) EXPECT_TRUE(colour_near(img, data_to_pixel({p}, 1, 1, kW, kH, 0, x, y), grid.colour)) << x << ", " << y;
  // The legend's marker right of the rightmost data, inside the figure.
  const double right = data_to_pixel({p}, 1, 1, kW, kH, 0, 40, 20).x;
  EXPECT_LT(right, kW - 200);
  cv::Mat beside;
  cv::inRange(img(cv::Rect(int(right) + 12, 0, kW - int(right) - 12, kH)), grid.colour - cv::Scalar::all(30), grid.colour + cv::Scalar::all(30), beside);
  EXPECT_GT(cv::countNonZero(beside), 10) << "no legend marker beside the plot";
  // With room inside (data in one corner only) the legend stays inside and the plot keeps its width.
  Panel sparse;
  sparse.series.push_back({"one corner", {0, 1}, {0, 1}, cv::Scalar(30, 140, 30), 2, true});
  sparse.series[0].x.push_back(10), sparse.series[0].y.push_back(0.5);
  Panel unlabelled = sparse;
  unlabelled.series[0].label.clear();  // no legend at all
  EXPECT_EQ(data_to_pixel({sparse}, 1, 1, kW, kH, 0, 10, 0.5), data_to_pixel({unlabelled}, 1, 1, kW, kH, 0, 10, 0.5));
  Panel grid_unlabelled = p;
  grid_unlabelled.series[0].label.clear();  // the dense grid without a legend: the full width
  EXPECT_LT(right, data_to_pixel({grid_unlabelled}, 1, 1, kW, kH, 0, 40, 20).x - 100) << "the plot did not make room for the legend";
}

TEST(VectorFigures, SaveFigureWritesTheFormatsAskedAndParseFormatsNamesABadOne) {
  const auto panels = sample_figure();
  const std::string stem = (scratch() / "three").string();
  const auto written = save_figure(stem, panels, 1, 2, kW, kH, parse_formats("png,pdf"));
  EXPECT_EQ(written, (std::vector<std::string>{stem + ".png", stem + ".pdf"}));
  EXPECT_TRUE(fs::exists(stem + ".png") && fs::exists(stem + ".pdf"));
  EXPECT_FALSE(fs::exists(stem + ".svg"));
  try {
    parse_formats("png,jpeg");
    ADD_FAILURE() << "jpeg accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("\"jpeg\""), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_formats(""), std::invalid_argument);
}

}  // namespace
}  // namespace hfc::plots
