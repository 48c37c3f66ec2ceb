#include "plots/figure.hpp"

// One drawing routine, three surfaces: cairo draws every figure, with the
// DejaVu Sans TrueType font, on an image surface (PNG and video frames, which
// OpenCV encodes), an SVG surface or a PDF surface. The layout is computed
// once in pixels; the vector surfaces keep those units (SVG in px, PDF at
// 96 px per inch), so a figure looks the same in all three.
#include <cairo-ft.h>
#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>
#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace hfc::plots {

const char* const kFontFile = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

namespace {

constexpr int kLeft = 70, kRight = 20, kTop = 34, kBottom = 48;
const cv::Scalar kBlack(0, 0, 0), kGrid(225, 225, 225), kWhite(255, 255, 255);
// Text sizes are given as a "scale" (the unit OpenCV's Hershey font used, which
// the figures were laid out in): scale 1 is an em of 30 px.
constexpr double kEmPerScale = 30.0;

// DejaVu Sans, loaded once by FreeType and kept for the program's life (cairo
// locks the face when glyphs are rasterised, so threads may share it).
cairo_font_face_t* font_face() {
  static std::once_flag once;
  static cairo_font_face_t* face = nullptr;
  static std::string error;
  std::call_once(once, [] {
    FT_Library lib = nullptr;
    FT_Face ft = nullptr;
    if (FT_Init_FreeType(&lib) != 0) {
      error = "FreeType does not initialise";
      return;
    }
    if (FT_New_Face(lib, kFontFile, 0, &ft) != 0) {
      error = std::string(kFontFile) + ": cannot load the figures' font (Debian package fonts-dejavu-core)";
      return;
    }
    face = cairo_ft_font_face_create_for_ft_face(ft, 0);
  });
  if (!face) throw std::runtime_error("figures: " + error);
  return face;
}

struct Range {

  double lo, hi;
};

Range data_range(const Panel& p, bool x_axis) {
  const Axis& a = x_axis ? p.x : p.y;
  if (a.min != 0 || a.max != 0) return {a.min, a.max};
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Series& s : p.series)
    for (double v : x_axis ? s.x : s.y)
      if (std::isfinite(v) && (!a.log || v > 0)) lo = std::min(lo, v), hi = std::max(hi, v);
  if (!x_axis)
    for (double v : p.hlines) lo = std::min(lo, v), hi = std::max(hi, v);
  if (!std::isfinite(lo)) return {a.log ? 1.0 : 0.0, a.log ? 10.0 : 1.0};
  if (a.log) return {std::pow(10, std::floor(std::log10(lo))), std::pow(10, std::ceil(std::log10(hi)))};
  if (hi == lo) return {lo - 1, hi + 1};
  const double pad = 0.05 * (hi - lo);
  return {lo - pad, hi + pad};
}

struct Frame {  // pixel rectangle of a panel's plotting area and its data ranges
  cv::Rect area;
  Range x, y;
  bool logx, logy;
  cv::Point2d map(double vx, double vy) const {
    const double fx = logx ? (std::log10(vx) - std::log10(x.lo)) / (std::log10(x.hi) - std::log10(x.lo))
                           : (vx - x.lo) / (x.hi - x.lo);
    const double fy = logy ? (std::log10(vy) - std::log10(y.lo)) / (std::log10(y.hi) - std::log10(y.lo))
                           : (vy - y.lo) / (y.hi - y.lo);
    return {area.x + fx * area.width, area.y + (1 - fy) * area.height};
  }
};

// `reserve_right`: pixels kept free right of the plot (for a legend placed outside it).
Frame frame_of(const Panel& p, int index, int rows, int cols, int width, int height, int reserve_right = 0) {
  const int pw = width / cols, ph = height / rows;
  const int r = index / cols, c = index % cols;
  Frame f;
  f.area = cv::Rect(c * pw + kLeft, r * ph + kTop, pw - kLeft - kRight - reserve_right, ph - kTop - kBottom);
  f.x = data_range(p, true);
  f.y = data_range(p, false);
  f.logx = p.x.log;
  f.logy = p.y.log;
  if (p.equal_aspect && !f.logx && !f.logy) {
    const double sx = (f.x.hi - f.x.lo) / f.area.width, sy = (f.y.hi - f.y.lo) / f.area.height;
    if (sx > sy) {
      const double mid = 0.5 * (f.y.lo + f.y.hi), half = 0.5 * sx * f.area.height;
      f.y = {mid - half, mid + half};
    } else {
      const double mid = 0.5 * (f.x.lo + f.x.hi), half = 0.5 * sy * f.area.width;
      f.x = {mid - half, mid + half};
    }
  }
  return f;
}


// Where the legend goes: of the four corners, then the middles of the four
// edges, the first whose box covers no data; where every one covers some, the
// one covering least. Data are the series' lines sampled every 4 px (not only
// their points: a ray drawn from two points crosses a corner between them).
std::pair<cv::Rect, long> legend_box(const Panel& p, const Frame& f, int w, int h) {
  const int l = f.area.x + 4, r = f.area.x + f.area.width - w - 4, t = f.area.y + 4, b = f.area.y + f.area.height - h - 4;
  const int cx = f.area.x + (f.area.width - w) / 2, cy = f.area.y + (f.area.height - h) / 2;
  const std::array<cv::Rect, 8> candidates = {cv::Rect(r, t, w, h),  cv::Rect(r, b, w, h),  cv::Rect(l, t, w, h),
                                              cv::Rect(l, b, w, h),  cv::Rect(cx, t, w, h), cv::Rect(cx, b, w, h),
                                              cv::Rect(r, cy, w, h), cv::Rect(l, cy, w, h)};
  std::array<long, 8> covered{};
  auto count = [&](cv::Point2d q) {
    for (std::size_t c = 0; c < candidates.size(); ++c) covered[c] += candidates[c].contains(cv::Point(int(q.x), int(q.y)));
  };
  for (const Series& s : p.series) {
    bool have_previous = false;
    cv::Point2d previous;
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || (f.logx && s.x[i] <= 0) || (f.logy && s.y[i] <= 0)) {
        have_previous = false;
        continue;
      }
      const cv::Point2d q = f.map(s.x[i], s.y[i]);
      if (s.line && have_previous) {
        const int steps = std::clamp(static_cast<int>(std::hypot(q.x - previous.x, q.y - previous.y) / 4), 1, 500);
        for (int k = 1; k < steps; ++k) count(previous + (q - previous) * (double(k) / steps));
      }
      count(q);
      previous = q;
      have_previous = true;
    }
  }
  const auto best = static_cast<std::size_t>(std::min_element(covered.begin(), covered.end()) - covered.begin());
  return {candidates[best], covered[best]};
}
// The drawing primitives the layout needs, over one cairo context.
class Painter {
 public:
  explicit Painter(cairo_t* cr) : cr_(cr) {
    cairo_set_font_face(cr_, font_face());
    // Unhinted outlines and metrics on every surface: the raster's text is then
    // the vector files' text rasterised, and a label measures the same in all three.
    cairo_font_options_t* o = cairo_font_options_create();
    cairo_font_options_set_hint_style(o, CAIRO_HINT_STYLE_NONE);
    cairo_font_options_set_hint_metrics(o, CAIRO_HINT_METRICS_OFF);
    cairo_font_options_set_antialias(o, CAIRO_ANTIALIAS_GRAY);
    cairo_set_font_options(cr_, o);
    cairo_font_options_destroy(o);
    cairo_set_line_join(cr_, CAIRO_LINE_JOIN_ROUND);
    cairo_set_line_cap(cr_, CAIRO_LINE_CAP_ROUND);
  }
  void colour(const cv::Scalar& bgr) { cairo_set_source_rgb(cr_, bgr[2] / 255.0, bgr[1] / 255.0, bgr[0] / 255.0); }
  void fill_rect(double x, double y, double w, double h, const cv::Scalar& c) {
    colour(c);
    cairo_rectangle(cr_, x, y, w, h);
    cairo_fill(cr_);
  }
  /// A one-pixel outline on the pixel grid (crisp in the raster).
  void frame_rect(const cv::Rect& r, const cv::Scalar& c) {
    colour(c);
    cairo_set_line_width(cr_, 1);
    cairo_rectangle(cr_, r.x + 0.5, r.y + 0.5, r.width - 1, r.height - 1);
    cairo_stroke(cr_);
  }
  /// A one-pixel horizontal or vertical grid line, snapped to the pixel grid.
  void grid_line(double x0, double y0, double x1, double y1, const cv::Scalar& c, bool dashed = false) {
    colour(c);
    cairo_set_line_width(cr_, 1);
    cairo_set_line_cap(cr_, CAIRO_LINE_CAP_BUTT);
    if (dashed) {
      const double dash[] = {6, 6};
      cairo_set_dash(cr_, dash, 2, 0);
    }
    auto snap = [](double v) { return std::floor(v) + 0.5; };
    cairo_move_to(cr_, x0 == x1 ? snap(x0) : x0, y0 == y1 ? snap(y0) : y0);
    cairo_line_to(cr_, x0 == x1 ? snap(x1) : x1, y0 == y1 ? snap(y1) : y1);
    cairo_stroke(cr_);
    cairo_set_dash(cr_, nullptr, 0, 0);
    cairo_set_line_cap(cr_, CAIRO_LINE_CAP_ROUND);
  }
  void polyline(const std::vector<cv::Point2d>& pts, const cv::Scalar& c, double width) {
    if (pts.size() < 2) return;
    colour(c);
    cairo_set_line_width(cr_, width);
    cairo_move_to(cr_, pts[0].x, pts[0].y);
    for (std::size_t i = 1; i < pts.size(); ++i) cairo_line_to(cr_, pts[i].x, pts[i].y);
    cairo_stroke(cr_);
  }
  void disc(cv::Point2d at, double radius, const cv::Scalar& c) {
    colour(c);
    cairo_new_sub_path(cr_);
    cairo_arc(cr_, at.x, at.y, radius, 0, 2 * M_PI);
    cairo_fill(cr_);
  }
  /// A shaft from a to b with a head of 0.3 of its length (at most 12 px), 30 degrees each side.
  /// 1.5 px wide: a 1 px line between pixel centres rasterises to two half-tone pixels, too faint
  /// for a quiver's colour to be read.
  void arrow(cv::Point2d a, cv::Point2d b, const cv::Scalar& c) {
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    if (!(len > 0)) return;
    const double head = std::min(0.3 * len, 12.0), ang = std::atan2(b.y - a.y, b.x - a.x);
    polyline({a, b}, c, 1.5);
    polyline({{b.x - head * std::cos(ang - M_PI / 6), b.y - head * std::sin(ang - M_PI / 6)}, b,
              {b.x - head * std::cos(ang + M_PI / 6), b.y - head * std::sin(ang + M_PI / 6)}},
             c, 1.5);
  }
  /// Text with its baseline at `at.y`; align 0 left, 1 centred, 2 right of `at.x`.
  void text(const std::string& s, cv::Point2d at, double scale, int align = 0, const cv::Scalar& c = kBlack) {
    if (s.empty()) return;
    cairo_set_font_size(cr_, scale * kEmPerScale);
    cairo_text_extents_t e;
    cairo_text_extents(cr_, s.c_str(), &e);
    if (align == 1) at.x -= e.x_advance / 2;
    if (align == 2) at.x -= e.x_advance;
    colour(c);
    cairo_move_to(cr_, at.x, at.y);
    cairo_show_text(cr_, s.c_str());
    cairo_new_path(cr_);
  }
  /// Advance width and ink height (from the baseline up) of a text.
  cv::Size2d text_size(const std::string& s, double scale) {
    cairo_set_font_size(cr_, scale * kEmPerScale);
    cairo_text_extents_t e;
    cairo_text_extents(cr_, s.c_str(), &e);
    return {e.x_advance, -e.y_bearing};
  }
  void clip(const cv::Rect& r) {
    cairo_save(cr_);
    cairo_rectangle(cr_, r.x, r.y, r.width, r.height);
    cairo_clip(cr_);
  }
  void unclip() { cairo_restore(cr_); }

 private:
  cairo_t* cr_;
};

// A text measurer that needs no figure (for layouts decided before drawing).
cv::Size2d measure(const std::string& s, double scale) {
  struct Scratch {  // one per thread, for the program's life
    cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, 1, 1);
    cairo_t* cr = cairo_create(surface);
    ~Scratch() {
      cairo_destroy(cr);
      cairo_surface_destroy(surface);
    }
  };
  thread_local Scratch scratch;
  return Painter(scratch.cr).text_size(s, scale);
}

constexpr double kLegendScale = 0.4;

// A panel laid out: its plotting area and ranges, and its legend's entries and
// box. Drawing and data_to_pixel share it, so a test's pixel is the drawn one.
struct Layout {
  Frame frame;
  std::vector<std::pair<const Series*, std::string>> entries;  ///< series and their (shortened) labels
  cv::Rect legend;
};

// The legend sits inside the plot on an opaque box as wide as its widest entry
// (at most 60 % of the plot; longer labels are shortened with "..." rather than
// run past the frame), where legend_box finds it covers no data; where every
// place inside covers some, the plot narrows and the legend stands right of it.
Layout layout_of(const Panel& p, int index, int rows, int cols, int width, int height) {
  Layout l;
  l.frame = frame_of(p, index, rows, cols, width, height);
  const double max_text = l.frame.area.width * 0.6 - 36;
  double widest = 0;
  for (const Series& s : p.series) {
    if (s.label.empty()) continue;
    std::string label = s.label;
    while (label.size() > 4 && measure(label, kLegendScale).width > max_text) label = label.substr(0, label.size() - 4) + "...";
    widest = std::max(widest, measure(label, kLegendScale).width);
    l.entries.emplace_back(&s, std::move(label));
  }
  if (l.entries.empty()) return l;
  const int w = static_cast<int>(std::ceil(widest)) + 40, h = static_cast<int>(l.entries.size()) * 16 + 6;
  const auto [inside, covered] = legend_box(p, l.frame, w, h);
  l.legend = inside;
  if (covered == 0 || w + 8 > l.frame.area.width / 2) return l;  // outside only where the plot keeps half its width
  l.frame = frame_of(p, index, rows, cols, width, height, w + 8);
  l.legend = cv::Rect(l.frame.area.x + l.frame.area.width + 8, l.frame.area.y, w, h);
  return l;
}

void draw(cairo_t* cr, const std::vector<Panel>& panels, int rows, int cols, int width, int height) {
  Painter g(cr);
  g.fill_rect(0, 0, width, height, kWhite);
  for (std::size_t k = 0; k < panels.size(); ++k) {
    const Panel& p = panels[k];
    const Layout layout = layout_of(p, static_cast<int>(k), rows, cols, width, height);
    const Frame& f = layout.frame;
    const double left = f.area.x, right = f.area.x + f.area.width, top = f.area.y, bottom = f.area.y + f.area.height;
    for (const Band& b : p.bands) {
      const double a = std::clamp(f.map(b.x0, f.y.lo).x, left, right), z = std::clamp(f.map(b.x1, f.y.lo).x, left, right);
      if (z - a < 1) continue;
      const double y0 = top + std::round(std::clamp(b.top, 0.0, 1.0) * f.area.height),
                   y1 = top + std::round(std::clamp(b.bottom, 0.0, 1.0) * f.area.height);
      if (y1 - y0 < 1) continue;
      g.fill_rect(std::round(a), y0, std::round(z - a), y1 - y0, b.colour);
      if (g.text_size(b.label, 0.35).width + 4 < z - a) g.text(b.label, {(a + z) / 2, y0 + 12}, 0.35, 1);
    }
    for (double t : ticks(f.x.lo, f.x.hi, f.logx)) {
      const double px = f.map(t, f.y.lo).x;
      g.grid_line(px, top, px, bottom, kGrid);
      g.text(tick_label(t), {px, bottom + 16}, 0.4, 1);
    }
    for (double t : ticks(f.y.lo, f.y.hi, f.logy)) {
      const double py = f.map(f.x.lo, t).y;
      g.grid_line(left, py, right, py, kGrid);
      g.text(tick_label(t), {left - 6, py + 4}, 0.4, 2);
    }
    g.frame_rect(f.area, kBlack);
    g.text(p.title, {left + f.area.width / 2.0, top - 12}, 0.5, 1);
    g.text(p.x.label, {left + f.area.width / 2.0, bottom + 38}, 0.45, 1);
    g.text(p.y.label, {left - kLeft + 4, top - 12}, 0.45, 0);
    g.clip(f.area);
    for (double h : p.hlines) {
      const double py = f.map(f.x.lo, h).y;
      g.grid_line(left, py, right, py, kBlack, true);
    }
    for (const Series& s : p.series) {
      // A non-finite point (or one a log axis cannot show) breaks the line.
      std::vector<cv::Point2d> pts;
      auto flush = [&] {
        if (s.line) g.polyline(s.reduce ? pixel_column_reduce(pts) : pts, s.colour, s.thickness);
        else
          for (const auto& q : pts) g.disc(q, s.thickness + 1, s.colour);
        pts.clear();
      };
      for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || (f.logx && s.x[i] <= 0) || (f.logy && s.y[i] <= 0)) {
          flush();
          continue;
        }
        pts.push_back(f.map(s.x[i], s.y[i]));
      }
      flush();
      for (std::size_t i = 0; i < std::min({s.u.size(), s.v.size(), s.x.size(), s.y.size()}); ++i) {
        if (!std::isfinite(s.u[i]) || !std::isfinite(s.v[i]) || !std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
        g.arrow(f.map(s.x[i], s.y[i]), f.map(s.x[i] + s.u[i], s.y[i] + s.v[i]), s.colour);
      }
    }
    for (const Note& n : p.notes) {
      const cv::Size2d sz = g.text_size(n.text, n.scale);
      const cv::Point2d q = f.map(n.x, n.y);
      g.text(n.text, {q.x - sz.width / 2, q.y + sz.height / 2}, n.scale);
    }
    g.unclip();
    if (layout.entries.empty()) continue;
    const cv::Rect& box = layout.legend;
    g.fill_rect(box.x, box.y, box.width, box.height, kWhite);
    g.frame_rect(box, kGrid);
    const double lx = box.x + 4;
    double ly = box.y + 12;
    for (const auto& [s, label] : layout.entries) {
      if (s->line) g.polyline({{lx, ly - 4}, {lx + 24, ly - 4}}, s->colour, 2);
      else g.disc({lx + 12, ly - 4}, s->thickness + 1, s->colour);  // a marker series: its marker
      g.text(label, {lx + 30, ly}, kLegendScale);
      ly += 16;
    }
  }
}

// Draws on a vector surface then finishes it into `file` through a temporary
// file, so a failed or interrupted write leaves no partial figure.
template <class Create>
void save_vector(const std::string& file, const char* kind, Create create, double scale, const std::vector<Panel>& panels, int rows,
                 int cols, int width, int height) {
  if (rows < 1 || cols < 1 || width < 100 || height < 100 || static_cast<int>(panels.size()) > rows * cols)
    throw std::invalid_argument("render: bad grid or size");
  const std::string tmp = file + ".tmp";
  cairo_surface_t* surface = create(tmp.c_str(), width * scale, height * scale);
  cairo_t* cr = cairo_create(surface);
  cairo_scale(cr, scale, scale);
  draw(cr, panels, rows, cols, width, height);
  const cairo_status_t drawn = cairo_status(cr);
  cairo_destroy(cr);
  cairo_surface_finish(surface);
  const cairo_status_t finished = cairo_surface_status(surface);
  cairo_surface_destroy(surface);
  if (drawn != CAIRO_STATUS_SUCCESS || finished != CAIRO_STATUS_SUCCESS) {
    std::remove(tmp.c_str());
    throw std::runtime_error(file + ": cannot write the " + kind + ": " +
                             cairo_status_to_string(drawn != CAIRO_STATUS_SUCCESS ? drawn : finished));
  }
  if (std::rename(tmp.c_str(), file.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error(file + ": cannot move the " + std::string(kind) + " into place");
  }
}

}  // namespace

std::vector<double> ticks(double lo, double hi, bool log, int target) {
  std::vector<double> t;
  if (!(hi > lo)) return t;
  if (log) {
    for (double d = std::pow(10, std::ceil(std::log10(lo) - 1e-9)); d <= hi * (1 + 1e-9); d *= 10) t.push_back(d);
    return t;
  }
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (raw <= m * mag) {
      step = m * mag;
      break;
    }
  // k * step for integer k, rounded to 12 significant digits so that ticks are
  // the decimal numbers they print as (0.6, not 0.6000000000000001).
  for (long k = static_cast<long>(std::ceil(lo / step - 1e-9)); k * step <= hi + 1e-9 * step; ++k) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.12g", k * step);
    t.push_back(k == 0 ? 0.0 : std::strtod(buf, nullptr));
  }
  return t;
}

std::string tick_label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

cv::Mat render(const std::vector<Panel>& panels, int rows, int cols, int width, int height) {
  if (rows < 1 || cols < 1 || width < 100 || height < 100 || static_cast<int>(panels.size()) > rows * cols)
    throw std::invalid_argument("render: bad grid or size");
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height);
  cairo_t* cr = cairo_create(surface);
  draw(cr, panels, rows, cols, width, height);
  cairo_destroy(cr);
  cairo_surface_flush(surface);
  if (cairo_surface_status(surface) != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(surface);
    throw std::runtime_error("render: cairo cannot draw the figure");
  }
  // RGB24 is one 32-bit word per pixel, 0xXXRRGGBB: bytes B, G, R, X on this
  // little-endian layout, which OpenCV reads as BGRA.
  static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "render: the cairo-to-OpenCV copy assumes little-endian pixels");
  const cv::Mat bgrx(height, width, CV_8UC4, cairo_image_surface_get_data(surface),
                     static_cast<std::size_t>(cairo_image_surface_get_stride(surface)));
  cv::Mat img;
  cv::cvtColor(bgrx, img, cv::COLOR_BGRA2BGR);
  cairo_surface_destroy(surface);
  return img;
}

void save_png(const std::string& file, const std::vector<Panel>& panels, int rows, int cols, int width, int height) {
  const cv::Mat img = render(panels, rows, cols, width, height);
  const std::string tmp = file + ".tmp.png";
  if (!cv::imwrite(tmp, img)) throw std::runtime_error(file + ": cannot write the PNG");
  if (std::rename(tmp.c_str(), file.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error(file + ": cannot move the PNG into place");
  }
}

void save_svg(const std::string& file, const std::vector<Panel>& panels, int rows, int cols, int width, int height) {
  save_vector(
      file, "SVG",
      [](const char* f, double w, double h) {
        cairo_surface_t* s = cairo_svg_surface_create(f, w, h);
        cairo_svg_surface_set_document_unit(s, CAIRO_SVG_UNIT_PX);
        return s;
      },
      1.0, panels, rows, cols, width, height);
}

void save_pdf(const std::string& file, const std::vector<Panel>& panels, int rows, int cols, int width, int height) {
  // A page at 96 px per inch: 72 points for every 96 pixels.
  save_vector(file, "PDF", cairo_pdf_surface_create, 72.0 / 96.0, panels, rows, cols, width, height);
}

std::vector<std::string> save_figure(const std::string& stem, const std::vector<Panel>& panels, int rows, int cols, int width,
                                     int height, const FigureFormats& formats) {
  std::vector<std::string> written;
  if (formats.png) save_png(stem + ".png", panels, rows, cols, width, height), written.push_back(stem + ".png");
  if (formats.svg) save_svg(stem + ".svg", panels, rows, cols, width, height), written.push_back(stem + ".svg");
  if (formats.pdf) save_pdf(stem + ".pdf", panels, rows, cols, width, height), written.push_back(stem + ".pdf");
  return written;
}

std::vector<cv::Point2d> pixel_column_reduce(const std::vector<cv::Point2d>& points) {
  std::vector<cv::Point2d> out;
  out.reserve(std::min<std::size_t>(points.size(), 4096));
  for (std::size_t i = 0; i < points.size();) {
    const double column = std::floor(points[i].x);
    std::size_t last = i, lowest = i, highest = i;
    while (last + 1 < points.size() && std::floor(points[last + 1].x) == column) {
      ++last;
      if (points[last].y < points[lowest].y) lowest = last;
      if (points[last].y > points[highest].y) highest = last;
    }
    out.push_back(points[i]);
    const std::size_t a = std::min(lowest, highest), b = std::max(lowest, highest);
    if (a != i && a != last) out.push_back(points[a]);
    if (b != i && b != last && b != a) out.push_back(points[b]);
    if (last != i) out.push_back(points[last]);
    i = last + 1;
  }
  return out;
}

std::string figure_stem(const std::string& file) {
  const std::filesystem::path p(file);
  return (p.parent_path() / p.stem()).string();
}

FigureFormats parse_formats(const std::string& list) {
  FigureFormats f{false, false, false};
  std::size_t at = 0;
  while (at <= list.size()) {
    const std::size_t comma = std::min(list.find(',', at), list.size());
    const std::string name = list.substr(at, comma - at);
    if (name == "png") f.png = true;
    else if (name == "svg") f.svg = true;
    else if (name == "pdf") f.pdf = true;
    else throw std::invalid_argument("--formats: \"" + name + "\" is not a figure format (png, svg, pdf)");
    at = comma + 1;
  }
  return f;
}

cv::Size note_size(const Note& n) {
  const cv::Size2d s = measure(n.text, n.scale);
  return {static_cast<int>(std::ceil(s.width)), static_cast<int>(std::ceil(s.height))};
}

cv::Point2d data_to_pixel(const std::vector<Panel>& panels, int rows, int cols, int width, int height, int index,
                          double x, double y) {
  return layout_of(panels.at(index), index, rows, cols, width, height).frame.map(x, y);
}

}  // namespace hfc::plots
