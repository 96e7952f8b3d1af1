#include "landmarks/internal/cv_image.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

namespace ph::internal {
namespace {

// photohead's own Lab conversion against OpenCV's, the reference, on random colours.
TEST(RgbToLab, MatchesOpenCv) {
  cv::Mat rgb8(64, 64, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(rgb8, cv::RNG::UNIFORM, 0, 256);
  cv::Mat ours8, ref8;
  rgbToLab(rgb8, ours8);
  cv::cvtColor(rgb8, ref8, cv::COLOR_RGB2Lab);
  cv::Mat diff8;
  cv::absdiff(ours8, ref8, diff8);
  double max8 = 0;
  cv::minMaxLoc(diff8.reshape(1), nullptr, &max8);
  EXPECT_LE(max8, 2.0);

  cv::Mat rgbf;
  rgb8.convertTo(rgbf, CV_32FC3, 1.0 / 255.0);
  cv::Mat oursf, reff;
  rgbToLab(rgbf, oursf);
  cv::cvtColor(rgbf, reff, cv::COLOR_RGB2Lab);
  double maxf = 0;
  cv::Mat difff = cv::abs(oursf - reff);
  cv::minMaxLoc(difff.reshape(1), nullptr, &maxf);
  EXPECT_LE(maxf, 0.5);
  // In place, as the jaw snap calls it.
  cv::Mat inplace = rgbf.clone();
  rgbToLab(inplace, inplace);
  EXPECT_EQ(cv::norm(inplace, oursf, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace ph::internal
