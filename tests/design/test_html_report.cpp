// The HTML stability-margin report: written by `hfc-design report`, every
// section and check present, and opened in headless Chromium: it renders with
// every figure decoded and no script errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "command_runner.hpp"

namespace hfc {
namespace {

TEST(HtmlReport, WritesEverySectionAndRendersInHeadlessChromium) {
  const auto dir = testing::scratch("hfc_test_report", "default");
  const testing::CommandResult r = testing::run_command("report --out-dir " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string html_path = (dir / "report.html").string();
  EXPECT_NE(r.output.find("wrote " + html_path), std::string::npos);
  std::ifstream in(html_path);
  const std::string html((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const std::string s : {"<h2>Summary: <span class=\"pass\">every check passes</span>", "Subsystem 1", "Subsystem 2",
                              "Closed-loop poles of A + B F", "||G22||&infin; = ", "peak servo", "Formation and supervisor",
                              "supervisor: controllable with respect to the plant", "data:image/png;base64,"})
    EXPECT_NE(html.find(s), std::string::npos) << s;
  for (const std::string f : {"subsystem_1_loci.png", "subsystem_2_g22_sigma.png", "subsystem_2_bode.png", "subsystem_1_inner_response.png",
                              "subsystem_2_outer_response.png", "formation_cell_fields.png", "subsystem_1_nyquist_contour.png"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;

  // The browser: installed by scripts/install-deps.sh.
  ASSERT_EQ(std::system("command -v chromium > /dev/null"), 0) << "chromium is not installed (scripts/install-deps.sh installs it)";
  const std::string dom = (dir / "dom.html").string();
  const std::string cmd = "chromium --headless --no-sandbox --disable-gpu --virtual-time-budget=5000 --dump-dom 'file://" + html_path +
                          "' > '" + dom + "' 2> /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream d(dom);
  const std::string rendered((std::istreambuf_iterator<char>(d)), std::istreambuf_iterator<char>());
  // The page's own load handler counts images that did not decode and script errors;
  // every <img> of the page (one per figure file) must be among those it saw.
  std::size_t images = 0;
  for (std::size_t p = html.find("<img "); p != std::string::npos; p = html.find("<img ", p + 1)) ++images;
  std::size_t pngs = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) pngs += e.path().extension() == ".png";
  EXPECT_EQ(images, pngs);
  EXPECT_GE(images, 5u);
  EXPECT_NE(rendered.find("data-images=\"" + std::to_string(images) + "\""), std::string::npos) << rendered.substr(0, 400);
  EXPECT_NE(rendered.find("data-broken=\"0\""), std::string::npos);
  EXPECT_NE(rendered.find("data-errors=\"0\""), std::string::npos);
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
