// Jaw refinement: snap the net's jaw points to the visible face outline.
//
// Each jaw point searches a band along its outward contour normal. A position scores by the
// colour contrast across it (CIELab, on a slightly blurred copy), weighted by polarity: the
// inner side should look more like the face's own skin than the outer side, which keeps the
// snap off hair and collar edges and on the face edge against background, neck or shadow. A
// Viterbi pass over the chain of points then picks one offset per point, trading edge score
// against a prior towards the net's estimate (no edge: no move) and a smoothness term between
// neighbours (the outline is smooth, a single point must not jump to a stray edge).
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "landmarks/internal/cv_image.h"
#include "landmarks/internal/front_geometry.h"

namespace ph::internal {
namespace {

cv::Point2f cvp(const Vec2f& v) { return cv::Point2f(v.x(), v.y()); }

// Bilinear sample of a CV_32FC3 image at pixel-centre coordinates; false outside.
bool sample(const cv::Mat& lab, float x, float y, cv::Vec3f* out) {
  x -= 0.5f;
  y -= 0.5f;
  const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= lab.cols || y0 + 1 >= lab.rows) return false;
  const float fx = x - float(x0), fy = y - float(y0);
  const cv::Vec3f* r0 = lab.ptr<cv::Vec3f>(y0);
  const cv::Vec3f* r1 = lab.ptr<cv::Vec3f>(y0 + 1);
  *out =
      (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x0 + 1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x0 + 1]);
  return true;
}

}  // namespace

JawSnapResult refineJaw(const cv::Mat& rgb, std::vector<Vec2f>& pts, std::vector<float>& conf,
                        const JawSnapParams& params) {
  JawSnapResult result;
  const float iod = (pts[36] - pts[45]).norm();
  if (iod < 8) return result;
  const int first = params.first_point, last = params.last_point;
  const float in = params.search_in * iod, out = params.search_out * iod;
  // ~0.005 inter-ocular per state: finer than the net's precision, still few states.
  const float step = std::max(0.25f, 0.005f * iod);
  const int states = int(std::floor((in + out) / step)) + 1;
  const float half = std::max(1.0f, 0.02f * iod);  // half the contrast baseline

  // Outward normals of the jaw chain (central differences; one-sided at the ends).
  Vec2f centre = Vec2f::Zero();
  for (int i = 27; i < 68; ++i) centre += pts[size_t(i)] / 41.0f;
  std::vector<Vec2f> normal(17);
  for (int i = 0; i <= 16; ++i) {
    const Vec2f t = pts[size_t(std::min(i + 1, 16))] - pts[size_t(std::max(i - 1, 0))];
    Vec2f n(t.y(), -t.x());
    n.normalize();
    if (n.dot(pts[size_t(i)] - centre) < 0) n = -n;
    normal[size_t(i)] = n;
  }

  // Blurred Lab copy of the jaw's neighbourhood only (the photo may have 12 megapixels).
  std::vector<cv::Point2f> band;
  for (int i = first; i <= last; ++i) {
    band.push_back(cvp(pts[size_t(i)] + (out + 2 * half) * normal[size_t(i)]));
    band.push_back(cvp(pts[size_t(i)] - (in + 2 * half) * normal[size_t(i)]));
  }
  for (int i : {2, 14, 30, 33}) band.push_back(cvp(pts[size_t(i)]));  // skin samples
  const cv::Rect roi = cv::boundingRect(band) & cv::Rect(0, 0, rgb.cols, rgb.rows);
  if (roi.width < 4 || roi.height < 4) return result;
  cv::Mat lab;
  rgb(roi).convertTo(lab, CV_32FC3, 1.0 / 255.0);
  cv::GaussianBlur(lab, lab, cv::Size(), std::max(0.7, 0.012 * iod));
  internal::rgbToLab(lab, lab);
  const float ox = float(roi.x), oy = float(roi.y);
  auto at = [&](const Vec2f& p, cv::Vec3f* v) { return sample(lab, p.x() - ox, p.y() - oy, v); };

  // The face's own skin: median Lab over the cheeks, between the jaw and the nose.
  std::vector<float> ch[3];
  for (int i = 2; i <= 14; ++i) {
    if (i >= 6 && i <= 10) continue;  // chin: may be beard or the lips' shadow
    for (float f : {0.25f, 0.4f, 0.55f}) {
      cv::Vec3f v;
      if (at(pts[size_t(i)] + f * (pts[33] - pts[size_t(i)]), &v))
        for (int c = 0; c < 3; ++c) ch[c].push_back(v[c]);
    }
  }
  if (ch[0].size() < 4) return result;
  cv::Vec3f skin;
  for (int c = 0; c < 3; ++c) {
    std::nth_element(ch[c].begin(), ch[c].begin() + long(ch[c].size() / 2), ch[c].end());
    skin[c] = ch[c][ch[c].size() / 2];
  }
  auto dist = [](const cv::Vec3f& a, const cv::Vec3f& b) { return float(cv::norm(a - b)); };

  // Edge score per point and state, in [0, 1].
  // Lab units across 2 * half for a full score: the chin's shading edge against the neck is a
  // few units, skin against background 20 and more (6 measured better than 12 on the bench
  // renders; a dead zone for weak edges lost the chin edges).
  constexpr float kFullContrast = 6.0f;
  const int n = last - first + 1;
  std::vector<float> score(size_t(n * states), 0.0f);
  for (int j = 0; j < n; ++j) {
    const int i = first + j;
    const Vec2f p = pts[size_t(i)], nn = normal[size_t(i)];
    for (int k = 0; k < states; ++k) {
      const float d = -in + float(k) * step;
      cv::Vec3f a, b;
      if (!at(p + (d - half) * nn, &a) || !at(p + (d + half) * nn, &b)) continue;
      const float contrast = dist(a, b);
      if (contrast < 1e-3f) continue;
      // +1: the outer side is farther from skin by the whole contrast; -1: the inner side.
      const float polarity = std::clamp((dist(b, skin) - dist(a, skin)) / contrast, -1.0f, 1.0f);
      score[size_t(j * states + k)] =
          std::min(1.0f, contrast / kFullContrast) * std::max(0.0f, 0.25f + 0.75f * polarity);
    }
  }

  // Viterbi over the chain: cost = -score + prior * |offset| + smooth * (offset step)^2. A
  // move of 0.1 inter-ocular needs 0.3 more edge score than staying; neighbours differing by
  // 0.02 cost 0.05, by 0.06 already 0.45 (the points are ~0.17 apart on a smooth outline).
  const float prior = 0.3f / (0.1f * iod);
  const float smooth = 0.05f / ((0.02f * iod) * (0.02f * iod));
  std::vector<float> cost(size_t(n * states));
  std::vector<int> back(size_t(n * states), 0);
  for (int j = 0; j < n; ++j)
    for (int k = 0; k < states; ++k) {
      const float d = -in + float(k) * step;
      const float unary = -score[size_t(j * states + k)] + prior * std::abs(d);
      if (j == 0) {
        cost[size_t(k)] = unary;
        continue;
      }
      float best = INFINITY;
      int arg = 0;
      for (int q = 0; q < states; ++q) {
        const float dd = float(k - q) * step;
        const float c = cost[size_t((j - 1) * states + q)] + smooth * dd * dd;
        if (c < best) best = c, arg = q;
      }
      cost[size_t(j * states + k)] = best + unary;
      back[size_t(j * states + k)] = arg;
    }
  std::vector<int> pick(static_cast<size_t>(n));
  pick[size_t(n - 1)] =
      int(std::min_element(cost.end() - states, cost.end()) - (cost.end() - states));
  for (int j = n - 1; j > 0; --j) pick[size_t(j - 1)] = back[size_t(j * states + pick[size_t(j)])];

  for (int j = 0; j < n; ++j) {
    const int i = first + j;
    const float d = std::clamp(-in + float(pick[size_t(j)]) * step, -params.max_shift * iod,
                               params.max_shift * iod);
    const float s = score[size_t(j * states + pick[size_t(j)])];
    pts[size_t(i)] += d * normal[size_t(i)];
    // A clear outline edge under the point is evidence of its own; keep the larger confidence.
    conf[size_t(i)] = std::max(conf[size_t(i)], s);
    result.mean_shift += std::abs(d) / iod / float(n);
    result.mean_edge += s / float(n);
  }
  return result;
}

}  // namespace ph::internal
