#include "plots/flight_figures.hpp"

#include <algorithm>
#include <limits>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>
#include <stdexcept>

#include "synthesis/formation/polar_partition.hpp"
#include "synthesis/formation/spherical_partition.hpp"

#include "common/json.hpp"
#include "common/read_file.hpp"
#include "flight/telemetry_log.hpp"

namespace hfc::plots {

namespace {

constexpr double kPi = 3.14159265358979323846;
// Coordination modes as logged (flight/coordination_layer.hpp).
const char* const kModes[] = {"Start", "PathZ", "PathC", "Ascend", "Hover", "Vel", "Descend", "Emergency", "Formation"};
const cv::Scalar kModeShade[] = {{245, 245, 245}, {230, 245, 230}, {245, 235, 225}, {230, 240, 250}, {240, 240, 240},
                                 {225, 235, 245}, {240, 230, 245}, {210, 210, 250}, {235, 250, 250}};

std::string stem(const std::string& path) { return std::filesystem::path(path).stem().string(); }

// The legend `hfc-fly csv --out F.csv` writes beside a CSV (F.csv.json,
// hfc.telemetry_csv/1): where present, each column's unit (for a header of
// bare names) and label for people come from it. A legend that does not parse,
// has another schema or names other columns than the header is refused.
void apply_csv_legend(const std::string& csv, FlightLog& log) {
  const std::string file = csv + ".json";
  const auto text = common::read_file(file);
  if (!text) return;
  const common::json::ParseResult r = common::json::parse(std::string_view(text->data(), text->size()));
  if (!r.value) throw std::invalid_argument(file + ": the CSV's legend does not parse: " + r.error);
  const common::json::Value* schema = r.value->find("schema");
  const common::json::Value* columns = r.value->find("columns");
  if (!schema || !schema->is_string() || schema->as_string() != "hfc.telemetry_csv/1" || !columns || !columns->is_array())
    throw std::invalid_argument(file + ": not an hfc.telemetry_csv/1 legend (schema, columns)");
  if (columns->as_array().size() != log.names.size())
    throw std::invalid_argument(file + ": the legend has " + std::to_string(columns->as_array().size()) + " columns, " + csv + " " +
                                std::to_string(log.names.size()));
  for (std::size_t i = 0; i < log.names.size(); ++i) {
    const common::json::Value& c = columns->as_array()[i];
    const common::json::Value *name = c.find("name"), *unit = c.find("unit"), *label = c.find("label");
    if (!name || !name->is_string() || name->as_string() != log.names[i] || !unit || !unit->is_string())
      throw std::invalid_argument(file + ": /columns/" + std::to_string(i) + ": not the CSV's column \"" + log.names[i] + "\" with a unit");
    if (!log.units[i].empty() && log.units[i] != unit->as_string())
      throw std::invalid_argument(file + ": /columns/" + std::to_string(i) + "/unit: \"" + unit->as_string() + "\", the CSV's header says \"" +
                                  log.units[i] + "\"");
    log.units[i] = unit->as_string();
    if (label && label->is_string() && !label->as_string().empty()) log.labels[i] = label->as_string();
  }
}

std::vector<Band> mode_bands(const FlightLog& log) {
  std::vector<Band> bands;
  const auto* t = log.column("t");
  const auto* m = log.column("coordination_mode");
  if (!t || !m || t->empty()) return bands;
  std::size_t start = 0;
  for (std::size_t i = 1; i <= t->size(); ++i)
    if (i == t->size() || (*m)[i] != (*m)[start]) {
      const int mode = static_cast<int>((*m)[start]);
      if (mode >= 0 && mode < 9) bands.push_back({(*t)[start], (*t)[i - 1], kModes[mode], kModeShade[mode]});
      start = i;
    }
  return bands;
}

// The telemetry's own columns (not the model's), named for people.
std::string fixed_column_label(const std::string& name) {
  static const std::pair<const char*, const char*> labels[] = {
      {"est_x", "north x, estimated"}, {"true_x", "north x, true"},   {"est_y", "east y, estimated"},
      {"true_y", "east y, true"},      {"est_z", "down z, estimated"}, {"true_z", "down z, true"},
      {"est_psi", "heading psi, estimated"}, {"true_psi", "heading psi, true"}};
  for (const auto& [n, l] : labels)
    if (name == n) return l;
  return "";
}

std::string unit_of(const FlightLog& log, const std::string& name) {
  for (std::size_t i = 0; i < log.names.size() && i < log.units.size(); ++i)
    if (log.names[i] == name) return log.units[i];
  return "";
}

constexpr double kDegPerRad = 180.0 / kPi;

// One panel of columns against time, for every log; `names` in the order of the colours within a log.
// With `degrees`, columns in rad (and the reference lines, which are then in rad) are drawn in degrees.
Panel time_panel(const std::vector<FlightLog>& logs, const std::vector<std::string>& names, const std::string& title,
                 const std::string& y_label, const std::vector<double>& hlines = {}, bool degrees = false) {
  Panel p;
  p.title = title;
  p.x.label = "time (s)";
  p.y.label = y_label;
  p.hlines = hlines;
  if (degrees)
    for (double& h : p.hlines) h *= kDegPerRad;
  // Every vehicle's flight modes: one horizontal strip per log, labelled with the log where several overlay.
  for (std::size_t k = 0; k < logs.size(); ++k)
    for (Band b : mode_bands(logs[k])) {
      b.top = static_cast<double>(k) / static_cast<double>(logs.size());
      b.bottom = static_cast<double>(k + 1) / static_cast<double>(logs.size());
      if (logs.size() > 1) b.label = logs[k].label + ": " + b.label;
      p.bands.push_back(std::move(b));
    }
  for (std::size_t k = 0; k < logs.size(); ++k)
    for (std::size_t n = 0; n < names.size(); ++n) {
      const auto* t = logs[k].column("t");
      const auto* y = logs[k].column(names[n]);
      if (!t || !y) continue;
      Series s;
      const std::string fixed = fixed_column_label(names[n]), stored = unit_of(logs[k], names[n]);
      const bool to_degrees = degrees && (stored == "rad" || stored == "rad/s");
      const std::string unit = to_degrees ? (stored == "rad" ? "deg" : "deg/s") : stored;
      s.label = (logs.size() > 1 ? logs[k].label + ": " : std::string()) + (fixed.empty() ? logs[k].label_of(names[n]) : fixed) +
                (unit.empty() ? std::string() : " (" + unit + ")");
      s.x = *t;
      s.y = *y;
      if (to_degrees)
        for (double& v : s.y) v *= kDegPerRad;
      const cv::Scalar c = log_colour(k * names.size() + n);
      s.colour = c;
      s.thickness = 1;
      p.series.push_back(std::move(s));
    }
  return p;
}

bool any_series(const std::vector<Panel>& panels) {
  for (const auto& p : panels)
    if (!p.series.empty()) return true;
  return false;
}

// Plot convention for ground tracks: east to the right, north up.
Series track(const FlightLog& log, const std::string& x, const std::string& y, const std::string& label, cv::Scalar colour) {
  Series s;
  s.label = label;
  if (const auto* cx = log.column(x)) s.y = *cx;
  if (const auto* cy = log.column(y)) s.x = *cy;
  s.colour = colour;
  s.thickness = 1;
  return s;
}

bool formation(const FlightLog& log) {
  const auto* a = log.column("formation_active");
  if (!a) return false;
  for (double v : *a)
    if (v != 0) return true;
  return false;
}

// Only the samples where the formation layer ran.
// A panel seen from above (east right, north up, equal aspect), and a series of unjoined markers.
Panel view_from_above(const std::string& title, const std::string& east_label, const std::string& north_label) {
  Panel p;
  p.title = title;
  p.x.label = east_label;
  p.y.label = north_label;
  p.equal_aspect = true;
  return p;
}
Series markers(const std::string& label, int thickness, const cv::Scalar& colour) {
  Series s;
  s.label = label;
  s.line = false;
  s.thickness = thickness;
  s.colour = colour;
  return s;
}
const cv::Scalar kSlotColour{220, 200, 0};  // cyan (BGR): apart from the tracks' palette (orange is a track's)
const cv::Scalar kMarkColour{20, 20, 20};

Series formation_series(const FlightLog& log, const std::string& xs, const std::string& ys, double sx, double sy) {
  Series s;
  const auto *a = log.column("formation_active"), *x = log.column(xs), *y = log.column(ys);
  for (std::size_t i = 0; a && x && y && i < a->size(); ++i) {
    s.x.push_back((*a)[i] != 0 ? sx * (*x)[i] : NAN);
    s.y.push_back((*a)[i] != 0 ? sy * (*y)[i] : NAN);
  }
  return s;
}

}  // namespace

std::vector<PairSeparationSeries> pair_separations(const std::vector<FlightLog>& logs) {
  std::vector<const FlightLog*> with_truth;
  for (const FlightLog& l : logs)
    if (l.column("t") && l.column("true_x") && l.column("true_y") && l.column("true_z")) with_truth.push_back(&l);
  // One run: the first such log's folder (both executives write a run's logs
  // into one) and its clock; other logs join only from that folder with the
  // same t in every row (hfc-fly run --compare's linear/ and nonlinear/ are two runs).
  std::vector<const FlightLog*> run;
  auto folder = [](const FlightLog* l) { return std::filesystem::path(l->source).parent_path().lexically_normal(); };
  for (const FlightLog* l : with_truth) {
    const auto &t = *l->column("t");
    if (!run.empty()) {
      if (folder(l) != folder(run[0])) continue;
      const auto& t0 = *run[0]->column("t");
      if (t.size() != t0.size()) continue;
      bool same = true;
      for (std::size_t k = 0; same && k < t.size(); ++k) same = std::abs(t[k] - t0[k]) < 1e-9;
      if (!same) continue;
    }
    run.push_back(l);
  }
  std::vector<PairSeparationSeries> out;
  for (std::size_t i = 0; i < run.size(); ++i)
    for (std::size_t j = i + 1; j < run.size(); ++j) {
      PairSeparationSeries p{run[i]->label, run[j]->label, *run[i]->column("t"), {}, std::numeric_limits<double>::infinity(), 0};
      const auto &xa = *run[i]->column("true_x"), &ya = *run[i]->column("true_y"), &za = *run[i]->column("true_z");
      const auto &xb = *run[j]->column("true_x"), &yb = *run[j]->column("true_y"), &zb = *run[j]->column("true_z");
      for (std::size_t k = 0; k < p.t.size(); ++k) {
        const double d = std::sqrt((xa[k] - xb[k]) * (xa[k] - xb[k]) + (ya[k] - yb[k]) * (ya[k] - yb[k]) + (za[k] - zb[k]) * (za[k] - zb[k]));
        p.d.push_back(d);
        if (d < p.min_m) p.min_m = d, p.t_min_s = p.t[k];
      }
      out.push_back(std::move(p));
    }
  return out;
}

Histogram log_histogram(const std::vector<double>& values, int bins) {
  Histogram h;
  double lo = std::numeric_limits<double>::infinity(), hi = 0;
  for (double x : values)
    if (x > 0 && std::isfinite(x)) lo = std::min(lo, x), hi = std::max(hi, x);
  if (!(hi > 0) || bins < 1) return h;
  if (hi <= lo) hi = lo * 1.01;  // one distinct value: a narrow range around it
  const double l0 = std::log(lo), step = (std::log(hi) - l0) / bins;
  for (int b = 0; b <= bins; ++b) h.edges.push_back(std::exp(l0 + step * b));
  h.edges.front() = lo, h.edges.back() = hi;
  h.counts.assign(static_cast<std::size_t>(bins), 0.0);
  for (double x : values) {
    if (!(x > 0) || !std::isfinite(x)) continue;
    const auto at = std::upper_bound(h.edges.begin(), h.edges.end(), x) - h.edges.begin() - 1;  // edges[at] <= x < edges[at + 1]
    h.counts[static_cast<std::size_t>(std::clamp<std::ptrdiff_t>(at, 0, bins - 1))] += 1;
  }
  return h;
}

cv::Scalar log_colour(std::size_t i) {
  static const cv::Scalar c[] = {{180, 60, 20}, {30, 30, 200}, {40, 150, 40}, {0, 140, 230}, {150, 40, 150}, {120, 120, 0}};
  return c[i % 6];
}

PartitionOverlay partition_overlay(const flight::FormationGains& f) {
  PartitionOverlay o;
  const auto conv = formation::parse_count_convention(f.convention);
  o.present = true;
  o.spherical = f.spherical;
  o.R_m = f.R_m;
  if (f.spherical) {
    const formation::SphericalPartition p(f.R_m, f.n_r, f.n_theta, f.n_phi, conv);
    o.rings = p.rings(), o.sectors = p.sectors();
  } else {
    const formation::PolarPartition p(f.R_m, f.n_r, f.n_theta, conv);
    o.rings = p.rings(), o.sectors = p.sectors();
  }
  return o;
}

std::vector<Series> partition_lines(const PartitionOverlay& o, bool with_rays) {
  std::vector<Series> out;
  if (!o.present) return out;
  for (int i = 1; i <= o.rings; ++i) {
    Series c;
    const double r = o.R_m * i / o.rings;
    for (int k = 0; k <= 180; ++k) c.x.push_back(r * std::cos(2 * kPi * k / 180)), c.y.push_back(r * std::sin(2 * kPi * k / 180));
    c.colour = cv::Scalar(190, 190, 190);
    c.thickness = 1;
    out.push_back(std::move(c));
  }
  for (int j = 0; with_rays && j < o.sectors; ++j) {
    Series ray;
    const double a = 2 * kPi * j / o.sectors;
    ray.x = {0, o.R_m * std::sin(a)};
    ray.y = {0, o.R_m * std::cos(a)};
    ray.colour = cv::Scalar(210, 210, 210);
    ray.thickness = 1;
    out.push_back(std::move(ray));
  }
  return out;
}

std::vector<Note> ring_labels(const PartitionOverlay& o) {
  std::vector<Note> out;
  if (!o.present) return out;
  const double a = o.sectors > 0 ? kPi / o.sectors : kPi / 4;
  for (int i = 1; i <= o.rings; ++i) {
    const double r = o.R_m * i / o.rings;
    char t[32];
    std::snprintf(t, sizeof t, "%g m", r);
    out.push_back({r * std::sin(a), r * std::cos(a), t, 0.35});
  }
  return out;
}

const std::vector<double>* FlightLog::column(const std::string& name) const {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return &columns[i];
  return nullptr;
}

std::string FlightLog::label_of(const std::string& name) const {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return i < labels.size() && !labels[i].empty() ? labels[i] : name;
  return name;
}

FlightLog read_flight_log(const std::string& path) {
  FlightLog log;
  log.source = path;
  log.label = stem(path);
  std::ifstream probe(path, std::ios::binary);
  if (!probe) throw std::invalid_argument(path + ": cannot open the log");
  char magic[8] = {};
  probe.read(magic, 8);
  if (std::string(magic, 6) == "HFCLOG") {
    const flight::TelemetryRead r = flight::read_telemetry(path);
    if (!r.error.empty()) throw std::invalid_argument(r.error);
    for (const auto& f : r.fields) log.names.push_back(f.name), log.units.push_back(f.unit), log.labels.push_back(f.label.empty() ? f.name : f.label);
    log.columns.assign(log.names.size(), {});
    for (const auto& row : r.samples)
      for (std::size_t i = 0; i < row.size(); ++i) log.columns[i].push_back(row[i]);
  } else {
    std::ifstream in(path);
    std::string line;
    if (!std::getline(in, line)) throw std::invalid_argument(path + ": empty CSV file");
    std::stringstream header(line);
    for (std::string cell; std::getline(header, cell, ',');) {
      const auto b = cell.find(" [");
      const std::string name = b == std::string::npos ? cell : cell.substr(0, b);
      if (name.empty()) throw std::invalid_argument(path + ": header column " + std::to_string(log.names.size() + 1) + " has no name");
      log.names.push_back(name);
      log.labels.push_back(name);  // a CSV header carries names and units only
      const auto e = cell.rfind(']');
      log.units.push_back(b == std::string::npos || e == std::string::npos || e < b + 2 ? "" : cell.substr(b + 2, e - b - 2));
    }
    apply_csv_legend(path, log);
    log.columns.assign(log.names.size(), {});
    for (std::size_t row = 2; std::getline(in, line); ++row) {
      if (line.empty()) continue;
      std::stringstream cells(line);
      std::size_t c = 0;
      for (std::string cell; std::getline(cells, cell, ','); ++c) {
        if (c >= log.names.size()) throw std::invalid_argument(path + ": row " + std::to_string(row) + " has more values than the header names");
        char* end = nullptr;
        const double v = std::strtod(cell.c_str(), &end);
        if (cell.empty() || end != cell.c_str() + cell.size())
          throw std::invalid_argument(path + ": row " + std::to_string(row) + ", column \"" + log.names[c] + "\": not a number: \"" + cell + "\"");
        log.columns[c].push_back(v);
      }
      if (c != log.names.size())
        throw std::invalid_argument(path + ": row " + std::to_string(row) + " has " + std::to_string(c) + " values, the header names " +
                                    std::to_string(log.names.size()));
    }
  }
  if (!log.column("t")) throw std::invalid_argument(path + ": no column \"t\" (time, s)");
  // Tick timing beside the log (the log itself stays bit-identical between runs).
  std::ifstream ticks(path + ".ticks");
  for (double us; ticks >> us;) log.tick_us.push_back(us);
  return log;
}

namespace {

std::vector<std::string> of_unit(const std::vector<std::pair<std::string, std::string>>& columns, const std::string& unit) {
  std::vector<std::string> out;
  for (const auto& [name, u] : columns)
    if (u == unit) out.push_back(name);
  return out;
}

// The model's own columns of a telemetry log (flight/vehicle_telemetry.hpp):
// its states (est_<name>) between est_psi and ref_0, its inputs between ref_3
// and saturated (ref_0_velocity and ref_3_position in a CSV whose references
// were split, `hfc-fly csv`); with the units, so any airframe's log is drawn
// from its names.
struct ModelColumns {
  std::vector<std::pair<std::string, std::string>> states, inputs;  // (column, unit)
};
ModelColumns model_columns(const FlightLog& log) {
  ModelColumns m;
  auto at = [&](const char* n) { return std::find(log.names.begin(), log.names.end(), n) - log.names.begin(); };
  const auto n = static_cast<std::ptrdiff_t>(log.names.size());
  const auto psi = at("est_psi"), r0 = at("ref_0") < n ? at("ref_0") : at("ref_0_velocity"),
             r3 = at("ref_3") < n ? at("ref_3") : at("ref_3_position"), sat = at("saturated");
  const auto unit = [&](std::ptrdiff_t i) { return i < static_cast<std::ptrdiff_t>(log.units.size()) ? log.units[static_cast<std::size_t>(i)] : ""; };
  for (auto i = psi + 1; i < r0 && r0 < static_cast<std::ptrdiff_t>(log.names.size()); ++i) m.states.emplace_back(log.names[static_cast<std::size_t>(i)], unit(i));
  for (auto i = r3 + 1; i < sat && sat < static_cast<std::ptrdiff_t>(log.names.size()); ++i) m.inputs.emplace_back(log.names[static_cast<std::size_t>(i)], unit(i));
  return m;
}

}  // namespace

void label_logs_apart(std::vector<FlightLog>& logs) {
  std::vector<bool> shared(logs.size(), false);
  for (std::size_t i = 0; i < logs.size(); ++i)
    for (std::size_t j = i + 1; j < logs.size(); ++j)
      if (logs[i].label == logs[j].label) shared[i] = shared[j] = true;
  for (std::size_t i = 0; i < logs.size(); ++i)
    if (shared[i]) {
      const std::filesystem::path p(logs[i].source);
      const std::string folder = p.parent_path().filename().string();
      logs[i].label = (folder.empty() ? std::string(".") : folder) + "/" + p.stem().string();
    }
}

std::vector<FlightFigure> flight_figure_set(const std::vector<FlightLog>& logs, const PartitionOverlay& part,
                                           const FlightFigureOptions& options) {
  std::vector<FlightFigure> out;
  const ModelColumns model = logs.empty() ? ModelColumns{} : model_columns(logs[0]);
  auto save = [&](const std::string& name, const std::string& what, const std::vector<Panel>& panels, int rows, int cols) {
    if (any_series(panels)) out.push_back({name, what, panels, rows, cols});
  };
  const bool deg = options.degrees;
  const std::string angle = deg ? "deg" : "rad";
  {
    std::vector<Panel> states = {time_panel(logs, {"est_x", "true_x"}, "north position", "x (m)"),
                                 time_panel(logs, {"est_y", "true_y"}, "east position", "y (m)"),
                                 time_panel(logs, {"est_z", "true_z"}, "altitude", "z (m)"),
                                 time_panel(logs, {"est_psi"}, "heading", "psi (" + angle + ")", {}, deg)};
    // The model's states by unit, a few lines to a panel: at most kSeriesPerPanel
    // series (fewer columns where several logs overlay, one at the least).
    const std::size_t per = std::max<std::size_t>(1, kSeriesPerPanel / std::max<std::size_t>(1, logs.size()));
    const struct {
      const char *unit, *title, *axis;
    } groups[] = {{"m/s", "body velocities", "velocity (m/s)"},
                  {"rad/s", "angular rates", deg ? "rate (deg/s)" : "rate (rad/s)"},
                  {"rad", "attitude and rotor angles", deg ? "angle (deg)" : "angle (rad)"}};
    for (const auto& g : groups) {
      const std::vector<std::string> names = of_unit(model.states, g.unit);
      const std::size_t panels = (names.size() + per - 1) / per;
      for (std::size_t i = 0; i < names.size(); i += per)
        states.push_back(time_panel(logs, std::vector<std::string>(names.begin() + static_cast<std::ptrdiff_t>(i),
                                                                   names.begin() + static_cast<std::ptrdiff_t>(std::min(i + per, names.size()))),
                                    panels > 1 ? std::string(g.title) + " (" + std::to_string(i / per + 1) + " of " + std::to_string(panels) + ")"
                                               : std::string(g.title),
                                    g.axis, {}, deg));
    }
    save("states.png", "states against time, flight modes shaded", states, static_cast<int>((states.size() + 1) / 2), 2);
  }
  {  // one panel per servo of the model, named as the model names it
    std::vector<Panel> servos;
    for (const auto& [name, unit] : model.inputs) {
      const std::string u = unit.empty() ? "rad" : unit;
      servos.push_back(time_panel(logs, {name}, logs[0].label_of(name), name + " (" + (deg && u == "rad" ? "deg" : u) + ")", {-0.5, 0.5}, deg));
    }
    const int n = static_cast<int>(servos.size()), cols = n > 1 ? 2 : 1;
    if (n > 0) save("controls.png", "servo commands against time with the 0.5 rad limit", servos, (n + cols - 1) / cols, cols);
  }
  // x-y: every vehicle's track, and the leader's as its follower heard it.
  {
    Panel ground;
    ground.title = "x-y trajectories";
    ground.x.label = "east (m)";
    ground.y.label = "north (m)";
    ground.equal_aspect = true;
    for (std::size_t k = 0; k < logs.size(); ++k) {
      ground.series.push_back(track(logs[k], "true_x", "true_y", logs[k].label, log_colour(k)));
      if (formation(logs[k])) {
        Series l = formation_series(logs[k], "leader_y", "leader_x", 1, 1);
        l.label = logs[k].label + ": leader";
        l.colour = log_colour(k + 3);
        l.thickness = 1;
        ground.series.push_back(std::move(l));
      }
    }
    std::vector<Panel> panels = {ground};
    for (std::size_t k = 0; k < logs.size(); ++k) {
      if (!formation(logs[k]) || !part.present) continue;
      Panel rel;
      rel.title = "relative to the desired position, over the partition";
      rel.x.label = "east (m)";
      rel.y.label = "north (m)";
      rel.equal_aspect = true;
      rel.series = partition_lines(part, true);
      rel.notes = ring_labels(part);
      Series s = formation_series(logs[k], "rel_y", "rel_x", 1, 1);
      s.label = logs[k].label;
      s.colour = log_colour(k);
      rel.series.push_back(std::move(s));
      panels.push_back(std::move(rel));
      break;
    }
    save("trajectory_xy.png", "x-y trajectories, and the relative one over the partition", panels, 1, static_cast<int>(panels.size()));
  }
  // Distance to the desired position with the ring radii.
  {
    Panel d = time_panel({}, {}, "distance to the desired position", "distance (m)");
    for (std::size_t k = 0; k < logs.size(); ++k) {
      if (!formation(logs[k])) continue;
      for (const char* name : {"distance", "true_distance"}) {
        Series s = formation_series(logs[k], "t", name, 1, 1);
        s.label = logs[k].label + ": " + (std::string(name) == "distance" ? "estimated" : "true");
        s.colour = log_colour(2 * k + (std::string(name) == "distance" ? 0 : 1));
        s.thickness = 1;
        d.series.push_back(std::move(s));
      }
      if (d.bands.empty()) d.bands = mode_bands(logs[k]);
    }
    for (int i = 1; part.present && i <= std::min(part.rings, 4); ++i) d.hlines.push_back(part.R_m * i / part.rings);
    save("distance.png", "distance to the desired position with ring radii", {d}, 1, 1);
  }
  // Several vehicles of one run: the formation from above and every pair's separation.
  if (const std::vector<PairSeparationSeries> pairs = pair_separations(logs);
      pairs.size() >= 3 || (!pairs.empty() && (options.separation_limit_m > 0 || !options.obstacles.empty()))) {
    Panel top = view_from_above("the formation from above: tracks, final positions, slots at the end", "east (m)", "north (m)");
    Series ends = markers("final position", 5, kMarkColour), slots = markers("follower slot at the end", 3, kSlotColour);
    for (std::size_t k = 0; k < logs.size(); ++k) {
      const auto *x = logs[k].column("true_x"), *y = logs[k].column("true_y");
      if (!x || !y || x->empty()) continue;
      top.series.push_back(track(logs[k], "true_x", "true_y", logs[k].label, log_colour(k)));
      ends.x.push_back(y->back()), ends.y.push_back(x->back());
      // The slot: the estimate less the position relative to the desired one (both ground frame).
      const auto *ex = logs[k].column("est_x"), *ey = logs[k].column("est_y"), *rx = logs[k].column("rel_x"), *ry = logs[k].column("rel_y"),
                 *a = logs[k].column("formation_active");
      if (ex && ey && rx && ry && a && a->back() != 0) slots.x.push_back(ey->back() - ry->back()), slots.y.push_back(ex->back() - rx->back());
    }
    top.series.push_back(std::move(ends));
    if (!slots.x.empty()) top.series.push_back(std::move(slots));
    for (const FlightFigureOptions::Obstacle& ob : options.obstacles) {
      Series c;
      c.label = "obstacle " + ob.id + " (radius " + tick_label(ob.radius_m) + " m)";
      c.colour = {150, 30, 120};  // purple (BGR), apart from the tracks' colours
      c.thickness = 2;
      for (int i = 0; i <= 72; ++i) {  // its outline, 5 degrees per segment
        const double a = 2 * kPi * i / 72;
        c.x.push_back(ob.east_m + ob.radius_m * std::sin(a)), c.y.push_back(ob.north_m + ob.radius_m * std::cos(a));
      }
      top.series.push_back(std::move(c));
    }
    save("formation_top.png", "the formation from above: every vehicle's track, final position and slot", {top}, 1, 1);

    // The reference's frame: where each follower was against the state it flew by (the leader's, or in a
    // chain the follower ahead's: the log's leader_* columns), and the slots it was given, once a second (a
    // reconfiguration moves them; docs/des.md "Reconfiguration").
    Panel frame = view_from_above("relative to each follower's reference (as it heard it: the leader, or in a chain the follower ahead): tracks and slots",
                                  "east of the reference (m)", "north of the reference (m)");
    Series given = markers("slot given (once a second)", 2, kSlotColour), leader_mark = markers("reference", 5, kMarkColour);
    leader_mark.x = {0.0}, leader_mark.y = {0.0};
    for (std::size_t k = 0; k < logs.size(); ++k) {
      const auto *t = logs[k].column("t"), *a = logs[k].column("formation_active"), *ex = logs[k].column("est_x"), *ey = logs[k].column("est_y"),
                 *lx = logs[k].column("leader_x"), *ly = logs[k].column("leader_y"), *rx = logs[k].column("rel_x"), *ry = logs[k].column("rel_y");
      if (!formation(logs[k]) || !t || !ex || !ey || !lx || !ly || !rx || !ry) continue;
      Series s;
      s.label = logs[k].label;
      s.colour = log_colour(k);
      double next_slot_s = -INFINITY;
      for (std::size_t i = 0; i < a->size(); ++i) {
        const bool on = (*a)[i] != 0;
        s.x.push_back(on ? (*ey)[i] - (*ly)[i] : NAN), s.y.push_back(on ? (*ex)[i] - (*lx)[i] : NAN);
        if (on && (*t)[i] >= next_slot_s) {
          given.x.push_back((*ey)[i] - (*ry)[i] - (*ly)[i]), given.y.push_back((*ex)[i] - (*rx)[i] - (*lx)[i]);
          next_slot_s = (*t)[i] + 1;
        }
      }
      frame.series.push_back(std::move(s));
    }
    if (!frame.series.empty()) {
      frame.series.push_back(std::move(given));
      frame.series.push_back(std::move(leader_mark));
      save("formation_relative.png", "the formation relative to each follower's reference: every follower's track and the slots it was given", {frame}, 1, 1);
    }

    Panel least = time_panel({}, {}, "least separation over all " + std::to_string(pairs.size()) + " pairs (true positions)", "separation (m)");
    Series m;
    m.label = "least over pairs";
    m.colour = log_colour(0);
    for (std::size_t k = 0; k < pairs[0].t.size(); ++k) {
      double d = std::numeric_limits<double>::infinity();
      for (const auto& p : pairs) d = std::min(d, p.d[k]);
      m.x.push_back(pairs[0].t[k]), m.y.push_back(d);
    }
    least.series.push_back(std::move(m));
    if (options.separation_limit_m > 0) {
      least.hlines.push_back(options.separation_limit_m);
      least.notes.push_back({pairs[0].t.front(), options.separation_limit_m, "limit " + tick_label(options.separation_limit_m) + " m"});
    }
    std::vector<std::size_t> order(pairs.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) { return pairs[i].min_m < pairs[j].min_m; });
    const std::size_t shown = std::min(kSeriesPerPanel, pairs.size());
    Panel closest = time_panel({}, {}, "the " + std::to_string(shown) + " closest pairs" +
                                           (pairs.size() > shown ? "; every other pair at least " + tick_label(pairs[order[shown]].min_m) + " m apart" : ""),
                               "separation (m)");
    for (std::size_t i = 0; i < shown; ++i) {
      const PairSeparationSeries& p = pairs[order[i]];
      Series s;
      s.label = p.a + " - " + p.b + " (least " + tick_label(p.min_m) + " m)";
      s.x = p.t, s.y = p.d;
      s.colour = log_colour(i + 1);
      s.thickness = 1;
      closest.series.push_back(std::move(s));
    }
    closest.hlines = least.hlines;
    closest.notes = least.notes;
    save("separation.png", "separation of every pair of vehicles against time, with the limit", {least, closest}, 2, 1);
  }
  // 3-D: projections of the relative trajectory and an oblique view (NED partition frame shown with up positive).
  {
    std::vector<Panel> panels;
    const struct {
      const char *x, *y, *title, *xl, *yl;
      double sy;
    } views[] = {{"rel_y", "rel_x", "x-y projection", "east (m)", "north (m)", 1},
                 {"rel_x", "rel_z", "x-z projection", "north (m)", "up (m)", -1},
                 {"rel_y", "rel_z", "y-z projection", "east (m)", "up (m)", -1}};
    bool spherical = part.present && part.spherical;
    for (const auto& v : views) {
      Panel p;
      p.title = v.title;
      p.x.label = v.xl;
      p.y.label = v.yl;
      p.equal_aspect = true;
      p.series = partition_lines(part, false);
      for (std::size_t k = 0; k < logs.size() && spherical; ++k)
        if (formation(logs[k])) {
          Series s = formation_series(logs[k], v.x, v.y, 1, v.sy);
          s.label = logs[k].label;
          s.colour = log_colour(k);
          p.series.push_back(std::move(s));
        }
      panels.push_back(std::move(p));
    }
    Panel oblique;
    oblique.title = "oblique view";
    oblique.x.label = "(m)";
    oblique.y.label = "(m)";
    oblique.equal_aspect = true;
    for (std::size_t k = 0; k < logs.size() && spherical; ++k) {
      if (!formation(logs[k])) continue;
      const Series n = formation_series(logs[k], "rel_x", "rel_y", 1, 1), u = formation_series(logs[k], "t", "rel_z", 1, -1);
      Series s;
      s.label = logs[k].label;
      s.colour = log_colour(k);
      for (std::size_t i = 0; i < n.x.size(); ++i) {  // azimuth 30 deg, elevation 25 deg
        const double e = n.y[i], no = n.x[i], up = u.y[i];
        s.x.push_back(e * std::cos(0.52) - no * std::sin(0.52));
        s.y.push_back(up * std::cos(0.44) + (e * std::sin(0.52) + no * std::cos(0.52)) * std::sin(0.44));
      }
      oblique.series.push_back(std::move(s));
    }
    panels.push_back(std::move(oblique));
    bool any = false;
    for (const auto& p : panels)
      for (const auto& s : p.series) any = any || !s.label.empty();
    if (any) save("trajectory_3d.png", "3-D relative trajectory: projections and an oblique view", panels, 2, 2);
  }
  // Tick-time histogram.
  {
    Panel h;
    h.title = "control tick compute time";
    h.x.label = "tick time (us, log bins)";
    h.y.label = "ticks";
    h.x.log = true;
    for (std::size_t k = 0; k < logs.size(); ++k) {
      const Histogram hist = log_histogram(logs[k].tick_us, 40);
      if (hist.counts.empty()) continue;
      Series s;
      s.label = logs[k].label;
      s.colour = log_colour(k);
      for (std::size_t b = 0; b < hist.counts.size(); ++b) {  // steps
        s.x.insert(s.x.end(), {hist.edges[b], hist.edges[b + 1]});
        s.y.insert(s.y.end(), {hist.counts[b], hist.counts[b]});
      }
      h.series.push_back(std::move(s));
    }
    save("tick_histogram.png", "histogram of the control tick's compute time", {h}, 1, 1);
  }
  return out;
}

std::vector<FigureFile> flight_figures(const std::vector<FlightLog>& logs, const PartitionOverlay& part, const std::string& dir,
                                       int width, int height, const FigureFormats& formats, const FlightFigureOptions& options) {
  std::filesystem::create_directories(dir);
  std::vector<FigureFile> out;
  for (const FlightFigure& f : flight_figure_set(logs, part, options)) {
    const int h = height * std::max(3, f.rows) / 3;  // beyond three rows of panels, taller rather than squeezed
    for (const std::string& file : save_figure(dir + "/" + figure_stem(f.file), f.panels, f.rows, f.cols, width, h, formats))
      out.push_back({file, f.what});
  }
  return out;
}

void formation_video(const FlightLog& log, const PartitionOverlay& part, const std::string& path, double speedup, int fps, int size) {
  if (!formation(log)) throw std::invalid_argument(log.source + ": no formation columns (formation_active, rel_x, rel_y): not a follower's log");
  const auto *t = log.column("t"), *rx = log.column("rel_x"), *ry = log.column("rel_y"), *a = log.column("formation_active");
  const std::string tmp = path + ".tmp.avi";
  cv::VideoWriter w(tmp, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, cv::Size(size, size));
  if (!w.isOpened()) throw std::runtime_error(path + ": cannot open a video writer (MJPEG/AVI)");
  const double frame_dt = speedup / fps;
  const double R = part.present ? part.R_m : 50;
  std::size_t i = 0;
  for (double ft = t->front(); ft <= t->back(); ft += frame_dt) {
    while (i + 1 < t->size() && (*t)[i + 1] <= ft) ++i;
    Panel p;
    p.title = log.label + "  t = " + std::to_string(static_cast<int>(ft)) + " s";
    p.x.label = "east (m)";
    p.y.label = "north (m)";
    p.x.min = p.y.min = -R;
    p.x.max = p.y.max = R;
    p.equal_aspect = true;
    p.series = partition_lines(part, true);
    p.notes = ring_labels(part);
    Series trail, now;
    for (std::size_t k = 0; k <= i; ++k)
      if ((*a)[k] != 0) trail.x.push_back((*ry)[k]), trail.y.push_back((*rx)[k]);
    trail.colour = log_colour(0);
    trail.thickness = 1;
    now.line = false;
    now.thickness = 4;
    now.colour = log_colour(1);
    if (!trail.x.empty()) now.x = {trail.x.back()}, now.y = {trail.y.back()};
    p.series.push_back(std::move(trail));
    p.series.push_back(std::move(now));
    w.write(render({p}, 1, 1, size, size));
  }
  w.release();
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw std::runtime_error(path + ": cannot move the video into place");
}

}  // namespace hfc::plots
