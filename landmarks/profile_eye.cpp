// Eye and brow on the visible side of a profile photo: the reference skin on the cheekbone,
// then the eye white (its rear corner is the exocanthion) and the brow (its rear end).
#include "landmarks/internal/profile_eye.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "landmarks/internal/skin_labels.h"

namespace ph::internal {

namespace {

// A pixel's colour as intensity and chromaticity (r, g of r+g+b), which shading scales alike.
using Colour = SkinColour;

// Distance of a chromaticity from grey.
float chroma(const Colour& c) { return std::hypot(c.r - 1.0f / 3, c.g - 1.0f / 3); }

// The face frame: a forward of the nasion, d below it, in face heights F.
struct FaceFrame {
  Vec2f nasion, ant, down;
  float F;
  int W, H;

  Vec2f toImage(float a, float d) const { return Vec2f(nasion + F * (a * ant + d * down)); }
  Vec2f toFace(float x, float y) const {
    const Vec2f q = (Vec2f(x, y) - nasion) / F;
    return Vec2f(q.dot(ant), q.dot(down));
  }
  // Pixel box of a face-frame rectangle.
  cv::Rect box(const FaceWindow& w) const {
    float x0 = 1e9f, y0 = 1e9f, x1 = -1e9f, y1 = -1e9f;
    for (float a : {w.a0, w.a1})
      for (float d : {w.d0, w.d1}) {
        const Vec2f p = toImage(a, d);
        x0 = std::min(x0, p.x());
        x1 = std::max(x1, p.x());
        y0 = std::min(y0, p.y());
        y1 = std::max(y1, p.y());
      }
    return cv::Rect(cv::Point(int(std::floor(x0)), int(std::floor(y0))),
                    cv::Point(int(std::ceil(x1)) + 1, int(std::ceil(y1)) + 1)) &
           cv::Rect(0, 0, W, H);
  }
};

// Reference skin: the median intensity and chromaticity of the masked pixels in the window;
// nullopt with too few of them.
std::optional<Colour> referenceSkin(const cv::Mat& rgb, const cv::Mat& mask, const FaceFrame& f,
                                    const ProfileEyeOptions& o) {
  const cv::Rect r = f.box(o.skin_window);
  const std::optional<SkinModel> skin = learnSkin(rgb, mask, {&r, 1}, o.skin_min_pixels, 0.0f);
  if (!skin) return std::nullopt;
  return skin->median;
}

// A face-frame window as a pixel box with the head pixels in it that `keep` accepts.
struct Window {
  cv::Rect box;
  cv::Mat hits;  // CV_8U, box size
};

template <typename Keep>
Window classify(const cv::Mat& rgb, const cv::Mat& inside, const FaceFrame& f, const FaceWindow& fw,
                Keep keep) {
  Window w{f.box(fw), {}};
  w.hits = cv::Mat::zeros(w.box.size(), CV_8U);
  for (int y = w.box.y; y < w.box.y + w.box.height; ++y)
    for (int x = w.box.x; x < w.box.x + w.box.width; ++x) {
      if (!inside.at<uint8_t>(y, x)) continue;
      const Vec2f q = f.toFace(x + 0.5f, y + 0.5f);
      if (q.x() < fw.a0 || q.x() > fw.a1 || q.y() < fw.d0 || q.y() > fw.d1) continue;
      if (keep(colourOf(rgb.at<cv::Vec3b>(y, x))))
        w.hits.at<uint8_t>(y - w.box.y, x - w.box.x) = 255;
    }
  return w;
}

// A labelled blob's face-frame extent and its rear (least a), top and bottom ends.
struct Blob {
  float a_min = 1e9f, a_max = -1e9f, d_min = 1e9f, d_max = -1e9f;
  Vec2f rear = Vec2f::Zero(), top = Vec2f::Zero(), bottom = Vec2f::Zero();
};

// The blob's ends are the mean of its pixels within `band` F of an extreme, moved to the
// blob's edge (half a pixel out).
Blob describe(const Window& w, const cv::Mat& labels, int k, const FaceFrame& f, float band) {
  Blob b;
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x)
      if (labels.at<int>(y, x) == k) {
        const Vec2f q = f.toFace(w.box.x + x + 0.5f, w.box.y + y + 0.5f);
        b.a_min = std::min(b.a_min, q.x());
        b.a_max = std::max(b.a_max, q.x());
        b.d_min = std::min(b.d_min, q.y());
        b.d_max = std::max(b.d_max, q.y());
      }
  Vec2f sum[3] = {Vec2f::Zero(), Vec2f::Zero(), Vec2f::Zero()};
  int m[3] = {0, 0, 0};
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x)
      if (labels.at<int>(y, x) == k) {
        const Vec2f p(w.box.x + x + 0.5f, w.box.y + y + 0.5f);
        const Vec2f q = f.toFace(p.x(), p.y());
        const bool at[3] = {q.x() <= b.a_min + band, q.y() <= b.d_min + band,
                            q.y() >= b.d_max - band};
        for (int e = 0; e < 3; ++e)
          if (at[e]) sum[e] += p, ++m[e];
      }
  if (m[0] > 0) b.rear = sum[0] / float(m[0]) - 0.5f * f.ant;
  if (m[1] > 0) b.top = sum[1] / float(m[1]) - 0.5f * f.down;
  if (m[2] > 0) b.bottom = sum[2] / float(m[2]) + 0.5f * f.down;
  return b;
}

// Eye white: about grey and not dark, behind the nasion and below the brow. The sclera is the
// eye's one large grey region; the fissure's rear corner is the exocanthion. Returns the top
// of the eye (d, F), the default where no eye white is seen.
float findEyeWhite(const cv::Mat& rgb, const cv::Mat& inside, const FaceFrame& f,
                   const Colour& skin, const ProfileEyeOptions& o, ProfileEyeBrow& out) {
  const float skin_chroma = chroma(skin);
  const Window w = classify(rgb, inside, f, o.eye_window, [&](const Colour& c) {
    return c.i > o.white_min_intensity * skin.i && chroma(c) < o.white_max_chroma * skin_chroma;
  });
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(w.hits, labels, stats, centroids, 8);
  // The largest blob of a plausible size: a narrowed fissure at least, a part of the window
  // at most.
  const float min_area = (o.white_min_side * f.F) * (o.white_min_side * f.F);
  const float max_area = float(w.box.area()) / o.white_max_window_divisor;
  int best = -1;
  for (int k = 1; k < n; ++k) {
    const float area = float(stats.at<int>(k, cv::CC_STAT_AREA));
    if (area < min_area || area > max_area) continue;
    if (best < 0 || area > float(stats.at<int>(best, cv::CC_STAT_AREA))) best = k;
  }
  if (best <= 0) return o.eye_top_default;
  const Blob b = describe(w, labels, best, f, o.extreme_band);
  out.canthus = b.rear;
  // The lids slope back towards the canthus, so the fissure is highest and lowest at its
  // front, where the upper and lower lids' lateral points (ibug 44, 46) sit.
  out.upper_lid = b.top;
  out.lower_lid = b.bottom;
  out.eye_area_px = float(stats.at<int>(best, cv::CC_STAT_AREA));
  return b.d_min;
}

// Brow: a band of pixels much darker than the skin (at any chroma: brows run from fair to
// black) above the eye; its rear end is the brow's lateral end. Hair over the forehead is
// told apart by size: the brow blob must end within the window, not run out of its top.
void findBrow(const cv::Mat& rgb, const cv::Mat& inside, const FaceFrame& f, const Colour& skin,
              float eye_top_d, const ProfileEyeOptions& o, ProfileEyeBrow& out) {
  FaceWindow fw = o.brow_window;
  fw.d1 = std::min(fw.d1, eye_top_d - o.brow_eye_gap);
  if (!(fw.d1 > fw.d0)) return;
  Window w = classify(rgb, inside, f, fw,
                      [&](const Colour& c) { return c.i < o.brow_max_intensity * skin.i; });
  // Bridges hairs' gaps along the brow.
  cv::morphologyEx(
      w.hits, w.hits, cv::MORPH_CLOSE,
      cv::getStructuringElement(cv::MORPH_ELLIPSE, {o.brow_close_px, o.brow_close_px}));
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(w.hits, labels, stats, centroids, 8);
  const float F = f.F;
  for (int k = 1; k < n; ++k) {
    if (float(stats.at<int>(k, cv::CC_STAT_AREA)) < o.brow_min_area * F * F) continue;
    const Blob b = describe(w, labels, k, f, o.extreme_band);
    const float len = b.a_max - b.a_min, tall = b.d_max - b.d_min;
    // A brow: long, flat, clear of the window's top edge (hair) and its rear edge.
    if (len < o.brow_min_length || tall > o.brow_max_arch_ratio * len || tall > o.brow_max_arch)
      continue;
    if (b.d_min < fw.d0 + o.brow_edge_clear || b.a_min < fw.a0 + o.brow_edge_clear) continue;
    if (len * F > out.brow_length_px) {
      out.brow_tail = b.rear;
      out.brow_length_px = len * F;
    }
  }
}

}  // namespace

ProfileEyeBrow findProfileEyeAndBrow(const cv::Mat& rgb, const cv::Mat& mask, const Vec2f& nasion,
                                     const Vec2f& ant, const Vec2f& down, float face_height,
                                     const ProfileEyeOptions& o) {
  ProfileEyeBrow out;
  const float F = face_height;
  if (!(F > o.min_face_height_px) || rgb.empty() || rgb.size() != mask.size()) return out;
  const FaceFrame f{nasion, ant, down, F, rgb.cols, rgb.rows};
  // The cheekbone below and behind the eye (below the brow hair, above a beard); the median
  // of its masked pixels is lit skin.
  const std::optional<Colour> skin = referenceSkin(rgb, mask, f, o);
  if (!skin) return out;
  // Not a usable reference: grey-lit or desaturated skin leaves no chroma to tell the eye by.
  if (skin->i < o.skin_min_intensity || chroma(*skin) < o.skin_min_chroma) return out;
  cv::Mat inside;
  cv::erode(mask, inside,
            cv::getStructuringElement(cv::MORPH_ELLIPSE, {o.inside_erode_px, o.inside_erode_px}));
  const float eye_top_d = findEyeWhite(rgb, inside, f, *skin, o, out);
  findBrow(rgb, inside, f, *skin, eye_top_d, o, out);
  return out;
}

}  // namespace ph::internal
