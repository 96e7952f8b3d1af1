#pragma once
// Profile photo (yaw about 90 degrees): head silhouette and profile feature points.
//
// Stages (landmarks/internal/profile_stages.h): segmentation, view checks and facing, the
// canonical outline, midline points, side points. The person's facing direction is decided
// first and the work is done on a canonical copy
// whose face points to +x; results are mapped back to the photo's own pixels. The head, hair
// and neck are segmented with GrabCut seeded by skin colour (and the profile-face cascade when
// it fires), then refined at full resolution in a band around the edge. Feature points are
// read from the front part of the outline (extrema and deepest points between them, with the
// same anatomical definitions as synth/synth.h's ground truth); points that have no silhouette
// signature (mouth corner, jaw angle, ear) come from local appearance with anthropometric
// priors, and carry low confidences.
//
// Landmark ids (positions are photo pixels: x along the person's z axis, y down):
//   fdp.11.4 top of skull, fdp.11.1 hairline (only where a skin/hair change is seen),
//   profile.forehead, profile.glabella, profile.nasion, fdp.9.3 nose tip, profile.subnasale,
//   fdp.8.1 / fdp.8.2 upper / lower lip midpoints, profile.stomion, fdp.2.10 chin,
//   fdp.2.1 menton, fdp.11.6 back of skull, profile.neck_front, profile.neck_back,
//   and on the visible side (left: the face points to the image's left, as seen from the
//   person's left; right otherwise): mouth corner fdp.8.3 / 8.4, jaw angle fdp.2.13 / 2.14,
//   ear fdp.10.1 / 10.2 (top), 10.3 / 10.4 (back), 10.5 / 10.6 (lobe bottom),
//   10.9 / 10.10 (upper contact with the face), profile.ear_center, and, where the eye white
//   and the brow hair are seen, the outer eye corner ibug.45 / ibug.36 and the brow's rear end
//   ibug.26 / ibug.17.

#include <string>
#include <vector>

#include "core/error.h"
#include "core/image.h"
#include "core/landmarks.h"
#include "core/types.h"
#include "landmarks/profile_options.h"

namespace ph {

// What an outline point lies on: the fit uses skin points as silhouette, hair points (the hair's
// outline, not the skull's) and others (clothing, a collar, a hand) not.
enum class OutlineLabel : uint8_t { kSkin = 0, kHair = 1, kOther = 2 };

struct ProfileResult {
  Landmarks2D landmarks;                 // photo pixels, ids above
  Raster<uint8_t> mask;                  // photo size; 255 on head, hair and neck
  bool facing_left = true;               // the face points to the photo's left (-x)
  float segmentation_confidence = 0.0f;  // 0..1
  float head_height_px = 0.0f;           // top of skull to menton
  std::vector<Vec2f>
      outline;  // photo pixels: the front outline from the top of the head to the neck
  std::vector<OutlineLabel> outline_labels;  // per `outline` point
  // Photo size; 255 on the part of `mask` labelled skin (face, ears, neck), 0 on hair and
  // everything else. Labelled by a colour model learnt from the face's own skin.
  Raster<uint8_t> skin_mask;
  // The profile's yaw as synth/ defines it (90: a true profile, less: turned towards the
  // camera), estimated from the visible eye's position behind the nasion; `yaw_confidence`
  // 0 when the eye was not seen and `yaw_deg` is the 90-degree prior.
  float yaw_deg = 90.0f;
  float yaw_confidence = 0.0f;
};

// The result as JSON text: {"view":"profile","facing":"left"|"right","segmentation_confidence",
// "head_height_px","yaw_deg","yaw_confidence","landmarks":{id:{x,y,confidence}},
// "outline":[[x,y]...],"outline_labels":["skin"|"hair"|"other"...]}.
std::string profileResultJson(const ProfileResult& result, bool include_outline = true);

// Errors: INVALID_ARGUMENT (options or an empty image), NO_HEAD, WRONG_VIEW, HEAD_CROPPED,
// ASSET_MISSING only when use_cascade is set and the cascade is not installed.
Expected<ProfileResult> detectProfile(const Image& image, const ProfileOptions& options = {});

// The head (with hair and neck) segmented from the background in any view, by the same
// skin-seeded GrabCut as detectProfile but without its view checks. `seeds` (image pixels, e.g.
// the front face box) mark where the head is. Errors: INVALID_ARGUMENT, NO_HEAD.
Expected<Raster<uint8_t>> segmentHead(const Image& image, const ProfileOptions& options,
                                      const std::vector<Eigen::AlignedBox2f>& seeds);

}  // namespace ph
