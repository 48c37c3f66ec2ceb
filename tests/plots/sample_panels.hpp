#pragma once
// Panels the figure tests draw: known data whose pixels the tests can predict.
#include <string>

#include "plots/figure.hpp"

namespace hfc::testing {

/// y = x over 0..10 s in red (BGR 0, 0, 220), 101 points, with a dashed line at 8.
inline plots::Panel ramp_panel(const std::string& title) {
  plots::Panel a;
  a.title = title;
  a.x.label = "time (s)";
  a.y.label = "value (m)";
  plots::Series red{"y = x", {}, {}, cv::Scalar(0, 0, 220), 2, true};
  for (int i = 0; i <= 100; ++i) red.x.push_back(0.1 * i), red.y.push_back(0.1 * i);
  a.series.push_back(red);
  a.hlines.push_back(8.0);
  return a;
}

}  // namespace hfc::testing
