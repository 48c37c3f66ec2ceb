#pragma once
// Reading what another program (xmllint, poppler, Chromium) says, for tests
// that check our files with tools that did not write them.
#include <cstdio>
#include <string>

namespace hfc::testing {

/// The combined stdout and stderr of a shell command line.
inline std::string shell_output(const std::string& cmd) {
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  std::string out;
  if (!p) return out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  pclose(p);
  return out;
}

/// The value of "Name:   value" in a poppler tool's report (pdfinfo), "" if absent.
inline std::string poppler_field(const std::string& report, const std::string& name) {
  const std::size_t at = report.find(name + ":");
  if (at == std::string::npos) return "";
  const std::size_t begin = report.find_first_not_of(' ', at + name.size() + 1), end = report.find('\n', at);
  return begin == std::string::npos ? "" : report.substr(begin, end - begin);
}

}  // namespace hfc::testing
