#pragma once
// The stability-margin report as one self-contained HTML page (figures
// embedded as SVG data URIs), beside its PNG and SVG files: summary verdicts first (the
// export checks), then each subsystem's gains, closed-loop poles, characteristic
// loci, norms, margins and servo checks, then the formation (partition, fields)
// and supervisor (automata via Graphviz) checks.
#include <string>
#include <vector>

#include "design/gain_set_export.hpp"
#include "plots/figure.hpp"

namespace hfc {

struct ReportFiles {
  std::string html;
  std::vector<std::string> figures;
};

/// The Chapter 2 design figures of every subsystem (loci with -1/k, sigma(G22)
/// with ||G22|| marked, Bode magnitude of G_in's entries, and the Section 2.4
/// inner- and outer-loop time responses with the servo limit) in `dir`, in
/// `formats`. Returns every file written.
std::vector<std::string> design_figure_files(const MarginReport& r, const PlantModel& model, const std::string& dir,
                                             const plots::FigureFormats& formats = {});

/// Writes dir/report.html and its figures for a built candidate and its checks.
ReportFiles write_html_report(const GainSetSpec& spec, const GainSetCandidate& c, const std::vector<flight::ValidationItem>& checks,
                              const std::string& dir);

/// The report on a gain-set *file* (docs/gain-set.md), i.e. on what a vehicle
/// would fly: the file is loaded and fully verified by the flight loader
/// (a refused file is a DesignError carrying the loader's reason, and nothing
/// is written); then, recomputed from the model and gains the file carries,
/// per vehicle (vehicles with identical gains once) and subsystem: poles of
/// A + B F, the generalised-Nyquist k range, ||G22|| at the centre of K_p and
/// the K_p verdict, a unit reference step of the outer loop and the Chapter 2
/// figures; the embedded export checks; each follower's partition, fields and
/// supervisor. The file holds no disturbance matrix or gust spec, so the
/// Section 2.4 gust responses are only in the design report.
/// With `campaign_dir`, a finished campaign's section follows (campaign_report.hpp;
/// refused unless that campaign flew this set).
ReportFiles write_gain_set_file_report(const std::string& gain_set_file, const std::string& dir, const std::string& campaign_dir = "");

}  // namespace hfc
