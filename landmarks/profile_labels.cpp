// Profile stage 6, labels and yaw: the head mask's pixels as skin, hair or other (clothing,
// a collar, clutter the cut joined to the head) by a colour model learnt from the face's own
// cheek, the outline points' labels, and the profile's yaw from the visible eye's depth.
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "landmarks/internal/profile_stages.h"
#include "landmarks/internal/skin_labels.h"

namespace ph::internal {

namespace {

// The cheek window in canonical pixels (the eye options' skin window in the face frame).
cv::Rect cheekWindow(const ProfileOutline& c, const ProfileMidline& m, const FaceWindow& w,
                     float F) {
  const Vec2f n0 = c.front[size_t(m.nasion)];
  float x0 = 1e9f, y0 = 1e9f, x1 = -1e9f, y1 = -1e9f;
  for (float a : {w.a0, w.a1})
    for (float d : {w.d0, w.d1}) {
      const Vec2f p = n0 + F * (a * m.ant + d * m.down);
      x0 = std::min(x0, p.x());
      x1 = std::max(x1, p.x());
      y0 = std::min(y0, p.y());
      y1 = std::max(y1, p.y());
    }
  return cv::Rect(cv::Point(int(x0), int(y0)), cv::Point(int(x1) + 1, int(y1) + 1)) &
         cv::Rect(0, 0, c.mask.cols, c.mask.rows);
}

}  // namespace

ProfileLabels labelProfile(const ProfileOutline& c, const ProfileMidline& m,
                           const ProfileOptions& po) {
  const ProfileLabelOptions& o = po.labels;
  ProfileLabels out;
  out.labels = cv::Mat(c.mask.size(), CV_8U, cv::Scalar(kLabelBackground));
  if (m.nasion < 0 || m.menton < 0) return out;
  const Vec2f n0 = c.front[size_t(m.nasion)], menp = c.front[size_t(m.menton)];
  const float F = m.down.dot(menp - n0);
  if (!(F > po.eye.min_face_height_px)) return out;
  const cv::Rect cheek = cheekWindow(c, m, po.eye.skin_window, F);
  const std::optional<SkinModel> skin =
      learnSkin(c.rgb, c.mask, {&cheek, 1}, o.min_reference_pixels, o.min_chroma_spread);
  if (!skin) return out;
  out.skin_found = true;
  // Below the neck's row nothing but skin is head: a collar, a hood or a shirt is clothing.
  const float neck_y = menp.y() + po.priors.neck_below_menton * m.hv;
  const cv::Rect box = cv::boundingRect(c.mask);
  cv::Mat skin_px = cv::Mat::zeros(c.mask.size(), CV_8U);
  for (int y = box.y; y < box.y + box.height; ++y) {
    const uint8_t* mk = c.mask.ptr<uint8_t>(y);
    const cv::Vec3b* px = c.rgb.ptr<cv::Vec3b>(y);
    uint8_t* sk = skin_px.ptr<uint8_t>(y);
    uint8_t* lb = out.labels.ptr<uint8_t>(y);
    for (int x = box.x; x < box.x + box.width; ++x) {
      if (!mk[x]) continue;
      const SkinColour q = colourOf(px[x]);
      if (isSkin(q, *skin, o)) sk[x] = 255;
      const bool dark = q.i < o.hair_max_lightness * skin->median.i;
      lb[x] = dark && float(y) < neck_y ? kLabelHair : kLabelOther;
    }
  }
  // Skin parts count when they are large or near the largest (the scalp seen between hair
  // strands).
  cv::medianBlur(skin_px, skin_px, 3);
  skin_px &= c.mask;
  out.labels.setTo(kLabelSkin, faceSkinParts(skin_px, int(o.skin_part_reach * m.hv), o));
  return out;
}

uint8_t labelAt(const ProfileLabels& l, const cv::Mat& mask, const Vec2f& p, int radius) {
  int count[3] = {0, 0, 0};
  const int x0 = int(p.x()), y0 = int(p.y());
  for (int y = std::max(0, y0 - radius); y <= std::min(mask.rows - 1, y0 + radius); ++y)
    for (int x = std::max(0, x0 - radius); x <= std::min(mask.cols - 1, x0 + radius); ++x) {
      const uint8_t v = l.labels.at<uint8_t>(y, x);
      if (mask.at<uint8_t>(y, x) && v < 3) ++count[v];
    }
  // Skin wins ties: a face point is skin unless most of the head around it is not.
  if (count[kLabelSkin] >= count[kLabelHair] && count[kLabelSkin] >= count[kLabelOther])
    return kLabelSkin;
  return count[kLabelHair] >= count[kLabelOther] ? kLabelHair : kLabelOther;
}

ProfileYaw estimateYaw(const ProfileOutline& c, const ProfileMidline& m, const Landmarks2D& lm,
                       bool left_side, const ProfileOptions& po) {
  ProfileYaw out;
  const AnthropometricPriors& pr = po.priors;
  const Landmark2D* canthus = findLandmark(lm, left_side ? ibugId(45) : ibugId(36));
  if (!canthus || m.nasion < 0 || m.menton < 0) return out;
  const Vec2f n0 = c.front[size_t(m.nasion)];
  const float F = m.down.dot(c.front[size_t(m.menton)] - n0);
  if (!(F > po.eye.min_face_height_px)) return out;
  // The outer canthus lies L to the side of the nasion and D behind it (F units); seen at yaw t
  // it is L cos t + D sin t behind the nasion in the photo, R cos(t - phi).
  const float behind = (n0 - canthus->position).dot(m.ant) / F;
  const float L = pr.canthus_lateral_of_nasion, D = pr.canthus_behind_nasion;
  const float R = std::hypot(L, D), phi = std::atan2(D, L);
  const float t = phi + std::acos(std::clamp(behind / R, -1.0f, 1.0f));
  out.yaw_deg = std::clamp(float(t * 180.0 / M_PI), po.labels.yaw_min_deg, po.labels.yaw_max_deg);
  out.confidence = canthus->confidence;
  return out;
}

}  // namespace ph::internal
