#include "plots/figure.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace hfc::plots {
namespace {

constexpr int kLeft = 70, kRight = 20, kTop = 34, kBottom = 48;
const cv::Scalar kBlack(0, 0, 0), kGrid(225, 225, 225), kWhite(255, 255, 255);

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

Frame frame_of(const Panel& p, int index, int rows, int cols, int width, int height) {
  (void)rows;
  const int pw = width / cols, ph = height / rows;
  const int r = index / cols, c = index % cols;
  Frame f;
  f.area = cv::Rect(c * pw + kLeft, r * ph + kTop, pw - kLeft - kRight, ph - kTop - kBottom);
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

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.45, int align = 0) {
  int base = 0;
  const cv::Size sz = cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base);
  if (align == 1) at.x -= sz.width / 2;
  if (align == 2) at.x -= sz.width;
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, kBlack, 1, cv::LINE_AA);
}

constexpr double kLegendScale = 0.4;
int text_width(const std::string& s, double scale) {
  int base = 0;
  return cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base).width;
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
  cv::Mat img(height, width, CV_8UC3, kWhite);
  for (std::size_t k = 0; k < panels.size(); ++k) {
    const Panel& p = panels[k];
    const Frame f = frame_of(p, static_cast<int>(k), rows, cols, width, height);
    for (const Band& b : p.bands) {
      const double a = std::clamp(f.map(b.x0, f.y.lo).x, double(f.area.x), double(f.area.x + f.area.width));
      const double z = std::clamp(f.map(b.x1, f.y.lo).x, double(f.area.x), double(f.area.x + f.area.width));
      if (z - a < 1) continue;
      const int y0 = f.area.y + int(std::lround(std::clamp(b.top, 0.0, 1.0) * f.area.height)),
                y1 = f.area.y + int(std::lround(std::clamp(b.bottom, 0.0, 1.0) * f.area.height));
      if (y1 - y0 < 1) continue;
      cv::rectangle(img, cv::Rect(int(std::lround(a)), y0, int(std::lround(z - a)), y1 - y0), b.colour, cv::FILLED);
      if (z - a > 8 * static_cast<double>(b.label.size()) * 0.8) text(img, b.label, {int(std::lround((a + z) / 2)), y0 + 12}, 0.35, 1);
    }
    for (double t : ticks(f.x.lo, f.x.hi, f.logx)) {
      const double px = f.map(t, f.logy ? f.y.lo : f.y.lo).x;
      cv::line(img, {int(std::lround(px)), f.area.y}, {int(std::lround(px)), f.area.y + f.area.height}, kGrid, 1);
      text(img, tick_label(t), {int(std::lround(px)), f.area.y + f.area.height + 16}, 0.4, 1);
    }
    for (double t : ticks(f.y.lo, f.y.hi, f.logy)) {
      const double py = f.map(f.logx ? f.x.lo : f.x.lo, t).y;
      cv::line(img, {f.area.x, int(std::lround(py))}, {f.area.x + f.area.width, int(std::lround(py))}, kGrid, 1);
      text(img, tick_label(t), {f.area.x - 6, int(std::lround(py)) + 4}, 0.4, 2);
    }
    cv::rectangle(img, f.area, kBlack, 1);
    text(img, p.title, {f.area.x + f.area.width / 2, f.area.y - 12}, 0.5, 1);
    text(img, p.x.label, {f.area.x + f.area.width / 2, f.area.y + f.area.height + 38}, 0.45, 1);
    text(img, p.y.label, {f.area.x - kLeft + 4, f.area.y - 12}, 0.45, 0);
    cv::Mat roi = img(f.area);
    for (double h : p.hlines) {
      const int py = int(std::lround(f.map(f.logx ? f.x.lo : f.x.lo, h).y)) - f.area.y;
      for (int x0 = 0; x0 < f.area.width; x0 += 12) cv::line(roi, {x0, py}, {std::min(x0 + 6, f.area.width), py}, kBlack, 1, cv::LINE_AA);
    }
    for (const Series& s : p.series) {
      // A non-finite point (or one a log axis cannot show) breaks the line.
      std::vector<cv::Point> pts;
      auto flush = [&] {
        if (s.line && pts.size() > 1) cv::polylines(roi, pts, false, s.colour, s.thickness, cv::LINE_AA);
        if (!s.line)
          for (const auto& q : pts) cv::circle(roi, q, s.thickness + 1, s.colour, cv::FILLED, cv::LINE_AA);
        pts.clear();
      };
      for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || (f.logx && s.x[i] <= 0) || (f.logy && s.y[i] <= 0)) {
          flush();
          continue;
        }
        const cv::Point2d q = f.map(s.x[i], s.y[i]);
        pts.emplace_back(int(std::lround(q.x)) - f.area.x, int(std::lround(q.y)) - f.area.y);
      }
      flush();
      for (std::size_t i = 0; i < std::min({s.u.size(), s.v.size(), s.x.size(), s.y.size()}); ++i) {
        if (!std::isfinite(s.u[i]) || !std::isfinite(s.v[i]) || !std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
        const cv::Point2d a = f.map(s.x[i], s.y[i]), b = f.map(s.x[i] + s.u[i], s.y[i] + s.v[i]);
        const cv::Point pa(int(std::lround(a.x)) - f.area.x, int(std::lround(a.y)) - f.area.y),
            pb(int(std::lround(b.x)) - f.area.x, int(std::lround(b.y)) - f.area.y);
        cv::arrowedLine(roi, pa, pb, s.colour, 1, cv::LINE_AA, 0, 0.3);
      }
    }
    for (const Note& n : p.notes) {
      int base = 0;
      const cv::Size sz = cv::getTextSize(n.text, cv::FONT_HERSHEY_SIMPLEX, n.scale, 1, &base);
      const cv::Point2d q = f.map(n.x, n.y);
      const cv::Point at(int(std::lround(q.x)) - f.area.x - sz.width / 2, int(std::lround(q.y)) - f.area.y + sz.height / 2);
      cv::putText(roi, n.text, at, cv::FONT_HERSHEY_SIMPLEX, n.scale, kBlack, 1, cv::LINE_AA);
    }
    // The legend: top right inside the plot, on an opaque box as wide as its
    // widest entry (at most 60 % of the plot; longer labels are shortened
    // with "..." rather than run past the frame).
    std::vector<std::pair<const Series*, std::string>> entries;
    const int max_text = static_cast<int>(f.area.width * 0.6) - 36;
    int widest = 0;
    for (const Series& s : p.series) {
      if (s.label.empty()) continue;
      std::string label = s.label;
      while (label.size() > 4 && text_width(label, kLegendScale) > max_text) label = label.substr(0, label.size() - 4) + "...";
      widest = std::max(widest, text_width(label, kLegendScale));
      entries.emplace_back(&s, std::move(label));
    }
    if (!entries.empty()) {
      // Of the four corners, the one whose box hides the fewest data points.
      const int w = widest + 40, h = static_cast<int>(entries.size()) * 16 + 6;
      const std::array<cv::Rect, 4> corners = {cv::Rect(f.area.x + f.area.width - w - 4, f.area.y + 4, w, h),
                                               cv::Rect(f.area.x + f.area.width - w - 4, f.area.y + f.area.height - h - 4, w, h),
                                               cv::Rect(f.area.x + 4, f.area.y + 4, w, h),
                                               cv::Rect(f.area.x + 4, f.area.y + f.area.height - h - 4, w, h)};
      std::array<long, 4> hidden{};
      for (const Series& s : p.series) {
        const std::size_t step = std::max<std::size_t>(1, s.x.size() / 2000);  // a sample is enough to choose
        for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); i += step) {
          if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
          const cv::Point2d q = f.map(s.x[i], s.y[i]);
          for (std::size_t c = 0; c < corners.size(); ++c) hidden[c] += corners[c].contains(cv::Point(int(q.x), int(q.y)));
        }
      }
      const cv::Rect box = corners[static_cast<std::size_t>(std::min_element(hidden.begin(), hidden.end()) - hidden.begin())];
      cv::rectangle(img, box, kWhite, cv::FILLED);
      cv::rectangle(img, box, kGrid, 1);
      const int lx = box.x + 4;
      int ly = box.y + 12;
      for (const auto& [s, label] : entries) {
        cv::line(img, {lx, ly - 4}, {lx + 24, ly - 4}, s->colour, 2, cv::LINE_AA);
        text(img, label, {lx + 30, ly}, kLegendScale);
        ly += 16;
      }
    }
  }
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

cv::Size note_size(const Note& n) {
  int base = 0;
  return cv::getTextSize(n.text, cv::FONT_HERSHEY_SIMPLEX, n.scale, 1, &base);
}

cv::Point2d data_to_pixel(const std::vector<Panel>& panels, int rows, int cols, int width, int height, int index,
                          double x, double y) {
  return frame_of(panels.at(index), index, rows, cols, width, height).map(x, y);
}

}  // namespace hfc::plots
