#include "plots/automaton_figures.hpp"

#include <spawn.h>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "common/read_file.hpp"

extern char** environ;

namespace hfc::plots {
namespace {

// Runs argv (searched on PATH) with stderr to `err_file`; returns the exit status, -1 if it could not start.
int run(const std::vector<std::string>& argv, const std::string& err_file) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, args[0], &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}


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

std::string render_dot_png(const std::string& dot_text, const std::string& png) {
  if (!graphviz_available()) return "Graphviz is not installed (no `dot` on PATH; Debian package graphviz)";
  const std::string dot_file = png + ".tmp.dot", tmp = png + ".tmp.png", err = png + ".tmp.err";
  {
    std::ofstream out(dot_file);
    out << dot_text;
    if (!out) return dot_file + ": cannot write the DOT text";
  }
  const int rc = run({"dot", "-Tpng", dot_file, "-o", tmp}, err);
  std::string why;
  if (rc != 0) why = "dot exited with status " + std::to_string(rc) + ": " + common::read_file(err).value_or("");
  else if (std::rename(tmp.c_str(), png.c_str()) != 0) why = png + ": cannot move the PNG into place";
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
