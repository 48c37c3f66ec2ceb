#pragma once
// Pixel checks for figure tests: is a colour drawn near a point?
#include <cmath>
#include <cstdlib>
#include <opencv2/core.hpp>

namespace hfc::testing {

/// Some pixel within `radius` (a square) of `at` has every BGR channel within
/// `tol` of `colour` (anti-aliasing blends a line's edge with the background).
inline bool colour_near(const cv::Mat& img, cv::Point2d at, const cv::Scalar& colour, int radius = 2, int tol = 40) {
  for (int dy = -radius; dy <= radius; ++dy)
    for (int dx = -radius; dx <= radius; ++dx) {
      const int x = int(std::lround(at.x)) + dx, y = int(std::lround(at.y)) + dy;
      if (x < 0 || y < 0 || x >= img.cols || y >= img.rows) continue;
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      if (std::abs(p[0] - colour[0]) < tol && std::abs(p[1] - colour[1]) < tol && std::abs(p[2] - colour[2]) < tol) return true;
    }
  return false;
}

}  // namespace hfc::testing
