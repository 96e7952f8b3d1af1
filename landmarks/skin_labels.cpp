#include "landmarks/internal/skin_labels.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace ph::internal {

namespace {

float medianOf(std::vector<float> v) {
  std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

SkinColour colourOf(const cv::Vec3b& p) {
  const float s = float(p[0]) + float(p[1]) + float(p[2]);
  return s > 0 ? SkinColour{s / 3, float(p[0]) / s, float(p[1]) / s} : SkinColour{};
}

std::optional<SkinModel> learnSkin(const cv::Mat& rgb, const cv::Mat& mask,
                                   std::span<const cv::Rect> windows, int min_pixels,
                                   float min_spread) {
  std::vector<float> in, rr, gg;
  for (const cv::Rect& r : windows)
    for (int y = r.y; y < r.y + r.height; ++y)
      for (int x = r.x; x < r.x + r.width; ++x)
        if (mask.at<uint8_t>(y, x)) {
          const SkinColour c = colourOf(rgb.at<cv::Vec3b>(y, x));
          in.push_back(c.i);
          rr.push_back(c.r);
          gg.push_back(c.g);
        }
  if (in.size() < size_t(std::max(1, min_pixels))) return std::nullopt;
  SkinModel m;
  m.median = SkinColour{medianOf(in), medianOf(rr), medianOf(gg)};
  for (float& v : rr) v = std::abs(v - m.median.r);
  for (float& v : gg) v = std::abs(v - m.median.g);
  m.sr = std::max(min_spread, 1.4826f * medianOf(rr));
  m.sg = std::max(min_spread, 1.4826f * medianOf(gg));
  return m;
}

bool isSkin(const SkinColour& q, const SkinModel& skin, const ProfileLabelOptions& o) {
  const float dr = q.r - skin.median.r, dg = q.g - skin.median.g;
  const bool chroma_ok = std::hypot(dr / skin.sr, dg / skin.sg) < o.skin_max_spreads &&
                         std::hypot(dr, dg) < o.skin_max_chroma;
  return chroma_ok && q.i >= o.skin_min_lightness * skin.median.i;
}

cv::Mat faceSkinParts(const cv::Mat& candidates, int reach_px, const ProfileLabelOptions& o) {
  cv::Mat out = cv::Mat::zeros(candidates.size(), CV_8U);
  cv::Mat cc, stats, centroids;
  const int n = cv::connectedComponentsWithStats(candidates, cc, stats, centroids, 8);
  int largest = 0;
  for (int i = 1; i < n; ++i)
    if (largest == 0 ||
        stats.at<int>(i, cv::CC_STAT_AREA) > stats.at<int>(largest, cv::CC_STAT_AREA))
      largest = i;
  if (largest == 0) return out;
  cv::Mat near;
  const int reach = 2 * std::max(1, reach_px) + 1;
  cv::dilate(cc == largest, near, cv::getStructuringElement(cv::MORPH_ELLIPSE, {reach, reach}));
  std::vector<uint8_t> keep(size_t(n), 0);
  for (int y = 0; y < cc.rows; ++y) {
    const int* l = cc.ptr<int>(y);
    const uint8_t* q = near.ptr<uint8_t>(y);
    for (int x = 0; x < cc.cols; ++x)
      if (q[x]) keep[size_t(l[x])] = 1;
  }
  const int big = stats.at<int>(largest, cv::CC_STAT_AREA);
  keep[0] = 0;
  for (int i = 1; i < n; ++i)
    if (stats.at<int>(i, cv::CC_STAT_AREA) >= o.min_skin_part * big) keep[size_t(i)] = 1;
  for (int y = 0; y < cc.rows; ++y) {
    const int* l = cc.ptr<int>(y);
    uint8_t* d = out.ptr<uint8_t>(y);
    for (int x = 0; x < cc.cols; ++x)
      if (keep[size_t(l[x])]) d[x] = 255;
  }
  return out;
}

}  // namespace ph::internal
