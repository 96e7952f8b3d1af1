// Profile stage 1, segmentation: the head (with hair and neck) by GrabCut seeded with skin
// colour (and the profile-face cascade when the skin is ambiguous) at the work size, refined
// at full resolution in a band around the edge. Also segmentHead, the same without view checks.
#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <optional>

#include "core/assets.h"
#include "landmarks/internal/cv_image.h"
#include "landmarks/internal/profile_stages.h"
#include "landmarks/profile_landmarks.h"

namespace ph {
namespace internal {

namespace {

constexpr const char* kCascadeAsset = "models/haarcascades/haarcascade_profileface.xml";
constexpr int kCascadeWindow = 20;  // the cascade model's own window, pixels

cv::Mat ellipse(int diameter) {
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, {diameter, diameter});
}

// Skin by the classic YCrCb box, or by hue and relative saturation; 255 where skin.
cv::Mat skinMask(const cv::Mat& rgb, const ProfileSegmentationOptions& s) {
  const auto scalar = [](const std::array<int, 3>& v) { return cv::Scalar(v[0], v[1], v[2]); };
  cv::Mat ycrcb;
  cv::cvtColor(rgb, ycrcb, cv::COLOR_RGB2YCrCb);
  cv::Mat skin;
  cv::inRange(ycrcb, scalar(s.skin_ycrcb_min), scalar(s.skin_ycrcb_max), skin);
  // The box bounds chroma in absolute units, and chroma shrinks with brightness: dark skin in
  // shade and pale skin under grey light fall below its Cr bound. Hue and relative saturation
  // are brightness-free.
  cv::Mat hsv, by_hue;
  cv::cvtColor(rgb, hsv, cv::COLOR_RGB2HSV);
  cv::inRange(hsv, scalar(s.skin_hsv_min), scalar(s.skin_hsv_max), by_hue);
  skin |= by_hue;
  // Skin also orders its channels R > G > B (rules out pinks and magentas of the same chroma).
  std::vector<cv::Mat> ch;
  cv::split(rgb, ch);
  skin &= (ch[0] > ch[1]) & (ch[1] > ch[2]);
  cv::morphologyEx(skin, skin, cv::MORPH_OPEN, ellipse(s.skin_open_px));
  return skin;
}

void fillHoles(cv::Mat& mask) {
  cv::Mat inv;
  cv::copyMakeBorder(mask, inv, 1, 1, 1, 1, cv::BORDER_CONSTANT, 0);
  cv::floodFill(inv, cv::Point(0, 0), 255);
  cv::Mat holes = ~inv(cv::Rect(1, 1, mask.cols, mask.rows));
  mask |= holes;
}

std::vector<cv::Rect> detectProfileFaces(const cv::Mat& gray, bool flipped,
                                         const ProfileSegmentationOptions& o) {
  static cv::CascadeClassifier cascade;
  static bool loaded = false, tried = false;
  if (!tried) {
    tried = true;
    auto path = findAsset(kCascadeAsset);
    loaded = path.ok() && cascade.load(path->string());
  }
  std::vector<cv::Rect> faces;
  if (!loaded) return faces;
  // The faces sought are a sizeable part of the image, so a small copy keeps them above the
  // cascade's window at a fraction of the cost.
  const double s = std::min(1.0, o.cascade_rows / gray.rows);
  cv::Mat g;
  cv::resize(gray, g, cv::Size(), s, s, cv::INTER_AREA);
  if (flipped) cv::flip(g, g, 1);
  const int min_side = std::max(kCascadeWindow, g.rows / o.cascade_min_face_divisor);
  cascade.detectMultiScale(g, faces, o.cascade_scale_factor, o.cascade_min_neighbors, 0,
                           cv::Size(min_side, min_side));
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

// The skin cut into parts along colour steps, with what headSkinCore scores them by.
struct SkinParts {
  cv::Mat labels, stats;
  int n = 0;
  std::vector<int> edge_run;  // border pixels per part (two rows / columns each side)
  int long_run = 0;           // a part meeting the frame over more than this is background
};

SkinParts cutSkin(const cv::Mat& small, const cv::Mat& skin, const ProfileSegmentationOptions& o) {
  const int w = small.cols, h = small.rows;
  SkinParts p;
  const cv::Mat parts = skin & ~colourSteps(small, o.colour_step);
  cv::Mat centroids;
  p.n = cv::connectedComponentsWithStats(parts, p.labels, p.stats, centroids, 4);
  p.edge_run.assign(size_t(p.n), 0);
  for (int y = 0; y < h; ++y) {
    const int* l = p.labels.ptr<int>(y);
    if (y <= 1)
      for (int x = 0; x < w; ++x) ++p.edge_run[size_t(l[x])];
    for (int x : {0, 1, w - 2, w - 1})
      if (x >= 0 && x < w) ++p.edge_run[size_t(l[x])];
  }
  p.long_run = std::max(o.frame_run_min_px, h / o.frame_run_divisor);  // counted twice
  return p;
}

// Parts near the chosen one `best` with the same chroma (Lab a, b means; shading changes
// lightness) join it; frame parts not chosen go to `frame_parts`.
cv::Mat joinSameChroma(const cv::Mat& small, const SkinParts& p, int best,
                       const ProfileSegmentationOptions& o, cv::Mat& frame_parts) {
  const int w = small.cols, h = small.rows;
  cv::Mat lab;
  internal::rgbToLab(small, lab);
  std::vector<cv::Vec2d> chroma(size_t(p.n), cv::Vec2d(0, 0));
  for (int y = 0; y < h; ++y) {
    const int* l = p.labels.ptr<int>(y);
    const cv::Vec3b* c = lab.ptr<cv::Vec3b>(y);
    for (int x = 0; x < w; ++x) chroma[size_t(l[x])] += cv::Vec2d(c[x][1], c[x][2]);
  }
  for (int i = 1; i < p.n; ++i) chroma[size_t(i)] *= 1.0 / p.stats.at<int>(i, cv::CC_STAT_AREA);
  cv::Mat core = p.labels == best;
  cv::Mat near;
  cv::dilate(core, near, ellipse(o.join_reach_px));
  std::vector<uint8_t> touches(size_t(p.n), 0);
  for (int y = 0; y < h; ++y) {
    const int* l = p.labels.ptr<int>(y);
    const uint8_t* m = near.ptr<uint8_t>(y);
    for (int x = 0; x < w; ++x)
      if (m[x]) touches[size_t(l[x])] = 1;
  }
  for (int i = 1; i < p.n; ++i) {
    if (i == best) continue;
    const bool frame = p.edge_run[size_t(i)] > p.long_run;
    if (!frame && touches[size_t(i)] &&
        cv::norm(chroma[size_t(i)] - chroma[size_t(best)]) < o.join_max_chroma)
      core |= p.labels == i;
    else if (frame)
      frame_parts |= p.labels == i;
  }
  return core;
}

// The skin region that is the head. Skin-coloured background (a wall, a wooden door, a box
// behind the person) often touches the face, and a skin core that includes it becomes sure
// foreground that GrabCut cannot undo. So the skin mask is first cut along colour steps (the
// head's outline against a background of another skin-like hue is such a step; shading on
// the face is not), and the parts are scored by area, with cascade hits counting extra. A part
// that meets the top or a side of the frame over a long run is background in all but cropped
// photos (a head enters the frame from below, through the neck), so it counts less; such
// parts that are not chosen are returned in `frame_parts` to be marked as sure background.
// With `by_overlap` (the faces are detections, not cascade guesses) the part covering most of
// the faces wins, whatever its area: a skin-coloured wall around a small face is larger.
cv::Mat headSkinCore(const cv::Mat& small, const cv::Mat& skin, const std::vector<cv::Rect>& faces,
                     const ProfileSegmentationOptions& o, cv::Mat& frame_parts,
                     std::vector<int>* areas_out = nullptr, bool by_overlap = false) {
  const int w = small.cols, h = small.rows;
  const SkinParts p = cutSkin(small, skin, o);
  std::vector<int> overlap(size_t(p.n), 0);
  for (const cv::Rect& r : faces)
    for (int y = std::max(0, r.y); y < std::min(h, r.y + r.height); ++y)
      for (int x = std::max(0, r.x); x < std::min(w, r.x + r.width); ++x)
        ++overlap[size_t(p.labels.at<int>(y, x))];
  int best = -1;
  double best_score = 0;
  for (int i = 1; i < p.n; ++i) {
    const double area = p.stats.at<int>(i, cv::CC_STAT_AREA);
    if (areas_out) areas_out->push_back(int(area));
    if (!faces.empty() && overlap[size_t(i)] == 0) continue;
    const double score =
        (by_overlap ? overlap[size_t(i)] : area + o.seed_overlap_weight * overlap[size_t(i)]) *
        (p.edge_run[size_t(i)] > p.long_run ? o.frame_part_weight : 1);
    if (score > best_score) {
      best_score = score;
      best = i;
    }
  }
  if (areas_out) std::sort(areas_out->rbegin(), areas_out->rend());
  frame_parts = cv::Mat::zeros(small.size(), CV_8U);
  if (best < 0) return cv::Mat::zeros(small.size(), CV_8U);
  // Shading and the face's own edges (eye, lips, ear, jaw line) also cut the skin into parts.
  return joinSameChroma(small, p, best, o, frame_parts);
}

// GrabCut's starting labels around the skin core `core` (box: its bounding box).
cv::Mat grabCutSeeds(const cv::Mat& small, const cv::Mat& core, const cv::Rect& box,
                     const cv::Mat& frame_parts, const ProfileSegmentationOptions& o,
                     cv::Mat& sure) {
  const int w = small.cols, h = small.rows;
  // The foreground colour model must come from the skin core alone: anything marked as
  // probable foreground at the start teaches GrabCut its colours. So the surroundings start as
  // probable background and GrabCut grows the head into them where the colours agree.
  cv::Mat gc(small.size(), CV_8U, cv::Scalar(cv::GC_BGD));
  const int reach =
      std::max(o.grow_reach_min_px, int(o.grow_reach * float(std::max(box.width, box.height))));
  cv::Mat near;
  cv::dilate(core, near, ellipse(2 * reach + 1));
  gc.setTo(cv::GC_PR_BGD, near);
  // Not a dilated core: the ring around the skin is the background next to the head, and in
  // the foreground model it made GrabCut take in boxes of those colours that touch the head.
  gc.setTo(cv::GC_PR_FGD, core);
  // Hair, though, is not skin: dark pixels on the ring over the upper part of the core (the
  // scalp) are probable foreground so that the model learns the hair's colours.
  {
    cv::Mat ring, gray;
    cv::dilate(core, ring, ellipse(o.hair_ring_px));
    ring &= ~core;
    ring.rowRange(std::min(h, box.y + int(o.hair_rows * float(box.height))), h).setTo(0);
    cv::cvtColor(small, gray, cv::COLOR_RGB2GRAY);
    const double skin_luma = cv::mean(gray, core)[0];
    gc.setTo(cv::GC_PR_FGD, ring & (gray < o.hair_max_luma * skin_luma));
  }
  // Border: background unless the head evidence reaches it (then the head may be cropped).
  const int band = std::max(o.border_band_min_px, w / o.border_band_divisor);
  cv::Mat border = cv::Mat::zeros(small.size(), CV_8U);
  cv::rectangle(border, cv::Rect(0, 0, w, h), 255, band);
  cv::Mat near_core;
  cv::dilate(core, near_core, ellipse(o.border_keep_px));
  gc.setTo(cv::GC_BGD, border & ~near_core);
  gc.setTo(cv::GC_BGD, frame_parts);
  cv::erode(core, sure, ellipse(o.sure_erode_px));
  gc.setTo(cv::GC_FGD, sure);
  return gc;
}

// Coarse GrabCut on the working image. Returns 255 on the head or an empty Mat.
// `find_faces` (work-image boxes where the face is) is called when the skin is ambiguous (a
// second skin part at least a third the size of the largest), or always when `faces_known`:
// then the core must overlap them, since skin-coloured clothing or a wall larger than the
// face is not the head (the front mask once took a beige top for the head).
cv::Mat segmentCoarse(const cv::Mat& small, const ProfileOptions& po,
                      const std::function<std::vector<cv::Rect>()>& find_faces, bool faces_known) {
  const ProfileSegmentationOptions& o = po.segmentation;
  const cv::Mat skin = skinMask(small, o);
  cv::Mat frame_parts;
  std::vector<int> areas;
  cv::Mat core = headSkinCore(small, skin, {}, o, frame_parts, &areas);
  if (faces_known || (areas.size() >= 2 && o.ambiguous_part_divisor * areas[1] >= areas[0])) {
    const std::vector<cv::Rect> faces = find_faces();
    if (!faces.empty()) {
      cv::Mat seeded = headSkinCore(small, skin, faces, o, frame_parts, nullptr, faces_known);
      if (faces_known || cv::countNonZero(seeded) > 0) core = seeded;
    }
  }
  const int core_area = cv::countNonZero(core);
  const float min_side = po.min_head_fraction * float(small.rows);
  if (core_area < o.min_core_area * min_side * min_side) return {};
  cv::Mat sure;
  cv::Mat gc = grabCutSeeds(small, core, cv::boundingRect(core), frame_parts, o, sure);
  // A core covering the whole image (a skin-coloured wall) leaves GrabCut no background to
  // learn (it throws): no head there.
  if (cv::countNonZero((gc == cv::GC_BGD) | (gc == cv::GC_PR_BGD)) == 0) return {};
  cv::Mat bgd, fgd;
  cv::grabCut(small, gc, cv::Rect(), bgd, fgd, po.grabcut_iterations, cv::GC_INIT_WITH_MASK);
  cv::Mat fg = (gc == cv::GC_FGD) | (gc == cv::GC_PR_FGD);
  cv::morphologyEx(fg, fg, cv::MORPH_OPEN, ellipse(o.coarse_open_px));
  fg = largestComponent(fg, sure, o.seed_overlap_weight);
  fillHoles(fg);
  return fg;
}

// Thin structures joined to the head (strands, background lines and bars of a similar colour)
// are cut off: an opening removes everything thinner than about 3% of the region's height, the
// largest remaining part is kept, and the original pixels within reach of it are restored so
// that the nose tip and lips keep their exact outline.
cv::Mat removeThinLeaks(const cv::Mat& mask, const ProfileSegmentationOptions& o) {
  const cv::Rect box = cv::boundingRect(mask);
  if (box.area() == 0) return mask;
  const int r = std::max(o.leak_radius_min_px, int(std::lround(o.leak_radius * box.height)));
  cv::Mat opened;
  cv::morphologyEx(mask, opened, cv::MORPH_OPEN, ellipse(2 * r + 1));
  opened = largestComponent(opened);
  if (cv::countNonZero(opened) == 0) return mask;
  cv::Mat reach;
  cv::dilate(opened, reach, ellipse(2 * r + 3));  // a pixel beyond the opening's radius
  cv::Mat out = largestComponent(mask & reach);
  fillHoles(out);
  return out;
}

// The bays of mask `m` (what a closing adds), at 1 / bay_shrink of the resolution (the
// kernel's cost grows with its area); `r`: the closing's radius at that resolution.
cv::Mat outlineBays(const cv::Mat& m, const cv::Rect& box, const ProfileSegmentationOptions& o,
                    int& r) {
  const int shrink = o.bay_shrink;
  cv::Mat small, closed;
  cv::resize(m, small, cv::Size(), 1.0 / shrink, 1.0 / shrink, cv::INTER_AREA);
  small = small >= 128;
  r = std::max(2, int(std::lround(o.bay_close * box.height / shrink)));
  cv::morphologyEx(small, closed, cv::MORPH_CLOSE, ellipse(2 * r + 1));
  cv::Mat up;
  cv::resize(closed & ~small, up, m.size(), 0, 0, cv::INTER_NEAREST);
  cv::dilate(up, up, cv::getStructuringElement(cv::MORPH_RECT, {shrink + 1, shrink + 1}));
  return up & ~m;
}

// Dark features that the cut took out of the head along their own strong edges come back: a
// brow whose inner end reaches the profile's outline, over fair skin against a light
// background, where the skin/background edge is faint and the brow's edge is not (the outline
// ran round painted brows of ICT-FaceKit renders). The bays of the outline that are mostly
// dark rejoin the head; the nasion and the mouth's notch are bays of background colour and stay.
void restoreDarkBays(const cv::Mat& rgb, cv::Mat& mask, const cv::Rect& roi,
                     const ProfileSegmentationOptions& o) {
  cv::Mat m = mask(roi);
  const cv::Rect box = cv::boundingRect(m);
  if (box.height < o.bay_min_head_px) return;
  int r = 0;
  const cv::Mat bay = outlineBays(m, box, o, r);
  if (cv::countNonZero(bay) == 0) return;
  cv::Mat gray;
  cv::cvtColor(rgb(roi), gray, cv::COLOR_RGB2GRAY);
  std::vector<uint8_t> v;  // head pixels on every other row and column, for the median
  for (int y = 0; y < m.rows; y += 2)
    for (int x = 0; x < m.cols; x += 2)
      if (m.at<uint8_t>(y, x)) v.push_back(gray.at<uint8_t>(y, x));
  if (v.empty()) return;
  std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
  const cv::Mat dark = gray < o.bay_dark_luma * double(v[v.size() / 2]);
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(bay, labels, stats, centroids, 8);
  cv::Mat restored = cv::Mat::zeros(m.size(), CV_8U);
  for (int k = 1; k < n; ++k) {
    const cv::Rect b(stats.at<int>(k, cv::CC_STAT_LEFT), stats.at<int>(k, cv::CC_STAT_TOP),
                     stats.at<int>(k, cv::CC_STAT_WIDTH), stats.at<int>(k, cv::CC_STAT_HEIGHT));
    const cv::Mat comp = labels(b) == k;
    const int area = stats.at<int>(k, cv::CC_STAT_AREA);
    if (cv::countNonZero(comp & dark(b)) >= o.bay_min_dark_share * area)
      restored(b).setTo(255, comp);
  }
  if (cv::countNonZero(restored) == 0) return;
  m |= restored;
  // The closing bridged the bay's mouth with an arc, a dent in the outline that the nasion
  // search could take; a vertical closing near the bay bridges it straight, as the forehead
  // runs there.
  const int len = 2 * o.bay_shrink * r + 1;
  cv::Mat vertical, near;
  cv::morphologyEx(m, vertical, cv::MORPH_CLOSE,
                   cv::getStructuringElement(cv::MORPH_RECT, {1, len}));
  cv::dilate(restored, near, cv::getStructuringElement(cv::MORPH_RECT, {len, len}));
  m |= vertical & near;
}

// Each pixel of `band` within `roi` joins the side (sure inside `inner` or sure outside
// `outer`) whose mean colour over a window of `win` is nearer. Returns the roi's new mask.
cv::Mat classifyBand(const cv::Mat& rgb, const cv::Mat& up, const cv::Mat& inner,
                     const cv::Mat& outer, const cv::Rect& roi, const cv::Size& win) {
  cv::Mat f, in_w, out_w, in_sum, out_sum;
  rgb(roi).convertTo(f, CV_32FC3);
  cv::Mat in_m, out_m;
  inner(roi).convertTo(in_m, CV_32F, 1.0 / 255);
  cv::Mat(~outer(roi)).convertTo(out_m, CV_32F, 1.0 / 255);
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
  return sub;
}

// Full-resolution refinement in a band around the upsampled coarse edge: each band pixel
// joins the side whose local mean colour (sure inside or sure outside, over a window of a few
// band widths) is nearer. A graph cut over the whole head box at full resolution costs several
// times the coarse segmentation; the coarse edge is already within a work pixel, so a local
// colour decision is enough to put it on the right full-resolution pixel.
cv::Mat refineFull(const cv::Mat& rgb, const cv::Mat& coarse_in, const ProfileOptions& po) {
  const ProfileSegmentationOptions& o = po.segmentation;
  // Leaks are cut at the work resolution (an opening at full resolution costs more than the
  // rest of the refinement).
  const cv::Mat coarse = removeThinLeaks(coarse_in, o);
  cv::Mat up;
  cv::resize(coarse, up, rgb.size(), 0, 0, cv::INTER_LINEAR);
  up = up >= 128;
  if (!po.refine_edges) return up;
  const float scale = float(rgb.rows) / float(coarse.rows);
  const int r = std::max(po.refine_band_px, int(std::ceil(scale * o.refine_band_work_px)));
  const cv::Mat k = ellipse(2 * r + 1);
  cv::Mat inner, outer;
  cv::erode(up, inner, k);
  cv::dilate(up, outer, k);
  const int pad = o.refine_pad_bands * r;
  cv::Rect roi = cv::boundingRect(outer);
  roi.x = std::max(0, roi.x - pad);
  roi.y = std::max(0, roi.y - pad);
  roi.width = std::min(rgb.cols - roi.x, roi.width + 2 * pad);
  roi.height = std::min(rgb.rows - roi.y, roi.height + 2 * pad);
  const int win = o.refine_window_bands * r + 1;
  const cv::Mat sub = classifyBand(rgb, up, inner, outer, roi, cv::Size(win, win));
  cv::Mat out = cv::Mat::zeros(rgb.size(), CV_8U);
  sub.copyTo(out(roi));
  out = largestComponent(out, inner, o.seed_overlap_weight);
  restoreDarkBays(rgb, out, roi, o);
  fillHoles(out);
  return out;
}

// Mean colour contrast across the outline, 0..1.
float edgeConfidence(const cv::Mat& rgb, const std::vector<cv::Point>& contour,
                     const ProfileSegmentationOptions& o) {
  if (contour.size() < size_t(o.edge_min_points)) return 0.0f;
  double sum = 0;
  int n = 0;
  const int step = std::max<int>(1, int(contour.size()) / o.edge_samples);
  const size_t span = size_t(o.edge_tangent_span);
  for (size_t i = 0; i < contour.size(); i += size_t(step)) {
    const cv::Point a = contour[(i + contour.size() - span) % contour.size()];
    const cv::Point b = contour[(i + span) % contour.size()];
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
    auto s0 = sample(p + o.edge_probe_px * nrm), s1 = sample(p - o.edge_probe_px * nrm);
    if (!s0 || !s1) continue;
    sum += std::min(1.0, cv::norm(*s0 - *s1) / o.edge_full_contrast);
    ++n;
  }
  return n ? float(sum / n) : 0.0f;
}

}  // namespace

cv::Mat largestComponent(const cv::Mat& binary, const cv::Mat& must_touch, double overlap_weight) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(binary, labels, stats, centroids, 8);
  int best = -1;
  double best_score = 0;
  for (int i = 1; i < n; ++i) {
    double score = stats.at<int>(i, cv::CC_STAT_AREA);
    if (!must_touch.empty()) {
      const double overlap = cv::countNonZero((labels == i) & must_touch);
      if (overlap == 0) continue;
      score += overlap_weight * overlap;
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

ScopedRngSeed::ScopedRngSeed() : saved_(cv::theRNG().state) { cv::theRNG().state = kSeed; }
ScopedRngSeed::~ScopedRngSeed() { cv::theRNG().state = saved_; }

cv::Mat workImage(const cv::Mat& rgb, const ProfileOptions& o) {
  const float scale = std::min(1.0f, float(o.work_height) / float(rgb.rows));
  cv::Mat small;
  cv::resize(rgb, small,
             cv::Size(std::max(1, int(std::lround(rgb.cols * scale))),
                      std::max(1, int(std::lround(rgb.rows * scale)))),
             0, 0, cv::INTER_AREA);
  return small;
}

std::optional<cv::Rect> smallHeadCandidate(const cv::Mat& rgb, const ProfileOptions& o) {
  ProfileOptions fine = o;
  fine.work_height = o.small_head.search_rows;
  const cv::Mat small = workImage(rgb, fine);
  cv::Mat frame_parts;
  const cv::Mat core =
      headSkinCore(small, skinMask(small, o.segmentation), {}, o.segmentation, frame_parts);
  const cv::Rect box = cv::boundingRect(core);
  if (box.height < o.small_head.min_core_rows) return std::nullopt;
  const double s = double(rgb.rows) / small.rows;
  return cv::Rect(int(box.x * s), int(box.y * s), int(std::ceil(box.width * s)),
                  int(std::ceil(box.height * s))) &
         cv::Rect(0, 0, rgb.cols, rgb.rows);
}

cv::Mat segmentMask(const cv::Mat& rgb, const cv::Mat& small, const ProfileOptions& o,
                    const std::function<std::vector<cv::Rect>()>& seeds, bool seeds_known) {
  cv::Mat coarse = segmentCoarse(small, o, seeds, seeds_known);
  if (coarse.empty() || cv::countNonZero(coarse) == 0) return {};
  return refineFull(rgb, coarse, o);
}

Expected<ProfileSegmentation> segmentProfile(const cv::Mat& rgb, const ProfileOptions& o) {
  const int H = rgb.rows;
  const cv::Mat small = workImage(rgb, o);
  // Cascade hits in both orientations seed the head when the skin alone is ambiguous (the
  // cascade's cost is skipped otherwise).
  if (o.use_cascade) {
    auto path = findAsset(kCascadeAsset);
    if (!path) return path.error();
  }
  auto find_faces = [&]() {
    std::vector<cv::Rect> faces;
    if (!o.use_cascade) return faces;
    cv::Mat gray;
    cv::cvtColor(small, gray, cv::COLOR_RGB2GRAY);
    cv::equalizeHist(gray, gray);
    faces = detectProfileFaces(gray, false, o.segmentation);
    const std::vector<cv::Rect> mirrored = detectProfileFaces(gray, true, o.segmentation);
    faces.insert(faces.end(), mirrored.begin(), mirrored.end());
    return faces;
  };
  ProfileSegmentation seg;
  seg.mask = segmentMask(rgb, small, o, find_faces);
  if (seg.mask.empty())
    return makeError(ErrorCode::kNoHead, "no head-like skin region in the profile photo");
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(seg.mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  if (contours.empty())
    return makeError(ErrorCode::kNoHead, "no head silhouette in the profile photo");
  seg.outline = *std::max_element(contours.begin(), contours.end(),
                                  [](const auto& a, const auto& b) { return a.size() < b.size(); });
  seg.confidence = edgeConfidence(rgb, seg.outline, o.segmentation);
  seg.box = cv::boundingRect(seg.outline);
  // A head outline never fills its bounding box the way a background rectangle does.
  const double fill = cv::countNonZero(seg.mask) / std::max(1.0, double(seg.box.area()));
  if (seg.box.height < o.min_head_fraction * H || seg.confidence < o.min_confidence ||
      fill > o.segmentation.max_box_fill)
    return makeError(ErrorCode::kNoHead,
                     "no head silhouette in the profile photo (region too small or too faint)");
  return seg;
}

}  // namespace internal

Expected<Raster<uint8_t>> segmentHead(const Image& image, const ProfileOptions& o,
                                      const std::vector<Eigen::AlignedBox2f>& seeds) {
  PH_RETURN_IF_ERROR(o.check());
  const internal::ScopedRngSeed rng_seed;
  if (image.empty() || image.width < 32 || image.height < 32 ||
      (image.channels != 1 && image.channels != 3 && image.channels != 4))
    return makeError(ErrorCode::kInvalidArgument,
                     "the image is empty or has an unsupported layout");
  const cv::Mat rgb = internal::toRgbMat(image);  // read-only view
  const float scale = std::min(1.0f, float(o.work_height) / float(rgb.rows));
  const cv::Mat small = internal::workImage(rgb, o);
  std::vector<cv::Rect> faces;
  for (const auto& b : seeds)
    faces.emplace_back(int(b.min().x() * scale), int(b.min().y() * scale),
                       std::max(1, int(b.sizes().x() * scale)),
                       std::max(1, int(b.sizes().y() * scale)));
  const cv::Mat mask = internal::segmentMask(
      rgb, small, o, [&]() { return faces; }, !faces.empty());
  if (mask.empty()) return makeError(ErrorCode::kNoHead, "no head-like skin region in the photo");
  Raster<uint8_t> out(rgb.cols, rgb.rows, 0);
  for (int y = 0; y < rgb.rows; ++y) {
    const uint8_t* row = mask.ptr<uint8_t>(y);
    for (int x = 0; x < rgb.cols; ++x) out.at(x, y) = row[x] ? 255 : 0;
  }
  return out;
}

}  // namespace ph
