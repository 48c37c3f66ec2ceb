#include "plots/automaton_figures.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "common/read_file.hpp"
#include "common/run_program.hpp"

namespace hfc::plots {
namespace {

// The cells a state name refers to: the text inside each R(...), and a and b of each d(a>b).
std::vector<std::string> regions_in(const std::string& name) {
  std::vector<std::string> out;
  for (std::size_t k = 0; k + 1 < name.size(); ++k) {
    if (name[k + 1] != '(' || (name[k] != 'R' && name[k] != 'd')) continue;
    const std::size_t close = name.find(')', k + 2);
    if (close == std::string::npos) break;
    const std::string inside = name.substr(k + 2, close - k - 2);
    if (name[k] == 'R') out.push_back(inside);
    else if (const std::size_t gt = inside.find('>'); gt != std::string::npos) {
      out.push_back(inside.substr(0, gt));
      out.push_back(inside.substr(gt + 1));
    }
    k = close;
  }
  return out;
}

}  // namespace

bool graphviz_available() {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  for (std::string d; std::getline(dirs, d, ':');)
    if (!d.empty() && access((d + "/dot").c_str(), X_OK) == 0) return true;
  return false;
}

std::string render_dot(const std::string& dot_text, const std::string& png) {
  const std::string format = std::filesystem::path(png).extension().string();
  if (format != ".png" && format != ".svg" && format != ".pdf") return png + ": not a figure format Graphviz writes here (.png, .svg, .pdf)";
  if (!graphviz_available()) return "Graphviz is not installed (no `dot` on PATH; Debian package graphviz)";
  const std::string dot_file = png + ".tmp.dot", tmp = png + ".tmp" + format, err = png + ".tmp.err";
  {
    std::ofstream out(dot_file);
    out << dot_text;
    if (!out) return dot_file + ": cannot write the DOT text";
  }
  const int rc = common::run_program({"dot", "-T" + format.substr(1), dot_file, "-o", tmp}, err);
  std::string why;
  if (rc != 0) why = "dot exited with status " + std::to_string(rc) + ": " + common::read_file(err).value_or("");
  else if (std::rename(tmp.c_str(), png.c_str()) != 0) why = png + ": cannot move the figure into place";
  std::remove(dot_file.c_str());
  std::remove(err.c_str());
  std::remove(tmp.c_str());
  return why;
}

des::Automaton region_neighbourhood(const des::Automaton& g, const std::set<std::string>& cells) {
  std::vector<bool> keep(static_cast<std::size_t>(g.states()));
  for (int x = 0; x < g.states(); ++x) {
    const auto regions = regions_in(g.state_name(x));
    bool inside = !regions.empty();
    for (const auto& r : regions) inside = inside && cells.count(r) > 0;
    keep[static_cast<std::size_t>(x)] = inside;
  }
  return des::restrict_to(g, keep);
}

}  // namespace hfc::plots
