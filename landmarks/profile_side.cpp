// Profile stage 5, the visible side: points without a silhouette signature, from local
// appearance with anthropometric priors: the mouth corner (the lip line traced back from the
// stomion), the eye corner, lids and brow end (landmarks/profile_eye.cpp), and the ear and jaw
// angle (placed by the priors, the ear box moved to the strongest edge texture nearby).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "landmarks/internal/profile_eye.h"
#include "landmarks/internal/profile_stages.h"

namespace ph::internal {

namespace {

constexpr float kPi = std::numbers::pi_v<float>;

// Adds a point on the visible side: seen from the person's left the face points to the image's
// left, and the left-side id applies.
struct SidePut {
  Landmarks2D& lm;
  bool left_side;
  float conf;
  void operator()(const std::string& left_id, const std::string& right_id, const Vec2f& p,
                  float factor) const {
    lm.push_back({left_side ? left_id : right_id, p, std::clamp(conf * factor, 0.0f, 1.0f)});
  }
};

// Mouth corner: the dark lip line running back from the stomion, or the prior's place when the
// traced line is short or ends far from it (it followed shading, not the lips).
void addMouthCorner(const ProfileOutline& c, const ProfileMidline& m, const ProfileOptions& po,
                    const SidePut& put) {
  if (m.stomion < 0) return;
  const ProfileSideOptions& o = po.side;
  const cv::Mat& gray = c.gray;
  const int W = gray.cols, H = gray.rows;
  const float head_h = m.head_h;
  const Vec2f s = c.front[size_t(m.stomion)];
  const int k = std::max(o.lip_line_reach_min_px, int(o.lip_line_reach * head_h));
  auto g = [&](int x, int y) {
    return float(gray.at<uint8_t>(std::clamp(y, 0, H - 1), std::clamp(x, 0, W - 1)));
  };
  float ref = 0;
  int last = -1, gap = 0;
  float yline = s.y();
  for (int dx = int(o.lip_trace_start * head_h); dx < int(o.lip_trace_end * head_h); ++dx) {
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
    if (ref == 0) ref = std::max(best, o.lip_line_min_dark);
    if (best > o.lip_line_contrast * ref &&
        c.mask.at<uint8_t>(std::clamp(int(by), 0, H - 1), std::clamp(x, 0, W - 1))) {
      last = x;
      yline = (1.0f - o.lip_line_follow) * yline + o.lip_line_follow * by;
      gap = 0;
    } else if (++gap > o.lip_line_max_gap) {
      break;
    }
  }
  const AnthropometricPriors& pr = po.priors;
  const float prior_x = s.x() - pr.mouth_corner_behind_stomion * m.hv * m.ant.x();
  const bool seen = last >= 0 && s.x() - last > o.lip_min_length * head_h &&
                    std::abs(last - prior_x) < o.lip_prior_tolerance * m.hv;
  const Vec2f corner = seen ? Vec2f(last + 0.5f, yline + 0.5f)
                            : Vec2f(prior_x, s.y() + pr.mouth_corner_below_stomion * head_h);
  put(fdpId(8, 3), fdpId(8, 4), corner,
      seen ? po.confidence.mouth_corner : po.confidence.mouth_corner_prior);
}

// Outer eye corner, the lids' lateral points and the brow's rear end, where the eye white and
// the brow hair are seen: depth of the face's side, which the midline lacks.
void addEyeAndBrow(const ProfileOutline& c, const ProfileMidline& m, const ProfileOptions& po,
                   const SidePut& put) {
  if (m.nasion < 0) return;
  const Vec2f n0 = c.front[size_t(m.nasion)];
  const float face_h = m.down.dot(c.front[size_t(m.menton)] - n0);
  const ProfileEyeBrow eb = findProfileEyeAndBrow(c.rgb, c.mask, n0, m.ant, m.down, face_h, po.eye);
  const float k = po.confidence.eye;
  if (eb.canthus) put(ibugId(45), ibugId(36), *eb.canthus, k);
  if (eb.upper_lid) put(ibugId(44), ibugId(37), *eb.upper_lid, k);
  if (eb.lower_lid) put(ibugId(46), ibugId(41), *eb.lower_lid, k);
  if (eb.brow_tail) put(ibugId(26), ibugId(17), *eb.brow_tail, k);
}

// Edge magnitude of the canonical grey image inside the mask (away from its edge), zero
// outside `area`, as an integral image: gradients only around the ear's search area, as a
// full-image Sobel costs more than the rest of the ear.
cv::Mat edgeIntegral(const ProfileOutline& c, const cv::Rect& area, int inset_px) {
  const int W = c.gray.cols, H = c.gray.rows;
  cv::Mat mag = cv::Mat::zeros(H, W, CV_32F);
  if (area.area() > 0) {
    cv::Mat gx, gy, mg;
    cv::Sobel(c.gray(area), gx, CV_32F, 1, 0);
    cv::Sobel(c.gray(area), gy, CV_32F, 0, 1);
    cv::magnitude(gx, gy, mg);
    cv::Mat inside;
    cv::erode(c.mask(area), inside,
              cv::getStructuringElement(cv::MORPH_ELLIPSE, {inset_px, inset_px}));
    mg.setTo(0, inside == 0);
    mg.copyTo(mag(area));
  }
  cv::Mat integ;
  cv::integral(mag, integ, CV_64F);
  return integ;
}

// The ear's box: centre and scale factor, and whether its texture stands out.
struct EarBox {
  Vec2f center;
  float scale = 1.0f;
  bool seen = false;
};

// Position and size (ears vary by about +-10% around the norm) of the box of ew x eh around the
// prior centre c0 with the most edge energy over the square root of its area, so that neither
// the largest box nor the concha alone wins; a gentle prior prefers boxes near c0.
EarBox fitEarBox(const ProfileOutline& c, const Vec2f& c0, float ew, float eh, float head_h,
                 const ProfileSideOptions& o) {
  const int W = c.gray.cols, H = c.gray.rows;
  const float cx0 = c0.x(), cy0 = c0.y();
  const float reach = o.ear_reach * head_h;
  const cv::Rect area = cv::Rect(int(cx0 - ew / 2 - reach) - 2, int(cy0 - eh / 2 - reach) - 2,
                                 int(ew + 2 * reach) + 5, int(eh + 2 * reach) + 5) &
                        cv::Rect(0, 0, W, H);
  const cv::Mat integ = edgeIntegral(c, area, o.ear_inset_px);
  auto boxSum = [&](float cx, float cy, float bw, float bh) {
    const int x0 = std::clamp(int(cx - bw / 2), 0, W), x1 = std::clamp(int(cx + bw / 2), 0, W);
    const int y0 = std::clamp(int(cy - bh / 2), 0, H), y1 = std::clamp(int(cy + bh / 2), 0, H);
    return integ.at<double>(y1, x1) - integ.at<double>(y0, x1) - integ.at<double>(y1, x0) +
           integ.at<double>(y0, x0);
  };
  EarBox box{c0, 1.0f, false};
  const double base = boxSum(cx0, cy0, ew, eh) / std::sqrt(double(ew * eh));
  double best = -1;
  const float stp = std::max(1.0f, reach / float(o.ear_steps));
  for (const float sc : o.ear_scales)
    for (float dy = -reach; dy <= reach; dy += stp)
      for (float dx = -reach; dx <= reach; dx += stp) {
        const double v = boxSum(cx0 + dx, cy0 + dy, sc * ew, sc * eh) /
                         std::sqrt(double(sc * ew * sc * eh)) *
                         (1.0 - o.ear_prior_pull * (dx * dx + dy * dy) / (reach * reach));
        if (v > best) {
          best = v;
          box = {Vec2f(cx0 + dx, cy0 + dy), sc, false};
        }
      }
  box.seen = best > o.ear_seen_gain * base;
  return box;
}

// Ear and jaw angle from adult anthropometric norms in units of the face height nasion-menton
// F, measured on this outline (the whole head height would carry the hair and the cranium's
// own proportions), placed in the pitch-corrected frame from the nasion. No silhouette
// signature is used for the jaw angle.
void addEarAndJaw(const ProfileOutline& c, const ProfileMidline& m, const ProfileOptions& po,
                  const SidePut& put) {
  const AnthropometricPriors& pr = po.priors;
  const ProfileSideOptions& o = po.side;
  const Vec2f ant = m.ant, down = m.down;
  const Vec2f tipp = c.front[size_t(m.tip)], menp = c.front[size_t(m.menton)];
  const float face_h =
      m.nasion >= 0 ? std::max(o.min_face_height_px, down.dot(menp - c.front[size_t(m.nasion)]))
                    : pr.face_fraction_of_head * m.hv;
  const Vec2f n0 = m.nasion >= 0 ? c.front[size_t(m.nasion)]
                                 : tipp - pr.nasion_behind_tip * face_h * ant -
                                       pr.nasion_above_tip * face_h * down;
  const Vec2f tragion =
      n0 - pr.tragion_behind_nasion * face_h * ant + pr.tragion_below_nasion * face_h * down;
  float eh = std::max(o.min_face_height_px, pr.ear_length * face_h), ew = pr.ear_width_ratio * eh;
  const Vec2f c0 = tragion - pr.ear_center_behind_tragion * face_h * ant;
  const EarBox box = fitEarBox(c, c0, ew, eh, m.head_h, o);
  eh *= box.scale;
  ew *= box.scale;
  const float ear_k = box.seen ? po.confidence.ear_seen : po.confidence.ear_prior;
  // The ear's axes: `along` down its length (leaning back at the top), `across` forward.
  const float inc = pr.ear_lean_deg * kPi / 180.0f;
  const Vec2f along = std::cos(inc) * down + std::sin(inc) * ant;
  const Vec2f across = std::cos(inc) * ant - std::sin(inc) * down;
  const Vec2f ec = box.center;
  put(profileId("ear_center"), profileId("ear_center"), ec, ear_k);
  // Superaurale, subaurale and postaurale are the highest, lowest and rearmost points of the
  // ear: the extremes of an ellipse of the ear's length and width leaning by `inc`.
  const float ea = 0.5f * eh, eb = 0.5f * ew, si = std::sin(inc), co = std::cos(inc);
  const float v_ext = std::sqrt(ea * ea * co * co + eb * eb * si * si);
  const float h_ext = std::sqrt(ea * ea * si * si + eb * eb * co * co);
  const float shear = (ea * ea - eb * eb) * si * co;
  const Vec2f top_off = -v_ext * down - (shear / v_ext) * ant;
  put(fdpId(10, 1), fdpId(10, 2), ec + top_off, ear_k);
  put(fdpId(10, 3), fdpId(10, 4), ec - h_ext * ant - (shear / h_ext) * down, ear_k);
  put(fdpId(10, 5), fdpId(10, 6), ec - top_off, ear_k);
  put(fdpId(10, 9), fdpId(10, 10), ec + 0.5f * ew * across - pr.otobasion_above_center * eh * along,
      ear_k);
  put(fdpId(2, 13), fdpId(2, 14),
      tragion + pr.gonion_forward_of_tragion * face_h * ant +
          pr.gonion_below_tragion * face_h * down,
      po.confidence.jaw_angle);
}

}  // namespace

void addSidePoints(const ProfileOutline& c, const ProfileMidline& m, bool left_side, float conf,
                   const ProfileOptions& o, Landmarks2D& lm) {
  const SidePut put{lm, left_side, conf};
  addMouthCorner(c, m, o, put);
  addEyeAndBrow(c, m, o, put);
  addEarAndJaw(c, m, o, put);
}

}  // namespace ph::internal
