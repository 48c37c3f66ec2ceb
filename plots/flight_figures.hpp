#pragma once
// Flight-test figures from telemetry logs (or CSV files with named columns):
// states and controls against time with the flight modes shaded and labelled
// (Figs. 2.17-2.23, 3.8-3.10, 5.4-5.18), x-y trajectories of leader and
// follower and the relative trajectory over the partition (Figs. 4.14, 4.17,
// 5.6, 5.8, 5.14), the distance to the desired position with the ring radii
// (Figs. 4.16, 5.12, 5.19), 3-D trajectories in projections and an oblique view
// (Figs. 4.23-4.25, 5.20-5.21), the tick-time histogram, and a video of the
// formation (cv::VideoWriter). Several logs overlay in one figure set.
#include <string>
#include <vector>

#include "flight/gain_set.hpp"
#include "plots/figure.hpp"

namespace hfc::plots {

/// A flight log as named columns.
struct FlightLog {
  std::string source, label;  ///< label: the legend entry (the file's stem)
  std::vector<std::string> names;
  std::vector<std::string> units;  ///< per column ("" where a CSV header gives none)
  std::vector<std::string> labels; ///< per column, for people (the log's label, else the name)
  std::vector<std::vector<double>> columns;
  std::vector<double> tick_us;  ///< per-tick compute time, from <log>.ticks when it exists
  /// The column, or nullptr.
  const std::vector<double>* column(const std::string& name) const;
  /// The column's label for people ("lateral body velocity V_yb"), or the name itself.
  std::string label_of(const std::string& name) const;
  std::size_t rows() const { return columns.empty() ? 0 : columns[0].size(); }
};

/// Reads an hfc telemetry log, or a CSV file whose header row names its
/// columns ("name" or "name [unit]"). Throws std::invalid_argument naming the
/// file and, for CSV, the row and column of a malformed value; a log without a
/// "t" column is refused by name.
FlightLog read_flight_log(const std::string& path);

/// Where logs to be overlaid share a label (the same vehicle flown twice, e.g.
/// `hfc-fly run --compare`'s linear/follower.log and nonlinear/follower.log),
/// labels each of them by its folder and stem ("nonlinear/follower").
void label_logs_apart(std::vector<FlightLog>& logs);

struct PartitionOverlay {  ///< the formation partition to draw (from the gain set)
  bool present = false, spherical = false;
  double R_m = 0;
  int rings = 0, sectors = 0;
};

/// The overlay for a follower's partition as its gain set describes it (rings
/// and sectors from n_r, n_theta and the count convention).
PartitionOverlay partition_overlay(const flight::FormationGains& f);

/// The overlay's ring circles and (with_rays) sector rays as grey lines, in the
/// plot convention of every x-y figure here: east to the right, north up, so a
/// ray at theta (from north towards east) runs to (R sin theta, R cos theta).
std::vector<Series> partition_lines(const PartitionOverlay& o, bool with_rays);
/// Each ring's radius written on it ("4 m"), half a sector clockwise of north
/// so that no ray runs through the text.
std::vector<Note> ring_labels(const PartitionOverlay& o);

/// One file written: a figure in one format.
struct FigureFile {
  std::string path, what;
};

/// One figure of the set, before rendering.
struct FlightFigure {
  std::string file, what;
  std::vector<Panel> panels;
  int rows = 1, cols = 1;
};
/// How the flight figures are drawn.
struct FlightFigureOptions {
  bool degrees = false;  ///< angles (rad) and rates (rad/s), servo limits included, in deg and deg/s
  /// The least distance two vehicles may come to (m; 0: none), drawn on the separation figure.
  double separation_limit_m = 0;
  /// Declared obstacles (a scenario's `obstacles`: vertical cylinders), drawn on the formation seen from above.
  struct Obstacle {
    std::string id;
    double north_m = 0, east_m = 0, radius_m = 0;
  };
  std::vector<Obstacle> obstacles{};
};

/// Two vehicles' true separation over time, from two logs of one run.
struct PairSeparationSeries {
  std::string a, b;  ///< the logs' labels
  std::vector<double> t, d;
  double min_m = 0, t_min_s = 0;
};
/// For every pair of logs of one run with true_x, true_y, true_z: |true
/// position a - true position b| at every row, in log order. One run: the
/// first such log's folder and clock (the same t in every row), as both
/// executives write a run; logs of another run overlaid (another folder or
/// clock) are left out of every pair.
std::vector<PairSeparationSeries> pair_separations(const std::vector<FlightLog>& logs);
/// At most this many series in a time panel (a panel of the model's states
/// holds kSeriesPerPanel / logs columns, at least one; more make more panels).
inline constexpr std::size_t kSeriesPerPanel = 4;

/// The figure set for `logs` (overlaid); a figure whose columns no log has is
/// left out. With three or more vehicles of one run (or two and a separation
/// limit): formation_top (every vehicle's true track, its final position and
/// each follower's slot at the end: its estimate less its relative position)
/// and separation (the least separation over all pairs against time with the
/// limit, then the four closest pairs). Series are named for people with their unit ("north x,
/// estimated (m)", "lateral body velocity V_yb (m/s)"), prefixed with the log
/// where several overlay.
std::vector<FlightFigure> flight_figure_set(const std::vector<FlightLog>& logs, const PartitionOverlay& partition,
                                           const FlightFigureOptions& options = {});

/// flight_figure_set written to `dir` in `formats` (FlightFigure::file's stem
/// with .png, .svg, .pdf), width x height px (taller by rows / 3 beyond three
/// rows of panels). Returns every file written, in order.
std::vector<FigureFile> flight_figures(const std::vector<FlightLog>& logs, const PartitionOverlay& partition,
                                       const std::string& dir, int width = 1200, int height = 800, const FigureFormats& formats = {},
                                       const FlightFigureOptions& options = {});

/// A video of the formation from a follower's log: the relative position over
/// the partition with its trail, `fps` frames per second of video at `speedup`
/// times real time (MJPEG in AVI). Throws std::invalid_argument if the log has
/// no formation columns, std::runtime_error if the file cannot be written.
void formation_video(const FlightLog& log, const PartitionOverlay& partition, const std::string& path, double speedup = 10,
                     int fps = 10, int size = 640);

/// Colours (BGR) given to overlaid logs in order.
cv::Scalar log_colour(std::size_t index);

/// A histogram over logarithmically spaced bins from the smallest positive
/// value to the largest (tick times: a few slow ticks must not squeeze the
/// thousands of ordinary ones into one bar). edges has bins + 1 entries; value
/// x counts in bin b when edges[b] <= x < edges[b + 1] (the largest in the
/// last bin); values <= 0 or not finite are not counted. Empty for no such value.
struct Histogram {
  std::vector<double> edges, counts;
};
Histogram log_histogram(const std::vector<double>& values, int bins);

}  // namespace hfc::plots
