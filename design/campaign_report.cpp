#include "design/campaign_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "design/html_page.hpp"
#include "design/json_io.hpp"
#include "flight/telemetry_log.hpp"
#include "plots/figure.hpp"
#include "synthesis/state_space.hpp"

namespace hfc::campaign {

namespace {

using html::escape;

const cv::Scalar kGreen{60, 150, 40}, kRed{40, 40, 200}, kBlue{180, 90, 20}, kGrey{120, 120, 120};

std::string fmt(double x, const char* f = "%.3g") {
  char b[64];
  std::snprintf(b, sizeof b, f, x);
  return b;
}

// A histogram as one line tracing its bars.
plots::Series histogram(const std::vector<double>& v, int bins, const std::string& label) {
  plots::Series s;
  s.label = label;
  s.colour = kBlue;
  if (v.empty()) return s;
  const auto [lo_it, hi_it] = std::minmax_element(v.begin(), v.end());
  double lo = *lo_it, hi = *hi_it;
  if (hi - lo < 1e-9) lo -= 0.5, hi += 0.5;
  std::vector<int> count(static_cast<std::size_t>(bins), 0);
  for (double x : v) ++count[static_cast<std::size_t>(std::min(bins - 1, static_cast<int>((x - lo) / (hi - lo) * bins)))];
  for (int b = 0; b < bins; ++b) {
    const double x0 = lo + (hi - lo) * b / bins, x1 = lo + (hi - lo) * (b + 1) / bins, c = count[static_cast<std::size_t>(b)];
    for (const auto& [x, y] : {std::pair{x0, 0.0}, std::pair{x0, c}, std::pair{x1, c}, std::pair{x1, 0.0}}) s.x.push_back(x), s.y.push_back(y);
  }
  return s;
}

plots::Series cdf(std::vector<double> v, const std::string& label) {
  plots::Series s;
  s.label = label;
  s.colour = kBlue;
  std::sort(v.begin(), v.end());
  for (std::size_t i = 0; i < v.size(); ++i) {
    s.x.push_back(v[i]), s.y.push_back(static_cast<double>(i) / static_cast<double>(v.size()));
    s.x.push_back(v[i]), s.y.push_back(static_cast<double>(i + 1) / static_cast<double>(v.size()));
  }
  return s;
}

double parameter(const SampleResult& r, const std::string& name) {
  for (const auto& [n, v] : r.parameters)
    if (n == name) return v;
  return 0;
}

int column(const flight::TelemetryRead& r, const std::string& name) {
  for (std::size_t i = 0; i < r.fields.size(); ++i)
    if (r.fields[i].name == name) return static_cast<int>(i);
  return -1;
}

// The follower's true position relative to the leader's (east, north), from the two logs of one run.
bool relative_track(const std::string& dir, plots::Series& s) {
  const flight::TelemetryRead l = flight::read_telemetry(dir + "/leader.log"), f = flight::read_telemetry(dir + "/follower.log");
  const int lx = column(l, "true_x"), ly = column(l, "true_y"), fx = column(f, "true_x"), fy = column(f, "true_y");
  if (!l.error.empty() || !f.error.empty() || lx < 0 || ly < 0 || fx < 0 || fy < 0) return false;
  for (std::size_t k = 0; k < std::min(l.samples.size(), f.samples.size()); k += 5) {
    s.x.push_back(f.samples[k][static_cast<std::size_t>(fy)] - l.samples[k][static_cast<std::size_t>(ly)]);
    s.y.push_back(f.samples[k][static_cast<std::size_t>(fx)] - l.samples[k][static_cast<std::size_t>(lx)]);
  }
  return !s.x.empty();
}

}  // namespace

ReportFiles write_campaign_report(const CampaignSpec& c, const flight::GainSet& g, const CampaignResult& r, const Aggregate& a,
                                  const std::optional<SearchResult>& search, const std::string& dir) {
  ReportFiles out;
  const std::string fig_dir = dir + "/figures";
  std::error_code ec;
  std::filesystem::create_directories(fig_dir, ec);
  std::string figs;
  auto save = [&](const std::string& name, const plots::Panel& p, const std::string& caption) {
    const std::string f = fig_dir + "/" + name + ".png";
    plots::save_png(f, {p}, 1, 1, 720, 480);
    out.figures.push_back(f);
    figs += html::figure(f, caption);
  };

  std::vector<double> times, separations;
  for (const SampleResult& s : r.rows) {
    if (s.reached) times.push_back(s.time_to_ring1_s);
    if (s.min_true_separation_m >= 0) separations.push_back(s.min_true_separation_m);
  }
  if (!times.empty()) {
    plots::Panel p;
    p.title = "time to ring 1 (" + std::to_string(times.size()) + " of " + std::to_string(r.rows.size()) + " samples reached it)";
    p.x.label = "time to ring 1 (s)";
    p.y.label = "samples";
    p.series.push_back(histogram(times, 20, ""));
    save("time_to_ring1_histogram", p, "Histogram of the time to ring 1 over the samples that reached it.");
  }
  if (!separations.empty()) {
    plots::Panel p;
    p.title = "closest true approach of a follower to the leader";
    p.x.label = "worst true separation (m)";
    p.y.label = "share of samples";
    p.series.push_back(cdf(separations, "empirical CDF"));
    if (c.min_separation_m) {
      plots::Series req;
      req.label = "required " + fmt(*c.min_separation_m) + " m";
      req.colour = kRed;
      req.x = {*c.min_separation_m, *c.min_separation_m};
      req.y = {0, 1};
      p.series.push_back(req);
    }
    save("separation_cdf", p, "Empirical CDF of each sample's worst true separation.");
  }
  if (c.uncertainties.initial_offset_m > 0) {
    plots::Panel p;
    p.title = "follower start, relative to the scenario's (coloured by outcome)";
    p.x.label = "east offset (m)";
    p.y.label = "north offset (m)";
    p.equal_aspect = true;
    plots::Series ok, bad;
    ok.label = "success", ok.colour = kGreen, ok.line = false;
    bad.label = "failure", bad.colour = kRed, bad.line = false;
    for (const SampleResult& s : r.rows) {
      plots::Series& t = s.success ? ok : bad;
      t.x.push_back(parameter(s, "initial_offset_east_m"));
      t.y.push_back(parameter(s, "initial_offset_north_m"));
    }
    for (plots::Series* s : {&ok, &bad})
      if (!s->x.empty()) p.series.push_back(*s);
    save("start_map", p, "Where each sample's follower started, relative to the scenario's start, green for success and red for failure.");
  }
  // The worst samples, flown again with telemetry: the follower's true track relative to the leader.
  {
    plots::Panel p;
    p.title = "worst samples: follower relative to the leader (true)";
    p.x.label = "east of the leader (m)";
    p.y.label = "north of the leader (m)";
    p.equal_aspect = true;
    const cv::Scalar colours[] = {kRed, kBlue, kGrey};
    int n = 0;
    for (long i : a.worst) {
      if (n == 3) break;
      const auto it = std::find_if(r.rows.begin(), r.rows.end(), [&](const SampleResult& s) { return s.point.index == i; });
      if (it == r.rows.end()) continue;
      const std::string logs = dir + "/worst/logs_" + std::to_string(i);
      fly_point(c, g, it->point, logs);
      plots::Series s;
      s.label = "sample " + std::to_string(i) + (it->success ? "" : " (" + (it->fault != "none" ? it->fault : std::string("not kept")) + ")");
      if (s.label.size() > 48) s.label = s.label.substr(0, 45) + "...";
      s.colour = colours[n];
      if (relative_track(logs, s)) p.series.push_back(s), ++n;
    }
    if (const flight::VehicleGains* f = [&]() -> const flight::VehicleGains* {
          for (const auto& v : g.vehicles)
            if (v.formation) return &v;
          return nullptr;
        }()) {
      plots::Series d;
      d.label = "desired position";
      d.colour = kGreen;
      d.line = false;
      d.thickness = 4;
      d.x = {f->formation->desired_offset_m.y()};
      d.y = {f->formation->desired_offset_m.x()};
      p.series.push_back(d);
    }
    if (n > 0) save("worst_trajectories", p, "The worst samples' follower tracks relative to the leader (true positions), flown again with telemetry.");
  }

  std::string h = html::page_begin("hfc campaign " + c.name);
  h += "<h1>Campaign " + escape(c.name) + "</h1>\n<p>Spec " + escape(c.file) + "; gain set " + escape(g.digest) + "; campaign digest " +
       escape(r.digest) + " (docs/campaign.md).</p>\n<table>";
  auto row = [&](const std::string& k, const std::string& v) { h += "<tr><th>" + escape(k) + "</th><td>" + escape(v) + "</td></tr>\n"; };
  row("samples", std::to_string(a.samples));
  row("success (reached ring 1, kept within ring " + std::to_string(c.kept_ring) + ", no fault)",
      std::to_string(a.success.successes) + " = " + fmt(100 * a.success.rate, "%.1f") + " %, " + fmt(100 * c.confidence, "%g") +
          " % Clopper-Pearson interval [" + fmt(100 * a.success.lo, "%.1f") + ", " + fmt(100 * a.success.hi, "%.1f") + "] %");
  if (a.reached > 0)
    row("time to ring 1", "median " + fmt(a.time_to_ring1_p50_s) + " s, 90 % " + fmt(a.time_to_ring1_p90_s) + " s, max " + fmt(a.time_to_ring1_max_s) + " s");
  if (a.worst_separation_m >= 0) row("worst true separation", fmt(a.worst_separation_m) + " m (sample " + std::to_string(a.worst_separation_index) + ")");
  row("saturation share", "mean " + fmt(a.saturation_share_mean) + ", max " + fmt(a.saturation_share_max));
  std::string faults = std::to_string(a.faults);
  for (const auto& [cause, k] : a.faults_by_cause) faults += "; " + cause + ": " + std::to_string(k);
  row("faults", faults);
  if (search)
    row("worst-case search", search->global_method + " + sbplx, " + std::to_string(search->evaluations) + " evaluations: " + to_string(c.search.criterion) +
                                 " " + fmt(search->worst.objective(c.search.criterion)) + (search->worst.success ? "" : " (a failure)"));
  const std::string why = criteria_verdict(c, a);
  h += "</table>\n<p>Criteria: " +
       std::string(!c.min_success_rate && !c.min_separation_m ? "none stated."
                   : why.empty()                                ? "<span class=\"pass\">met</span>."
                                                                : "<span class=\"fail\">NOT MET</span>: " + escape(why)) +
       "</p>\n<h2>Figures</h2>\n" + figs + html::page_end();
  out.html = dir + "/report.html";
  io::write_file_atomically(out.html, h);
  return out;
}

}  // namespace hfc::campaign
