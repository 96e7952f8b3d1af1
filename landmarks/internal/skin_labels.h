#pragma once
// Internal to photohead_landmarks: skin pixels of a head mask by a colour model learnt from the
// face's own cheek, shared by the profile's labels and eye search and the front's skin mask.

#include <opencv2/core.hpp>
#include <optional>
#include <span>

#include "landmarks/profile_options.h"

namespace ph::internal {

// Intensity and chromaticity (r, g over their sum): shading scales a surface's colour, which
// keeps its chromaticity but not its Lab chroma.
struct SkinColour {
  float i = 0;                       // (R + G + B) / 3, 0..255
  float r = 1.0f / 3, g = 1.0f / 3;  // grey's for black, which has no chromaticity
};
SkinColour colourOf(const cv::Vec3b& p);

struct SkinModel {
  SkinColour median;
  float sr = 1, sg = 1;  // robust spreads of r and g
};

// The skin colour of this photo: medians and spreads (1.4826 median absolute deviations, at
// least `min_spread`) of the masked pixels (mask CV_8U, non-zero inside) in the reference
// windows; none with fewer than `min_pixels` of them.
std::optional<SkinModel> learnSkin(const cv::Mat& rgb, const cv::Mat& mask,
                                   std::span<const cv::Rect> windows, int min_pixels,
                                   float min_spread);

// Whether a pixel's colour is the model's skin (ProfileLabelOptions' chromaticity and lightness
// bounds).
bool isSkin(const SkinColour& q, const SkinModel& skin, const ProfileLabelOptions& o);

// The face's skin among `candidates` (CV_8U, 255 on skin-coloured pixels of the mask): the
// largest part, the parts within `reach_px` of it and those of at least
// ProfileLabelOptions::min_skin_part of its area (skin-like clutter joined to the head apart
// from the face is not skin). CV_8U, 255 on skin; all zero without any part.
cv::Mat faceSkinParts(const cv::Mat& candidates, int reach_px, const ProfileLabelOptions& o);

}  // namespace ph::internal
