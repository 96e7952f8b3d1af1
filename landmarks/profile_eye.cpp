#include "landmarks/internal/profile_eye.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace ph::internal {

namespace {

// A pixel's colour as intensity and chromaticity (r, g of r+g+b), which shading scales alike.
struct Colour {
  float intensity = 0;  // (R + G + B) / 3, 0..255
  float r = 1.0f / 3, g = 1.0f / 3;
};

Colour colourAt(const cv::Vec3b& p) {
  const float s = float(p[0]) + float(p[1]) + float(p[2]);
  Colour c;
  c.intensity = s / 3.0f;
  if (s > 0) {
    c.r = float(p[0]) / s;
    c.g = float(p[1]) / s;
  }
  return c;
}

// Distance of a chromaticity from grey.
float chroma(const Colour& c) { return std::hypot(c.r - 1.0f / 3, c.g - 1.0f / 3); }

}  // namespace

ProfileEyeBrow findProfileEyeAndBrow(const cv::Mat& rgb, const cv::Mat& mask, const Vec2f& nasion,
                                     const Vec2f& ant, const Vec2f& down, float face_height) {
  ProfileEyeBrow out;
  const float F = face_height;
  if (!(F > 8) || rgb.empty() || rgb.size() != mask.size()) return out;
  const int W = rgb.cols, H = rgb.rows;
  // Face frame: a forward of the nasion, d below it, in face heights.
  const auto toImage = [&](float a, float d) { return Vec2f(nasion + F * (a * ant + d * down)); };
  const auto toFace = [&](float x, float y) {
    const Vec2f q = (Vec2f(x, y) - nasion) / F;
    return Vec2f(q.dot(ant), q.dot(down));
  };
  // Pixel box of a face-frame rectangle.
  const auto box = [&](float a0, float a1, float d0, float d1) {
    float x0 = 1e9f, y0 = 1e9f, x1 = -1e9f, y1 = -1e9f;
    for (float a : {a0, a1})
      for (float d : {d0, d1}) {
        const Vec2f p = toImage(a, d);
        x0 = std::min(x0, p.x());
        x1 = std::max(x1, p.x());
        y0 = std::min(y0, p.y());
        y1 = std::max(y1, p.y());
      }
    return cv::Rect(cv::Point(int(std::floor(x0)), int(std::floor(y0))),
                    cv::Point(int(std::ceil(x1)) + 1, int(std::ceil(y1)) + 1)) &
           cv::Rect(0, 0, W, H);
  };
  // Reference skin: the cheekbone below and behind the eye (below the brow hair, above a
  // beard), brightest half of the masked pixels (the median of that half is lit skin).
  Colour skin;
  {
    const cv::Rect r = box(-0.30f, -0.12f, 0.20f, 0.32f);
    std::vector<float> in, rr, gg;
    for (int y = r.y; y < r.y + r.height; ++y)
      for (int x = r.x; x < r.x + r.width; ++x)
        if (mask.at<uint8_t>(y, x)) {
          const Colour c = colourAt(rgb.at<cv::Vec3b>(y, x));
          in.push_back(c.intensity);
          rr.push_back(c.r);
          gg.push_back(c.g);
        }
    if (in.size() < 20) return out;
    const auto med = [](std::vector<float> v) {
      std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
      return v[v.size() / 2];
    };
    skin.intensity = med(in);
    skin.r = med(rr);
    skin.g = med(gg);
  }
  const float skin_chroma = chroma(skin);
  // Not a usable reference: grey-lit or desaturated skin leaves no chroma to tell the eye by.
  if (skin.intensity < 25 || skin_chroma < 0.015f) return out;

  cv::Mat inside;
  cv::erode(mask, inside, cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5}));
  // A face-frame window as a pixel box with the head pixels in it that `keep` accepts.
  struct Window {
    cv::Rect box;
    cv::Mat hits;  // CV_8U, box size
  };
  const auto classify = [&](float a0, float a1, float d0, float d1, auto keep) {
    Window w{box(a0, a1, d0, d1), {}};
    w.hits = cv::Mat::zeros(w.box.size(), CV_8U);
    for (int y = w.box.y; y < w.box.y + w.box.height; ++y)
      for (int x = w.box.x; x < w.box.x + w.box.width; ++x) {
        if (!inside.at<uint8_t>(y, x)) continue;
        const Vec2f q = toFace(x + 0.5f, y + 0.5f);
        if (q.x() < a0 || q.x() > a1 || q.y() < d0 || q.y() > d1) continue;
        if (keep(colourAt(rgb.at<cv::Vec3b>(y, x))))
          w.hits.at<uint8_t>(y - w.box.y, x - w.box.x) = 255;
      }
    return w;
  };
  // A labelled blob's face-frame extent and its rear (least a), top and bottom ends.
  struct Blob {
    float a_min = 1e9f, a_max = -1e9f, d_min = 1e9f, d_max = -1e9f;
    Vec2f rear = Vec2f::Zero(), top = Vec2f::Zero(), bottom = Vec2f::Zero();
  };
  const auto describe = [&](const Window& w, const cv::Mat& labels, int k) {
    Blob b;
    for (int y = 0; y < labels.rows; ++y)
      for (int x = 0; x < labels.cols; ++x)
        if (labels.at<int>(y, x) == k) {
          const Vec2f q = toFace(w.box.x + x + 0.5f, w.box.y + y + 0.5f);
          b.a_min = std::min(b.a_min, q.x());
          b.a_max = std::max(b.a_max, q.x());
          b.d_min = std::min(b.d_min, q.y());
          b.d_max = std::max(b.d_max, q.y());
        }
    // The mean of the blob's pixels within 1% of F of an extreme, moved to the blob's edge.
    Vec2f sum[3] = {Vec2f::Zero(), Vec2f::Zero(), Vec2f::Zero()};
    int m[3] = {0, 0, 0};
    for (int y = 0; y < labels.rows; ++y)
      for (int x = 0; x < labels.cols; ++x)
        if (labels.at<int>(y, x) == k) {
          const Vec2f p(w.box.x + x + 0.5f, w.box.y + y + 0.5f);
          const Vec2f q = toFace(p.x(), p.y());
          const bool at[3] = {q.x() <= b.a_min + 0.01f, q.y() <= b.d_min + 0.01f,
                              q.y() >= b.d_max - 0.01f};
          for (int e = 0; e < 3; ++e)
            if (at[e]) sum[e] += p, ++m[e];
        }
    if (m[0] > 0) b.rear = sum[0] / float(m[0]) - 0.5f * ant;
    if (m[1] > 0) b.top = sum[1] / float(m[1]) - 0.5f * down;
    if (m[2] > 0) b.bottom = sum[2] / float(m[2]) + 0.5f * down;
    return b;
  };

  // Eye white: about grey (under half the skin's chroma) and not dark, behind the nasion and
  // below the brow. The sclera is the eye's one large grey region; the fissure's rear corner is
  // the exocanthion.
  float eye_top_d = 0.03f;
  {
    const Window w = classify(-0.32f, -0.04f, -0.04f, 0.22f, [&](const Colour& c) {
      return c.intensity > 0.55f * skin.intensity && chroma(c) < 0.45f * skin_chroma;
    });
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(w.hits, labels, stats, centroids, 8);
    // The largest blob of a plausible size: at least 0.02 F square (a narrowed fissure), at
    // most a sixth of the window.
    const float min_area = (0.02f * F) * (0.02f * F);
    const float max_area = float(w.box.area()) / 6.0f;
    int best = -1;
    for (int k = 1; k < n; ++k) {
      const float area = float(stats.at<int>(k, cv::CC_STAT_AREA));
      if (area < min_area || area > max_area) continue;
      if (best < 0 || area > float(stats.at<int>(best, cv::CC_STAT_AREA))) best = k;
    }
    if (best > 0) {
      const Blob b = describe(w, labels, best);
      out.canthus = b.rear;
      // The lids slope back towards the canthus, so the fissure is highest and lowest at its
      // front, where the upper and lower lids' lateral points (ibug 44, 46) sit.
      out.upper_lid = b.top;
      out.lower_lid = b.bottom;
      out.eye_area_px = float(stats.at<int>(best, cv::CC_STAT_AREA));
      eye_top_d = b.d_min;
    }
  }
  // Brow: a band of pixels much darker than the skin (at any chroma: brows run from fair to
  // black) above the eye; its rear end is the brow's lateral end. Hair over the forehead is
  // told apart by size: the brow blob must end within the window, not run out of its top.
  const float a0 = -0.40f, a1 = 0.03f, d0 = -0.30f, d1 = std::min(0.08f, eye_top_d - 0.01f);
  if (d1 > d0) {
    Window w = classify(a0, a1, d0, d1,
                        [&](const Colour& c) { return c.intensity < 0.6f * skin.intensity; });
    // Bridges hairs' gaps along the brow.
    cv::morphologyEx(w.hits, w.hits, cv::MORPH_CLOSE,
                     cv::getStructuringElement(cv::MORPH_ELLIPSE, {3, 3}));
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(w.hits, labels, stats, centroids, 8);
    for (int k = 1; k < n; ++k) {
      if (float(stats.at<int>(k, cv::CC_STAT_AREA)) < 0.0005f * F * F) continue;
      const Blob b = describe(w, labels, k);
      const float len = b.a_max - b.a_min, tall = b.d_max - b.d_min;
      // A brow: long (at least 0.08 F front to back), flat (its arch under 0.2 F and under
      // 0.8 of its length), clear of the window's top edge (hair) and its rear edge.
      if (len < 0.08f || tall > 0.8f * len || tall > 0.2f) continue;
      if (b.d_min < d0 + 0.01f || b.a_min < a0 + 0.01f) continue;
      if (len * F > out.brow_length_px) {
        out.brow_tail = b.rear;
        out.brow_length_px = len * F;
      }
    }
  }
  return out;
}

}  // namespace ph::internal
