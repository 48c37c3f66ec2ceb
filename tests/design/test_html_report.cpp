// The HTML stability-margin report: written by `hfc-design report`, every
// section and check present, and opened in headless Chromium: it renders with
// every figure decoded and no script errors; `--pdf` prints it, read back by poppler.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "command_runner.hpp"
#include "data_path.hpp"
#include "design/gain_set_export.hpp"
#include "tool_output.hpp"

namespace hfc {
namespace {

std::string read(const std::filesystem::path& p) {
  std::ifstream in(p);
  return {(std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()};
}

// Opens the page in headless Chromium (installed by scripts/install-deps.sh):
// every <img> of the page, one per PNG written under `dir`, decodes, and no
// script error is raised (the page's own load handler counts both).
void expect_renders_in_chromium(const std::filesystem::path& dir) {
  const std::string html_path = (dir / "report.html").string(), html = read(html_path);
  ASSERT_EQ(std::system("command -v chromium > /dev/null"), 0) << "chromium is not installed (scripts/install-deps.sh installs it)";
  const std::string dom = (dir / "dom.html").string();
  const std::string cmd = "chromium --headless --no-sandbox --disable-gpu --virtual-time-budget=5000 --dump-dom 'file://" + html_path +
                          "' > '" + dom + "' 2> /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string rendered = read(dom);
  std::size_t images = 0;
  for (std::size_t p = html.find("<img "); p != std::string::npos; p = html.find("<img ", p + 1)) ++images;
  std::size_t pngs = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) pngs += e.path().extension() == ".png";
  EXPECT_EQ(images, pngs);
  EXPECT_GE(images, 5u);
  EXPECT_NE(rendered.find("data-images=\"" + std::to_string(images) + "\""), std::string::npos) << rendered.substr(0, 400);
  EXPECT_NE(rendered.find("data-broken=\"0\""), std::string::npos);
  EXPECT_NE(rendered.find("data-errors=\"0\""), std::string::npos);
}

using testing::poppler_field;

using testing::shell_output;

// report.pdf, as poppler reads it: A4 pages, each section's heading and each
// figure's caption in its text, the first page rendered not blank; and the page
// in a Chromium screenshot shows the loci figure's own colours (the embedded SVG drew).
void expect_pdf_and_screenshot(const std::filesystem::path& dir) {
  const std::string pdf = (dir / "report.pdf").string();
  ASSERT_TRUE(std::filesystem::exists(pdf));
  EXPECT_FALSE(std::filesystem::exists(pdf + ".tmp.pdf"));
  const std::string info = shell_output("pdfinfo '" + pdf + "'");
  const int pages = std::atoi(poppler_field(info, "Pages").c_str());
  EXPECT_GE(pages, 5) << info;  // 20 figures at the page's width do not fit on fewer
  EXPECT_NE(poppler_field(info, "Page size").find("(A4)"), std::string::npos) << info;
  const std::string text = shell_output("pdftotext -layout '" + pdf + "' -");
  for (const std::string s : {"Summary", "Subsystem 1", "Subsystem 2", "Closed-loop poles of A + B F", "Automata",
                              "characteristic loci of G_in (subsystem_1)"})
    EXPECT_NE(text.find(s), std::string::npos) << s;
  const auto pages_dir = testing::scratch("hfc_test_report", "pdf_pages");
  shell_output("pdftoppm -r 50 -png -f 1 -l 1 '" + pdf + "' '" + (pages_dir / "page").string() + "'");
  std::vector<std::filesystem::path> rendered;
  for (const auto& e : std::filesystem::directory_iterator(pages_dir))
    if (e.path().extension() == ".png") rendered.push_back(e.path());
  ASSERT_EQ(rendered.size(), 1u);
  cv::Mat page = cv::imread(rendered[0].string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(page.empty());
  EXPECT_GT(cv::countNonZero(page < 200), page.total() / 200) << "page 1 of report.pdf is blank";

  // The page as a reader's browser shows it, 1200 px wide: the summary and the
  // first subsystem's figures, the loci among them drawn in their own colours.
  const std::string shot = (pages_dir / "screenshot.png").string();
  shell_output("chromium --headless --no-sandbox --disable-gpu --hide-scrollbars --force-device-scale-factor=1 --user-data-dir='" +
            (pages_dir / "profile").string() + "' --window-size=1200,6000 --screenshot='" + shot + "' 'file://" +
            (dir / "report.html").string() + "'");
  const cv::Mat screen = cv::imread(shot);
  ASSERT_FALSE(screen.empty()) << "no screenshot from chromium";
  for (const cv::Scalar& locus : {cv::Scalar(200, 60, 0), cv::Scalar(0, 0, 200)}) {  // design_figures.cpp: loci 1 and 2
    cv::Mat near;
    cv::inRange(screen, locus - cv::Scalar::all(30), locus + cv::Scalar::all(30), near);
    EXPECT_GT(cv::countNonZero(near), 200) << "the loci figure's colour " << locus << " is not on the screenshot";
  }
}

TEST(HtmlReport, WritesEverySectionAndRendersInHeadlessChromium) {
  const auto dir = testing::scratch("hfc_test_report", "default");
  const testing::CommandResult r = testing::run_command("report --pdf --out-dir " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("wrote " + (dir / "report.html").string()), std::string::npos);
  const std::string html = read(dir / "report.html");
  for (const std::string s : {"<h2>Summary: <span class=\"pass\">every check passes</span>", "Subsystem 1", "Subsystem 2",
                              "Closed-loop poles of A + B F", "||G22||&infin; = ", "peak servo", "Formation and supervisor",
                              "supervisor: controllable with respect to the plant", "data:image/svg+xml;base64,", "<h3>Automata</h3>",
                              "<h3>Margins at the plant input (servo commands)</h3>",
                              "<h3>Margins at the outer-loop output (position / heading)</h3>",
                              "Gain margins certified by the phase crossovers and by the closed-loop eigenvalues: <span class=\"pass\">yes",
                              "subsystem_2: gate min_disk_margin"})
    EXPECT_NE(html.find(s), std::string::npos) << s;
  EXPECT_EQ(html.find("Graphviz is not installed"), std::string::npos);
  // Every Chapter 2 figure, the partition, each label's field over every cell,
  // one cell's labels, and the four automata (plant, S_F, S_C, closed loop).
  for (const std::string f : {"subsystem_1_loci.png", "subsystem_2_g22_sigma.png", "subsystem_2_bode.png", "subsystem_1_inner_response.png",
                              "subsystem_2_outer_response.png", "subsystem_1_nyquist_contour.png", "formation_partition.png",
                              "formation_field_0.png", "formation_field_1.png", "formation_field_2.png", "formation_field_3.png",
                              "formation_field_4.png", "formation_cell.png", "automaton_plant_G.png", "automaton_S_F.png",
                              "automaton_S_C.png", "automaton_closed_loop.png", "automaton_closed_loop.dot",
                              "subsystem_1_bode_margins_input.png", "subsystem_2_bode_margins_output.png"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  // Every figure embedded as SVG (sharp at any zoom), none as PNG.
  EXPECT_EQ(html.find("data:image/png"), std::string::npos);
  expect_renders_in_chromium(dir);
  expect_pdf_and_screenshot(dir);
}

// A set with position hold: its section, with the steady wind it rejects
// (tests/design/test_gain_set_export.cpp checks the figure in flight); a set
// without hold has none.
TEST(HtmlReport, ASetWithPositionHoldReportsTheSteadyWindItRejects) {
  const auto dir = testing::scratch("hfc_test_report", "hold");
  const testing::CommandResult r = testing::run_command("report " + testing::data_path("gainsets/wedge_4_hold.json") + " --out-dir " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string html = read(dir / "report.html");
  const GainSetCandidate c = build_gain_set_candidate(load_gain_set_spec(testing::data_path("gainsets/wedge_4_hold.json")));
  std::ostringstream wind;
  wind << std::setprecision(3) << position_hold_wind_authority(c).steady_wind_m_s;  // the page's figure, 3 digits
  for (const std::string s : {std::string("<h2>Position hold</h2>"), std::string("Axes xyz, band 1.9 m, Emergency band 6.9 m"),
                              std::string("without dragging the reference"), "<b>" + wind.str() + " m/s</b>"})
    EXPECT_NE(html.find(s), std::string::npos) << s;
  const auto plain = testing::scratch("hfc_test_report", "no_hold");
  ASSERT_EQ(testing::run_command("report " + testing::data_path("gainsets/wedge_4.json") + " --out-dir " + plain.string()).exit_code, 0);
  EXPECT_EQ(read(plain / "report.html").find("<h2>Position hold</h2>"), std::string::npos);
}

// The report on a gain-set file: what would fly, recomputed from the file.
TEST(HtmlReport, AGainSetFileIsReportedFromWhatItCarries) {
  const auto dir = testing::scratch("hfc_test_report", "gain_set_file");
  const std::string file = std::string(HFC_TEST_GAINSET_DIR) + "/formation_3d.json";
  const testing::CommandResult r = testing::run_command("report " + file + " --out-dir " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string html = read(dir / "report.html");
  for (const std::string s : {"<h1>Gain-set report</h1>", "ACCEPTED</span> by the flight loader", "the export checks embedded in the file",
                              "Vehicle leader", "Vehicle follower", "The same model, gains and servo limit as vehicle leader",
                              "Poles of A + B F", "Centre of K_p", "unit reference step", "Spherical partition", "Supervisor G || S_F || S_C"})
    EXPECT_NE(html.find(s), std::string::npos) << s;
  for (const std::string f : {"leader_subsystem_1_loci.png", "leader_subsystem_2_outer_response.png", "follower/formation_partition.png",
                              "follower/formation_field_6.png", "follower/automaton_closed_loop.png"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  expect_renders_in_chromium(dir);
}

TEST(HtmlReport, ARefusedGainSetFileIsNotReported) {
  const auto dir = testing::scratch("hfc_test_report", "refused");
  std::string text = read(std::string(HFC_TEST_GAINSET_DIR) + "/single_vehicle.json");
  const std::size_t at = text.find("\"gamma_star\"");
  ASSERT_NE(at, std::string::npos);
  text.insert(text.find("\"value\": ", at) + 9, "1");  // another number: the digest no longer matches
  std::ofstream(dir / "tampered.json") << text;
  const testing::CommandResult r = testing::run_command("report " + (dir / "tampered.json").string() + " --out-dir " + dir.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("digest"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("the report describes only gain sets the flight loader accepts"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "report.html"));
}

TEST(HtmlReport, RefusesAFileThatIsNeitherSpec) {
  const auto dir = testing::scratch("hfc_test_report", "bad");
  std::ofstream(dir / "x.json") << R"({"schema": "hfc.formation_spec/1"})";
  const testing::CommandResult r = testing::run_command("report " + (dir / "x.json").string() + " --out-dir " + dir.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("report takes a design spec"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "report.html"));
}

}  // namespace
}  // namespace hfc
