#pragma once
// The landmark net's check of a detector candidate, and the face-sized work copy of the photo
// that the front stage runs the net on. Internal to photohead_landmarks.

#include <functional>
#include <opencv2/core.hpp>
#include <vector>

#include "landmarks/front_landmarks.h"

namespace ph::internal {

// The face region the landmark model works on: a copy of the photo around the face, scaled so
// the detector box is about kWorkFacePx wide. Mirroring and jitter then cost little even on a
// 12-megapixel photo.
constexpr float kWorkFacePx = 160.0f;

struct WorkImage {
  cv::Mat rgb, rgb_mirrored;  // rgb_mirrored only when asked for
  cv::Point2f origin;         // image position of work pixel (0, 0)'s corner
  float scale = 1.0f;         // work pixels per image pixel
  cv::Point2f toImage(cv::Point2f p) const { return origin + p * (1.0f / scale); }
  cv::Point2f toWork(cv::Point2f p) const { return (p - origin) * scale; }
};

WorkImage makeWorkImage(const cv::Mat& rgb, const FaceDetection& face, bool mirrored = true);

// 68 points (iBUG order, work pixels) for a square crop of `side` centred at `center`.
using FitSquare =
    std::function<std::vector<cv::Point2f>(const cv::Mat& rgb, cv::Point2f center, float side)>;

// Fills candidate.confirmed / drift / eye_distance / rejected / first_crop_points
// (FaceConfirmOptions). crop_scale: FrontLandmarksOptions::crop_scale, the first crop's side
// over the detector box's.
void confirmFace(const FitSquare& fit, const cv::Mat& rgb, const FaceConfirmOptions& options,
                 float crop_scale, FaceCandidate& candidate);

// BlazeFace's nose tip off the midpoint of its tragion points, over their distance (0 without
// key points): FaceConfirmOptions::turned_nose_offset.
float noseOffset(const FaceDetection& detection);

// Picks the subject among search.candidates' confirmed faces (FrontLandmarksOptions: prominence,
// comparable faces, min_face_fraction, min_face_px) and sets their prominence, search.main and
// search.status. No confirmed face gives NO_FACE.
void chooseFace(const FrontLandmarksOptions& options, int width, int height, FaceSearch& search);

}  // namespace ph::internal
