// Profile stage 2, the view: the head-height guess from the mask, then the checks that the
// photo is a usable profile (head not cropped, not a front view) and the facing direction.
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>

#include "landmarks/internal/cv_image.h"
#include "landmarks/internal/profile_stages.h"

namespace ph::internal {

namespace {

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
// The lead must hold over d / hold_divisor rows either side (the least lead among them
// counts): a nose tip is a rounded peak, a stray hair strand's row a spike.
float sharpLead(const std::vector<float>& x, int y0, int y1, int d, float max_lead,
                int hold_divisor, const std::vector<uint8_t>& counts = {}) {
  std::vector<float> lead(x.size(), -INFINITY);
  for (int y = y0 + 2 * d; y < y1 - 2 * d; ++y) {
    if (!counts.empty() && !counts[size_t(y)]) continue;
    const float v = x[size_t(y)];
    const float s1 = v - std::max(x[size_t(y - d)], x[size_t(y + d)]);
    const float s2 = v - 0.5f * (x[size_t(y - 2 * d)] + x[size_t(y + 2 * d)]);
    const float s = std::min(s1, s2);
    if (s <= max_lead) lead[size_t(y)] = s;
  }
  const int k = std::max(1, d / hold_divisor);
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
const char* touchedEdge(const cv::Mat& full, int radius, int y0, int y1, int margin, int min_run,
                        int max_rows) {
  cv::Mat mask = full;
  if (full.rows > max_rows) {
    const double f = double(max_rows) / full.rows;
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

// Each side's outline per row over the head rows: `left` as -x of the leftmost pixel, `right`
// as x of the rightmost (so that both grow towards their side), and which rows are skin.
struct SideProfiles {
  std::vector<float> left, right;
  std::vector<uint8_t> skin_left, skin_right;
  int band0 = 0, band1 = 0;  // the nose band's rows
};

// Only skin-coloured outline rows may vote: a background leak of another colour that GrabCut
// joined to the back of the head must not outvote the nose. Chroma (Lab a, b) against the
// face's median, so that shading does not matter.
void markSkinRows(const cv::Mat& rgb, const cv::Mat& mask, const cv::Rect& bbox,
                  const std::vector<std::pair<int, int>>& ext, float hb,
                  const ProfileViewOptions& o, SideProfiles& s) {
  const int W = rgb.cols, band0 = s.band0, band1 = s.band1;
  cv::Mat lab_band;
  // Lab of the band rows within the head's columns only (the conversion is most of this
  // step's cost); indices are offset by (bbox.x, band0).
  const int bx0 = bbox.x, bx1 = bbox.x + bbox.width - 1;
  internal::rgbToLab(rgb(cv::Rect(bx0, band0, bbox.width, std::max(1, band1 - band0))), lab_band);
  auto labAt = [&](int y, int x) {
    return lab_band.at<cv::Vec3b>(y - band0, std::clamp(x, bx0, bx1) - bx0);
  };
  std::vector<uint8_t> vl, va, vb;  // every other row and column, for the medians
  for (int y = band0; y < band1; y += 2)
    for (int x = bx0; x <= bx1; x += 2)
      if (mask.at<uint8_t>(y, x)) {
        const cv::Vec3b c = labAt(y, x);
        vl.push_back(c[0]);
        va.push_back(c[1]);
        vb.push_back(c[2]);
      }
  if (va.empty()) return;
  std::nth_element(vl.begin(), vl.begin() + vl.size() / 2, vl.end());
  std::nth_element(va.begin(), va.begin() + va.size() / 2, va.end());
  std::nth_element(vb.begin(), vb.begin() + vb.size() / 2, vb.end());
  const float rl = vl[vl.size() / 2], ra = va[va.size() / 2], rb = vb[vb.size() / 2];
  const int in = std::max(o.skin_inset_min_px, int(o.skin_inset * hb));
  auto skinAt = [&](int x, int y) {
    const cv::Vec3b c = labAt(y, x);
    return std::hypot(float(c[1]) - ra, float(c[2]) - rb) < o.skin_max_chroma &&
           c[0] >= o.skin_min_lightness * rl;
  };
  // A skin-like background region that GrabCut joined to the face hides the nose in the
  // mask's extent, so a row whose outline is not skin-coloured is measured at its outermost
  // run of skin instead, and does not vote when none is seen.
  const int reach = std::max(o.skin_reach_min_px, int(o.skin_reach * hb));
  auto skinEdge = [&](int from, int step, int y) {
    int run = 0;
    for (int k = 0, x = from; k < reach && x >= 0 && x < W; ++k, x += step) {
      run = mask.at<uint8_t>(y, x) && skinAt(x, y) ? run + 1 : 0;
      if (run == o.skin_run_px) return x - (o.skin_run_px - 1) * step;
    }
    return -1;
  };
  for (int y = band0; y < band1; ++y) {
    const auto [lo, hi] = ext[size_t(y)];
    if (lo < 0) continue;
    s.skin_left[size_t(y)] = skinAt(lo + in, y);
    s.skin_right[size_t(y)] = skinAt(hi - in, y);
    if (!s.skin_left[size_t(y)]) {
      const int x = skinEdge(lo, 1, y);
      if (x >= 0) s.left[size_t(y)] = float(-x), s.skin_left[size_t(y)] = 1;
    }
    if (!s.skin_right[size_t(y)]) {
      const int x = skinEdge(hi, -1, y);
      if (x >= 0) s.right[size_t(y)] = float(x), s.skin_right[size_t(y)] = 1;
    }
  }
}

SideProfiles sideProfiles(const cv::Mat& rgb, const cv::Mat& mask, const cv::Rect& bbox,
                          const std::vector<std::pair<int, int>>& ext, const ProfileView& v,
                          const ProfileViewOptions& o) {
  const int H = rgb.rows, y0 = v.top_y, y1 = v.bottom_y;
  SideProfiles s;
  s.left.assign(size_t(H), 0);
  s.right.assign(size_t(H), 0);
  for (int y = y0; y < y1; ++y) {
    const auto [lo, hi] = ext[size_t(y)];
    s.left[size_t(y)] = lo >= 0 ? float(-lo) : s.left[size_t(std::max(y0, y - 1))];
    s.right[size_t(y)] = hi >= 0 ? float(hi) : s.right[size_t(std::max(y0, y - 1))];
  }
  s.band0 = y0 + int(o.nose_band_top * v.hb);
  s.band1 = std::min(y1, y0 + int(o.nose_band_bottom * v.hb));
  s.skin_left.assign(size_t(H), 1);
  s.skin_right.assign(size_t(H), 1);
  markSkinRows(rgb, mask, bbox, ext, v.hb, o, s);
  return s;
}

// Facing: the nose sticks out of the side it is on. Sets v.facing_left and v.protrusion.
void decideFacing(const SideProfiles& s, const ProfileViewOptions& o, ProfileView& v) {
  const float hb = v.hb;
  const int y0 = v.top_y, y1 = v.bottom_y, band0 = s.band0, band1 = s.band1;
  const float sigma = std::max(o.protrusion_sigma_min_px, o.protrusion_sigma * hb);
  const int band_end = std::max(band0 + 1, band1);
  const float prot_left = protrusion(s.left, band0, band_end, sigma, s.skin_left);
  const float prot_right = protrusion(s.right, band0, band_end, sigma, s.skin_right);
  // The nose is the sharpest lead on either side.
  const int lead_d = std::max(2, int(std::lround(o.lead_step * hb)));
  const int lead0 = std::max(y0, band0 - 2 * lead_d), lead1 = std::min(y1, band1 + 2 * lead_d);
  const float max_lead = o.lead_max * hb;
  const float lead_left =
      sharpLead(s.left, lead0, lead1, lead_d, max_lead, o.lead_hold_divisor, s.skin_left);
  const float lead_right =
      sharpLead(s.right, lead0, lead1, lead_d, max_lead, o.lead_hold_divisor, s.skin_right);
  // A lead decides when it is clearly the larger and more than a pixel; at low resolution or
  // with a stub left by a cut leak the two are close, and the smoothed protrusion decides.
  const float lead_hi = std::max(lead_left, lead_right), lead_lo = std::min(lead_left, lead_right);
  v.facing_left =
      lead_hi > std::max(o.lead_min_px, o.lead_min * hb) && lead_hi >= o.lead_margin * lead_lo
          ? lead_left >= lead_right
          : prot_left >= prot_right;
  // The view check looks at the whole face side (a nose outside the band still counts).
  const int face0 = y0 + int(o.nose_band_top * hb);
  v.protrusion = std::max(prot_left, prot_right) > 0
                     ? std::max({prot_left, prot_right, protrusion(s.left, face0, y1, sigma),
                                 protrusion(s.right, face0, y1, sigma)})
                     : 0.0f;
}

// Symmetry about the centre column over the head rows: a front view is nearly symmetric.
float mirrorIou(const cv::Mat& mask, const cv::Rect& bbox, int y0, int y1) {
  const int W = mask.cols;
  double inter = 0, uni = 0;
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
  return uni > 0 ? float(inter / uni) : 1.0f;
}

}  // namespace

Expected<ProfileView> checkProfileView(const cv::Mat& rgb, const ProfileSegmentation& seg,
                                       const ProfileOptions& po) {
  const ProfileViewOptions& o = po.view;
  const cv::Mat& mask = seg.mask;
  const int H = rgb.rows;
  ProfileView v;
  // Head rows: from the top down by about one head length (the neck and shoulders follow).
  const auto ext = rowExtents(mask);
  v.top_y = seg.box.y;
  int head_len = 0;
  for (int y = v.top_y; y < std::min(H, v.top_y + int(o.head_length_rows * seg.box.height) + 1);
       ++y)
    if (ext[size_t(y)].first >= 0)
      head_len = std::max(head_len, ext[size_t(y)].second - ext[size_t(y)].first + 1);
  v.hb = o.head_height_per_length * float(head_len);
  v.bottom_y = std::min(H, v.top_y + int(v.hb));
  const float hb = v.hb;

  // Cropped: the head (down to the mouth; shoulders may run off the sides) meets the top or a
  // side edge, leaks through narrow necks not counted.
  if (const char* edge = touchedEdge(mask, std::max(2, int(o.crop_neck * hb)), v.top_y,
                                     v.top_y + int(o.crop_rows * hb), po.crop_margin_px,
                                     std::max(3, int(o.crop_run * hb)), o.crop_max_rows))
    return makeError(ErrorCode::kHeadCropped,
                     std::string("the head touches the ") + edge + " of the photo");

  decideFacing(sideProfiles(rgb, mask, seg.box, ext, v, o), o, v);
  v.symmetry = mirrorIou(mask, seg.box, v.top_y, v.bottom_y);
  if (v.symmetry > po.max_symmetry || v.protrusion < po.min_nose_protrusion * hb)
    return makeError(ErrorCode::kWrongView,
                     "the photo does not look like a profile (yaw far from 90 degrees); symmetry " +
                         std::to_string(v.symmetry) + ", nose protrusion " +
                         std::to_string(v.protrusion / hb));
  return v;
}

}  // namespace ph::internal
