#pragma once
// The stages of detectProfile in data-flow order, each with a typed result:
//   segmentProfile  (profile_segmentation.cpp): head mask, outline, edge confidence;
//   checkProfileView (profile_view.cpp): head-height guess, facing, cropped / front-view checks;
//   canonicalOutline (profile_outline.cpp): face-to-+x copy and its front and back chains;
//   findMidline      (profile_midline.cpp): points on the outline, nose tip to neck;
//   addSidePoints    (profile_side.cpp): mouth corner, eye and brow, ear and jaw angle.
// Internal to photohead_landmarks (and its tests): the results carry cv:: types.

#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "core/error.h"
#include "core/landmarks.h"
#include "core/types.h"
#include "landmarks/profile_options.h"

namespace ph::internal {

// GrabCut seeds its colour models' k-means from OpenCV's (thread-local) global RNG, so results
// would depend on whatever ran before. A fixed seed for the duration of one call makes them
// repeatable; the caller's RNG state is put back afterwards. The seed is cv::RNG's default
// (what a fresh thread starts with), not one picked on a benchmark.
class ScopedRngSeed {
 public:
  static constexpr uint64_t kSeed = 0xFFFFFFFFull;
  ScopedRngSeed();
  ~ScopedRngSeed();
  ScopedRngSeed(const ScopedRngSeed&) = delete;
  ScopedRngSeed& operator=(const ScopedRngSeed&) = delete;

 private:
  uint64_t saved_;
};

// The largest 8-connected part of `binary`; with `must_touch`, only parts overlapping it, which
// count `overlap_weight` per overlapping pixel on top of their area.
cv::Mat largestComponent(const cv::Mat& binary, const cv::Mat& must_touch = {},
                         double overlap_weight = 4.0);

// The coarse-resolution copy the segmentation works on: `work_height` rows at most.
cv::Mat workImage(const cv::Mat& rgb, const ProfileOptions& o);

// Skin-seeded GrabCut at the work size refined at full resolution: 255 on the head, or an empty
// Mat when no head-like skin region is found. `seeds` (work-image boxes where the face is) are
// asked for only when the skin is ambiguous, unless `seeds_known` (a detected face): then
// always, and only skin overlapping them can be the head.
cv::Mat segmentMask(const cv::Mat& rgb, const cv::Mat& small, const ProfileOptions& o,
                    const std::function<std::vector<cv::Rect>()>& seeds, bool seeds_known = false);

// The bounding box (photo pixels) of the head-like skin part at ProfileSmallHeadOptions::
// search_rows, however small: where a head too small for the coarse segmentation may be.
std::optional<cv::Rect> smallHeadCandidate(const cv::Mat& rgb, const ProfileOptions& o);

struct ProfileSegmentation {
  cv::Mat mask;                    // CV_8U, photo size, 255 on head, hair and neck
  std::vector<cv::Point> outline;  // the mask's longest external contour, photo pixels
  cv::Rect box;                    // the outline's bounding box
  float confidence = 0;            // mean colour contrast across the outline, 0..1
};

// rgb: CV_8UC3 RGB photo. Errors: NO_HEAD, ASSET_MISSING (use_cascade without the cascade).
Expected<ProfileSegmentation> segmentProfile(const cv::Mat& rgb, const ProfileOptions& o);

struct ProfileView {
  bool facing_left = true;  // the face points to the photo's -x
  float hb = 0;             // head-height guess, px (1.15 x the head's front-to-back length)
  int top_y = 0;            // the head's first row
  int bottom_y = 0;         // top_y + hb, clipped to the photo
  float symmetry = 0;       // mirror IoU of the head rows about their centre column
  float protrusion = 0;     // the nose's lead over its smoothed outline, px
};

// Errors: HEAD_CROPPED, WRONG_VIEW.
Expected<ProfileView> checkProfileView(const cv::Mat& rgb, const ProfileSegmentation& seg,
                                       const ProfileOptions& o);

struct ProfileOutline {
  cv::Mat rgb, mask, gray;   // canonical (face to +x) copies of the photo and its mask
  std::vector<Vec2f> front;  // smoothed outline from the top of the head down the face
  std::vector<Vec2f> back;   // from the top down the back of the head
  float face_luma = 0;       // median grey of the face's skin
};

ProfileOutline canonicalOutline(const cv::Mat& rgb, const ProfileSegmentation& seg,
                                const ProfileView& view, const ProfileOptions& o);

// Midline points as indices into the front (or back) chain, -1 where not found.
struct ProfileMidline {
  Vec2f skull_top = Vec2f::Zero();
  int tip = -1, nasion = -1, glabella = -1, subnasale = -1, upper_lip = -1, stomion = -1,
      lower_lip = -1, pogonion = -1, menton = -1;
  bool lips_found = false, chin_found = false;
  int back = -1;                        // back of the skull, on the back chain
  int neck_front = -1, neck_back = -1;  // on the front / back chain, -1 when off their row
  int neck_row = -1;                    // the front chain's index at the neck's row
  int hairline = -1, forehead = -1;
  // The head's pitch-corrected frame: `ant` forward, `down` along its vertical.
  Vec2f ant = Vec2f(1, 0), down = Vec2f(0, 1);
  float hh = 0;      // head height from the top-to-tip distance, px
  float head_h = 0;  // top of skull to menton, px (as synth measures it)
  float hv = 0;      // its vertical part, px
};

// Errors: WRONG_VIEW (no nose on the outline).
Expected<ProfileMidline> findMidline(const ProfileOutline& c, const ProfileView& view,
                                     const ProfileOptions& o);

// The midline points with their confidences (conf: the segmentation confidence), canonical
// pixels, in the order the result lists them.
void addMidlinePoints(const ProfileOutline& c, const ProfileMidline& m, float conf,
                      const ProfileOptions& o, Landmarks2D& lm);

// Mouth corner, eye and brow, ear and jaw angle on the visible side, canonical pixels.
void addSidePoints(const ProfileOutline& c, const ProfileMidline& m, bool left_side, float conf,
                   const ProfileOptions& o, Landmarks2D& lm);

// Pixel labels of the canonical mask (ProfileLabels::labels).
constexpr uint8_t kLabelSkin = 0, kLabelHair = 1, kLabelOther = 2, kLabelBackground = 3;

struct ProfileLabels {
  cv::Mat labels;           // CV_8U, canonical, kLabel* per pixel
  bool skin_found = false;  // the cheek gave a skin model (else every head pixel is "other")
};

// Skin, hair and other on the canonical mask, by a skin model learnt from the cheek.
ProfileLabels labelProfile(const ProfileOutline& c, const ProfileMidline& m,
                           const ProfileOptions& o);

// The majority label of the head pixels within `radius` of p (skin on ties).
uint8_t labelAt(const ProfileLabels& l, const cv::Mat& mask, const Vec2f& p, int radius);

struct ProfileYaw {
  float yaw_deg = 90.0f;  // synth's convention: 90 a true profile, less turned to the camera
  float confidence = 0;   // 0: the visible eye was not found, the prior
};

// The yaw from the visible outer canthus behind the nasion (lm: canonical points so far).
ProfileYaw estimateYaw(const ProfileOutline& c, const ProfileMidline& m, const Landmarks2D& lm,
                       bool left_side, const ProfileOptions& o);

}  // namespace ph::internal
