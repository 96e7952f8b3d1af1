#pragma once
// Skin of a front head mask: the face's own colour, learnt below the eyes, labels the mask's
// pixels, so that the fit can tell the head's outline (cheeks, ears, jaw) from hair or a collar
// that hide it (FitView::skin).

#include "core/image.h"
#include "core/landmarks.h"
#include "landmarks/profile_options.h"

namespace ph {

// `image` and `mask` (>= 128 on the head, hair and neck) of the same size; `ibug` the 68 points
// in their pixels. 255 on the mask's skin-coloured pixels joined to the face (the profile
// labels' rule, ProfileLabelOptions); empty when the cheeks give no skin model (fewer than 68
// points, cheeks outside the mask or the photo) or the sizes differ.
Raster<uint8_t> frontSkinMask(const Image& image, const Raster<uint8_t>& mask,
                              const Landmarks2D& ibug, const ProfileLabelOptions& options = {});

}  // namespace ph
