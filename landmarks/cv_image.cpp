#include "landmarks/internal/cv_image.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>

namespace ph::internal {

cv::Mat toRgbMat(const Image& image) {
  cv::Mat src(image.height, image.width, CV_8UC(image.channels),
              const_cast<uint8_t*>(image.pixels.data()));
  cv::Mat rgb;
  if (image.channels == 3)
    rgb = src;  // a view, no copy: callers only read
  else if (image.channels == 4)
    cv::cvtColor(src, rgb, cv::COLOR_RGBA2RGB);
  else
    cv::cvtColor(src, rgb, cv::COLOR_GRAY2RGB);
  return rgb;
}

cv::Mat toGrayMat(const Image& image, int max_side, float* to_image) {
  cv::Mat src(image.height, image.width, CV_8UC(image.channels),
              const_cast<uint8_t*>(image.pixels.data()));
  cv::Mat gray;
  if (image.channels == 3)
    cv::cvtColor(src, gray, cv::COLOR_RGB2GRAY);
  else if (image.channels == 4)
    cv::cvtColor(src, gray, cv::COLOR_RGBA2GRAY);
  else
    gray = src.clone();
  const int side = std::max(image.width, image.height);
  *to_image = 1.0f;
  if (max_side > 0 && side > max_side) {
    const double s = double(max_side) / side;
    cv::resize(gray, gray, cv::Size(), s, s, cv::INTER_AREA);
    *to_image = float(image.width) / float(gray.cols);
  }
  return gray;
}

}  // namespace ph::internal
