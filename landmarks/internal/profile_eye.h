#pragma once
// Eye and brow on the visible side of a profile photo, from appearance: the eye fissure shows
// the eyeball's white (and the iris), the brow is a band of dark hair above it. Internal to
// photohead_landmarks (profile_side.cpp calls it on its canonical, face-to-+x copy).

#include <opencv2/core.hpp>
#include <optional>

#include "core/types.h"
#include "landmarks/profile_options.h"

namespace ph::internal {

struct ProfileEyeBrow {
  std::optional<Vec2f> canthus;    // exocanthion: the rear corner of the eye fissure, pixels
  std::optional<Vec2f> upper_lid;  // the fissure's highest point, at the upper lid, pixels
  std::optional<Vec2f> lower_lid;  // the fissure's lowest point, at the lower lid, pixels
  std::optional<Vec2f> brow_tail;  // the rear (lateral) end of the brow, pixels
  float eye_area_px = 0;           // the eye-white blob the canthus came from
  float brow_length_px = 0;        // front-to-back extent of the brow blob
};

// rgb: CV_8UC3 RGB, face towards +x; mask: CV_8U head mask of the same size. `nasion` on the
// outline, `ant` / `down` the head's pitch-corrected anterior and downward unit vectors, and
// `face_height` nasion to menton, pixels (> 0).
ProfileEyeBrow findProfileEyeAndBrow(const cv::Mat& rgb, const cv::Mat& mask, const Vec2f& nasion,
                                     const Vec2f& ant, const Vec2f& down, float face_height,
                                     const ProfileEyeOptions& options = {});

}  // namespace ph::internal
