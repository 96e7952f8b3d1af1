#pragma once
// Geometry on the 68 points of a front photo: jaw snapping, FDP derivation, face quality.
// Internal to photohead_landmarks.

#include <opencv2/core.hpp>
#include <vector>

#include "core/landmarks.h"
#include "landmarks/front_landmarks.h"

namespace ph::internal {

// Band and chain of the jaw snap; lengths are fractions of the outer-eye-corner distance.
struct JawSnapParams {
  float search_in = 0.0f;
  float search_out = 0.15f;
  float max_shift = 0.15f;
  int first_point = 5;  // points first_point..last_point are snapped
  int last_point = 11;
};
struct JawSnapResult {
  float mean_shift = 0.0f;  // mean |move| of the snapped points, inter-ocular units
  float mean_edge = 0.0f;   // mean edge score under the snapped points, in [0, 1]
};

// Moves jaw points along their contour normal onto the face outline (front_jaw.cpp).
// rgb: the photo or a scaled copy, in the same pixel frame as pts; pts: 68 points, updated in
// place; conf: 68, raised where a clear edge supports a point.
JawSnapResult refineJaw(const cv::Mat& rgb, std::vector<Vec2f>& pts, std::vector<float>& conf,
                        const JawSnapParams& params);

// The 3D model estimateHeadPose fits: the template head's rigid iBUG points, mm, x the
// subject's left, y down, z away from the camera.
struct PoseModelPoint {
  int ibug;
  Vec3f mm;
};
std::vector<PoseModelPoint> poseModel();

// FDP feature points covered by the 68 points, plus pupils 3.5/3.6 (dark-blob search in the
// eye when find_pupils, else the eye-contour centre).
Landmarks2D fdpFromIbug(const cv::Mat& rgb, const std::vector<Vec2f>& pts,
                        const std::vector<float>& conf, bool find_pupils);

// Pupil (iris centre) inside the eye contour eye6 (6 iBUG eye points); *confidence in [0, 1].
Vec2f findPupil(const cv::Mat& gray, const std::vector<Vec2f>& eye6, float* confidence);

FaceQuality faceQuality(const cv::Mat& rgb, const std::vector<Vec2f>& pts, const HeadPose& pose,
                        int min_face_px);

}  // namespace ph::internal
