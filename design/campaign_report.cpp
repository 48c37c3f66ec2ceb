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

// The summary and verdict from campaign.json (so the campaign page and the gain-set report say the same).
std::string summary_table(const io::json& d) {
  std::string h = "<table>";
  auto row = [&](const std::string& k, const std::string& v) { h += "<tr><th>" + escape(k) + "</th><td>" + escape(v) + "</td></tr>\n"; };
  auto num = [](const io::json& v, const char* f = "%.3g") { return v.is_number() ? fmt(v.get<double>(), f) : std::string("-"); };
  const io::json& s = d.at("success");
  row("samples", std::to_string(d.at("samples").get<long>()) + (d.value("complete", false) ? "" : " (incomplete)"));
  row("success (reached ring 1, kept within ring " + std::to_string(d.at("criteria").value("kept_ring", 2)) + ", no fault)",
      std::to_string(s.at("successes").get<long>()) + " = " + fmt(100 * s.at("rate").get<double>(), "%.1f") + " %, " +
          fmt(100 * s.at("confidence").get<double>(), "%g") + " % Clopper-Pearson interval [" + fmt(100 * s.at("lo").get<double>(), "%.1f") + ", " +
          fmt(100 * s.at("hi").get<double>(), "%.1f") + "] %");
  const io::json& t = d.at("time_to_ring1_s");
  if (t.at("p50").is_number()) row("time to ring 1", "median " + num(t["p50"]) + " s, 90 % " + num(t["p90"]) + " s, max " + num(t["max"]) + " s");
  if (d.contains("reach_bound") && d["reach_bound"].at("judged").get<long>() > 0) {
    const io::json& b = d["reach_bound"];
    row("time to ring 1 against the abstraction's bound of its start", std::to_string(b.at("over").get<long>()) + " of " +
                                                                          std::to_string(b.at("judged").get<long>()) + " judged samples over it, the largest at " +
                                                                          fmt(100 * b.at("worst_ratio").get<double>(), "%.0f") + " % (sample " +
                                                                          std::to_string(b.at("worst_index").get<long>()) + ")");
  }
  if (d.at("worst_separation").value("lost", false))
    row("worst true separation", "LOST (not a number) in sample " + std::to_string(d["worst_separation"]["index"].get<long>()));
  else if (d.at("worst_separation").at("m").is_number())
    row("worst true separation", num(d["worst_separation"]["m"]) + " m (sample " + std::to_string(d["worst_separation"]["index"].get<long>()) + ")");
  if (d.contains("worst_obstacle_clearance") && d["worst_obstacle_clearance"].value("lost", false))
    row("least obstacle clearance", "LOST (not a number) in sample " + std::to_string(d["worst_obstacle_clearance"]["index"].get<long>()));
  else if (d.contains("worst_obstacle_clearance") && d["worst_obstacle_clearance"]["m"].is_number())
    row("least obstacle clearance", num(d["worst_obstacle_clearance"]["m"]) + " m (sample " +
                                        std::to_string(d["worst_obstacle_clearance"]["index"].get<long>()) + ")");
  if (d.contains("worst_leader_hold_drag") && d["worst_leader_hold_drag"]["index"].get<long>() >= 0)
    row("largest leader hold drag", num(d["worst_leader_hold_drag"]["m"]) + " m (sample " + std::to_string(d["worst_leader_hold_drag"]["index"].get<long>()) + ")");
  if (d.contains("worst_velocity_margin") && d["worst_velocity_margin"]["m_s"].is_number())
    row("least margin to the velocity bound", num(d["worst_velocity_margin"]["m_s"]) + " m/s (sample " +
                                                  std::to_string(d["worst_velocity_margin"]["index"].get<long>()) + ")");
  row("saturation share", "mean " + num(d.at("saturation_share").at("mean")) + ", max " + num(d.at("saturation_share").at("max")));
  row("detections", std::to_string(d.at("detections").at("total").get<long>()) + ", of which off the supervisor's model " +
                        std::to_string(d.at("detections").at("off_model").get<long>()));
  row("switch blends cut", std::to_string(d.at("blend_cuts").at("total").get<long>()) + " vertices in " +
                               std::to_string(d.at("blend_cuts").at("samples").get<long>()) + " samples");
  std::string faults = std::to_string(d.at("faults").get<long>());
  for (const auto& [cause, k] : d.at("faults_by_cause").items()) faults += "; " + cause + ": " + std::to_string(k.get<long>());
  row("faults", faults);
  if (const io::json& w = d.at("worst_case_search"); w.is_object())
    row("worst-case search", w.at("global").get<std::string>() + " + " + w.at("local").get<std::string>() + ", " + std::to_string(w.at("evaluations").get<int>()) +
                                 " evaluations: " + w.at("criterion").get<std::string>() + " " + num(w.at("worst").at("objective")) +
                                 (w.at("worst").at("success").get<bool>() ? "" : " (a failure)"));
  const io::json& k = d.at("criteria");
  const bool stated = k.contains("min_success_rate") || k.contains("min_separation_m");
  h += "</table>\n<p>Criteria: " +
       std::string(!stated                    ? "none stated."
                   : k.at("met").get<bool>() ? "<span class=\"pass\">met</span>."
                                             : "<span class=\"fail\">NOT MET</span>: " + escape(k.at("why_not").get<std::string>())) +
       "</p>\n";
  return h;
}

}  // namespace

ReportFiles write_campaign_report(const CampaignSpec& c, const flight::GainSet& g, const CampaignResult& r, const Aggregate& a,
                                  const std::string& dir) {
  ReportFiles out;
  const std::string fig_dir = dir + "/figures";
  std::error_code ec;
  std::filesystem::create_directories(fig_dir, ec);
  std::string figs;
  auto save = [&](const std::string& name, const plots::Panel& p, const std::string& caption) {
    // PNG for other documents, SVG embedded in the page.
    for (const std::string& f : plots::save_figure(fig_dir + "/" + name, {p}, 1, 1, 720, 480, {true, true, false})) out.figures.push_back(f);
    figs += html::figure(fig_dir + "/" + name + ".png", caption);
  };

  std::vector<double> times, separations;
  long lost = 0;
  for (const SampleResult& s : r.rows) {
    if (s.reached) times.push_back(s.time_to_ring1_s);
    if (s.separation_lost) ++lost;
    else if (s.min_true_separation_m >= 0) separations.push_back(s.min_true_separation_m);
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
    p.title = "closest true approach of any two vehicles" + (lost ? " (" + std::to_string(lost) + " samples lost it: not shown)" : std::string());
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
  std::vector<double> ratios;
  for (const SampleResult& s : r.rows)
    if (s.reach_bound_ratio >= 0) ratios.push_back(s.reach_bound_ratio);
  if (!ratios.empty()) {
    plots::Panel p;
    p.title = "time to ring 1 / its start's bound (" + std::to_string(ratios.size()) + " judged)";
    p.x.label = "flown time / bound";
    p.y.label = "share of samples";
    p.series.push_back(cdf(ratios, "empirical CDF"));
    plots::Series bound;
    bound.label = "the bound";
    bound.colour = kRed;
    bound.x = {1, 1};
    bound.y = {0, 1};
    p.series.push_back(bound);
    save("reach_bound_cdf", p,
         "Empirical CDF of each judged sample's time to ring 1 over the abstraction's time-to-ring-1 bound for where it started (right of 1: "
         "slower than any run of the abstraction; a follower that never reached ring 1 counts once it outlasted its bound).");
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
       escape(r.digest) + " (docs/campaign.md).</p>\n" + summary_table(io::read_json_file(dir + "/campaign.json")) + "<h2>Figures</h2>\n" + figs +
       html::page_end();
  out.html = dir + "/report.html";
  io::write_file_atomically(out.html, h);
  return out;
}

std::string campaign_section_html(const std::string& campaign_dir, const flight::GainSet& set) {
  const io::json d = io::read_json_file(campaign_dir + "/campaign.json");
  if (d.value("schema", "") != "hfc.campaign_result/1") throw DesignError(campaign_dir + "/campaign.json: /schema: expected \"hfc.campaign_result/1\"");
  const std::string flown = d.value("gain_set_digest", ""), digest = d.value("digest", "");
  bool bound = flown == set.digest;
  for (const flight::ValidationItem& v : set.validation)  // a gated set cites the campaign that cleared it and the set it flew
    bound = bound || (v.check.rfind("campaign: ", 0) == 0 && v.figure.find(digest) != std::string::npos &&
                      v.figure.find("digest " + flown + ")") != std::string::npos);
  if (!bound)
    throw DesignError(campaign_dir + ": the campaign flew the gain set " + flown + ", not this one (" + set.digest +
                      "), and the set's validation does not cite it");
  std::string h = "<h2>Campaign " + escape(d.value("campaign", "")) + "</h2>\n<p>From <code>" + escape(campaign_dir) + "</code>: campaign digest <code>" +
                  escape(digest) + "</code>, flown on the set <code>" + escape(flown) + "</code>" + (flown == set.digest ? "" : " (this set without its gate's checks)") +
                  ".</p>\n" + summary_table(d);
  for (const char* f : {"time_to_ring1_histogram", "separation_cdf", "start_map", "worst_trajectories"}) {
    const std::string png = campaign_dir + "/figures/" + f + ".png";
    if (std::filesystem::exists(png)) h += html::figure(png, std::string("campaign: ") + f);
  }
  return h;
}

}  // namespace hfc::campaign
