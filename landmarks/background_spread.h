#pragma once
// How busy a photo's background is next to a head mask: a segmentation's outline is as
// trustworthy as the background it was cut from is plain (ModelFit's silhouette noise per view,
// PipelineOptions::silhouette_trust).

#include <optional>

#include "core/error.h"
#include "core/image.h"
#include "core/types.h"

namespace ph {

struct BackgroundSpreadOptions {
  // The band outside the mask that is sampled, as distances from the mask in units of the
  // mask's size (the square root of its area): near enough to be what the outline was cut
  // against, clear of the outline's own blur.
  float band_inner = 0.02f;
  float band_outer = 0.08f;
  int min_samples = 50;  // fewer band pixels inside the photo: no figure
  Status check() const;
};

// The robust colour spread of the photo's pixels in the band outside `mask` (>= 128 inside):
// the root sum over R, G, B of the squared 1.4826 x median absolute deviation, in 8-bit levels
// (a greyscale photo counts its level in each channel). About the noise level on a plain wall,
// tens on a photographic or cluttered one. `mask` may be smaller than `photo` (a segmentation
// copy at the same aspect): it is mapped onto it. Mask rows below `last_row` (mask pixels; the
// chin's, say) are not sampled: shoulders and clothes are beside the neck, not the face and
// skull. nullopt when the mask is empty or the band holds fewer than min_samples pixels.
std::optional<float> backgroundSpread(const Image& photo, const Raster<uint8_t>& mask,
                                      const BackgroundSpreadOptions& options = {},
                                      std::optional<float> last_row = std::nullopt);

}  // namespace ph
