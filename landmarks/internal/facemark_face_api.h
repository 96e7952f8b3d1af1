#pragma once
// cv::face::Facemark adapter for photohead's FaceLandmark68Net, so the front pipeline can drive
// it and any other Facemark (e.g. cv::face::FacemarkLBF with a user lbfmodel.yaml) the same way.

#include <opencv2/core.hpp>
#include <opencv2/face/facemark.hpp>
#include <optional>
#include <vector>

#include "landmarks/landmark68_net.h"

namespace ph::internal {

// Square crop of side `side` (image pixels) centred at `center`, resampled to size x size RGB;
// pixels outside the image are black, as face-api pads its crops. Coordinates are continuous
// with the origin at the top-left pixel's corner.
cv::Mat cropSquare(const cv::Mat& rgb, cv::Point2f center, float side, int size);

class FacemarkFaceApi : public cv::face::Facemark {
 public:
  FacemarkFaceApi() = default;
  explicit FacemarkFaceApi(Landmark68Net net) : net_(std::move(net)) {}

  // `model`: path of face_landmark_68_model-weights_manifest.json; empty = the asset cache.
  // Throws cv::Exception on failure, as Facemark implementations do.
  void loadModel(cv::String model) override;

  // image: CV_8UC3 RGB. faces: std::vector<cv::Rect> or std::vector<cv::Rect2f>-compatible
  // (Mat of 4 ints). landmarks: std::vector<std::vector<cv::Point2f>>, 68 per face. Each face
  // is cropped as face-api does: the box padded to a square about its centre.
  bool fit(cv::InputArray image, cv::InputArray faces, cv::OutputArrayOfArrays landmarks) override;

  // The same for one square crop with sub-pixel placement (no rounding of the box).
  std::vector<cv::Point2f> fitSquare(const cv::Mat& rgb, cv::Point2f center, float side) const;

 private:
  std::optional<Landmark68Net> net_;
};

}  // namespace ph::internal
