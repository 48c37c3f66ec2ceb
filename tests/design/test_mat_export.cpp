// hfc-design mat (design/mat_export.hpp): the MAT-file is read back by an
// independent reader, Octave (octave-cli, scripts/install-deps.sh), and every
// value compared with its source exactly: the numbers travel as doubles and
// are printed by Octave with 17 significant digits, which round-trip.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "command_runner.hpp"
#include "design/mat_export.hpp"
#include "flight/gain_set.hpp"
#include "flight/sil_scenario.hpp"
#include "flight/telemetry_log.hpp"
#include "flight/vehicle_telemetry.hpp"
#include "flight_fixture.hpp"

namespace hfc {
namespace {

using testing::run_command;

// Octave's stdout for `script` (stderr dropped: Octave's exit chatter).
std::string octave(const std::filesystem::path& dir, const std::string& script) {
  const std::filesystem::path f = dir / "check.m";
  std::ofstream(f) << script;
  FILE* p = popen(("cd '" + dir.string() + "' && octave-cli --no-gui --norc -q check.m 2>/dev/null").c_str(), "r");
  if (!p) return {};
  std::string out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  pclose(p);
  return out;
}

double number(const std::string& s) { return std::strtod(s.c_str(), nullptr); }  // reads Octave's NaN and Inf too

bool same(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

TEST(MatExport, LogsAndAGainSetReadBackInOctaveValueForValue) {
  const auto dir = testing::scratch("hfc_mat", "logs");
  flight::Scenario s = testing::scenario("section54_line");
  s.duration_s = 20;
  flight::run_scenario(s, testing::loaded_gain_set("flight_test_2d"), dir.string());
  const std::string gains = testing::exported_gain_set("flight_test_2d");
  const auto r = run_command("mat " + (dir / "leader.log").string() + " " + (dir / "follower.log").string() + " " + gains + " --out " +
                             (dir / "flight.mat").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("follower: telemetry"), std::string::npos) << r.output;

  // Every column of the follower at three samples, and the legend.
  const flight::TelemetryRead log = flight::read_telemetry((dir / "follower.log").string());
  ASSERT_TRUE(log.error.empty());
  const std::size_t n = log.samples.size(), at[3] = {0, n / 2, n - 1};
  const std::string out = octave(dir, "load flight.mat\n"
                                      "f = fieldnames(follower);\n"
                                      "for i = 1:numel(f)\n"
                                      "  if isnumeric(follower.(f{i}))\n"
                                      "    x = follower.(f{i});\n"
                                      "    printf('%s %d %.17g %.17g %.17g %s\\n', f{i}, numel(x), x(1), x(" + std::to_string(at[1] + 1) + "), x(end), follower.units.(f{i}));\n"
                                      "  end\n"
                                      "end\n"
                                      "printf('codes %d\\n%s\\n%s\\n', numel(follower.codes.coordination_mode), follower.codes.phase{1}, follower.codes.fault{2});\n");
  std::istringstream in(out);
  std::size_t seen = 0;
  std::string name;
  while (in >> name && name != "codes") {
    std::size_t count = 0;
    std::string v[3], unit;
    ASSERT_TRUE(in >> count >> v[0] >> v[1] >> v[2] >> unit) << out;
    std::size_t c = 0;
    while (c < log.fields.size() && log.fields[c].name != name) ++c;
    ASSERT_LT(c, log.fields.size()) << "Octave has a column " << name << " that the log does not";
    EXPECT_EQ(count, n);
    EXPECT_EQ(unit, log.fields[c].unit) << name;
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(same(number(v[k]), log.samples[at[k]][c])) << name << " sample " << at[k] << ": " << v[k];
    ++seen;
  }
  EXPECT_EQ(seen, log.fields.size()) << "Octave read: " << out;
  std::string idle, altitude;
  std::size_t modes = 0;
  ASSERT_TRUE(in >> modes) << out;
  in.ignore(1);
  ASSERT_TRUE(std::getline(in, idle) && std::getline(in, altitude)) << out;
  EXPECT_EQ(idle, "Idle");
  EXPECT_EQ(altitude, flight::to_string(flight::FaultCause::Altitude));
  EXPECT_EQ(modes, flight::telemetry_codes("coordination_mode").size());

  // Every gain of every subsystem of every vehicle, entry for entry.
  const flight::GainSet& g = testing::loaded_gain_set("flight_test_2d");
  std::string script = "load flight.mat\nprintf('%s\\n', gain_set.digest);\n";
  for (const auto& v : g.vehicles)
    for (const auto& sub : v.subsystems)
      for (const char* m : {"F", "G", "A"})
        script += "x = gain_set.vehicles." + v.id + ".subsystems." + hfc::mat::matlab_identifier(sub.key) + "." + m +
                  "; printf('%d %d', rows(x), columns(x)); printf(' %.17g', x); printf('\\n');\n";
  const std::string gout = octave(dir, script);
  std::istringstream gin(gout);
  std::string digest;
  ASSERT_TRUE(gin >> digest) << gout;
  EXPECT_EQ(digest, g.digest);
  for (const auto& v : g.vehicles)
    for (const auto& sub : v.subsystems)
      for (const Eigen::MatrixXd* m : {&sub.F, &sub.G, &sub.A}) {
        long rows = 0, cols = 0;
        ASSERT_TRUE(gin >> rows >> cols) << gout;
        EXPECT_EQ(rows, m->rows());
        EXPECT_EQ(cols, m->cols());
        for (Eigen::Index j = 0; j < m->cols(); ++j)  // Octave prints column by column
          for (Eigen::Index i = 0; i < m->rows(); ++i) {
            std::string x;
            ASSERT_TRUE(gin >> x);
            EXPECT_EQ(number(x), (*m)(i, j)) << v.id << " " << sub.key << " (" << i << ", " << j << ")";
          }
      }
}

TEST(MatExport, JsonBecomesStructsMatricesCellsAndIdentifiers) {
  const auto dir = testing::scratch("hfc_mat", "json");
  std::ofstream(dir / "doc.json") << R"({"gamma_star": 1.25, "row": [1, 2.5, -3], "M": [[1, 2, 3], [4, 5, 6]], "name": "HeLion",
    "ok": true, "none": null, "mixed": [1, "two"], "nested": {"a-b": 7, "a_b": 8, "1st": 9, "‖G22‖∞": 0.3},
    "subsystems": [{"key": "heave"}, {"key": "lateral"}]})";
  const auto r = run_command("mat " + (dir / "doc.json").string() + " --out " + (dir / "doc.mat").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string out = octave(dir, "load doc.mat\n"
                                      "printf('%.17g|%d %d|%.17g|%.17g|%s|%d|%d|%d|%s|%.17g %.17g %.17g|%s|%s\\n', doc.gamma_star,"
                                      " rows(doc.M), columns(doc.M), doc.M(2,1), doc.row(2), doc.name, islogical(doc.ok) && doc.ok,"
                                      " isempty(doc.none), iscell(doc.mixed), doc.mixed{2}, doc.nested.a_b, doc.nested.a_b_2, doc.nested.x1st,"
                                      " strjoin(fieldnames(doc.nested)', ','), doc.subsystems{2}.key);\n");
  std::istringstream in(out);
  std::vector<std::string> f;
  for (std::string x; std::getline(in, x, '|');) f.push_back(x);
  ASSERT_EQ(f.size(), 12u) << out;
  EXPECT_EQ(f[0], "1.25");
  EXPECT_EQ(f[1], "2 3");                 // [[1,2,3],[4,5,6]]: row i = element i
  EXPECT_EQ(f[2], "4");
  EXPECT_EQ(f[3], "2.5");
  EXPECT_EQ(f[4], "HeLion");
  EXPECT_EQ(f[5], "1");                   // a logical true
  EXPECT_EQ(f[6], "1");                   // null: []
  EXPECT_EQ(f[7], "1");                   // mixed array: a cell
  EXPECT_EQ(f[8], "two");
  EXPECT_EQ(f[9], "7 8 9");               // "a-b" and "a_b" both kept (the second suffixed), "1st" made an identifier
  // In the JSON's key order; every non-ASCII byte of "‖G22‖∞" an underscore, a leading 'x'.
  EXPECT_EQ(f[10], "x1st,a_b,a_b_2,x___G22______") << "field names as Octave sees them";
  EXPECT_EQ(f[10], "x1st,a_b,a_b_2," + hfc::mat::matlab_identifier("‖G22‖∞"));
  EXPECT_EQ(f[11].substr(0, f[11].find('\n')), "lateral");  // an array of objects: a cell of structs
}

TEST(MatExport, RefusesATamperedGainSetAndUnreadableInputsAndWritesNothing) {
  const auto dir = testing::scratch("hfc_mat", "refuse");
  nlohmann::json g = nlohmann::json::parse(std::ifstream(testing::exported_gain_set("flight_test_2d")));
  g["content"]["vehicles"][0]["servo_limit_rad"] = 0.7;  // the digest no longer matches
  std::ofstream(dir / "tampered.json") << g.dump();
  std::ofstream(dir / "junk.log") << "not a log";
  for (const std::string& input : {(dir / "tampered.json").string(), (dir / "junk.log").string(), (dir / "missing.log").string()}) {
    const auto r = run_command("mat " + input + " --out " + (dir / "x.mat").string());
    EXPECT_EQ(r.exit_code, 1) << input << ": " << r.output;
    EXPECT_NE(r.output.find(input), std::string::npos) << "the refusal names the input: " << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir / "x.mat")) << input;
  }
  EXPECT_EQ(run_command("mat --out " + (dir / "x.mat").string()).exit_code, 2);  // no input: usage
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().extension() == ".mat" || e.path().filename().string().find(".tmp.") != std::string::npos, false) << e.path();
}

}  // namespace
}  // namespace hfc
