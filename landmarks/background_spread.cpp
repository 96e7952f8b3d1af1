#include "landmarks/background_spread.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace ph {

Status BackgroundSpreadOptions::check() const {
  if (!(band_inner >= 0 && band_outer > band_inner && band_outer < 1))
    return makeError(ErrorCode::kInvalidArgument,
                     "BackgroundSpreadOptions: need 0 <= band_inner < band_outer < 1");
  if (min_samples < 1)
    return makeError(ErrorCode::kInvalidArgument, "BackgroundSpreadOptions: min_samples >= 1");
  return {};
}

namespace {

// 1.4826 x the median absolute deviation: the standard deviation of the bulk, unmoved by an
// object or a shoulder that takes part of the band.
float robustSpread(std::vector<float>& v) {
  auto mid = v.begin() + long(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  const float median = *mid;
  for (float& x : v) x = std::abs(x - median);
  std::nth_element(v.begin(), mid, v.end());
  return 1.4826f * *mid;
}

}  // namespace

std::optional<float> backgroundSpread(const Image& photo, const Raster<uint8_t>& mask,
                                      const BackgroundSpreadOptions& o,
                                      std::optional<float> last_row) {
  if (!o.check() || photo.empty() || mask.empty() || photo.channels < 1) return std::nullopt;
  const cv::Mat m(mask.height, mask.width, CV_8U, const_cast<uint8_t*>(mask.data.data()));
  const cv::Mat inside = m >= 128;
  const int area = cv::countNonZero(inside);
  if (area == 0) return std::nullopt;
  cv::Mat outside_distance;
  cv::distanceTransform(~inside, outside_distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  const float size = std::sqrt(float(area));
  const float d0 = std::max(1.0f, o.band_inner * size), d1 = std::max(d0 + 1, o.band_outer * size);
  const float sx = float(photo.width) / float(mask.width);
  const float sy = float(photo.height) / float(mask.height);
  const int colours = photo.channels >= 3 ? 3 : 1;
  std::vector<float> channel[3];
  const int rows = last_row ? std::clamp(int(*last_row) + 1, 0, mask.height) : mask.height;
  for (int y = 0; y < rows; ++y) {
    const float* d = outside_distance.ptr<float>(y);
    const int py = std::min(photo.height - 1, int((float(y) + 0.5f) * sy));
    for (int x = 0; x < mask.width; ++x) {
      if (d[x] < d0 || d[x] > d1) continue;
      const int px = std::min(photo.width - 1, int((float(x) + 0.5f) * sx));
      const uint8_t* p = photo.pixel(px, py);
      for (int c = 0; c < colours; ++c) channel[c].push_back(float(p[c]));
    }
  }
  if (channel[0].size() < size_t(o.min_samples)) return std::nullopt;
  float sum = 0;
  for (int c = 0; c < colours; ++c) {
    const float s = robustSpread(channel[c]);
    sum += s * s;
  }
  // A greyscale level stands for all three channels.
  if (colours == 1) sum *= 3;
  return std::sqrt(sum);
}

}  // namespace ph
