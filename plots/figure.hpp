#pragma once
// A small plotting component: panels with linear or log axes, well-chosen
// ticks and tick labels, titles, axis labels, legends, line and scatter
// series, equal-aspect views. One figure description, drawn by cairo with the
// DejaVu Sans TrueType font on three surfaces: a raster (PNG through OpenCV,
// and video frames), SVG and PDF. Deterministic: the same data give the same
// pixels and files (but for the SVG's surface id, a process-wide count in
// cairo, and the PDF's creation date).
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace hfc::plots {

struct Series {
  std::string label;            ///< legend entry (empty: not in the legend)
  std::vector<double> x, y;      ///< a NaN breaks the line (e.g. a locus leaving the view)
  cv::Scalar colour{200, 0, 0};  ///< BGR
  int thickness = 2;
  bool line = true;             ///< line through the points, else markers only
  /// Quiver: when non-empty (one per point), an arrow from (x, y) to (x + u, y + v), data units.
  std::vector<double> u{}, v{};
  /// A line through many points is drawn through those that make the same
  /// pixels (pixel_column_reduce); false draws through every point.
  bool reduce = true;
};

/// Of consecutive points (pixels) that fall in one pixel column, the first,
/// the lowest, the highest and the last, in their order (M4: Jugel et al.,
/// VLDB 2014): the line through them covers the same pixels as the line through
/// all, up to anti-aliasing. A 300 s log at 50 Hz has 15 001 points for ~1 000
/// columns; stroking them all made the flight figures 25 times slower
/// (docs/benchmarks.md).
std::vector<cv::Point2d> pixel_column_reduce(const std::vector<cv::Point2d>& points);

/// A shaded span of x (e.g. a flight mode), labelled at its top.
struct Band {
  double x0 = 0, x1 = 0;
  std::string label;
  cv::Scalar colour{235, 235, 235};
  /// The strip of the plot's height it shades, as fractions from the top
  /// (0, 1: all of it; one strip per vehicle where several logs overlay).
  double top = 0, bottom = 1;
};

/// A text annotation centred on a data point (e.g. a cell label), drawn above the series.
struct Note {
  double x = 0, y = 0;
  std::string text;
  double scale = 0.35;  ///< text size: 1 is an em of 30 px (the figures' tick labels are 0.4)
};

struct Axis {
  std::string label;            ///< with units, e.g. "time (s)"
  bool log = false;
  double min = 0, max = 0;      ///< both 0: from the data
};

struct Panel {
  std::string title;
  Axis x, y;
  bool equal_aspect = false;
  std::vector<Series> series;
  std::vector<double> hlines;   ///< horizontal reference lines (e.g. a servo limit), dashed
  std::vector<Band> bands;      ///< drawn behind the grid and the series
  std::vector<Note> notes;      ///< clipped to the plotting area
};

/// The pixel size of a note's text (to decide whether it fits where it goes).
cv::Size note_size(const Note& n);

/// "Nice" tick positions covering [lo, hi] (1-2-5 steps; decades on a log axis).
std::vector<double> ticks(double lo, double hi, bool log, int target = 6);
/// Tick label text: the shortest of %g forms that keeps neighbours distinct.
std::string tick_label(double v);

/// Renders panels in a grid (rows x cols) to a width x height BGR image.
cv::Mat render(const std::vector<Panel>& panels, int rows, int cols, int width, int height);
/// render() then an atomic PNG write; throws std::runtime_error naming the file.
void save_png(const std::string& file, const std::vector<Panel>& panels, int rows, int cols, int width, int height);
/// The same figure as SVG (width x height px; text as the font's glyph outlines,
/// so it needs no font where it is viewed), written atomically.
void save_svg(const std::string& file, const std::vector<Panel>& panels, int rows, int cols, int width, int height);
/// The same figure as a one-page PDF at 96 px per inch (the font embedded, its
/// text extractable), written atomically.
void save_pdf(const std::string& file, const std::vector<Panel>& panels, int rows, int cols, int width, int height);

/// Which files a figure is written as.
struct FigureFormats {
  bool png = true, svg = true, pdf = true;
};
/// Parses a comma-separated list of "png", "svg", "pdf" (as `--formats` takes it);
/// anything else is refused with the name.
FigureFormats parse_formats(const std::string& list);
/// A file name without its extension ("states.png" -> "states").
std::string figure_stem(const std::string& file);
/// Writes stem + ".png" / ".svg" / ".pdf" per `formats`; returns the files written.
std::vector<std::string> save_figure(const std::string& stem, const std::vector<Panel>& panels, int rows, int cols, int width,
                                     int height, const FigureFormats& formats = {});

/// The TrueType font every figure is drawn with (Debian fonts-dejavu-core).
extern const char* const kFontFile;

/// Where a data point lands in the rendered image of panel `index` (for tests).
cv::Point2d data_to_pixel(const std::vector<Panel>& panels, int rows, int cols, int width, int height, int index,
                          double x, double y);

}  // namespace hfc::plots
