#pragma once
// ph::Image <-> cv::Mat helpers, internal to photohead_landmarks.

#include <opencv2/core.hpp>

#include "core/image.h"

namespace ph::internal {

// 3-channel RGB of any 1/3/4-channel image; for RGB input a read-only view of its pixels.
cv::Mat toRgbMat(const Image& image);
// 8-bit gray, downscaled so the longer side is at most max_side (0: no limit);
// *to_image receives image pixels per returned pixel.
cv::Mat toGrayMat(const Image& image, int max_side, float* to_image);

// CIE Lab (D65) of sRGB, with cv::cvtColor(COLOR_RGB2Lab)'s value conventions: CV_32FC3 input
// in 0..1 gives L 0..100 and a, b about -128..127; CV_8UC3 gives L * 255 / 100, a + 128, b + 128.
// OpenCV's own conversion builds its tables with software floats on first use (~30 ms per
// process), more than the small regions photohead converts.
void rgbToLab(const cv::Mat& rgb, cv::Mat& lab);

}  // namespace ph::internal
