#pragma once
// Geometry on the 68 points of a front photo: jaw snapping, FDP derivation, face quality.
// Internal to photohead_landmarks.

#include <opencv2/core.hpp>
#include <vector>

#include "core/landmarks.h"
#include "landmarks/front_landmarks.h"

namespace ph::internal {

// Moves jaw points 0..16 along their contour normal onto the strongest nearby luminance edge
// (the face outline). pts: 68 image points, updated in place; conf: 68, updated in place.
void refineJaw(const cv::Mat& rgb, std::vector<Vec2f>& pts, std::vector<float>& conf);

// FDP feature points covered by the 68 points, plus pupils 3.5/3.6 (dark-blob search in the
// eye when find_pupils, else the eye-contour centre).
Landmarks2D fdpFromIbug(const cv::Mat& rgb, const std::vector<Vec2f>& pts,
                        const std::vector<float>& conf, bool find_pupils);

// Pupil (iris centre) inside the eye contour eye6 (6 iBUG eye points); *confidence in [0, 1].
Vec2f findPupil(const cv::Mat& gray, const std::vector<Vec2f>& eye6, float* confidence);

FaceQuality faceQuality(const cv::Mat& rgb, const std::vector<Vec2f>& pts, const HeadPose& pose,
                        int min_face_px);

}  // namespace ph::internal
