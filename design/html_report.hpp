#pragma once
// The stability-margin report as one self-contained HTML page (figures
// embedded as data URIs), beside its PNG files: summary verdicts first (the
// export checks), then each subsystem's gains, closed-loop poles, characteristic
// loci, norms, margins and servo checks, then the formation and supervisor checks.
#include <string>
#include <vector>

#include "design/gain_set_export.hpp"

namespace hfc {

struct ReportFiles {
  std::string html;
  std::vector<std::string> figures;
};

/// The Chapter 2 design figures of every subsystem (loci with -1/k, sigma(G22)
/// with ||G22|| marked, Bode magnitude of G_in's entries, and the Section 2.4
/// inner- and outer-loop time responses with the servo limit) as PNGs in `dir`.
std::vector<std::string> design_figure_files(const MarginReport& r, const PlantModel& model, const std::string& dir);

/// Writes dir/report.html and its figures for a built candidate and its checks.
ReportFiles write_html_report(const GainSetSpec& spec, const GainSetCandidate& c, const std::vector<flight::ValidationItem>& checks,
                              const std::string& dir);

}  // namespace hfc
