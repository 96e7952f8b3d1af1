// Profile photo: segmentation (GrabCut seeded by skin colour and the profile-face cascade),
// facing direction, view checks and feature points on the outline.
#include "landmarks/profile_landmarks.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <optional>

#include "core/assets.h"
#include "landmarks/internal/cv_image.h"
#include "landmarks/internal/profile_eye.h"

namespace ph {

namespace {

constexpr float kPi = std::numbers::pi_v<float>;
// The pogonion of a chin without a local maximum is the searched most anterior point below the
// labiomental fold: less certain than a peak, still above the pipeline's 0.5 cut.
constexpr float kRecedingChinConfidence = 0.6f;

// GrabCut seeds its colour models' k-means from OpenCV's (thread-local) global RNG, so results
// would depend on whatever ran before. A fixed seed for the duration of one call makes them
// repeatable; the caller's RNG state is put back afterwards. The seed is cv::RNG's default
// (what a fresh thread starts with), not one picked on the benchmark: across seeds the bench
// median moves by about +-0.08% of head height, so the segmentation is seed-sensitive.
class ScopedRngSeed {
 public:
  static constexpr uint64_t kSeed = 0xFFFFFFFFull;
  ScopedRngSeed() : saved_(cv::theRNG().state) { cv::theRNG().state = kSeed; }
  ~ScopedRngSeed() { cv::theRNG().state = saved_; }
  ScopedRngSeed(const ScopedRngSeed&) = delete;
  ScopedRngSeed& operator=(const ScopedRngSeed&) = delete;

 private:
  uint64_t saved_;
};

// Skin by the classic YCrCb box, or by hue and relative saturation; 255 where skin.
cv::Mat skinMask(const cv::Mat& rgb) {
  cv::Mat ycrcb;
  cv::cvtColor(rgb, ycrcb, cv::COLOR_RGB2YCrCb);
  cv::Mat skin;
  cv::inRange(ycrcb, cv::Scalar(30, 136, 77), cv::Scalar(255, 180, 130), skin);
  // The box bounds chroma in absolute units, and chroma shrinks with brightness: dark skin in
  // shade and pale skin under grey light fall below its Cr bound. Hue (OpenCV's 0..180 scale)
  // and saturation are brightness-free: skin is orange-red (HSV hue 0..38 degrees) and
  // moderately saturated (0.12..0.65 of its value), which grey, blue and green backgrounds are
  // not. Below a value of 40 the pixel noise decides the hue, so those stay out.
  cv::Mat hsv, by_hue;
  cv::cvtColor(rgb, hsv, cv::COLOR_RGB2HSV);
  cv::inRange(hsv, cv::Scalar(0, 31, 40), cv::Scalar(19, 166, 255), by_hue);
  skin |= by_hue;
  // Skin also orders its channels R > G > B (rules out pinks and magentas of the same chroma).
  std::vector<cv::Mat> ch;
  cv::split(rgb, ch);
  skin &= (ch[0] > ch[1]) & (ch[1] > ch[2]);
  // Opening cuts thin bridges to skin-coloured background next to the head.
  cv::morphologyEx(skin, skin, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5}));
  return skin;
}

cv::Mat largestComponent(const cv::Mat& binary, const cv::Mat& must_touch = {}) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(binary, labels, stats, centroids, 8);
  int best = -1;
  double best_score = 0;
  for (int i = 1; i < n; ++i) {
    double score = stats.at<int>(i, cv::CC_STAT_AREA);
    if (!must_touch.empty()) {
      const double overlap = cv::countNonZero((labels == i) & must_touch);
      if (overlap == 0) continue;
      score += 4 * overlap;
    }
    if (score > best_score) {
      best_score = score;
      best = i;
    }
  }
  cv::Mat out = cv::Mat::zeros(binary.size(), CV_8U);
  if (best > 0) out = (labels == best);
  return out;
}

void fillHoles(cv::Mat& mask) {
  cv::Mat inv;
  cv::copyMakeBorder(mask, inv, 1, 1, 1, 1, cv::BORDER_CONSTANT, 0);
  cv::floodFill(inv, cv::Point(0, 0), 255);
  cv::Mat holes = ~inv(cv::Rect(1, 1, mask.cols, mask.rows));
  mask |= holes;
}

std::vector<cv::Rect> detectProfileFaces(const cv::Mat& gray, bool flipped) {
  static cv::CascadeClassifier cascade;
  static bool loaded = false, tried = false;
  if (!tried) {
    tried = true;
    auto path = findAsset("models/haarcascades/haarcascade_profileface.xml");
    loaded = path.ok() && cascade.load(path->string());
  }
  std::vector<cv::Rect> faces;
  if (!loaded) return faces;
  // The faces sought are at least an eighth of the image high, so 160 rows keep them above the
  // cascade's 20-pixel window at a fraction of the cost.
  const double s = std::min(1.0, 160.0 / gray.rows);
  cv::Mat g;
  cv::resize(gray, g, cv::Size(), s, s, cv::INTER_AREA);
  if (flipped) cv::flip(g, g, 1);
  const int min_side = std::max(20, g.rows / 8);
  cascade.detectMultiScale(g, faces, 1.15, 4, 0, cv::Size(min_side, min_side));
  for (cv::Rect& r : faces) {
    if (flipped) r.x = g.cols - r.x - r.width;
    r = cv::Rect(int(r.x / s), int(r.y / s), int(r.width / s), int(r.height / s)) &
        cv::Rect(0, 0, gray.cols, gray.rows);
  }
  return faces;
}

// Pixels where the colour changes by more than `step` (RGB distance, 8-bit units) to the
// right or down neighbour (both pixels marked), or across two pixels (the middle one marked: a
// downsampled, anti-aliased outline spreads its step over two pixels). 255 where an edge.
cv::Mat colourSteps(const cv::Mat& rgb, float step) {
  cv::Mat e = cv::Mat::zeros(rgb.size(), CV_8U);
  const float s2 = step * step;
  auto d2 = [](const cv::Vec3b& a, const cv::Vec3b& b) {
    const float r = float(a[0]) - b[0], g = float(a[1]) - b[1], bl = float(a[2]) - b[2];
    return r * r + g * g + bl * bl;
  };
  for (int y = 0; y < rgb.rows; ++y) {
    const cv::Vec3b* row = rgb.ptr<cv::Vec3b>(y);
    const cv::Vec3b* below = y + 1 < rgb.rows ? rgb.ptr<cv::Vec3b>(y + 1) : nullptr;
    const cv::Vec3b* below2 = y + 2 < rgb.rows ? rgb.ptr<cv::Vec3b>(y + 2) : nullptr;
    uint8_t* er = e.ptr<uint8_t>(y);
    uint8_t* eb = below ? e.ptr<uint8_t>(y + 1) : nullptr;
    for (int x = 0; x < rgb.cols; ++x) {
      if (x + 1 < rgb.cols && d2(row[x], row[x + 1]) > s2) er[x] = er[x + 1] = 255;
      if (x + 2 < rgb.cols && d2(row[x], row[x + 2]) > s2) er[x + 1] = 255;
      if (below && d2(row[x], below[x]) > s2) er[x] = eb[x] = 255;
      if (below2 && d2(row[x], below2[x]) > s2) eb[x] = 255;
    }
  }
  return e;
}

// The skin region that is the head. Skin-coloured background (a wall, a wooden door, a box
// behind the person) often touches the face, and a skin core that includes it becomes sure
// foreground that GrabCut cannot undo. So the skin mask is first cut along colour steps (the
// head's outline against a background of another skin-like hue is such a step; shading on
// the face is not), and the parts are scored by area, with cascade hits counting extra. A part
// that meets the top or a side of the frame over a long run is background in all but cropped
// photos (a head enters the frame from below, through the neck), so it counts a fifth; such
// parts that are not chosen are returned in `frame_parts` to be marked as sure background.
cv::Mat headSkinCore(const cv::Mat& small, const cv::Mat& skin, const std::vector<cv::Rect>& faces,
                     cv::Mat& frame_parts, std::vector<int>* areas_out = nullptr) {
  const int w = small.cols, h = small.rows;
  // 24 units: well above the pixel noise and shading of a face at the work size, well below the
  // step between two different skin-like hues (skin against orange or khaki is 60 and more).
  const cv::Mat parts = skin & ~colourSteps(small, 24.0f);
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(parts, labels, stats, centroids, 4);
  std::vector<int> edge_run(size_t(n), 0), overlap(size_t(n), 0);
  for (int y = 0; y < h; ++y) {
    const int* l = labels.ptr<int>(y);
    if (y <= 1)
      for (int x = 0; x < w; ++x) ++edge_run[size_t(l[x])];
    for (int x : {0, 1, w - 2, w - 1})
      if (x >= 0 && x < w) ++edge_run[size_t(l[x])];
  }
  for (const cv::Rect& r : faces)
    for (int y = std::max(0, r.y); y < std::min(h, r.y + r.height); ++y)
      for (int x = std::max(0, r.x); x < std::min(w, r.x + r.width); ++x)
        ++overlap[size_t(labels.at<int>(y, x))];
  const int long_run = std::max(6, h / 10);  // counted twice (two border rows / columns)
  int best = -1;
  double best_score = 0;
  std::vector<double> score(size_t(n), 0);
  for (int i = 1; i < n; ++i) {
    const double area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (areas_out) areas_out->push_back(int(area));
    if (!faces.empty() && overlap[size_t(i)] == 0) continue;
    score[size_t(i)] =
        (area + 4.0 * overlap[size_t(i)]) * (edge_run[size_t(i)] > long_run ? 0.2 : 1);
    if (score[size_t(i)] > best_score) {
      best_score = score[size_t(i)];
      best = i;
    }
  }
  if (areas_out) std::sort(areas_out->rbegin(), areas_out->rend());
  frame_parts = cv::Mat::zeros(small.size(), CV_8U);
  cv::Mat core = cv::Mat::zeros(small.size(), CV_8U);
  if (best < 0) return core;
  // Shading and the face's own edges (eye, lips, ear, jaw line) also cut the skin into parts:
  // parts near the chosen one with the same chroma (Lab a, b means; shading changes lightness)
  // join it, skin-like background of another hue does not.
  cv::Mat lab;
  internal::rgbToLab(small, lab);
  std::vector<cv::Vec2d> chroma(size_t(n), cv::Vec2d(0, 0));
  for (int y = 0; y < h; ++y) {
    const int* l = labels.ptr<int>(y);
    const cv::Vec3b* c = lab.ptr<cv::Vec3b>(y);
    for (int x = 0; x < w; ++x) chroma[size_t(l[x])] += cv::Vec2d(c[x][1], c[x][2]);
  }
  for (int i = 1; i < n; ++i) chroma[size_t(i)] *= 1.0 / stats.at<int>(i, cv::CC_STAT_AREA);
  core = labels == best;
  cv::Mat near;
  cv::dilate(core, near, cv::getStructuringElement(cv::MORPH_ELLIPSE, {7, 7}));
  std::vector<uint8_t> touches(size_t(n), 0);
  for (int y = 0; y < h; ++y) {
    const int* l = labels.ptr<int>(y);
    const uint8_t* m = near.ptr<uint8_t>(y);
    for (int x = 0; x < w; ++x)
      if (m[x]) touches[size_t(l[x])] = 1;
  }
  // 6 units of a or b: skin tones of one face under different light stay within it, skin
  // against pink, orange or khaki differs by 10 and more.
  for (int i = 1; i < n; ++i) {
    if (i == best) continue;
    const bool frame = edge_run[size_t(i)] > long_run;
    if (!frame && touches[size_t(i)] && cv::norm(chroma[size_t(i)] - chroma[size_t(best)]) < 6.0)
      core |= labels == i;
    else if (frame)
      frame_parts |= labels == i;
  }
  return core;
}

// Coarse GrabCut on the working image. Returns 255 on the head or an empty Mat.
// `find_faces` (work-image boxes where the face is) is only called when the skin is ambiguous:
// a second skin part at least a third the size of the largest.
template <typename FindFaces>
cv::Mat segmentCoarse(const cv::Mat& small, const ProfileOptions& o, FindFaces find_faces) {
  const int w = small.cols, h = small.rows;
  cv::Mat skin = skinMask(small);
  cv::Mat frame_parts;
  std::vector<int> areas;
  cv::Mat core = headSkinCore(small, skin, {}, frame_parts, &areas);
  if (areas.size() >= 2 && 3 * areas[1] >= areas[0]) {
    const std::vector<cv::Rect> faces = find_faces();
    if (!faces.empty()) {
      cv::Mat seeded = headSkinCore(small, skin, faces, frame_parts);
      if (cv::countNonZero(seeded) > 0) core = seeded;
    }
  }
  const int core_area = cv::countNonZero(core);
  const float min_side = o.min_head_fraction * float(h);
  if (core_area < 0.15f * min_side * min_side) return {};
  const cv::Rect box = cv::boundingRect(core);

  // The foreground colour model must come from the skin core alone: anything marked as
  // probable foreground at the start teaches GrabCut its colours. So the surroundings start as
  // probable background and GrabCut grows the head into them where the colours agree.
  cv::Mat gc(small.size(), CV_8U, cv::Scalar(cv::GC_BGD));
  const int reach = std::max(3, int(0.3f * float(std::max(box.width, box.height))));
  cv::Mat near;
  cv::dilate(core, near,
             cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * reach + 1, 2 * reach + 1}));
  gc.setTo(cv::GC_PR_BGD, near);
  // Not a dilated core: the ring around the skin is the background next to the head, and in
  // the foreground model it made GrabCut take in boxes of those colours that touch the head.
  gc.setTo(cv::GC_PR_FGD, core);
  // Hair, though, is not skin: dark pixels on the ring over the upper part of the core (the
  // scalp) are probable foreground so that the model learns the hair's colours.
  {
    cv::Mat ring, gray;
    cv::dilate(core, ring, cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5}));
    ring &= ~core;
    ring.rowRange(std::min(h, box.y + int(0.6f * float(box.height))), h).setTo(0);
    cv::cvtColor(small, gray, cv::COLOR_RGB2GRAY);
    const double skin_luma = cv::mean(gray, core)[0];
    gc.setTo(cv::GC_PR_FGD, ring & (gray < 0.55 * skin_luma));
  }
  // Border: background unless the head evidence reaches it (then the head may be cropped).
  const int band = std::max(2, w / 50);
  cv::Mat border = cv::Mat::zeros(small.size(), CV_8U);
  cv::rectangle(border, cv::Rect(0, 0, w, h), 255, band);
  cv::Mat near_core;
  cv::dilate(core, near_core, cv::getStructuringElement(cv::MORPH_ELLIPSE, {9, 9}));
  gc.setTo(cv::GC_BGD, border & ~near_core);
  gc.setTo(cv::GC_BGD, frame_parts);
  cv::Mat sure;
  cv::erode(core, sure, cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5}));
  gc.setTo(cv::GC_FGD, sure);
  cv::Mat bgd, fgd;
  cv::grabCut(small, gc, cv::Rect(), bgd, fgd, o.grabcut_iterations, cv::GC_INIT_WITH_MASK);
  cv::Mat fg = (gc == cv::GC_FGD) | (gc == cv::GC_PR_FGD);
  cv::morphologyEx(fg, fg, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_ELLIPSE, {3, 3}));
  fg = largestComponent(fg, sure);
  fillHoles(fg);
  return fg;
}

// Thin structures joined to the head (strands, background lines and bars of a similar colour)
// are cut off: an opening removes everything thinner than about 3% of the region's height, the
// largest remaining part is kept, and the original pixels within reach of it are restored so
// that the nose tip and lips keep their exact outline.
cv::Mat removeThinLeaks(const cv::Mat& mask) {
  const cv::Rect box = cv::boundingRect(mask);
  if (box.area() == 0) return mask;
  const int r = std::max(2, int(std::lround(0.015 * box.height)));
  cv::Mat opened;
  cv::morphologyEx(mask, opened, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * r + 1, 2 * r + 1}));
  opened = largestComponent(opened);
  if (cv::countNonZero(opened) == 0) return mask;
  cv::Mat reach;
  cv::dilate(opened, reach, cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * r + 3, 2 * r + 3}));
  cv::Mat out = largestComponent(mask & reach);
  fillHoles(out);
  return out;
}

// Dark features that the cut took out of the head along their own strong edges come back: a
// brow whose inner end reaches the profile's outline, over fair skin against a light
// background, where the skin/background edge is faint and the brow's edge is not (seen on
// ICT-FaceKit renders with painted brows: the outline ran round the brow). The bays of the
// outline (what a closing of 2.5% of the head's height adds) that are mostly dark rejoin the
// head; the nasion and the mouth's notch are bays of background colour and stay.
void restoreDarkBays(const cv::Mat& rgb, cv::Mat& mask, const cv::Rect& roi) {
  cv::Mat m = mask(roi);
  const cv::Rect box = cv::boundingRect(m);
  if (box.height < 40) return;
  // The closing at a quarter of the resolution: its kernel's cost grows with its area.
  constexpr int kShrink = 4;
  cv::Mat small, closed;
  cv::resize(m, small, cv::Size(), 1.0 / kShrink, 1.0 / kShrink, cv::INTER_AREA);
  small = small >= 128;
  const int r = std::max(2, int(std::lround(0.025 * box.height / kShrink)));
  cv::morphologyEx(small, closed, cv::MORPH_CLOSE,
                   cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * r + 1, 2 * r + 1}));
  cv::Mat up;
  cv::resize(closed & ~small, up, m.size(), 0, 0, cv::INTER_NEAREST);
  cv::dilate(up, up, cv::getStructuringElement(cv::MORPH_RECT, {kShrink + 1, kShrink + 1}));
  const cv::Mat bay = up & ~m;
  if (cv::countNonZero(bay) == 0) return;
  cv::Mat gray;
  cv::cvtColor(rgb(roi), gray, cv::COLOR_RGB2GRAY);
  std::vector<uint8_t> v;
  for (int y = 0; y < m.rows; y += 2)
    for (int x = 0; x < m.cols; x += 2)
      if (m.at<uint8_t>(y, x)) v.push_back(gray.at<uint8_t>(y, x));
  if (v.empty()) return;
  std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
  const cv::Mat dark = gray < 0.55 * double(v[v.size() / 2]);
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(bay, labels, stats, centroids, 8);
  cv::Mat restored = cv::Mat::zeros(m.size(), CV_8U);
  for (int k = 1; k < n; ++k) {
    const cv::Rect b(stats.at<int>(k, cv::CC_STAT_LEFT), stats.at<int>(k, cv::CC_STAT_TOP),
                     stats.at<int>(k, cv::CC_STAT_WIDTH), stats.at<int>(k, cv::CC_STAT_HEIGHT));
    const cv::Mat comp = labels(b) == k;
    const int area = stats.at<int>(k, cv::CC_STAT_AREA);
    if (cv::countNonZero(comp & dark(b)) >= 0.3 * area) restored(b).setTo(255, comp);
  }
  if (cv::countNonZero(restored) == 0) return;
  m |= restored;
  // The closing bridged the bay's mouth with an arc, a dent in the outline that the nasion
  // search could take; a vertical closing near the bay bridges it straight, as the forehead
  // runs there.
  const int len = 2 * kShrink * r + 1;
  cv::Mat vertical, near;
  cv::morphologyEx(m, vertical, cv::MORPH_CLOSE,
                   cv::getStructuringElement(cv::MORPH_RECT, {1, len}));
  cv::dilate(restored, near, cv::getStructuringElement(cv::MORPH_RECT, {len, len}));
  m |= vertical & near;
}

// Full-resolution refinement in a band around the upsampled coarse edge: each band pixel
// joins the side whose local mean colour (sure inside or sure outside, over a window of a few
// band widths) is nearer. A graph cut over the whole head box at full resolution costs several
// times the coarse segmentation; the coarse edge is already within a work pixel, so a local
// colour decision is enough to put it on the right full-resolution pixel.
cv::Mat refineFull(const cv::Mat& rgb, const cv::Mat& coarse_in, const ProfileOptions& o) {
  // Leaks are cut at the work resolution (an opening at full resolution costs more than the
  // rest of the refinement).
  const cv::Mat coarse = removeThinLeaks(coarse_in);
  cv::Mat up;
  cv::resize(coarse, up, rgb.size(), 0, 0, cv::INTER_LINEAR);
  up = up >= 128;
  if (!o.refine_edges) return up;
  const float scale = float(rgb.rows) / float(coarse.rows);
  const int r = std::max(o.refine_band_px, int(std::ceil(scale * 1.5f)));
  const cv::Mat k = cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * r + 1, 2 * r + 1});
  cv::Mat inner, outer;
  cv::erode(up, inner, k);
  cv::dilate(up, outer, k);
  const int pad = 3 * r;
  cv::Rect roi = cv::boundingRect(outer);
  roi.x = std::max(0, roi.x - pad);
  roi.y = std::max(0, roi.y - pad);
  roi.width = std::min(rgb.cols - roi.x, roi.width + 2 * pad);
  roi.height = std::min(rgb.rows - roi.y, roi.height + 2 * pad);
  cv::Mat f, in_w, out_w, in_sum, out_sum;
  rgb(roi).convertTo(f, CV_32FC3);
  cv::Mat in_m, out_m;
  inner(roi).convertTo(in_m, CV_32F, 1.0 / 255);
  cv::Mat(~outer(roi)).convertTo(out_m, CV_32F, 1.0 / 255);
  const cv::Size win(4 * r + 1, 4 * r + 1);
  cv::boxFilter(in_m, in_w, -1, win, {-1, -1}, false);
  cv::boxFilter(out_m, out_w, -1, win, {-1, -1}, false);
  cv::Mat f_in, f_out;
  cv::merge(std::vector<cv::Mat>{in_m, in_m, in_m}, f_in);
  cv::merge(std::vector<cv::Mat>{out_m, out_m, out_m}, f_out);
  cv::boxFilter(f.mul(f_in), in_sum, -1, win, {-1, -1}, false);
  cv::boxFilter(f.mul(f_out), out_sum, -1, win, {-1, -1}, false);
  cv::Mat sub = up(roi).clone();
  const cv::Mat band = outer(roi) & ~inner(roi);
  for (int y = 0; y < sub.rows; ++y) {
    const uint8_t* b = band.ptr<uint8_t>(y);
    uint8_t* m = sub.ptr<uint8_t>(y);
    const cv::Vec3f* c = f.ptr<cv::Vec3f>(y);
    const float* wi = in_w.ptr<float>(y);
    const float* wo = out_w.ptr<float>(y);
    const cv::Vec3f* si = in_sum.ptr<cv::Vec3f>(y);
    const cv::Vec3f* so = out_sum.ptr<cv::Vec3f>(y);
    for (int x = 0; x < sub.cols; ++x) {
      if (!b[x] || wi[x] < 1.0f || wo[x] < 1.0f) continue;
      const cv::Vec3f di = c[x] - si[x] / wi[x], dd = c[x] - so[x] / wo[x];
      m[x] = di.dot(di) <= dd.dot(dd) ? 255 : 0;
    }
  }
  cv::medianBlur(sub, sub, 3);  // isolated band pixels of the other side's colour
  cv::Mat out = cv::Mat::zeros(rgb.size(), CV_8U);
  sub.copyTo(out(roi));
  out = largestComponent(out, inner);
  restoreDarkBays(rgb, out, roi);
  fillHoles(out);
  return out;
}

// Mean colour contrast across the outline, 0..1.
float edgeConfidence(const cv::Mat& rgb, const std::vector<cv::Point>& contour) {
  if (contour.size() < 20) return 0.0f;
  double sum = 0;
  int n = 0;
  const int step = std::max<int>(1, int(contour.size()) / 400);
  for (size_t i = 0; i < contour.size(); i += size_t(step)) {
    const cv::Point a = contour[(i + contour.size() - 3) % contour.size()];
    const cv::Point b = contour[(i + 3) % contour.size()];
    Vec2f t(float(b.x - a.x), float(b.y - a.y));
    if (t.norm() < 1e-3f) continue;
    t.normalize();
    const Vec2f nrm(t.y(), -t.x());
    const Vec2f p(float(contour[i].x), float(contour[i].y));
    auto sample = [&](const Vec2f& q) -> std::optional<cv::Vec3f> {
      const int x = int(std::lround(q.x())), y = int(std::lround(q.y()));
      if (x < 0 || y < 0 || x >= rgb.cols || y >= rgb.rows) return std::nullopt;
      return cv::Vec3f(rgb.at<cv::Vec3b>(y, x));
    };
    auto s0 = sample(p + 3.0f * nrm), s1 = sample(p - 3.0f * nrm);
    if (!s0 || !s1) continue;
    sum += std::min(1.0, cv::norm(*s0 - *s1) / 60.0);
    ++n;
  }
  return n ? float(sum / n) : 0.0f;
}

// Per-row extents of the mask: #rows pairs (min x, max x), -1 where empty.
std::vector<std::pair<int, int>> rowExtents(const cv::Mat& mask) {
  std::vector<std::pair<int, int>> ext(size_t(mask.rows), {-1, -1});
  for (int y = 0; y < mask.rows; ++y) {
    const uint8_t* row = mask.ptr<uint8_t>(y);
    int lo = -1, hi = -1;
    for (int x = 0; x < mask.cols; ++x)
      if (row[x]) {
        if (lo < 0) lo = x;
        hi = x;
      }
    ext[size_t(y)] = {lo, hi};
  }
  return ext;
}

// How far a side's outline sticks out of its own large-scale smoothing (the nose does; the
// back of the head does not), over rows [y0, y1).
// `counts` (#rows, optional): rows whose protrusion may count (the others still smooth).
float protrusion(const std::vector<float>& x, int y0, int y1, float sigma,
                 const std::vector<uint8_t>& counts = {}) {
  float best = 0;
  const int r = int(3 * sigma);
  for (int y = y0; y < y1; ++y) {
    double sw = 0, sx = 0;
    for (int k = -r; k <= r; ++k) {
      const int yy = std::clamp(y + k, y0, y1 - 1);
      const double wgt = std::exp(-0.5 * k * k / (sigma * sigma));
      sw += wgt;
      sx += wgt * x[size_t(yy)];
    }
    if (counts.empty() || counts[size_t(y)]) best = std::max(best, float(x[size_t(y)] - sx / sw));
  }
  return best;
}

// How sharply a side's outline leads its neighbours over rows [y0, y1): per row the smaller of
// its lead over both rows `d` away (each, not their mean: a smooth skull leads by a fraction
// of a pixel, a nose by a few percent of the head height) and over the mean of the rows `2d`
// away. Rows leading by more than `max_lead` are leaks (a bar or a box corner joined to the
// head), not a nose, and do not count; nor do rows that `counts` (#rows, optional) excludes.
// The lead must hold over d/8 rows either side (the least lead among them counts): a nose tip
// is a rounded peak, a stray hair strand's row a spike.
float sharpLead(const std::vector<float>& x, int y0, int y1, int d, float max_lead,
                const std::vector<uint8_t>& counts = {}) {
  std::vector<float> lead(x.size(), -INFINITY);
  for (int y = y0 + 2 * d; y < y1 - 2 * d; ++y) {
    if (!counts.empty() && !counts[size_t(y)]) continue;
    const float v = x[size_t(y)];
    const float s1 = v - std::max(x[size_t(y - d)], x[size_t(y + d)]);
    const float s2 = v - 0.5f * (x[size_t(y - 2 * d)] + x[size_t(y + 2 * d)]);
    const float s = std::min(s1, s2);
    if (s <= max_lead) lead[size_t(y)] = s;
  }
  const int k = std::max(1, d / 8);
  float best = 0;
  for (int y = y0 + 2 * d + k; y < y1 - 2 * d - k; ++y) {
    float m = INFINITY;
    for (int j = y - k; j <= y + k; ++j) m = std::min(m, lead[size_t(j)]);
    best = std::max(best, m);
  }
  return best;
}

// Whether the head itself, not a leak joined to it, reaches the frame: the mask is opened with
// a disk of `radius` (cutting everything joined by a narrower neck), the largest part kept and
// grown back by the radius; it must then meet the top edge over more than `min_run` pixels or
// a side edge over more than `min_run` rows in [y0, y1). Returns the edge's name or nullptr.
const char* touchedEdge(const cv::Mat& full, int radius, int y0, int y1, int margin, int min_run) {
  // At most 240 rows: the opening's cost grows with the radius squared.
  cv::Mat mask = full;
  if (full.rows > 240) {
    const double f = 240.0 / full.rows;
    cv::resize(full, mask, cv::Size(), f, f, cv::INTER_AREA);
    mask = mask >= 64;  // a pixel touching the edge keeps its small pixel
    radius = std::max(1, int(std::lround(radius * f)));
    y0 = int(y0 * f);
    y1 = int(std::ceil(y1 * f));
    margin = int(margin * f);
    min_run = std::max(1, int(min_run * f));
  }
  cv::Mat body;
  cv::morphologyEx(mask, body, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * radius + 1, 2 * radius + 1}));
  body = largestComponent(body);
  cv::dilate(body, body,
             cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * radius + 5, 2 * radius + 5}));
  body &= mask;
  const int W = mask.cols;
  int top = 0;
  for (int y = 0; y <= margin && y < mask.rows; ++y)
    top = std::max(top, cv::countNonZero(body.row(y)));
  if (top > min_run) return "top";
  int left = 0, right = 0;
  for (int y = std::max(0, y0); y < std::min(mask.rows, y1); ++y) {
    const uint8_t* row = body.ptr<uint8_t>(y);
    bool l = false, r = false;
    for (int x = 0; x <= margin; ++x) l = l || row[x];
    for (int x = W - 1 - margin; x < W; ++x) r = r || row[x];
    left += l;
    right += r;
  }
  if (left > min_run || right > min_run) return "side";
  return nullptr;
}

struct Chain {
  std::vector<Vec2f> p;  // ordered outline points (canonical pixels, pixel centres)
};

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

template <typename Score>
int argBest(const std::vector<Vec2f>& c, int i0, int i1, Score score) {
  int best = -1;
  float bs = -INFINITY;
  for (int i = std::max(0, i0); i <= std::min(i1, int(c.size()) - 1); ++i) {
    const float s = score(c[size_t(i)]);
    if (s > bs) {
      bs = s;
      best = i;
    }
  }
  return best;
}

// Deepest point between i0 < i1 below the chord, measured towards -x (into the head); with
// `ahead`, the point furthest ahead of the chord (towards +x) instead.
int deepest(const std::vector<Vec2f>& c, int i0, int i1, bool ahead = false) {
  if (i0 < 0 || i1 <= i0 + 1) return -1;
  const Vec2f a = c[size_t(i0)], b = c[size_t(i1)];
  Vec2f nrm(-(b - a).y(), (b - a).x());
  if (nrm.norm() < 1e-6f) return -1;
  nrm.normalize();
  if ((nrm.x() > 0) != ahead) nrm = -nrm;
  return argBest(c, i0 + 1, i1 - 1, [&](const Vec2f& p) { return nrm.dot(p - a); });
}

int firstWithY(const std::vector<Vec2f>& c, int from, float y) {
  for (int i = std::max(0, from); i < int(c.size()); ++i)
    if (c[size_t(i)].y() >= y) return i;
  return int(c.size()) - 1;
}

// Front-most x per row of an outline chain: #rows from y0, -inf where the chain has no point.
std::vector<float> rowFront(const std::vector<Vec2f>& c, int y0, int rows) {
  std::vector<float> fx(size_t(std::max(rows, 0)), -INFINITY);
  for (const Vec2f& p : c) {
    const int y = int(std::floor(p.y())) - y0;
    if (y >= 0 && y < rows) fx[size_t(y)] = std::max(fx[size_t(y)], p.x());
  }
  // Rows skipped by a steep part of the chain take their upper neighbour's value.
  for (size_t y = 1; y < fx.size(); ++y)
    if (!std::isfinite(fx[y])) fx[y] = fx[y - 1];
  return fx;
}

// The nose tip (pronasale): the sharpest forward protrusion of the front outline between 30%
// and 85% of the head height. A bulging forehead or a prominent chin can stand further forward
// than the nose, so the plain x maximum is not used: the score is the outline's lead over the
// mean of its neighbours 5% of the head height above and below (the nose's small radius of
// curvature) and 10% (a spike next to a notch, e.g. at the eye, is not a nose), and the
// highest candidate scoring at least half the best wins (the chin, the
// other sharp protrusion, lies below). Within that candidate's neighbourhood the most
// anterior point is the tip, as in the anthropometric definition. -1 when none.
// `skin_like(p)` rejects protrusions that are not skin (hair over the forehead protrudes too).
template <typename SkinLike>
int findNoseTip(const std::vector<Vec2f>& front, float top_y, float hb, SkinLike skin_like) {
  const int y0 = int(std::floor(top_y));
  const int rows = int(hb) + 2;
  const std::vector<float> fx = rowFront(front, y0, rows);
  const int d = std::max(2, int(std::lround(0.05f * hb))), d2 = 2 * d;
  const int lo = std::max(d2, int(0.3f * hb)), hi = std::min(rows - 1 - d2, int(0.85f * hb));
  if (hi <= lo) return -1;
  std::vector<float> score(size_t(rows), -INFINITY);
  float best = -INFINITY;
  for (int y = lo; y <= hi; ++y) {
    if (!std::isfinite(fx[size_t(y)]) || !std::isfinite(fx[size_t(y - d2)])) continue;
    // Both scales must protrude: a notch-and-spike at the eye protrudes only at the small one.
    // At the small scale the tip must lead both neighbours, not just their mean: the corner
    // where a vertical chin meets a level jaw underside leads the mean by far but not the row
    // above it.
    const float s1 = fx[size_t(y)] - std::max(fx[size_t(y - d)], fx[size_t(y + d)]);
    const float s2 = fx[size_t(y)] - 0.5f * (fx[size_t(y - d2)] + fx[size_t(y + d2)]);
    if (!skin_like(Vec2f(fx[size_t(y)], float(y0 + y) + 0.5f))) continue;
    score[size_t(y)] = std::min(s1, s2);
    best = std::max(best, score[size_t(y)]);
  }
  if (!(best > 0)) return -1;
  int pick = -1;
  for (int y = lo; y <= hi && pick < 0; ++y)
    if (score[size_t(y)] >= 0.5f * best) {
      // Climb to this candidate's local score maximum.
      pick = y;
      while (pick + 1 <= hi && score[size_t(pick + 1)] >= score[size_t(pick)]) ++pick;
    }
  const float ya = float(y0 + pick) - 0.6f * float(d), yb = float(y0 + pick) + 0.6f * float(d);
  return argBest(front, 0, int(front.size()) - 1,
                 [&](const Vec2f& p) { return p.y() >= ya && p.y() <= yb ? p.x() : -INFINITY; });
}

}  // namespace

Status ProfileOptions::check() const {
  if (work_height < 64 || work_height > 2048)
    return makeError(ErrorCode::kInvalidArgument, "work_height must be 64..2048");
  if (grabcut_iterations < 1 || grabcut_iterations > 20)
    return makeError(ErrorCode::kInvalidArgument, "grabcut_iterations must be 1..20");
  if (refine_band_px < 1 || refine_band_px > 64)
    return makeError(ErrorCode::kInvalidArgument, "refine_band_px must be 1..64");
  if (!(min_head_fraction > 0 && min_head_fraction < 1))
    return makeError(ErrorCode::kInvalidArgument, "min_head_fraction must be in (0, 1)");
  if (!(min_confidence >= 0 && min_confidence <= 1))
    return makeError(ErrorCode::kInvalidArgument, "min_confidence must be 0..1");
  if (!(max_symmetry > 0 && max_symmetry <= 1))
    return makeError(ErrorCode::kInvalidArgument, "max_symmetry must be in (0, 1]");
  if (!(min_nose_protrusion >= 0 && min_nose_protrusion < 0.5f))
    return makeError(ErrorCode::kInvalidArgument, "min_nose_protrusion must be in [0, 0.5)");
  if (crop_margin_px < 0 || crop_margin_px > 64)
    return makeError(ErrorCode::kInvalidArgument, "crop_margin_px must be 0..64");
  return {};
}

Expected<Raster<uint8_t>> segmentHead(const Image& image, const ProfileOptions& o,
                                      const std::vector<Eigen::AlignedBox2f>& seeds) {
  PH_RETURN_IF_ERROR(o.check());
  const ScopedRngSeed rng_seed;
  if (image.empty() || image.width < 32 || image.height < 32 ||
      (image.channels != 1 && image.channels != 3 && image.channels != 4))
    return makeError(ErrorCode::kInvalidArgument,
                     "the image is empty or has an unsupported layout");
  const cv::Mat rgb = internal::toRgbMat(image);  // read-only view
  const float scale = std::min(1.0f, float(o.work_height) / float(rgb.rows));
  cv::Mat small;
  cv::resize(rgb, small,
             cv::Size(std::max(1, int(std::lround(rgb.cols * scale))),
                      std::max(1, int(std::lround(rgb.rows * scale)))),
             0, 0, cv::INTER_AREA);
  std::vector<cv::Rect> faces;
  for (const auto& b : seeds)
    faces.emplace_back(int(b.min().x() * scale), int(b.min().y() * scale),
                       std::max(1, int(b.sizes().x() * scale)),
                       std::max(1, int(b.sizes().y() * scale)));
  cv::Mat coarse = segmentCoarse(small, o, [&]() { return faces; });
  if (coarse.empty() || cv::countNonZero(coarse) == 0)
    return makeError(ErrorCode::kNoHead, "no head-like skin region in the photo");
  const cv::Mat mask = refineFull(rgb, coarse, o);
  Raster<uint8_t> out(rgb.cols, rgb.rows, 0);
  for (int y = 0; y < rgb.rows; ++y) {
    const uint8_t* row = mask.ptr<uint8_t>(y);
    for (int x = 0; x < rgb.cols; ++x) out.at(x, y) = row[x] ? 255 : 0;
  }
  return out;
}

Expected<ProfileResult> detectProfile(const Image& image, const ProfileOptions& o) {
  PH_RETURN_IF_ERROR(o.check());
  const ScopedRngSeed rng_seed;
  if (image.empty() || image.width < 32 || image.height < 32 ||
      (image.channels != 1 && image.channels != 3 && image.channels != 4))
    return makeError(ErrorCode::kInvalidArgument,
                     "the profile image is empty or has an unsupported layout");
  const cv::Mat rgb = internal::toRgbMat(image);  // read-only view
  const int W = rgb.cols, H = rgb.rows;
  const float scale = std::min(1.0f, float(o.work_height) / float(H));
  cv::Mat small;
  cv::resize(
      rgb, small,
      cv::Size(std::max(1, int(std::lround(W * scale))), std::max(1, int(std::lround(H * scale)))),
      0, 0, cv::INTER_AREA);

  // Cascade hits in both orientations seed the head when the skin alone is ambiguous (the
  // cascade's cost is skipped otherwise).
  if (o.use_cascade) {
    auto path = findAsset("models/haarcascades/haarcascade_profileface.xml");
    if (!path) return path.error();
  }
  auto find_faces = [&]() {
    std::vector<cv::Rect> faces;
    if (!o.use_cascade) return faces;
    cv::Mat gray;
    cv::cvtColor(small, gray, cv::COLOR_RGB2GRAY);
    cv::equalizeHist(gray, gray);
    faces = detectProfileFaces(gray, false);
    const std::vector<cv::Rect> mirrored = detectProfileFaces(gray, true);
    faces.insert(faces.end(), mirrored.begin(), mirrored.end());
    return faces;
  };
  cv::Mat coarse = segmentCoarse(small, o, find_faces);
  if (coarse.empty() || cv::countNonZero(coarse) == 0)
    return makeError(ErrorCode::kNoHead, "no head-like skin region in the profile photo");
  cv::Mat mask = refineFull(rgb, coarse, o);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  if (contours.empty())
    return makeError(ErrorCode::kNoHead, "no head silhouette in the profile photo");
  const auto& outline_px =
      *std::max_element(contours.begin(), contours.end(),
                        [](const auto& a, const auto& b) { return a.size() < b.size(); });
  const float seg_conf = edgeConfidence(rgb, outline_px);
  const cv::Rect bbox = cv::boundingRect(outline_px);
  // A head outline never fills its bounding box the way a background rectangle does.
  const double fill = cv::countNonZero(mask) / std::max(1.0, double(bbox.area()));
  if (bbox.height < o.min_head_fraction * H || seg_conf < o.min_confidence || fill > 0.9)
    return makeError(ErrorCode::kNoHead,
                     "no head silhouette in the profile photo (region too small or too faint)");

  // Head rows: from the top down by about one head length (the neck and shoulders follow).
  const auto ext = rowExtents(mask);
  const int top_y = bbox.y;
  int head_len = 0;
  for (int y = top_y; y < std::min(H, top_y + int(0.7f * bbox.height) + 1); ++y)
    if (ext[size_t(y)].first >= 0)
      head_len = std::max(head_len, ext[size_t(y)].second - ext[size_t(y)].first + 1);
  const float hb = 1.15f * float(head_len);  // head height guess: depth incl. nose x 1.15
  const int head_bottom = std::min(H, top_y + int(hb));

  // Cropped: the head (down to the mouth; shoulders may run off the sides) meets the top or a
  // side edge over a run of 5% of its height, leaks through narrow necks not counted.
  if (const char* edge =
          touchedEdge(mask, std::max(2, int(0.06f * hb)), top_y, top_y + int(0.75f * hb),
                      o.crop_margin_px, std::max(3, int(0.05f * hb))))
    return makeError(ErrorCode::kHeadCropped,
                     std::string("the head touches the ") + edge + " of the photo");

  // Facing: the nose sticks out of the side it is on.
  std::vector<float> left(size_t(H), 0), right(size_t(H), 0);
  int y0 = top_y, y1 = head_bottom;
  for (int y = y0; y < y1; ++y) {
    const auto [lo, hi] = ext[size_t(y)];
    left[size_t(y)] = lo >= 0 ? float(-lo) : left[size_t(std::max(y0, y - 1))];
    right[size_t(y)] = hi >= 0 ? float(hi) : right[size_t(std::max(y0, y - 1))];
  }
  const float sigma = std::max(2.0f, 0.08f * hb);
  // Only the nose band: background blobs joined to the crown must not outvote the nose.
  const int band0 = y0 + int(0.3f * hb), band1 = std::min(y1, y0 + int(0.95f * hb));
  // Only skin-coloured outline rows may vote: a background leak of another colour that GrabCut
  // joined to the back of the head must not outvote the nose. Chroma (Lab a, b) against the
  // face's median, so that shading does not matter.
  std::vector<uint8_t> skin_left(size_t(H), 1), skin_right(size_t(H), 1);
  {
    cv::Mat lab_band;
    // Lab of the band rows within the head's columns only (the conversion is most of this
    // step's cost); indices are offset by (bbox.x, band0).
    const int bx0 = bbox.x, bx1 = bbox.x + bbox.width - 1;
    internal::rgbToLab(rgb(cv::Rect(bx0, band0, bbox.width, std::max(1, band1 - band0))), lab_band);
    auto labAt = [&](int y, int x) {
      return lab_band.at<cv::Vec3b>(y - band0, std::clamp(x, bx0, bx1) - bx0);
    };
    std::vector<uint8_t> vl, va, vb;
    for (int y = band0; y < band1; y += 2)
      for (int x = bx0; x <= bx1; x += 2)
        if (mask.at<uint8_t>(y, x)) {
          const cv::Vec3b c = labAt(y, x);
          vl.push_back(c[0]);
          va.push_back(c[1]);
          vb.push_back(c[2]);
        }
    if (!va.empty()) {
      std::nth_element(vl.begin(), vl.begin() + vl.size() / 2, vl.end());
      std::nth_element(va.begin(), va.begin() + va.size() / 2, va.end());
      std::nth_element(vb.begin(), vb.begin() + vb.size() / 2, vb.end());
      const float rl = vl[vl.size() / 2], ra = va[va.size() / 2], rb = vb[vb.size() / 2];
      const int in = std::max(2, int(0.01f * hb));
      // Dark brown hair has nearly the chroma of skin: lightness tells them apart.
      auto skinAt = [&](int x, int y) {
        const cv::Vec3b c = labAt(y, x);
        return std::hypot(float(c[1]) - ra, float(c[2]) - rb) < 18.0f && c[0] >= 0.5f * rl;
      };
      // A skin-like background region that GrabCut joined to the face hides the nose in the
      // mask's extent, so a row whose outline is not skin-coloured is measured at its outermost
      // run of skin instead (within a quarter head height), and does not vote when none is seen.
      const int reach = std::max(4, int(0.25f * hb));
      auto skinEdge = [&](int from, int step, int y) {
        int run = 0;
        for (int k = 0, x = from; k < reach && x >= 0 && x < W; ++k, x += step) {
          run = mask.at<uint8_t>(y, x) && skinAt(x, y) ? run + 1 : 0;
          if (run == 3) return x - 2 * step;
        }
        return -1;
      };
      for (int y = band0; y < band1; ++y) {
        const auto [lo, hi] = ext[size_t(y)];
        if (lo < 0) continue;
        skin_left[size_t(y)] = skinAt(lo + in, y);
        skin_right[size_t(y)] = skinAt(hi - in, y);
        if (!skin_left[size_t(y)]) {
          const int x = skinEdge(lo, 1, y);
          if (x >= 0) left[size_t(y)] = float(-x), skin_left[size_t(y)] = 1;
        }
        if (!skin_right[size_t(y)]) {
          const int x = skinEdge(hi, -1, y);
          if (x >= 0) right[size_t(y)] = float(x), skin_right[size_t(y)] = 1;
        }
      }
    }
  }
  const float prot_left = protrusion(left, band0, std::max(band0 + 1, band1), sigma, skin_left);
  const float prot_right = protrusion(right, band0, std::max(band0 + 1, band1), sigma, skin_right);
  // The nose is the sharpest lead on either side.
  const int lead_d = std::max(2, int(std::lround(0.05f * hb)));
  const int lead0 = std::max(y0, band0 - 2 * lead_d), lead1 = std::min(y1, band1 + 2 * lead_d);
  const float lead_left = sharpLead(left, lead0, lead1, lead_d, 0.12f * hb, skin_left);
  const float lead_right = sharpLead(right, lead0, lead1, lead_d, 0.12f * hb, skin_right);
  // A lead decides when it is clearly the larger (a third more) and more than a pixel; at low
  // resolution or with a stub left by a cut leak the two are close, and the smoothed
  // protrusion of the side decides.
  const float lead_hi = std::max(lead_left, lead_right), lead_lo = std::min(lead_left, lead_right);
  const bool facing_left = lead_hi > std::max(1.0f, 0.005f * hb) && lead_hi >= 1.33f * lead_lo
                               ? lead_left >= lead_right
                               : prot_left >= prot_right;
  // The view check looks at the whole face side (a nose outside the band still counts).
  const float prot =
      std::max(prot_left, prot_right) > 0
          ? std::max({prot_left, prot_right, protrusion(left, y0 + int(0.3f * hb), y1, sigma),
                      protrusion(right, y0 + int(0.3f * hb), y1, sigma)})
          : 0.0f;

  // Symmetry about the centre column over the head rows: a front view is nearly symmetric.
  double inter = 0, uni = 0;
  {
    const cv::Moments m = cv::moments(mask(cv::Rect(0, y0, W, y1 - y0)), true);
    const float cx = m.m00 > 0 ? float(m.m10 / m.m00) : W * 0.5f;
    for (int y = y0; y < y1; ++y)
      for (int x = bbox.x; x < bbox.x + bbox.width; ++x) {
        const int xm = int(std::lround(2 * cx - x - 1));
        const bool a = mask.at<uint8_t>(y, x) != 0;
        const bool b = xm >= 0 && xm < W && mask.at<uint8_t>(y, xm) != 0;
        inter += a && b;
        uni += a || b;
      }
  }
  const float symmetry = uni > 0 ? float(inter / uni) : 1.0f;
  if (symmetry > o.max_symmetry || prot < o.min_nose_protrusion * hb)
    return makeError(ErrorCode::kWrongView,
                     "the photo does not look like a profile (yaw far from 90 degrees); symmetry " +
                         std::to_string(symmetry) + ", nose protrusion " +
                         std::to_string(prot / hb));

  // Canonical copy: face to +x.
  cv::Mat cmask, crgb;  // fresh buffers: flipping into a shared header would flip `mask` too
  if (facing_left) {
    cv::flip(mask, cmask, 1);
    cv::flip(rgb, crgb, 1);
  } else {
    cmask = mask;
    crgb = rgb;
  }
  std::vector<std::vector<cv::Point>> cc;
  cv::findContours(cmask.clone(), cc, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  const auto& contour = *std::max_element(
      cc.begin(), cc.end(), [](const auto& a, const auto& b) { return a.size() < b.size(); });
  const int n = int(contour.size());
  // Top: the middle of the highest run.
  int top_i = 0;
  for (int i = 0; i < n; ++i)
    if (contour[size_t(i)].y < contour[size_t(top_i)].y) top_i = i;
  {
    // The middle of the flat run at the top (a flat crown has no single highest pixel).
    const int ymin = contour[size_t(top_i)].y;
    const int tol = std::max(1, int(0.004f * hb));
    std::vector<int> run;
    for (int i = 0; i < n; ++i)
      if (contour[size_t(i)].y <= ymin + tol) run.push_back(i);
    std::sort(run.begin(), run.end(),
              [&](int a, int b) { return contour[size_t(a)].x < contour[size_t(b)].x; });
    top_i = run[run.size() / 2];
  }
  // Walk both ways from the top; the front chain is the one that moves to +x.
  auto walk = [&](int dir) {
    std::vector<Vec2f> c;
    int maxy = -1;
    for (int k = 0; k < n; ++k) {
      const cv::Point& q = contour[size_t(((top_i + dir * k) % n + n) % n)];
      c.push_back(center(q));
      maxy = std::max(maxy, q.y);
      if (q.y >= H - 1 || (k > 10 && q.y < maxy - 0.25f * hb))
        break;  // the bottom, or back up the other side
    }
    return c;
  };
  std::vector<Vec2f> a = walk(1), b = walk(-1);
  auto meanX = [](const std::vector<Vec2f>& c) {
    double s = 0;
    for (size_t i = 0; i < std::min<size_t>(c.size(), 200); ++i) s += c[i].x();
    return s / double(std::min<size_t>(c.size(), 200));
  };
  // Smoothing in head heights, not pixels, so that a larger photo is not read at a finer scale
  // (1.5 px was 0.0045 hb at 600 rows). Bench medians (600 / 800 rows) by the fraction: 0.0045
  // 1.57 / 1.59, 0.005 1.50 / 1.52, 0.006 1.50 / 1.73, 0.01 1.73 / 1.74; noisy, so 0.005 is
  // partly the bench's luck.
  const float outline_sigma = std::max(1.5f, 0.005f * hb);
  std::vector<Vec2f> front = smooth(meanX(a) > meanX(b) ? a : b, outline_sigma);
  std::vector<Vec2f> back = smooth(meanX(a) > meanX(b) ? b : a, outline_sigma);
  const float top_yc = front.front().y();

  const float conf = seg_conf;
  Landmarks2D lm;
  auto put = [&](const std::string& id, const Vec2f& p, float c) {
    lm.push_back({id, p, std::clamp(c, 0.0f, 1.0f)});
  };
  // Nose tip, then up (nasion, glabella) and down (lips, chin).
  // Hair is far darker than the face's skin: the nose tip must not be (strands at the forehead
  // can protrude as sharply as a small nose).
  cv::Mat cgray;
  cv::cvtColor(crgb, cgray, cv::COLOR_RGB2GRAY);
  float face_luma = 0;
  {
    std::vector<uint8_t> v;
    for (int y = top_y + int(0.4f * hb); y < std::min(H, top_y + int(0.8f * hb)); y += 2)
      for (int x = 0; x < W; x += 2)
        if (cmask.at<uint8_t>(y, x)) v.push_back(cgray.at<uint8_t>(y, x));
    if (!v.empty()) {
      std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
      face_luma = v[v.size() / 2];
    }
  }
  auto skinLike = [&](const Vec2f& p) {
    // The pixels just inside the outline: a strand's stub is dark right at the edge.
    const int x = std::clamp(int(p.x()), 0, W - 1), y = std::clamp(int(p.y()), 0, H - 1);
    const cv::Rect r = cv::Rect(x - 2, y - 1, 2, 3) & cv::Rect(0, 0, W, H);
    return r.area() > 0 && cv::mean(cgray(r), cmask(r))[0] >= 0.5 * face_luma;
  };
  const int tip = findNoseTip(front, top_yc, hb, skinLike);
  // Top of the skull: the highest outline point with skin below it, so that strands standing
  // above a bald or thin-haired crown do not count; under a full head of hair (no skin near the
  // top) the hair's top stands in for it.
  Vec2f skull_top = front.front();
  {
    std::vector<Vec2f> run;
    float best_y = INFINITY;
    auto skinBelow = [&](const Vec2f& p) {
      const int x = std::clamp(int(p.x()), 0, W - 1), y = std::clamp(int(p.y()), 0, H - 1);
      const cv::Rect r = cv::Rect(x - 1, y + 1, 3, 2) & cv::Rect(0, 0, W, H);
      return r.area() > 0 && cv::mean(cgray(r), cmask(r))[0] >= 0.5 * face_luma;
    };
    for (const std::vector<Vec2f>* c : {&front, &back})
      for (const Vec2f& p : *c)
        if (p.y() < top_yc + 0.25f * hb && p.y() < best_y + 1.0f && skinBelow(p)) {
          if (p.y() < best_y - 1.0f) run.clear();
          best_y = std::min(best_y, p.y());
          run.push_back(p);
        }
    if (!run.empty()) {
      std::sort(run.begin(), run.end(),
                [](const Vec2f& a, const Vec2f& b) { return a.x() < b.x(); });
      skull_top = run[run.size() / 2];
    }
  }
  if (tip < 0) return makeError(ErrorCode::kWrongView, "no nose on the profile outline");
  const Vec2f tipp = front[size_t(tip)];
  // Head height from the top-to-tip distance (the tip sits at 59% (ICT-FaceKit) to 64%
  // (template) of it): a steadier scale for the priors below than the width-based guess.
  const float hh = std::max(8.0f, (tipp.y() - skull_top.y()) / 0.62f);
  auto inRows = [&](float ya, float yb) {
    return [=](const Vec2f& p) { return p.y() >= ya && p.y() <= yb; };
  };
  auto argBestIf = [&](int i0, int i1, auto pred, auto score) {
    return argBest(front, i0, i1, [&](const Vec2f& p) { return pred(p) ? score(p) : -INFINITY; });
  };
  // Nasion as anthropometry (and the template) defines it: the most posterior point between
  // the nose and the brows, searched where it lies on the template and ICT heads (8% to 24% of
  // the head height above the tip, below the brow line).
  int nasion = argBestIf(0, tip - 1, inRows(tipp.y() - 0.24f * hh, tipp.y() - 0.07f * hh),
                         [](const Vec2f& p) { return -p.x(); });

  // Local maxima of x below the tip: lip midpoints and chin, assigned by their expected heights.
  const int i_low = firstWithY(front, tip, tipp.y() + 0.5f * hb);
  struct Cand {
    int i;
    float prominence;
  };
  const int win = std::max(2, int(0.015f * hb));
  const auto findCandidates = [&](float min_prominence) {
    std::vector<Cand> cands;
    for (int i = tip + win; i < i_low - win; ++i) {
      const float x = front[size_t(i)].x();
      bool is_max = true;
      float lo_l = x, lo_r = x;
      for (int k = 1; k <= win && is_max; ++k)
        is_max = front[size_t(i - k)].x() <= x && front[size_t(i + k)].x() <= x;
      if (!is_max) continue;
      for (int k = i - 1; k > tip; --k) {
        lo_l = std::min(lo_l, front[size_t(k)].x());
        if (front[size_t(k)].x() > x) break;
      }
      for (int k = i + 1; k < i_low; ++k) {
        lo_r = std::min(lo_r, front[size_t(k)].x());
        if (front[size_t(k)].x() > x) break;
      }
      const float prom = x - std::max(lo_l, lo_r);
      if (prom < min_prominence * hb) continue;
      // Maxima closer than the window, or two ends of one flat crest (the outline between
      // them dips less than 0.2% of the head height), are one candidate.
      if (!cands.empty()) {
        float dip = x;
        for (int k = cands.back().i + 1; k < i; ++k) dip = std::min(dip, front[size_t(k)].x());
        const float crest = std::min(x, front[size_t(cands.back().i)].x());
        if (i - cands.back().i < win || crest - dip < 0.002f * hb) {
          if (x > front[size_t(cands.back().i)].x()) cands.back() = {i, prom};
          continue;
        }
      }
      cands.push_back({i, prom});
    }
    return cands;
  };
  // Expected offsets below the nose tip, fractions of the head height, from adult soft-tissue
  // norms (means of men and women): subnasale-labrale superius 1.45 cm, subnasale-stomion
  // 2.5 cm, lower vermilion 1.4 cm (the lower lip's most anterior point about halfway down
  // it), subnasale-menton 7.3 cm with the pogonion about 1.3 cm above the menton; the nose tip
  // about 0.5 cm above the subnasale (an estimate); head height vertex-gnathion about 22.5 cm
  // (Farkas 1994). Only used to tell the lips and chin apart, with a 3% tolerance.
  const float prior[3] = {0.087f, 0.164f, 0.29f};
  int ul = -1, ll = -1, pog = -1;
  const auto assign = [&](const std::vector<Cand>& cands) {
    float best_cost = INFINITY;
    const int nc = int(cands.size());
    auto cost1 = [&](int c, int k) {
      const float dy = (front[size_t(cands[size_t(c)].i)].y() - tipp.y()) / hb - prior[k];
      return dy * dy / (0.03f * 0.03f) - 2.0f * cands[size_t(c)].prominence / (0.01f * hb);
    };
    // Each point within three tolerances of its expected height.
    const auto within3 = [&](int c, int k) {
      return std::abs((front[size_t(cands[size_t(c)].i)].y() - tipp.y()) / hb - prior[k]) <=
             3 * 0.03f;
    };
    for (int p = 0; p < nc; ++p)
      for (int q = p + 1; q < nc; ++q)
        for (int r = q + 1; r < nc; ++r) {
          const float c = cost1(p, 0) + cost1(q, 1) + cost1(r, 2);
          if (within3(p, 0) && within3(q, 1) && within3(r, 2) && c < best_cost) {
            best_cost = c;
            ul = cands[size_t(p)].i;
            ll = cands[size_t(q)].i;
            pog = cands[size_t(r)].i;
          }
        }
    // A receding chin has no local maximum of its own: then the two lips alone, and the chin
    // from the search below.
    if (ul < 0)
      for (int p = 0; p < nc; ++p)
        for (int q = p + 1; q < nc; ++q) {
          const float c = cost1(p, 0) + cost1(q, 1);
          if (within3(p, 0) && within3(q, 1) && c < best_cost) {
            best_cost = c;
            ul = cands[size_t(p)].i;
            ll = cands[size_t(q)].i;
          }
        }
  };
  assign(findCandidates(0.003f));
  // A flat upper lip that slopes back from the nose barely bulges (a pixel at 800 rows): look
  // again with a lower prominence threshold, which the height priors still keep from noise.
  if (ul < 0) assign(findCandidates(0.0005f));
  const bool lips_found = ul >= 0;
  const bool chin_found = pog >= 0;
  auto atPrior = [&](float f) { return firstWithY(front, tip, tipp.y() + f * hb); };
  if (!lips_found) {
    ul = atPrior(prior[0]);
    ll = atPrior(prior[1]);
  }
  if (!chin_found) pog = std::max(ll + 1, atPrior(prior[2]));
  const int subnasale = deepest(front, tip, ul);
  const int stomion = deepest(front, ul, ll);

  // Head pitch. In a level head (Frankfort plane horizontal) the soft-tissue facial line from
  // the nasion to the pogonion is close to vertical: Holdaway's soft-tissue facial angle (FH to
  // N'-Pog') has a norm of about 90-92 degrees with a spread of several degrees between people.
  // So only the part of that line's tilt beyond 7 degrees is taken as the photo's pitch: a
  // person's own chin position does not turn the frame, a head tipped up or down does.
  // `ant` points forward in the head's frame, `down` along its vertical.
  Vec2f ant(1, 0), down(0, 1);
  if (nasion >= 0 && pog > nasion) {
    const Vec2f np = front[size_t(pog)] - front[size_t(nasion)];
    const float tilt = std::atan2(np.x(), np.y());  // > 0: chin forward of the nasion
    const float dead = 7.0f * kPi / 180.0f;
    const float pitch = std::copysign(std::max(0.0f, std::abs(tilt) - dead), tilt);
    ant = Vec2f(std::cos(pitch), -std::sin(pitch));
    down = Vec2f(std::sin(pitch), std::cos(pitch));
  }
  auto antOf = [&](int i) { return ant.dot(front[size_t(i)]); };
  auto downOf = [&](int i) { return down.dot(front[size_t(i)]); };

  // Glabella: the most prominent (anterior, pitch-corrected) point between the brows above the
  // nasion. The range ends 13% of the head height above the nasion: the brow ridge lies about
  // 1.5-3 cm above the nasion, and a forehead that keeps advancing higher up is not glabella.
  int glabella = -1;
  if (nasion >= 0) {
    const float dn = downOf(nasion);
    float best = -INFINITY;
    for (int i = nasion - 1; i >= 0 && downOf(i) >= dn - 0.13f * hh; --i)
      if (downOf(i) <= dn - 0.015f * hh && antOf(i) > best) {
        best = antOf(i);
        glabella = i;
      }
  }

  // Pogonion: the most anterior point of the chin below the labiomental fold (the deepest
  // point between the lower lip and the chin), in the pitch-corrected frame; it ends where the
  // outline turns back under the chin.
  {
    const int fold = deepest(front, ll, pog);
    const int i0 = fold >= 0 ? fold : ll + 1;
    const int i_end = firstWithY(front, i0, front[size_t(i0)].y() + 0.15f * hb);
    int best = pog;
    for (int i = i0; i <= i_end; ++i) {
      if (antOf(i) < antOf(best) - 0.1f * hb) break;  // under the chin, towards the neck
      if (antOf(i) > antOf(best)) best = i;
    }
    if (best > ll) pog = best;
  }
  // Menton: the extreme point along the direction 25 degrees forward of the head's down.
  const float c25 = std::cos(25.0f * kPi / 180.0f), s25 = std::sin(25.0f * kPi / 180.0f);
  const Vec2f men_dir = c25 * down + s25 * ant;
  const Vec2f pogp = front[size_t(pog)];
  const int i_men_hi = firstWithY(front, pog, pogp.y() + 0.15f * hb);
  int menton = -1;
  {
    float bs = -INFINITY;
    for (int i = pog; i <= i_men_hi; ++i) {
      const Vec2f& p = front[size_t(i)];
      if (ant.dot(p) < ant.dot(pogp) - 0.15f * hb) break;  // reached the neck
      const float s = men_dir.dot(p);
      if (s > bs) {
        bs = s;
        menton = i;
      }
    }
  }
  const Vec2f menp = front[size_t(menton)];
  const float head_h = std::max(1.0f, (menp - skull_top).norm());  // as synth measures it
  const float hv = std::max(8.0f, menp.y() - skull_top.y());       // vertical head height

  put(fdpId(11, 4), skull_top, conf);
  put(fdpId(9, 3), tipp, conf);
  if (nasion >= 0) put(profileId("nasion"), front[size_t(nasion)], conf * 0.9f);
  if (glabella >= 0) put(profileId("glabella"), front[size_t(glabella)], conf * 0.8f);
  if (subnasale >= 0)
    put(profileId("subnasale"), front[size_t(subnasale)], conf * (lips_found ? 0.9f : 0.4f));
  put(fdpId(8, 1), front[size_t(ul)], conf * (lips_found ? 0.9f : 0.3f));
  if (stomion >= 0)
    put(profileId("stomion"), front[size_t(stomion)], conf * (lips_found ? 0.8f : 0.3f));
  put(fdpId(8, 2), front[size_t(ll)], conf * (lips_found ? 0.9f : 0.3f));
  put(fdpId(2, 10), pogp, conf * (chin_found ? 0.9f : lips_found ? kRecedingChinConfidence : 0.3f));
  put(fdpId(2, 1), menp, conf * 0.8f);

  // Back of the head: the rearmost outline point above the nose tip.
  int back_i =
      argBest(back, 0, firstWithY(back, 0, tipp.y()), [](const Vec2f& p) { return -p.x(); });
  Vec2f backp = back_i >= 0 ? back[size_t(back_i)] : Vec2f(float(bbox.x), tipp.y());
  if (back_i >= 0) put(fdpId(11, 6), backp, conf);
  // Neck 20% of the head height (vertical, as synth/ defines it) below the menton.
  const float yn = menp.y() + 0.2f * hv;
  const int nf = firstWithY(front, menton, yn), nb = firstWithY(back, 0, yn);
  if (nf >= 0 && std::abs(front[size_t(nf)].y() - yn) < 2.0f)
    put(profileId("neck_front"), front[size_t(nf)], conf * 0.8f);
  if (nb >= 0 && std::abs(back[size_t(nb)].y() - yn) < 2.0f)
    put(profileId("neck_back"), back[size_t(nb)], conf * 0.8f);

  // Hairline: going up from the glabella, where the colour just inside the outline stops
  // looking like the face's skin.
  cv::Mat lab;
  internal::rgbToLab(crgb, lab);
  auto labAt = [&](const Vec2f& p) {
    const int x = std::clamp(int(p.x()), 0, W - 1), y = std::clamp(int(p.y()), 0, H - 1);
    return cv::Vec3f(lab.at<cv::Vec3b>(y, x));
  };
  const float inset = 0.03f * head_h;
  cv::Vec3f skin_ref(0, 0, 0);
  {
    int cnt = 0;
    const int g0 = glabella >= 0 ? glabella : tip;
    for (int i = g0; i <= tip; ++i) {
      skin_ref += labAt(front[size_t(i)] - Vec2f(inset, 0));
      ++cnt;
    }
    skin_ref *= 1.0f / float(std::max(cnt, 1));
  }
  int hairline = -1;
  if (glabella >= 0) {
    int run = 0;
    const int need = std::max(3, int(0.03f * head_h));
    const auto notSkin = [&](int i) {
      const Vec2f q = front[size_t(i)] + Vec2f(-inset, inset * 0.5f);
      return float(cv::norm(labAt(q) - skin_ref)) > 25.0f;
    };
    for (int i = glabella; i >= 0; --i) {
      run = notSkin(i) ? run + 1 : 0;
      if (run < need) continue;
      // Hair goes on up to the crown; a brow (its inner end reaches the outline in many
      // profiles) is a band with skin above it: most of the next 8% of the head height is skin.
      int seen = 0, hair = 0;
      for (int k = i - 1; k >= 0 && front[size_t(k)].y() > front[size_t(i)].y() - 0.08f * head_h;
           --k) {
        ++seen;
        hair += notSkin(k);
      }
      if (seen > 0 && hair < 0.6f * float(seen)) {
        run = 0;
        continue;
      }
      hairline = std::min(int(front.size()) - 1, i + need - 1);
      break;
    }
    if (hairline >= 0 && front[size_t(hairline)].y() > front[size_t(glabella)].y() - 0.05f * head_h)
      hairline = -1;
  }
  if (hairline >= 0) put(fdpId(11, 1), front[size_t(hairline)], conf * 0.5f);
  if (glabella >= 0) {
    const float yf = hairline >= 0
                         ? 0.5f * (front[size_t(hairline)].y() + front[size_t(glabella)].y())
                         : front[size_t(glabella)].y() - 0.12f * head_h;
    int fi = glabella;
    while (fi > 0 && front[size_t(fi)].y() > yf) --fi;
    put(profileId("forehead"), front[size_t(fi)], conf * 0.7f);
  }

  // Visible-side points from appearance with anthropometric priors. Seen from the person's
  // left the face points to the image's left.
  const bool left_side = facing_left;
  cv::Mat gray;
  cv::cvtColor(crgb, gray, cv::COLOR_RGB2GRAY);
  // Mouth corner: the dark lip line running back from the stomion.
  if (stomion >= 0) {
    const Vec2f s = front[size_t(stomion)];
    const int k = std::max(2, int(0.02f * head_h));
    auto g = [&](int x, int y) {
      return float(gray.at<uint8_t>(std::clamp(y, 0, H - 1), std::clamp(x, 0, W - 1)));
    };
    float ref = 0;
    int last = -1, gap = 0;
    float yline = s.y();
    for (int dx = int(0.02f * head_h); dx < int(0.2f * head_h); ++dx) {
      const int x = int(s.x()) - dx;
      float best = -INFINITY, by = yline;
      for (int dy = -k; dy <= k; ++dy) {
        const int y = int(yline) + dy;
        const float dark = 0.5f * (g(x, y - k) + g(x, y + k)) - g(x, y);
        if (dark > best) {
          best = dark;
          by = float(y);
        }
      }
      if (ref == 0) ref = std::max(best, 4.0f);
      if (best > 0.35f * ref &&
          cmask.at<uint8_t>(std::clamp(int(by), 0, H - 1), std::clamp(x, 0, W - 1))) {
        last = x;
        yline = 0.8f * yline + 0.2f * by;
        gap = 0;
      } else if (++gap > 3) {
        break;
      }
    }
    // Prior: the commissure lies about 1.2 cm (0.055 of the head height) behind the stomion, a
    // geometric estimate, not a measured norm: the lips follow the dental arch, whose depth from
    // the incisors back to the canines (where the corners of a 5.2-5.6 cm wide mouth sit) is
    // about 1 cm, plus the lips' lead over the incisors. A traced lip line that ends far from
    // it followed shading, not the lips.
    const float prior_x = s.x() - 0.055f * hv * ant.x();
    const bool seen =
        last >= 0 && s.x() - last > 0.04f * head_h && std::abs(last - prior_x) < 0.035f * hv;
    const Vec2f corner =
        seen ? Vec2f(last + 0.5f, yline + 0.5f) : Vec2f(prior_x, s.y() + 0.005f * head_h);
    // A traced corner is as sure as the eye corner (0.6: it reaches the fit, not the profile
    // alignment): on 30 ICT renders 18 were traced, 16 of them within 0.6% of the head height.
    put(left_side ? fdpId(8, 3) : fdpId(8, 4), corner, conf * (seen ? 0.6f : 0.2f));
  }
  // Outer eye corner, the lids' lateral points and the brow's rear end, where the eye white and
  // the brow hair are seen: depth of the face's side, which the midline lacks. With exact points
  // the fitting bench's error falls from 1.45 to 1.23 mm (--profile-extra 45,26); end to end on
  // 20 ICT heads these detected ones gave 1.425 -> 1.387 mm within 60 mm of the nose tip, 1.476
  // either way within 100 mm. The lids (ibug 44 / 46: 0.30-0.36% of the head height from the
  // truth on ICT renders, against 0.6% for the canthus) then took 30 heads from 1.235 / 1.240 to
  // 1.226 / 1.232 mm; exact ones at full weight would give more (fitting bench --photos
  // --profile-extra 44,46: 1.219 -> 1.062 mm), but as alignment points (confidence >= 0.7) they
  // cost 1.151 -> 1.182 on 20 heads, and full weight outside the alignment 1.162.
  if (nasion >= 0) {
    const Vec2f n0 = front[size_t(nasion)];
    const float face_h = down.dot(menp - n0);
    const internal::ProfileEyeBrow eb =
        internal::findProfileEyeAndBrow(crgb, cmask, n0, ant, down, face_h);
    if (eb.canthus) put(left_side ? ibugId(45) : ibugId(36), *eb.canthus, conf * 0.6f);
    if (eb.upper_lid) put(left_side ? ibugId(44) : ibugId(37), *eb.upper_lid, conf * 0.6f);
    if (eb.lower_lid) put(left_side ? ibugId(46) : ibugId(41), *eb.lower_lid, conf * 0.6f);
    if (eb.brow_tail) put(left_side ? ibugId(26) : ibugId(17), *eb.brow_tail, conf * 0.6f);
  }
  // Ear and jaw angle from adult anthropometric norms (Farkas, Anthropometry of the Head and
  // Face, 1994; means of men and women) in units of the face height nasion-menton F (about
  // 12 cm), measured on this outline: the whole head height would carry the hair and the
  // cranium's own proportions (0.46 to 0.52 of it is face on the template and ICT heads).
  // Placed in the pitch-corrected frame from the nasion:
  // - ear length superaurale-subaurale about 6.1 cm (0.51 F), ear width 0.56 of its length,
  //   the ear's long axis leaning back about 17 degrees from the vertical;
  // - the tragion about 3.2 cm (0.27 F) below the nasion: just under the porion, which lies on
  //   the Frankfort plane with the orbitale, 2.5-3 cm below the nasion;
  // - upper face depth tragion-nasion about 11.7 cm with half the bitragion width about 7 cm:
  //   the tragion lies about 9 cm (0.75 F) behind the nasion in a profile;
  // - the ear's centre at the tragion's height (the ear spans about the nasion-to-subnasale
  //   height, the classical brow-to-nose-base canon) and about 1.1 cm (0.09 F) behind it: half
  //   the 3.4 cm ear width less the tragion's 0.6 cm or so behind the ear's front attachment
  //   (an estimate);
  // - the gonion about one ramus height (5.5 cm, 0.46 F) below the tragion and 0.7 cm (0.06 F)
  //   forward of it.
  // The ear box then moves to the strongest edge texture nearby. No silhouette signature is
  // used for the jaw angle.
  {
    const float face_h =
        nasion >= 0 ? std::max(4.0f, down.dot(menp - front[size_t(nasion)])) : 0.52f * hv;
    const Vec2f n0 =
        nasion >= 0 ? front[size_t(nasion)] : tipp - 0.2f * face_h * ant - 0.4f * face_h * down;
    const Vec2f tragion = n0 - 0.75f * face_h * ant + 0.27f * face_h * down;
    float eh = std::max(4.0f, 0.51f * face_h), ew = 0.56f * eh;
    const Vec2f c0 = tragion - 0.09f * face_h * ant;
    const float cx0 = c0.x(), cy0 = c0.y();
    // Gradients only around the search area (full-image Sobel costs more than the rest here).
    const float reach0 = 0.08f * head_h;
    const cv::Rect area = cv::Rect(int(cx0 - ew / 2 - reach0) - 2, int(cy0 - eh / 2 - reach0) - 2,
                                   int(ew + 2 * reach0) + 5, int(eh + 2 * reach0) + 5) &
                          cv::Rect(0, 0, W, H);
    cv::Mat mag = cv::Mat::zeros(H, W, CV_32F);
    if (area.area() > 0) {
      cv::Mat gx, gy, m;
      cv::Sobel(gray(area), gx, CV_32F, 1, 0);
      cv::Sobel(gray(area), gy, CV_32F, 0, 1);
      cv::magnitude(gx, gy, m);
      cv::Mat inside;
      cv::erode(cmask(area), inside, cv::getStructuringElement(cv::MORPH_ELLIPSE, {7, 7}));
      m.setTo(0, inside == 0);
      m.copyTo(mag(area));
    }
    cv::Mat integ;
    cv::integral(mag, integ, CV_64F);
    auto boxSum = [&](float cx, float cy, float bw, float bh) {
      const int x0 = std::clamp(int(cx - bw / 2), 0, W), x1 = std::clamp(int(cx + bw / 2), 0, W);
      const int yy0 = std::clamp(int(cy - bh / 2), 0, H), yy1 = std::clamp(int(cy + bh / 2), 0, H);
      return integ.at<double>(yy1, x1) - integ.at<double>(yy0, x1) - integ.at<double>(yy1, x0) +
             integ.at<double>(yy0, x0);
    };
    // Position and size (ears vary by about +-10% around the norm): edge energy over the square
    // root of the box area, so that neither the largest box nor the concha alone wins.
    float bx = cx0, by = cy0, bscale = 1.0f;
    const double base = boxSum(cx0, cy0, ew, eh) / std::sqrt(double(ew * eh));
    double best = -1;
    const float reach = 0.08f * head_h;
    const float stp = std::max(1.0f, reach / 10.0f);
    for (const float sc : {0.8f, 0.9f, 1.0f, 1.1f})
      for (float dy = -reach; dy <= reach; dy += stp)
        for (float dx = -reach; dx <= reach; dx += stp) {
          // Gentle prior: prefer boxes near the expected place.
          const double v = boxSum(cx0 + dx, cy0 + dy, sc * ew, sc * eh) /
                           std::sqrt(double(sc * ew * sc * eh)) *
                           (1.0 - 0.3 * (dx * dx + dy * dy) / (reach * reach));
          if (v > best) {
            best = v;
            bx = cx0 + dx;
            by = cy0 + dy;
            bscale = sc;
          }
        }
    eh *= bscale;
    ew *= bscale;
    const float ear_conf = conf * (best > 1.3 * base ? 0.35f : 0.2f);
    // The ear's axes: `along` down its length (leaning back at the top), `across` forward.
    const float inc = 17.0f * kPi / 180.0f;
    const Vec2f along = std::cos(inc) * down + std::sin(inc) * ant;
    const Vec2f across = std::cos(inc) * ant - std::sin(inc) * down;
    const Vec2f ec(bx, by);
    put(profileId("ear_center"), ec, ear_conf);
    // Superaurale, subaurale and postaurale are the highest, lowest and rearmost points of the
    // ear: the extremes of an ellipse of the ear's length and width leaning by `inc`.
    const float ea = 0.5f * eh, eb = 0.5f * ew, si = std::sin(inc), co = std::cos(inc);
    const float v_ext = std::sqrt(ea * ea * co * co + eb * eb * si * si);
    const float h_ext = std::sqrt(ea * ea * si * si + eb * eb * co * co);
    const float shear = (ea * ea - eb * eb) * si * co;
    const Vec2f top_off = -v_ext * down - (shear / v_ext) * ant;
    put(left_side ? fdpId(10, 1) : fdpId(10, 2), ec + top_off, ear_conf);
    put(left_side ? fdpId(10, 3) : fdpId(10, 4), ec - h_ext * ant - (shear / h_ext) * down,
        ear_conf);
    put(left_side ? fdpId(10, 5) : fdpId(10, 6), ec - top_off, ear_conf);
    // Otobasion superius (the upper attachment to the face) a third of the length up the
    // front edge.
    put(left_side ? fdpId(10, 9) : fdpId(10, 10),
        ec + 0.5f * ew * across - (1.0f / 6.0f) * eh * along, ear_conf);
    put(left_side ? fdpId(2, 13) : fdpId(2, 14),
        tragion + 0.06f * face_h * ant + 0.46f * face_h * down, conf * 0.15f);
  }

  ProfileResult result;
  result.facing_left = facing_left;
  result.segmentation_confidence = seg_conf;
  result.head_height_px = head_h;
  auto toPhoto = [&](Vec2f p) {
    if (facing_left) p.x() = float(W) - p.x();
    return p;
  };
  for (Landmark2D& l : lm) l.position = toPhoto(l.position);
  result.landmarks = std::move(lm);
  const int i_end = nf >= 0 ? nf : int(front.size()) - 1;
  for (int i = 0; i <= i_end; ++i) result.outline.push_back(toPhoto(front[size_t(i)]));
  result.mask = Raster<uint8_t>(W, H);
  std::copy(mask.datastart, mask.dataend, result.mask.data.begin());
  return result;
}

std::string profileResultJson(const ProfileResult& r, bool include_outline) {
  nlohmann::json j;
  j["view"] = "profile";
  j["facing"] = r.facing_left ? "left" : "right";
  j["segmentation_confidence"] = r.segmentation_confidence;
  j["head_height_px"] = r.head_height_px;
  j["landmarks"] = nlohmann::json::object();
  for (const Landmark2D& l : r.landmarks)
    j["landmarks"][l.id] = {
        {"x", l.position.x()}, {"y", l.position.y()}, {"confidence", l.confidence}};
  if (include_outline) {
    nlohmann::json o = nlohmann::json::array();
    for (const Vec2f& p : r.outline) o.push_back({p.x(), p.y()});
    j["outline"] = o;
  }
  return j.dump(2);
}

}  // namespace ph
