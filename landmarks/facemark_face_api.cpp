#include "landmarks/internal/facemark_face_api.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

namespace ph::internal {

cv::Mat cropSquare(const cv::Mat& rgb, cv::Point2f center, float side, int size) {
  const float a = side / float(size);  // image pixels per crop pixel
  const float ox = center.x - 0.5f * side, oy = center.y - 0.5f * side;
  // Crop pixel index j has its centre at ox + a * (j + 0.5) in corner-origin coordinates, that
  // is source index ox + a * (j + 0.5) - 0.5.
  cv::Mat out;
  // Pre-blur when shrinking a lot: bilinear sampling alone would alias fine texture. Only the
  // crop's own region is blurred (the source may be a 12-megapixel photo).
  if (a > 2.0f) {
    const cv::Rect roi = cv::Rect(cv::Point(int(std::floor(ox)) - 4, int(std::floor(oy)) - 4),
                                  cv::Size(int(side) + 10, int(side) + 10)) &
                         cv::Rect(0, 0, rgb.cols, rgb.rows);
    if (roi.area() > 0) {
      cv::Mat blurred;
      const double sigma = 0.5 * std::sqrt(double(a) * a - 1.0);
      cv::GaussianBlur(rgb(roi), blurred, cv::Size(), sigma);
      cv::Matx23f m(a, 0, ox - roi.x + 0.5f * a - 0.5f, 0, a, oy - roi.y + 0.5f * a - 0.5f);
      cv::warpAffine(blurred, out, m, cv::Size(size, size), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                     cv::BORDER_CONSTANT, cv::Scalar::all(0));
      return out;
    }
  }
  cv::Matx23f m(a, 0, ox + 0.5f * a - 0.5f, 0, a, oy + 0.5f * a - 0.5f);
  cv::warpAffine(rgb, out, m, cv::Size(size, size), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                 cv::BORDER_CONSTANT, cv::Scalar::all(0));
  return out;
}

void FacemarkFaceApi::loadModel(cv::String model) {
  auto net = model.empty() ? Landmark68Net::load() : Landmark68Net::loadFrom(std::string(model));
  if (!net) CV_Error(cv::Error::StsError, net.error().toString());
  net_ = std::move(*net);
}

std::vector<cv::Point2f> FacemarkFaceApi::fitSquare(const cv::Mat& rgb, cv::Point2f center,
                                                    float side) const {
  CV_Assert(net_.has_value() && rgb.type() == CV_8UC3);
  const int n = Landmark68Net::kInputSize;
  cv::Mat crop = cropSquare(rgb, center, side, n);
  if (!crop.isContinuous()) crop = crop.clone();
  const auto pts = net_->predict(crop.ptr<uint8_t>());
  std::vector<cv::Point2f> out(pts.size());
  const float a = side / float(n);
  for (size_t i = 0; i < pts.size(); ++i)
    out[i] = cv::Point2f(center.x - 0.5f * side + a * pts[i].x(),
                         center.y - 0.5f * side + a * pts[i].y());
  return out;
}

bool FacemarkFaceApi::fit(cv::InputArray image, cv::InputArray faces,
                          cv::OutputArrayOfArrays landmarks) {
  if (!net_) return false;
  const cv::Mat rgb = image.getMat();
  std::vector<cv::Rect> rects;
  faces.getMat().copyTo(rects);
  std::vector<std::vector<cv::Point2f>> all;
  for (const cv::Rect& r : rects) {
    const cv::Point2f c(r.x + 0.5f * r.width, r.y + 0.5f * r.height);
    all.push_back(fitSquare(rgb, c, float(std::max(r.width, r.height))));
  }
  landmarks.create(int(all.size()), 1, CV_32FC2);
  for (size_t i = 0; i < all.size(); ++i) {
    landmarks.create(int(all[i].size()), 1, CV_32FC2, int(i));
    cv::Mat(all[i]).copyTo(landmarks.getMat(int(i)));
  }
  return !all.empty();
}

}  // namespace ph::internal
