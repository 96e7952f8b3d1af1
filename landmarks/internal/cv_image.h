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

}  // namespace ph::internal
