#pragma once
// Front photo -> face box -> 68 iBUG landmarks -> MPEG-4 FDP feature points, with per-point
// confidence, head pose and a face quality score.

#include <memory>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/image.h"
#include "core/landmarks.h"
#include "landmarks/face_detector.h"

namespace ph {

// Head rotation from the 68 points and a generic 3D mean face, in degrees. yaw > 0: the subject
// turns towards their left (the nose moves to the image's right); pitch > 0: chin up;
// roll > 0: the head tilts clockwise in the image.
struct HeadPose {
  float yaw_deg = 0.0f;
  float pitch_deg = 0.0f;
  float roll_deg = 0.0f;
};

// Each score is in [0, 1], 1 = ideal; overall is their minimum.
struct FaceQuality {
  float face_width_px = 0.0f;  // outer jaw width (ibug 0..16), image pixels
  float sharpness = 0.0f;      // variance of the Laplacian on the face, normalised to a 256 px face
  float edge_width_px = 0.0f;  // Gaussian width of the strongest edges on that 256 px face; 0: none
  float mean_luma = 0.0f;      // mean face luma in [0, 1]
  float clipped_fraction = 0.0f;  // face pixels at 0..4 or 251..255
  float size_score = 0.0f;
  float blur_score = 0.0f;
  float exposure_score = 0.0f;
  float pose_score = 0.0f;
  float overall = 0.0f;
};

struct FrontLandmarksOptions {
  FaceDetectorOptions detector;  // see face_detector.h
  // Two faces count as "comparable" when the smaller box has at least this fraction of the
  // larger box's area; then MULTIPLE_FACES, unless pick_largest_face. In (0, 1].
  float comparable_face_area = 0.4f;
  bool pick_largest_face = false;
  // Faces narrower than this (detector box width, image pixels) give FACE_TOO_SMALL. The
  // landmark net sees 112 px crops; below ~64 px the jaw and eye points get unreliable.
  int min_face_px = 64;
  // |yaw| above this (degrees) gives WRONG_VIEW: the photo is not a front view.
  float max_yaw_deg = 30.0f;

  // Empty: photohead's FaceLandmark68Net. Else a cv::face::FacemarkLBF model file (e.g. a
  // user-supplied lbfmodel.yaml, 68 iBUG points) driven through the same Facemark interface.
  std::string facemark_lbf_model;

  // Refinements (see bench/landmarks.sh for what each buys).
  float crop_scale = 1.0f;     // first crop side / detector box side
  bool recrop = true;          // second pass on a crop placed from the first estimate
  float recrop_scale = 1.05f;  // re-crop side / landmark bounding-box side
  int recrop_passes = 1;       // re-crops in a row, each placed from the one before
  // Jittered crops are added on the final pass only (the first pass of a re-crop only places
  // the second crop); placement_single_crop also drops the mirrored crop there.
  bool placement_single_crop = true;
  bool mirror_average = true;   // average with the mirrored crop (left/right points swapped)
  int jitter_crops = 2;         // extra crops shifted/scaled by +-jitter_amount, averaged
  float jitter_amount = 0.03f;  // fraction of the crop side
  bool refine_jaw = true;       // snap jaw points to the face outline (landmarks/front_jaw.cpp)
  // Jaw snap band, inside and outside the net's jaw, and the cap on a point's move: fractions
  // of the outer-eye-corner distance. Outward only by default: on the bench renders the net's
  // lower jaw lies on or inside the outline, and inward edges are mostly the chin's own
  // shading (inward moves made a skin-coloured-background render worse). Points
  // jaw_first_point..16-jaw_first_point are snapped: further up, the cheek's outline meets
  // the ear and, on the shadow side, the neck's silhouette, which the snap mistook for it.
  float jaw_search_in = 0.0f;
  float jaw_search_out = 0.15f;
  float jaw_max_shift = 0.15f;
  int jaw_first_point = 5;
  bool find_pupils = true;  // FDP 3.5/3.6 by a dark-blob search, else the eye centre

  Status check() const;
};

struct FrontLandmarks {
  FaceDetection face;                    // the face used
  int faces_found = 0;                   // all faces the detector reported
  int face_index = 0;                    // index of `face` in all_faces
  std::vector<FaceDetection> all_faces;  // most confident first
  Landmarks2D ibug;                      // 68 entries "ibug.0".."ibug.67", in order, image pixels
  Landmarks2D fdp;                       // "fdp.G.I" points derived from the 68 and the image
  HeadPose pose;
  FaceQuality quality;
  double detect_ms = 0.0;     // wall time of face detection
  double landmarks_ms = 0.0;  // wall time of everything after detection
};

// Errors: INVALID_ARGUMENT, ASSET_MISSING/ASSET_CORRUPT (models), NO_FACE, MULTIPLE_FACES,
// FACE_TOO_SMALL, WRONG_VIEW.
class FrontLandmarker {
 public:
  static Expected<FrontLandmarker> load(const FrontLandmarksOptions& options = {});
  Expected<FrontLandmarks> run(const Image& image);
  const FrontLandmarksOptions& options() const;

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

// One-shot convenience: loads the models and runs once.
Expected<FrontLandmarks> detectFrontLandmarks(const Image& image,
                                              const FrontLandmarksOptions& options = {});

// The FDP points derived from 68 iBUG points (e.g. after a reviewer corrected some), as
// FrontLandmarks::fdp: `ibug` holds "ibug.0".."ibug.67" in any order, pixels of `image`.
// Errors: INVALID_ARGUMENT when a point is missing.
Expected<Landmarks2D> fdpFromIbug(const Image& image, const Landmarks2D& ibug,
                                  bool find_pupils = true);

// The iBUG index that the mirror image of point i lands on (e.g. 36 <-> 45).
int ibugMirror(int index);
// 68 points (image pixels, iBUG order) -> head pose, using a generic mean face and a pinhole
// camera with focal length = max(width, height) of the image.
HeadPose estimateHeadPose(const std::vector<Vec2f>& ibug68, int image_width, int image_height);

}  // namespace ph
