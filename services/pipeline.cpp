#include "services/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>

#include "core/hash.h"
#include "core/image.h"
#include "gltf/gltf_scene.h"
#include "head/template_head.h"
#include "landmarks/front_skin.h"
#include "landmarks/profile_landmarks.h"
#include "render/renderer.h"
#include "rig/rig_gltf.h"
#include "services/internal/pipeline_stages.h"
#include "services/internal/plausibility.h"
#include "services/options_json.h"

namespace ph {

namespace fs = std::filesystem;
using Json = nlohmann::json;

Status HeadTopOptions::check() const {
  if (!(face_inset >= 0 && face_inset < 0.5f))
    return makeError(ErrorCode::kInvalidArgument, "head_top.face_inset must be in [0, 0.5)");
  if (cropped_rows < 0)
    return makeError(ErrorCode::kInvalidArgument, "head_top.cropped_rows must be >= 0");
  if (!(min_above_eyes >= 0) || !std::isfinite(min_above_eyes))
    return makeError(ErrorCode::kInvalidArgument, "head_top.min_above_eyes must be >= 0");
  if (!(confidence > 0 && confidence <= 1))
    return makeError(ErrorCode::kInvalidArgument, "head_top.confidence must be in (0, 1]");
  return {};
}

Status SilhouetteTrustOptions::check() const {
  if (!(plain_spread >= 0 && busy_spread > plain_spread) || !std::isfinite(busy_spread))
    return makeError(ErrorCode::kInvalidArgument,
                     "silhouette_trust: need 0 <= plain_spread < busy_spread");
  for (float f : {front_max_sigma_scale, profile_max_sigma_scale})
    if (!(f >= 1 && f <= 100))
      return makeError(ErrorCode::kInvalidArgument,
                       "silhouette_trust: the max sigma scales must be in [1, 100]");
  return band.check();
}

float SilhouetteTrustOptions::sigmaScale(std::optional<float> spread, bool profile) const {
  if (!spread) return 1.0f;
  const float t = std::clamp((*spread - plain_spread) / (busy_spread - plain_spread), 0.0f, 1.0f);
  return 1.0f + t * ((profile ? profile_max_sigma_scale : front_max_sigma_scale) - 1.0f);
}

Status QaOptions::check() const {
  if (!(reason_below >= 0 && reason_below <= 1) ||
      !(unregistered_profile >= 0 && unregistered_profile <= 1) ||
      !(unconfirmed_profile >= 0 && unconfirmed_profile <= 1))
    return makeError(
        ErrorCode::kInvalidArgument,
        "qa.reason_below, qa.unregistered_profile and qa.unconfirmed_profile must be in "
        "[0, 1]");
  for (double span :
       {landmark_span, seam_span, photo_agreement_span, silhouette_span, quality_span_mm})
    if (!(span > 0) || !std::isfinite(span))
      return makeError(ErrorCode::kInvalidArgument, "qa score spans must be positive");
  for (double v : {landmark_full, seam_full, photo_agreement_full, silhouette_zero,
                   error_intercept_mm, error_per_face_departure_mm, error_per_landmark_rel,
                   error_per_eye_offset_mm, error_per_mouth_gap, quality_full_mm})
    if (!std::isfinite(v))
      return makeError(ErrorCode::kInvalidArgument, "qa bounds must be finite");
  PH_RETURN_IF_ERROR(plausibility.check());
  return eyes.check();
}

Status PipelineOptions::check() const {
  if (texture_size != 1024 && texture_size != 2048 && texture_size != 4096)
    return makeError(ErrorCode::kInvalidArgument, "--texture-size must be 1024, 2048 or 4096");
  if (threads < 1 || threads > 64)
    return makeError(ErrorCode::kInvalidArgument, "--threads must be 1..64");
  if (decode_dimension < 0)
    return makeError(ErrorCode::kInvalidArgument, "decode_dimension must be >= 0");
  if (segmentation_rows < 200)
    return makeError(ErrorCode::kInvalidArgument, "segmentation_rows must be >= 200");
  if (max_pixels <= 0) return makeError(ErrorCode::kInvalidArgument, "max_pixels must be positive");
  if (!(front_mask_min_face_share >= 0 && front_mask_min_face_share <= 1))
    return makeError(ErrorCode::kInvalidArgument, "front_mask_min_face_share must be in [0, 1]");
  if (!(greyscale_max_spread >= 0 && greyscale_max_spread < 255))
    return makeError(ErrorCode::kInvalidArgument, "greyscale_max_spread must be in [0, 255)");
  if (!(blank_max_luma_sd >= 0 && blank_max_luma_sd < 128))
    return makeError(ErrorCode::kInvalidArgument, "blank_max_luma_sd must be in [0, 128)");
  if (thumbnail_size < 32 || thumbnail_size > 4096)
    return makeError(ErrorCode::kInvalidArgument, "thumbnail_size must be 32..4096");
  if (jpeg_quality < 1 || jpeg_quality > 100)
    return makeError(ErrorCode::kInvalidArgument, "jpeg_quality must be 1..100");
  for (const std::string& id : front_fit_fdp)
    if (id.rfind("fdp.", 0) != 0)
      return makeError(ErrorCode::kInvalidArgument,
                       "front_fit_fdp holds FDP ids (fdp.G.I), not '" + id + "'");
  PH_RETURN_IF_ERROR(head_top.check());
  PH_RETURN_IF_ERROR(silhouette_trust.check());
  PH_RETURN_IF_ERROR(qa.check());
  PH_RETURN_IF_ERROR(front.check());
  PH_RETURN_IF_ERROR(profile.check());
  PH_RETURN_IF_ERROR(fit.check());
  PH_RETURN_IF_ERROR(model_fit.check());
  PH_RETURN_IF_ERROR(rig.check());
  TextureBuilderOptions tex = texture;
  tex.atlas.size = texture_size;
  PH_RETURN_IF_ERROR(tex.check());
  return {};
}

std::string PipelineOptions::fingerprint() const {
  PipelineOptions o = *this;
  o.threads = 1;
  o.decode_dimension = decodeDimension();
  o.texture.atlas.size = texture_size;
  Fnv1a64 h;
  h.add(pipelineOptionsToJson(o).dump());
  return "options-" + h.hex();
}

namespace {
using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}
}  // namespace

struct Pipeline::Impl {
  PipelineOptions options;
  TemplateHead head;
  FitTemplate fit_template;
  ShapeModel shape_model;  // loaded when PipelineOptions::shape_prior is on
  std::unique_ptr<FrontLandmarker> landmarker;
  std::unique_ptr<TextureBuilder> texture_builder;
  services_internal::HeadLayout layout;  // what the plausibility checks measure
  Json setup_ms;  // one-off cost of create(), per step; a batch pays it once per worker
};

Pipeline::Pipeline() : impl_(std::make_unique<Impl>()) {}
Pipeline::Pipeline(Pipeline&&) noexcept = default;
Pipeline& Pipeline::operator=(Pipeline&&) noexcept = default;
Pipeline::~Pipeline() = default;
const PipelineOptions& Pipeline::options() const { return impl_->options; }

Expected<Pipeline> Pipeline::create(const PipelineOptions& options) {
  PH_RETURN_IF_ERROR(options.check());
  // One head runs on `threads` threads; OpenCV's pool follows (0 disables it).
  cv::setNumThreads(options.threads == 1 ? 0 : options.threads);
  Pipeline p;
  Impl& m = *p.impl_;
  m.options = options;
  auto t = Clock::now();
  auto head = loadTemplateHead();
  if (!head) return head.error();
  m.head = std::move(*head);
  m.setup_ms["template"] = msSince(t);
  t = Clock::now();
  m.fit_template = makeFitTemplate(m.head);
  m.setup_ms["fit_template"] = msSince(t);
  const bool has_model = options.shape_prior != PipelineOptions::ShapePrior::kOff;
  if (has_model) {
    t = Clock::now();
    auto model = loadShapeModel();
    if (!model) return model.error();
    m.shape_model = std::move(*model);
    m.setup_ms["shape_model"] = msSince(t);
  }
  m.layout = services_internal::headLayout(m.head, has_model ? &m.shape_model : nullptr);
  t = Clock::now();
  FrontLandmarksOptions front = options.front;
  front.pick_largest_face = options.pick_largest_face;
  auto lm = FrontLandmarker::load(front);
  if (!lm) return lm.error();
  m.landmarker = std::make_unique<FrontLandmarker>(std::move(*lm));
  m.setup_ms["landmark_models"] = msSince(t);
  t = Clock::now();
  TextureBuilderOptions tex = options.texture;
  tex.atlas.size = options.texture_size;
  auto builder = TextureBuilder::create(m.head, tex);
  if (!builder) return builder.error();
  m.texture_builder = std::make_unique<TextureBuilder>(std::move(*builder));
  m.setup_ms["texture_atlas"] = msSince(t);
  return p;
}

namespace {

using namespace services_internal;

Error inStage(const Error& e, const std::string& stage) {
  return Error{e.code, stage + ": " + e.message};
}

// Intrinsics from EXIF: pinhole when a 35 mm-equivalent focal length is known.
Camera intrinsicsFor(const Image& img, const ImageInfo& info) {
  Camera cam;
  cam.width = img.width;
  cam.height = img.height;
  cam.cx = img.width * 0.5f;
  cam.cy = img.height * 0.5f;
  if (info.focal_length_35mm > 0) {
    cam.projection = Projection::kPinhole;
    cam.fx = cam.fy = Camera::focalPixelsFrom35mm(info.focal_length_35mm, img.width, img.height);
  }
  return cam;
}

// How thumbnails look: a light grey backdrop, the head filling 90% of the frame, 2x2 samples
// per pixel; the mouth cavity, which has no texture, in a dark red.
constexpr float kThumbnailFill = 0.9f;
constexpr int kThumbnailSupersample = 2;
const Vec3f kThumbnailBackground(0.92f, 0.92f, 0.94f);
const Vec3f kMouthCavityColor(0.25f, 0.06f, 0.06f);

// The textured head as a reviewer sees it, framed on the mesh bounds.
Expected<Image> thumbnail(const Mesh& mesh, const Image& skin, const Image& eyes, float yaw_deg,
                          int size) {
  const Eigen::AlignedBox3f box = mesh.bounds();
  const float extent = box.sizes().maxCoeff();
  Camera cam = Camera::orbitOrthographic(yaw_deg, 0, box.center(), kThumbnailFill * size / extent,
                                         size, size);
  RenderOptions ro;
  ro.background = kThumbnailBackground;
  ro.supersample = kThumbnailSupersample;
  ro.part_materials.resize(mesh.partNames().size());
  for (size_t i = 0; i < mesh.partNames().size(); ++i) {
    const std::string& n = mesh.partNames()[i];
    if (n == "skin")
      ro.part_materials[i].texture = &skin;
    else if (n == "eye_l" || n == "eye_r")
      ro.part_materials[i].texture = &eyes;
    else if (n == "mouth_cavity")
      ro.part_materials[i].color = kMouthCavityColor;
  }
  auto r = renderMesh(mesh, cam, ro);
  if (!r) return r.error();
  return std::move(r->color);
}

// Segmentation (GrabCut) cost grows with the pixel count but its accuracy does not need more
// than about a thousand rows: it runs on a copy at most `max_rows` high.
struct Downscaled {
  Image image;
  float scale = 1.0f;  // downscaled / original pixels
};
Downscaled downscaleForSegmentation(const Image& img, int max_rows) {
  Downscaled d;
  if (img.height <= max_rows) {
    d.image = img;
    return d;
  }
  d.scale = float(max_rows) / float(img.height);
  const int w = std::max(1, int(std::lround(img.width * d.scale)));
  d.image = Image(w, max_rows, img.channels);
  const cv::Mat src(img.height, img.width, CV_8UC(img.channels),
                    const_cast<uint8_t*>(img.pixels.data()));
  cv::Mat dst(d.image.height, d.image.width, CV_8UC(img.channels), d.image.pixels.data());
  cv::resize(src, dst, dst.size(), 0, 0, cv::INTER_AREA);
  return d;
}

// A mask of the downscaled copy brought back to the photo's size (nearest neighbour).
Raster<uint8_t> upscaleMask(const Raster<uint8_t>& mask, int width, int height) {
  if (mask.width == width && mask.height == height) return mask;
  Raster<uint8_t> out(width, height, 0);
  const cv::Mat src(mask.height, mask.width, CV_8UC1, const_cast<uint8_t*>(mask.data.data()));
  cv::Mat dst(height, width, CV_8UC1, out.data.data());
  cv::resize(src, dst, dst.size(), 0, 0, cv::INTER_LINEAR);
  cv::threshold(dst, dst, 127, 255, cv::THRESH_BINARY);
  return out;
}

// ---- stages -----------------------------------------------------------------------------

// Decodes only the resolution the texture needs.
Expected<DecodedPhotos> decodePhotos(const fs::path& front_path, const fs::path& profile_path,
                                     const PipelineOptions& options) {
  ImageReadOptions read;
  read.max_pixels = options.max_pixels;
  read.max_needed_dimension = options.decodeDimension();
  DecodedPhotos d;
  auto front = readImage(front_path, read, &d.front_info);
  if (!front) return inStage(front.error(), "front photo");
  auto profile = readImage(profile_path, read, &d.profile_info);
  if (!profile) return inStage(profile.error(), "profile photo");
  d.front = std::move(*front);
  d.profile = std::move(*profile);
  return d;
}

Expected<FrontStage> detectFront(FrontLandmarker& landmarker, const DecodedPhotos& photos,
                                 const PipelineOptions& options,
                                 const LandmarkCorrections* corrections) {
  const Image& front = photos.front;
  auto lm = landmarker.run(front);
  if (!lm) return inStage(lm.error(), "front landmarks");
  FrontStage out;
  out.landmarks = std::move(*lm);
  out.fit_fdp = options.front_fit_fdp;  // + the reviewer's FDP points
  if (corrections == nullptr || corrections->front.empty()) {
    out.eyes = assessEyes(front, out.landmarks.ibug, options.qa.eyes);
    return out;
  }
  // Reviewer's points, from original to decoded pixels; corrected iBUG points re-derive the
  // FDPs and the pose, explicit FDP corrections then win.
  FrontLandmarks& l = out.landmarks;
  const float s = float(front.width) / float(std::max(1, photos.front_info.width));
  Landmarks2D ibug_fix, fdp_fix;
  for (const Landmark2D& c : corrections->front) {
    (ibugIndex(c.id) ? ibug_fix : fdp_fix).push_back(c);
    if (!ibugIndex(c.id)) out.fit_fdp.push_back(c.id);
    out.corrected.push_back(c.id);
  }
  if (!ibug_fix.empty()) {
    applyCorrections(ibug_fix, s, l.ibug);
    auto fdp = fdpFromIbug(front, l.ibug, options.front.find_pupils);
    if (!fdp) return inStage(fdp.error(), "landmark corrections");
    l.fdp = std::move(*fdp);
    std::vector<Vec2f> pts;
    for (const Landmark2D& p : l.ibug) pts.push_back(p.position);
    l.pose = estimateHeadPose(pts, front.width, front.height);
  }
  applyCorrections(fdp_fix, s, l.fdp);
  out.eyes = assessEyes(front, l.ibug, options.qa.eyes);
  return out;
}

// A view's silhouette trust from the background next to its head mask (`mask` a segmentation
// copy of `photo`; rows below `chin_row`, mask pixels, are not read).
SilhouetteTrust silhouetteTrust(const Image& photo, const Raster<uint8_t>& mask,
                                std::optional<float> chin_row, bool profile,
                                const SilhouetteTrustOptions& options) {
  SilhouetteTrust t;
  t.background_spread = backgroundSpread(photo, mask, options.band, chin_row);
  t.sigma_scale = options.sigmaScale(t.background_spread, profile);
  return t;
}

// Profile landmarks and head silhouette, detected on the segmentation copy.
Expected<ProfileStage> detectProfileView(const DecodedPhotos& photos,
                                         const PipelineOptions& options,
                                         const LandmarkCorrections* corrections) {
  const Image& profile = photos.profile;
  const Downscaled small = downscaleForSegmentation(profile, options.segmentation_rows);
  auto prof = detectProfile(small.image, options.profile);
  if (!prof) return inStage(prof.error(), "profile landmarks");
  ProfileStage out;
  out.result = std::move(*prof);
  for (Landmark2D& l : out.result.landmarks) l.position /= small.scale;
  out.result.head_height_px /= small.scale;
  if (corrections != nullptr && !corrections->profile.empty()) {
    applyCorrections(corrections->profile,
                     float(profile.width) / float(std::max(1, photos.profile_info.width)),
                     out.result.landmarks);
    for (const Landmark2D& c : corrections->profile) out.corrected.push_back(c.id);
  }
  out.mask_small = out.result.mask;  // for the fit and QA
  out.small_scale = small.scale;
  std::optional<float> chin_row;
  if (const Landmark2D* chin = findLandmark(out.result.landmarks, "fdp.2.1"))
    chin_row = chin->position.y() * small.scale;
  out.trust = silhouetteTrust(profile, out.mask_small, chin_row, true, options.silhouette_trust);
  out.result.mask = upscaleMask(out.result.mask, profile.width, profile.height);
  return out;
}

// The profile stage's error stands unless the fallback applies (PipelineOptions::
// front_only_fallback): then a profile stage without landmarks or mask.
Expected<ProfileStage> frontOnlyFallback(FrontLandmarker& landmarker, const DecodedPhotos& photos,
                                         const Error& profile_error,
                                         const PipelineOptions& options) {
  const ErrorCode c = profile_error.code;
  // The face search is skipped when even its most admitting outcome, a face turned away,
  // would not let this error fall back.
  if (frontOnlyReason(c, ErrorCode::kWrongView, {}, options) == FrontOnlyReason::kNone)
    return profile_error;
  auto search = landmarker.findFaces(photos.profile);
  if (!search) return profile_error;
  const ImageTones tones = measureTones(photos.profile);
  const FrontOnlyReason why = frontOnlyReason(c, search->status.code(), tones, options);
  if (why == FrontOnlyReason::kNone) return profile_error;
  ProfileStage out;
  out.fallback_error = profile_error.toString();
  if (why == FrontOnlyReason::kGreyscale)
    out.fallback_error += " (a greyscale photo: no skin colour to find the head by)";
  else if (why == FrontOnlyReason::kUnreadProfile)
    out.fallback_error += " (no face seen in the photo either: the outline could not be read)";
  return out;
}

// Share of the inner face points (iBUG 17..67, photo pixels) on the mask (at `scale`).
float faceShareInMask(const Raster<uint8_t>& mask, const Landmarks2D& ibug, float scale) {
  int in = 0, n = 0;
  for (size_t i = 17; i < ibug.size() && i < 68; ++i, ++n) {
    const int x = int(ibug[i].position.x() * scale), y = int(ibug[i].position.y() * scale);
    in += x >= 0 && y >= 0 && x < mask.width && y < mask.height && mask.at(x, y) >= 128;
  }
  return n > 0 ? float(in) / float(n) : 0.0f;
}

// Front head mask: silhouette term for the fit, texture mask and QA. Optional: a photo whose
// head cannot be segmented, or whose mask misses the face, is still built, without it.
FrontMask segmentFront(const Image& front, const FrontLandmarks& lm,
                       const PipelineOptions& options) {
  FrontMask out;
  if (!options.front_silhouette) return out;
  const FaceDetection& face = lm.face;
  const Downscaled small = downscaleForSegmentation(front, options.segmentation_rows);
  const Eigen::AlignedBox2f seed(face.min * small.scale, face.max * small.scale);
  auto seg = segmentHead(small.image, options.profile, {seed});
  if (seg && faceShareInMask(*seg, lm.ibug, small.scale) >= options.front_mask_min_face_share) {
    out.small = std::move(*seg);
    out.small_scale = small.scale;
    out.full = upscaleMask(out.small, front.width, front.height);
    std::optional<float> chin_row;
    if (lm.ibug.size() > 8) chin_row = lm.ibug[8].position.y() * small.scale;
    out.trust = silhouetteTrust(front, out.small, chin_row, false, options.silhouette_trust);
    if (options.front_silhouette_skin) {
      Landmarks2D ibug = lm.ibug;
      for (Landmark2D& l : ibug) l.position *= small.scale;
      out.skin_small = frontSkinMask(small.image, out.small, ibug, options.profile.labels);
    }
  }
  return out;
}

// The front view's fit inputs at scale `s` (segmentation copy / photo pixels). A head top
// found in the mask joins both the inputs and front.landmarks.fdp (photo pixels).
FitView frontFitView(const DecodedPhotos& photos, FrontStage& front, const FrontMask& mask, float s,
                     const PipelineOptions& options) {
  FrontLandmarks& lm = front.landmarks;
  FitView v;
  v.mask = mask.small;
  v.skin = mask.skin_small;  // FitView::skin
  v.silhouette_sigma_scale = mask.trust.sigma_scale;
  v.camera = scaledCamera(intrinsicsFor(photos.front, photos.front_info), s,
                          int(std::lround(photos.front.width * s)),
                          int(std::lround(photos.front.height * s)));
  if (!mask.small.empty()) {
    v.camera.width = mask.small.width;
    v.camera.height = mask.small.height;
  }
  v.landmarks = lm.ibug;
  // The front FDP points measured in the photo itself (or placed by a reviewer) constrain the
  // whole fit; the others are the 68 again (copies and means) under slightly different
  // template anchors: they steady the global fit's proportions (without them the cranium can
  // end short of the head top, and the head-top point then pulls a cone) but in the non-rigid
  // stage they would double-count the 68 and pull against them.
  v.landmarks.insert(v.landmarks.end(), lm.fdp.begin(), lm.fdp.end());
  for (const Landmark2D& l : lm.fdp)
    if (std::find(front.fit_fdp.begin(), front.fit_fdp.end(), l.id) == front.fit_fdp.end())
      v.global_only.push_back(l.id);
  for (Landmark2D& l : v.landmarks) l.position *= s;
  // A closed eye's lid points show the blink, not the rest shape's lids: left to the fit they
  // would close the rest lids over the eyeball (iBUG 37, 38, 40, 41 and 43, 44, 46, 47).
  for (int e = 0; e < 2; ++e)
    for (int k : {1, 2, 4, 5})
      if (front.eyes.closed[e] && std::find(front.corrected.begin(), front.corrected.end(),
                                            ibugId(36 + 6 * e + k)) == front.corrected.end())
        v.landmarks[size_t(36 + 6 * e + k)].confidence = 0.0f;
  if (!mask.small.empty() && findLandmark(v.landmarks, fdpId(11, 4)) == nullptr) {
    const auto& f = v.landmarks;
    const float eye_y = 0.5f * (f[36].position.y() + f[45].position.y());
    if (auto top = frontHeadTop(mask.small, lm.face.min.x() * s, lm.face.max.x() * s, eye_y,
                                f[8].position.y(), options.head_top)) {
      v.landmarks.push_back(*top);
      Landmark2D in_photo = *top;
      in_photo.position /= s;
      lm.fdp.push_back(in_photo);
    }
  }
  for (const std::string& id : front.corrected) v.pinned.push_back(id);
  return v;
}

FitView profileFitView(const DecodedPhotos& photos, const ProfileStage& profile,
                       const PipelineOptions& options) {
  const float s = profile.small_scale;
  FitView v;
  if (!profile.fallback_error.empty()) return v;  // no profile: the fit ignores the view
  v.camera = scaledCamera(intrinsicsFor(photos.profile, photos.profile_info), s,
                          profile.mask_small.width, profile.mask_small.height);
  // Appearance-only profile points (ear, jaw angle, mouth corner) are priors with low
  // confidence; as hard fitting handles they distort the skull, so only the outline points
  // the detector is sure of constrain the fit.
  for (const Landmark2D& l : profile.result.landmarks)
    if (l.confidence >= options.min_profile_confidence) {
      v.landmarks.push_back(l);
      v.landmarks.back().position *= s;
    }
  v.mask = profile.mask_small;
  // Hair and clothing inside the silhouette are not the skull's outline (FitView::skin).
  if (options.profile_silhouette_skin) v.skin = profile.result.skin_mask;
  v.silhouette_sigma_scale = profile.trust.sigma_scale;
  v.yaw_deg = profile.result.yaw_deg;  // the fit's camera prior (CameraPriorOptions)
  v.yaw_confidence = profile.result.yaw_confidence;
  for (const std::string& id : profile.corrected) v.pinned.push_back(id);
  return v;
}

// Fits in the pixels of the segmentation copies (the silhouette terms' distance transforms
// cost per pixel, and landmarks keep their sub-pixel positions at any scale), then brings
// cameras and residuals back to the photos' pixels.
Expected<FitResult> fitToPhotos(const FitTemplate& tmpl, const ShapeModel& model,
                                const DecodedPhotos& photos, FrontStage& front,
                                const ProfileStage& profile, const FrontMask& mask,
                                const PipelineOptions& options, ModelFitResult* stage1) {
  const float front_scale = mask.small.empty() ? 1.0f : mask.small_scale;
  const float profile_scale = profile.small_scale;
  FitInputs inputs;
  inputs.front = frontFitView(photos, front, mask, front_scale, options);
  inputs.profile = profileFitView(photos, profile, options);
  using Prior = PipelineOptions::ShapePrior;
  // Points a reviewer placed are trusted as detections are not: the refinement then follows
  // them (and only them) where the model alone cannot.
  const bool reviewed = !front.corrected.empty() || !profile.corrected.empty();
  auto fit =
      options.shape_prior == Prior::kOff
          ? fitHead(tmpl, inputs, options.fit)
          : fitHeadWithPrior(tmpl, model, inputs, options.fit, options.model_fit,
                             options.shape_prior == Prior::kModelThenRefine || reviewed, stage1);
  if (!fit) return inStage(fit.error(), "fitting");
  fit->front_camera =
      scaledCamera(fit->front_camera, 1.0f / front_scale, photos.front.width, photos.front.height);
  fit->profile_camera = scaledCamera(fit->profile_camera, 1.0f / profile_scale,
                                     photos.profile.width, photos.profile.height);
  const float view_scale[2] = {front_scale, profile_scale};
  for (int v = 0; v < 2; ++v) {
    fit->landmark_rms_px[v] /= view_scale[v];
    fit->contour_rms_px[v] /= view_scale[v];
  }
  for (ConstraintResidual& r : fit->landmark_residuals) r.pixels /= view_scale[r.view == 0 ? 0 : 1];
  return fit;
}

Expected<TextureResult> textureHead(TextureBuilder& builder, const DecodedPhotos& photos,
                                    const FitResult& fit, const ProfileStage& profile,
                                    const FrontMask& mask) {
  TexturePhoto front_photo{&photos.front, fit.front_camera,
                           mask.full.empty() ? nullptr : &mask.full};
  TexturePhoto profile_photo{&photos.profile, fit.profile_camera, &profile.result.mask};
  if (!fit.has_profile) profile_photo = front_photo;  // no profile registration: front only
  auto tex = builder.build(fit.mesh, front_photo, profile_photo);
  if (!tex) return inStage(tex.error(), "texturing");
  return tex;
}

// Writes under a temporary name first so an interrupted build never leaves a half file.
Status writeFileAtomically(const fs::path& path, const std::vector<uint8_t>& bytes) {
  std::error_code ec;
  if (path.has_parent_path()) fs::create_directories(path.parent_path(), ec);
  const fs::path tmp = path.string() + ".part";
  std::ofstream f(tmp, std::ios::binary);
  f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  f.close();
  if (!f) return makeError(ErrorCode::kIoError, "cannot write " + path.string());
  fs::rename(tmp, path, ec);
  if (ec)
    return makeError(ErrorCode::kIoError, "cannot write " + path.string() + ": " + ec.message());
  return {};
}

// The GLB: skin faces take the atlas; the eyes keep the template's UVs into the stock eye
// texture.
Expected<GlbStage> writeHeadGlb(const TemplateHead& head, const FitResult& fit,
                                const TextureResult& tex, const rig::FaceRig& face_rig,
                                const PipelineOptions& options, const fs::path& path) {
  GlbStage out;
  out.mesh = fit.mesh;
  std::vector<Vec2f> uvs = tex.corner_uvs;
  const auto template_uvs = head.mesh.cornerUvs();
  const auto parts = out.mesh.faceParts();
  for (int f = 0; f < out.mesh.numFaces(); ++f) {
    const std::string& part = out.mesh.partNames()[size_t(parts[size_t(f)])];
    if ((part == "eye_l" || part == "eye_r") && !template_uvs.empty())
      for (int k = 0; k < 3; ++k) uvs[size_t(3 * f + k)] = template_uvs[size_t(3 * f + k)];
  }
  out.mesh.setCornerUvs(uvs);
  rig::RigGltfOptions gopt;
  gopt.jpeg_quality = options.jpeg_quality;
  auto scene = rig::rigToGltf(out.mesh, face_rig, &tex.texture, &head.eye_texture, gopt);
  if (!scene) return inStage(scene.error(), "glTF");
  auto glb = writeGlb(*scene);
  if (!glb) return inStage(glb.error(), "glTF");
  out.bytes = std::move(*glb);
  PH_RETURN_IF_ERROR(writeFileAtomically(path, out.bytes));
  return out;
}

// Front, 45-degree and side renders of the textured head.
Status writeThumbnails(const Mesh& mesh, const Image& skin, const Image& eyes, int size,
                       const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  const std::pair<float, const char*> views[] = {
      {0.0f, "front.png"}, {45.0f, "45.png"}, {90.0f, "side.png"}};
  for (const auto& [yaw, name] : views) {
    auto img = thumbnail(mesh, skin, eyes, yaw, size);
    if (!img) return inStage(img.error(), "thumbnails");
    PH_RETURN_IF_ERROR(writeImage(*img, dir / name));
  }
  return {};
}

// Wall time of each stage into the report's timings_ms, and each stage's name to the caller's
// progress callback as it starts.
class StageClock {
 public:
  StageClock(Json* timings, const std::function<void(std::string_view)>& on_stage)
      : timings_(timings), on_stage_(on_stage) {}
  // Ends the stage running (if any) and starts `stage`.
  void start(const char* stage) {
    stop();
    stage_ = stage;
    if (on_stage_) on_stage_(stage);
  }
  void stop() {
    if (stage_) (*timings_)[stage_] = msSince(t_);
    stage_ = nullptr;
    t_ = Clock::now();
  }

 private:
  Json* timings_;
  const std::function<void(std::string_view)>& on_stage_;
  const char* stage_ = nullptr;
  Clock::time_point t_ = Clock::now();
};

}  // namespace

namespace services_internal {
std::optional<Landmark2D> frontHeadTop(const Raster<uint8_t>& mask, float face_x0, float face_x1,
                                       float eye_y, float chin_y, const HeadTopOptions& o) {
  const float w = face_x1 - face_x0;
  const int x0 = std::max(0, int(face_x0 + o.face_inset * w)),
            x1 = std::min(mask.width - 1, int(face_x1 - o.face_inset * w));
  if (x1 <= x0 || chin_y <= eye_y) return std::nullopt;
  for (int y = 0; y < mask.height; ++y) {
    int n = 0;
    double sx = 0;
    for (int x = x0; x <= x1; ++x)
      if (mask.at(x, y) >= 128) ++n, sx += x + 0.5;
    if (n == 0) continue;
    if (y <= o.cropped_rows || eye_y - float(y) < o.min_above_eyes * (chin_y - eye_y))
      return std::nullopt;
    return Landmark2D{fdpId(11, 4), Vec2f(float(sx / n), float(y)), o.confidence};
  }
  return std::nullopt;
}

FrontOnlyReason frontOnlyReason(ErrorCode profile_error, ErrorCode face_search,
                                const ImageTones& tones, const PipelineOptions& o) {
  const ErrorCode c = profile_error;
  if (!o.front_only_fallback ||
      (c != ErrorCode::kNoHead && c != ErrorCode::kHeadCropped && c != ErrorCode::kWrongView))
    return FrontOnlyReason::kNone;
  // A face turned away (and none frontal) is a head seen from the side that the profile stage
  // could not read; a frontal face (or several) is not a profile photo, and a photo of almost
  // one tone (a blank) holds no head.
  if (face_search == ErrorCode::kWrongView) return FrontOnlyReason::kTurnedFace;
  // With no face seen: a NO_HEAD in a photo without colour says nothing, since the profile
  // stage finds a head by its skin colour and the face search rarely sees one at 90 degrees.
  if (face_search != ErrorCode::kNoFace || tones.luma_sd < o.blank_max_luma_sd)
    return FrontOnlyReason::kNone;
  if (c == ErrorCode::kNoHead && o.front_only_on_greyscale &&
      tones.mean_spread <= o.greyscale_max_spread)
    return FrontOnlyReason::kGreyscale;
  // A head-like region was found but not read, and no frontal face is there: a side photo
  // whose outline clutter spoilt, not a second front photo (that one shows a frontal face).
  if (c != ErrorCode::kNoHead && o.front_only_on_unread_profile)
    return FrontOnlyReason::kUnreadProfile;
  return FrontOnlyReason::kNone;
}

Camera scaledCamera(Camera c, float scale, int width, int height) {
  c.fx *= scale;
  c.fy *= scale;
  c.cx *= scale;
  c.cy *= scale;
  c.width = width;
  c.height = height;
  return c;
}
}  // namespace services_internal

Expected<BuildSummary> Pipeline::build(const fs::path& front_path, const fs::path& profile_path,
                                       const PipelineOutputs& outputs, Json* report_out,
                                       Mesh* fitted_mesh, const LandmarkCorrections* corrections) {
  Impl& m = *impl_;
  const PipelineOptions& o = m.options;
  const auto t_start = Clock::now();
  Json report;
  report["schema"] = "photohead.report/1";
  report["inputs"] = {{"front", front_path.string()}, {"profile", profile_path.string()}};
  report["setup_ms"] = m.setup_ms;
  StageClock clock(&report["timings_ms"], outputs.on_stage);
  clock.start("decode");
  auto photos = decodePhotos(front_path, profile_path, o);
  if (!photos) return photos.error();
  clock.start("front_landmarks");
  auto front = detectFront(*m.landmarker, *photos, o, corrections);
  if (!front) return front.error();
  clock.start("profile_landmarks");
  auto profile = detectProfileView(*photos, o, corrections);
  if (!profile) profile = frontOnlyFallback(*m.landmarker, *photos, profile.error(), o);
  if (!profile) return profile.error();
  clock.start("front_mask");
  const FrontMask front_mask = segmentFront(photos->front, front->landmarks, o);
  clock.start("fit");
  ModelFitResult stage1;
  auto fit =
      fitToPhotos(m.fit_template, m.shape_model, *photos, *front, *profile, front_mask, o, &stage1);
  if (!fit) return fit.error();
  const ModelFitResult* prior_fit = stage1.identity.empty() ? nullptr : &stage1;
  const bool has_model = o.shape_prior != PipelineOptions::ShapePrior::kOff;
  const ConservativeFit conservative = [&]() -> Expected<FitResult> {
    // Stage 1 with the prior outweighing the photos, never refined (a reviewer's points are
    // what the refinement follows): the mean person in cameras of its own.
    PipelineOptions c = o;
    c.shape_prior = PipelineOptions::ShapePrior::kModelOnly;
    c.model_fit.landmark_sigma *= o.qa.plausibility.conservative_sigma_scale;
    c.model_fit.contour_sigma *= o.qa.plausibility.conservative_sigma_scale;
    FrontStage front_copy = *front;  // the fit adds the head top to its FDP points
    front_copy.corrected.clear();
    ProfileStage profile_copy = *profile;
    profile_copy.corrected.clear();
    return fitToPhotos(m.fit_template, m.shape_model, *photos, front_copy, profile_copy, front_mask,
                       c, nullptr);
  };
  auto plausible = keepPlausible(&*fit, prior_fit, has_model ? conservative : ConservativeFit(),
                                 m.layout, o.qa.plausibility);
  if (!plausible) return inStage(plausible.error(), "QA");
  clock.start("texture");
  auto tex = textureHead(*m.texture_builder, *photos, *fit, *profile, front_mask);
  if (!tex) return tex.error();
  clock.start("rig");
  auto face_rig = rig::buildRig(m.head, fit->mesh, o.rig);
  if (!face_rig) return inStage(face_rig.error(), "rig");
  clock.start("glb");
  auto glb = writeHeadGlb(m.head, *fit, *tex, *face_rig, o, outputs.glb);
  if (!glb) return glb.error();
  clock.start("qa");
  const BuildRecord record{*photos, *front,    *profile, front_mask, *fit,
                           *tex,    *face_rig, *glb,     prior_fit,  &*plausible};
  const QaResult qa = assessBuild(record, o.qa);
  addBuildReport(record, qa, outputs.glb.string(), &report);
  if (o.thumbnails && !outputs.thumbnail_dir.empty()) {
    clock.start("thumbnails");
    PH_RETURN_IF_ERROR(writeThumbnails(glb->mesh, tex->texture, m.head.eye_texture,
                                       o.thumbnail_size, outputs.thumbnail_dir));
  }
  clock.stop();

  BuildSummary summary;
  summary.quality = qa.quality;
  summary.glb_bytes = glb->bytes.size();
  summary.profile_fallback = profile->fallback_error;
  summary.wall_ms = msSince(t_start);
  report["timings_ms"]["total"] = summary.wall_ms;
  if (!outputs.report.empty()) {
    std::ofstream f(outputs.report);
    f << report.dump(2) << "\n";
    if (!f) return makeError(ErrorCode::kIoError, "cannot write " + outputs.report.string());
  }
  if (report_out) *report_out = std::move(report);
  if (fitted_mesh) *fitted_mesh = std::move(glb->mesh);
  return summary;
}

HeadBuilder pipelineHeadBuilder(Pipeline* pipeline) {
  return [pipeline](const BatchJob& job,
                    const std::filesystem::path& dir) -> Expected<BatchHeadOutcome> {
    PipelineOutputs out;
    out.glb = dir / "head.glb";
    out.report = dir / "report.json";
    out.thumbnail_dir = pipeline->options().thumbnails ? dir : std::filesystem::path();
    out.on_stage = job.on_stage;
    LandmarkCorrections corrections;
    if (!job.landmarks.empty()) {
      auto c = readLandmarkCorrections(job.landmarks);
      if (!c) return c.error();
      corrections = std::move(*c);
    }
    auto r = pipeline->build(job.front, job.profile, out, nullptr, nullptr, &corrections);
    if (!r) return r.error();
    return BatchHeadOutcome{r->quality, !r->profile_fallback.empty()};
  };
}

}  // namespace ph
