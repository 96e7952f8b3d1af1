#include "landmarks/internal/cv_image.h"

#include <algorithm>
#include <array>
#include <cmath>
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

namespace {

float srgbToLinear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

float labF(float t) { return t > 0.008856f ? std::cbrt(t) : 7.787f * t + 16.0f / 116.0f; }

// Linear RGB -> L, a, b.
cv::Vec3f linearToLab(float r, float g, float b) {
  const float x = (0.412453f * r + 0.357580f * g + 0.180423f * b) / 0.950456f;
  const float y = 0.212671f * r + 0.715160f * g + 0.072169f * b;
  const float z = (0.019334f * r + 0.119193f * g + 0.950227f * b) / 1.088754f;
  const float fx = labF(x), fy = labF(y), fz = labF(z);
  const float l = y > 0.008856f ? 116.0f * fy - 16.0f : 903.3f * y;
  return cv::Vec3f(l, 500.0f * (fx - fy), 200.0f * (fy - fz));
}

}  // namespace

void rgbToLab(const cv::Mat& rgb, cv::Mat& lab) {
  CV_Assert(rgb.type() == CV_8UC3 || rgb.type() == CV_32FC3);
  cv::Mat out(rgb.size(), rgb.type());
  if (rgb.type() == CV_8UC3) {
    static const std::array<float, 256> linear = [] {
      std::array<float, 256> t{};
      for (int i = 0; i < 256; ++i) t[size_t(i)] = srgbToLinear(float(i) / 255.0f);
      return t;
    }();
    for (int y = 0; y < rgb.rows; ++y)
      for (int x = 0; x < rgb.cols; ++x) {
        const cv::Vec3b p = rgb.at<cv::Vec3b>(y, x);
        const cv::Vec3f v = linearToLab(linear[p[0]], linear[p[1]], linear[p[2]]);
        out.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uint8_t>(v[0] * 255.0f / 100.0f),
                                            cv::saturate_cast<uint8_t>(v[1] + 128.0f),
                                            cv::saturate_cast<uint8_t>(v[2] + 128.0f));
      }
  } else {
    for (int y = 0; y < rgb.rows; ++y)
      for (int x = 0; x < rgb.cols; ++x) {
        const cv::Vec3f p = rgb.at<cv::Vec3f>(y, x);
        out.at<cv::Vec3f>(y, x) = linearToLab(srgbToLinear(std::clamp(p[0], 0.0f, 1.0f)),
                                              srgbToLinear(std::clamp(p[1], 0.0f, 1.0f)),
                                              srgbToLinear(std::clamp(p[2], 0.0f, 1.0f)));
      }
  }
  lab = out;
}

}  // namespace ph::internal
