#pragma once
// Fast downscaling of large photos for the front pipeline. Internal to photohead_landmarks.

#include <opencv2/core.hpp>

namespace ph::internal {

// src resized to `size`. Same result class as cv::INTER_AREA (a box average), but for large
// factors (a 12-megapixel photo to a 256 px detector input: 74 ms with INTER_AREA on one
// thread) it first samples bilinearly down to 4x the target and box-averages from there
// (~3 ms): each output pixel still averages 4x4 bilinear samples, enough against aliasing
// on camera photos. Upscaling and small factors use INTER_LINEAR / INTER_AREA directly.
void resizeDown(const cv::Mat& src, cv::Mat& dst, cv::Size size);

}  // namespace ph::internal
