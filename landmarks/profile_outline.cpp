// Profile stage 3, the outline: a canonical copy of the photo whose face points to +x, and its
// outline as two chains from the top of the head, down the face (front) and down the back.
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "landmarks/internal/profile_stages.h"

namespace ph::internal {

namespace {

Vec2f center(const cv::Point& q) { return Vec2f(q.x + 0.5f, q.y + 0.5f); }

std::vector<Vec2f> smooth(const std::vector<Vec2f>& in, float sigma) {
  const int r = int(3 * sigma), n = int(in.size());
  std::vector<Vec2f> out(in.size());
  for (int i = 0; i < n; ++i) {
    Vec2f s = Vec2f::Zero();
    float sw = 0;
    for (int k = -r; k <= r; ++k) {
      const int j = std::clamp(i + k, 0, n - 1);
      const float wgt = std::exp(-0.5f * k * k / (sigma * sigma));
      s += wgt * in[size_t(j)];
      sw += wgt;
    }
    out[size_t(i)] = s / sw;
  }
  return out;
}

// The contour index of the top of the head: the middle of the flat run at the top (a flat
// crown has no single highest pixel).
int topIndex(const std::vector<cv::Point>& contour, float hb, const ProfileOutlineOptions& o) {
  const int n = int(contour.size());
  int top_i = 0;
  for (int i = 0; i < n; ++i)
    if (contour[size_t(i)].y < contour[size_t(top_i)].y) top_i = i;
  const int ymin = contour[size_t(top_i)].y;
  const int tol = std::max(1, int(o.crown_flat * hb));
  std::vector<int> run;
  for (int i = 0; i < n; ++i)
    if (contour[size_t(i)].y <= ymin + tol) run.push_back(i);
  std::sort(run.begin(), run.end(),
            [&](int a, int b) { return contour[size_t(a)].x < contour[size_t(b)].x; });
  return run[run.size() / 2];
}

// Median grey of the canonical mask's pixels in the face rows (every other row and column).
float faceLuma(const cv::Mat& gray, const cv::Mat& mask, int top_y, float hb,
               const ProfileOutlineOptions& o) {
  std::vector<uint8_t> v;
  for (int y = top_y + int(o.face_rows_top * hb);
       y < std::min(gray.rows, top_y + int(o.face_rows_bottom * hb)); y += 2)
    for (int x = 0; x < gray.cols; x += 2)
      if (mask.at<uint8_t>(y, x)) v.push_back(gray.at<uint8_t>(y, x));
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

ProfileOutline canonicalOutline(const cv::Mat& rgb, const ProfileSegmentation& seg,
                                const ProfileView& view, const ProfileOptions& po) {
  const ProfileOutlineOptions& o = po.outline;
  const int H = rgb.rows;
  const float hb = view.hb;
  ProfileOutline c;
  // Fresh buffers: flipping into a shared header would flip the segmentation's mask too.
  if (view.facing_left) {
    cv::flip(seg.mask, c.mask, 1);
    cv::flip(rgb, c.rgb, 1);
  } else {
    c.mask = seg.mask;
    c.rgb = rgb;
  }
  std::vector<std::vector<cv::Point>> cc;
  cv::findContours(c.mask.clone(), cc, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  const auto& contour = *std::max_element(
      cc.begin(), cc.end(), [](const auto& a, const auto& b) { return a.size() < b.size(); });
  const int n = int(contour.size());
  const int top_i = topIndex(contour, hb, o);
  // Walk both ways from the top; the front chain is the one that moves to +x.
  auto walk = [&](int dir) {
    std::vector<Vec2f> chain;
    int maxy = -1;
    for (int k = 0; k < n; ++k) {
      const cv::Point& q = contour[size_t(((top_i + dir * k) % n + n) % n)];
      chain.push_back(center(q));
      maxy = std::max(maxy, q.y);
      if (q.y >= H - 1 || (k > o.walk_min_steps && q.y < maxy - o.walk_turn_back * hb))
        break;  // the bottom, or back up the other side
    }
    return chain;
  };
  std::vector<Vec2f> a = walk(1), b = walk(-1);
  auto meanX = [&](const std::vector<Vec2f>& chain) {
    const size_t m = std::min<size_t>(chain.size(), size_t(o.chain_side_points));
    double s = 0;
    for (size_t i = 0; i < m; ++i) s += chain[i].x();
    return s / double(m);
  };
  const float sigma = std::max(o.smooth_min_px, o.smooth * hb);
  c.front = smooth(meanX(a) > meanX(b) ? a : b, sigma);
  c.back = smooth(meanX(a) > meanX(b) ? b : a, sigma);
  cv::cvtColor(c.rgb, c.gray, cv::COLOR_RGB2GRAY);
  c.face_luma = faceLuma(c.gray, c.mask, view.top_y, hb, o);
  return c;
}

}  // namespace ph::internal
