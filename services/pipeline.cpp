#include "services/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>

#include "core/image.h"
#include "gltf/gltf_scene.h"
#include "head/template_head.h"
#include "landmarks/profile_landmarks.h"
#include "render/renderer.h"
#include "rig/rig_gltf.h"

namespace ph {

namespace fs = std::filesystem;
using Json = nlohmann::json;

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
  if (thumbnail_size < 32 || thumbnail_size > 4096)
    return makeError(ErrorCode::kInvalidArgument, "thumbnail_size must be 32..4096");
  if (jpeg_quality < 1 || jpeg_quality > 100)
    return makeError(ErrorCode::kInvalidArgument, "jpeg_quality must be 1..100");
  for (const std::string& id : front_fit_fdp)
    if (id.rfind("fdp.", 0) != 0)
      return makeError(ErrorCode::kInvalidArgument,
                       "front_fit_fdp holds FDP ids (fdp.G.I), not '" + id + "'");
  PH_RETURN_IF_ERROR(front.check());
  PH_RETURN_IF_ERROR(profile.check());
  PH_RETURN_IF_ERROR(fit.check());
  PH_RETURN_IF_ERROR(model_fit.check());
  PH_RETURN_IF_ERROR(rig.check());
  return {};
}

std::string PipelineOptions::fingerprint() const {
  // Everything that changes the outputs (GLB, report, thumbnails); threads do not. The version
  // goes up when stage defaults change, so a resumed batch rebuilds older heads (v5: derived
  // front FDP points in the global fit only, soft weight 1, traced profile mouth corner; v6:
  // soft-stage regularisation, lips of a receding chin; v7: profile lid points, the mouth cavity
  // kept behind the skin, the texture's inset from the mask's edge).
  std::ostringstream s;
  s << "v7 tex=" << texture_size << " largest=" << pick_largest_face
    << " decode=" << decodeDimension() << " jpeg=" << jpeg_quality << " thumbs=" << thumbnails
    << "x" << thumbnail_size << " refine_jaw=" << front.refine_jaw << " recrop=" << front.recrop
    << " mirror=" << front.mirror_average << " icp=" << fit.icp_rounds
    << " pinned=" << fit.pinned_landmark_weight << " soft=" << fit.soft_weight << "/"
    << fit.soft.regularization << " aniso=" << fit.anisotropic << " sym=" << fit.symmetry_weight
    << " jitter=" << front.jitter_crops << " slide=" << fit.landmark_slide_weight << "/"
    << fit.landmark_slide_min_cos << " seg=" << segmentation_rows
    << " minconf=" << min_profile_confidence << " inner=" << fit.keep_inner_parts_inside << "/"
    << fit.inner_parts.margin << "/" << fit.inner_parts.falloff_rings << " fit_fdp=";
  if (shape_prior != ShapePrior::kOff) s << "prior=" << int(shape_prior) << " ";
  for (const std::string& id : front_fit_fdp) s << id << ",";
  return s.str();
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
  if (options.shape_prior != PipelineOptions::ShapePrior::kOff) {
    t = Clock::now();
    auto model = loadShapeModel();
    if (!model) return model.error();
    m.shape_model = std::move(*model);
    m.setup_ms["shape_model"] = msSince(t);
  }
  t = Clock::now();
  FrontLandmarksOptions front = options.front;
  front.pick_largest_face = options.pick_largest_face;
  auto lm = FrontLandmarker::load(front);
  if (!lm) return lm.error();
  m.landmarker = std::make_unique<FrontLandmarker>(std::move(*lm));
  m.setup_ms["landmark_models"] = msSince(t);
  t = Clock::now();
  TextureBuilderOptions tex;
  tex.atlas.size = options.texture_size;
  auto builder = TextureBuilder::create(m.head, tex);
  if (!builder) return builder.error();
  m.texture_builder = std::make_unique<TextureBuilder>(std::move(*builder));
  m.setup_ms["texture_atlas"] = msSince(t);
  return p;
}

namespace {

Error inStage(const Error& e, const std::string& stage) {
  return Error{e.code, stage + ": " + e.message};
}

Json landmarksJson(const Landmarks2D& l) {
  Json out = Json::array();
  for (const auto& p : l)
    out.push_back(Json{
        {"id", p.id}, {"x", p.position.x()}, {"y", p.position.y()}, {"confidence", p.confidence}});
  return out;
}

Json cameraJson(const Camera& c) {
  Json r = Json::array();
  for (int i = 0; i < 3; ++i) r.push_back({c.rotation(i, 0), c.rotation(i, 1), c.rotation(i, 2)});
  return {{"projection", c.projection == Projection::kOrthographic ? "orthographic" : "pinhole"},
          {"rotation", r},
          {"translation", {c.translation.x(), c.translation.y(), c.translation.z()}},
          {"fx", c.fx},
          {"fy", c.fy},
          {"cx", c.cx},
          {"cy", c.cy},
          {"width", c.width},
          {"height", c.height}};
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

// IoU of the rendered head `model` with the photo's head mask, over the rows the model
// reaches: the photo shows more neck than the template, which ends at its neck cut.
double iou(const Raster<uint8_t>& model, const Raster<uint8_t>& photo) {
  if (model.width != photo.width || model.height != photo.height || model.empty()) return -1.0;
  int last_row = -1;
  for (int y = 0; y < model.height; ++y)
    for (int x = 0; x < model.width; ++x)
      if (model.at(x, y) >= 128) last_row = y;
  size_t inter = 0, uni = 0;
  for (int y = 0; y <= last_row; ++y)
    for (int x = 0; x < model.width; ++x) {
      const bool a = model.at(x, y) >= 128, b = photo.at(x, y) >= 128;
      inter += a && b;
      uni += a || b;
    }
  return uni ? double(inter) / double(uni) : -1.0;
}

// The textured head as a reviewer sees it, framed on the mesh bounds.
Expected<Image> thumbnail(const Mesh& mesh, const Image& skin, const Image& eyes, float yaw_deg,
                          int size) {
  const Eigen::AlignedBox3f box = mesh.bounds();
  const float extent = box.sizes().maxCoeff();
  Camera cam =
      Camera::orbitOrthographic(yaw_deg, 0, box.center(), 0.9f * size / extent, size, size);
  RenderOptions ro;
  ro.background = Vec3f(0.92f, 0.92f, 0.94f);
  ro.supersample = 2;
  ro.part_materials.resize(mesh.partNames().size());
  for (size_t i = 0; i < mesh.partNames().size(); ++i) {
    const std::string& n = mesh.partNames()[i];
    if (n == "skin")
      ro.part_materials[i].texture = &skin;
    else if (n == "eye_l" || n == "eye_r")
      ro.part_materials[i].texture = &eyes;
    else if (n == "mouth_cavity")
      ro.part_materials[i].color = Vec3f(0.25f, 0.06f, 0.06f);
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

// The camera of a copy of the photo resized by `scale` to width x height.
Camera scaledCamera(Camera c, float scale, int width, int height) {
  c.fx *= scale;
  c.fy *= scale;
  c.cx *= scale;
  c.cy *= scale;
  c.width = width;
  c.height = height;
  return c;
}

// The top of the head in the front photo from its head mask: the highest mask pixel over the
// middle half of the face box. Both photos show it (the profile's fdp.11.4 comes from its
// silhouette too), so it ties the two photos' vertical scales together where the profile's
// lips and chin are unsure. Nothing when the head runs into the top edge or the mask ends
// implausibly close above the eyes. `face_*`, `eye_y`, `chin_y`: mask pixels.
std::optional<Landmark2D> frontHeadTop(const Raster<uint8_t>& mask, float face_x0, float face_x1,
                                       float eye_y, float chin_y) {
  const float w = face_x1 - face_x0;
  const int x0 = std::max(0, int(face_x0 + 0.25f * w)),
            x1 = std::min(mask.width - 1, int(face_x1 - 0.25f * w));
  if (x1 <= x0 || chin_y <= eye_y) return std::nullopt;
  for (int y = 0; y < mask.height; ++y) {
    int n = 0;
    double sx = 0;
    for (int x = x0; x <= x1; ++x)
      if (mask.at(x, y) >= 128) ++n, sx += x + 0.5;
    if (n == 0) continue;
    // y <= 1: cropped by the top edge; closer above the eyes than 0.6 eye-to-chin: not a head.
    if (y <= 1 || eye_y - float(y) < 0.6f * (chin_y - eye_y)) return std::nullopt;
    return Landmark2D{fdpId(11, 4), Vec2f(float(sx / n), float(y)), 0.8f};
  }
  return std::nullopt;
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

}  // namespace

Expected<BuildSummary> Pipeline::build(const fs::path& front_path, const fs::path& profile_path,
                                       const PipelineOutputs& outputs, Json* report_out,
                                       Mesh* fitted_mesh, const LandmarkCorrections* corrections) {
  Impl& m = *impl_;
  const auto t_start = Clock::now();
  Json report;
  report["schema"] = "photohead.report/1";
  report["inputs"] = {{"front", front_path.string()}, {"profile", profile_path.string()}};
  Json& timings = report["timings_ms"];
  report["setup_ms"] = m.setup_ms;

  // Decode only the resolution the texture needs.
  auto t = Clock::now();
  ImageReadOptions read;
  read.max_pixels = m.options.max_pixels;
  read.max_needed_dimension = m.options.decodeDimension();
  ImageInfo front_info, profile_info;
  auto front = readImage(front_path, read, &front_info);
  if (!front) return inStage(front.error(), "front photo");
  auto profile = readImage(profile_path, read, &profile_info);
  if (!profile) return inStage(profile.error(), "profile photo");
  timings["decode"] = msSince(t);
  report["photos"] = {{"front",
                       {{"width", front_info.width},
                        {"height", front_info.height},
                        {"decoded_width", front->width},
                        {"decode_scale", front_info.decode_scale},
                        {"focal_35mm", front_info.focal_length_35mm}}},
                      {"profile",
                       {{"width", profile_info.width},
                        {"height", profile_info.height},
                        {"decoded_width", profile->width},
                        {"decode_scale", profile_info.decode_scale},
                        {"focal_35mm", profile_info.focal_length_35mm}}}};

  // Front landmarks.
  t = Clock::now();
  auto lm = m.landmarker->run(*front);
  if (!lm) return inStage(lm.error(), "front landmarks");
  Json corrected = {{"front", Json::array()}, {"profile", Json::array()}};
  std::vector<std::string> fit_fdp = m.options.front_fit_fdp;  // + the reviewer's FDP points
  if (corrections != nullptr && !corrections->front.empty()) {
    // Reviewer's points, from original to decoded pixels; corrected iBUG points re-derive the
    // FDPs and the pose, explicit FDP corrections then win.
    const float s = float(front->width) / float(std::max(1, front_info.width));
    Landmarks2D ibug_fix, fdp_fix;
    for (const Landmark2D& c : corrections->front) {
      (ibugIndex(c.id) ? ibug_fix : fdp_fix).push_back(c);
      if (!ibugIndex(c.id)) fit_fdp.push_back(c.id);
      corrected["front"].push_back(c.id);
    }
    if (!ibug_fix.empty()) {
      applyCorrections(ibug_fix, s, lm->ibug);
      auto fdp = fdpFromIbug(*front, lm->ibug, m.options.front.find_pupils);
      if (!fdp) return inStage(fdp.error(), "landmark corrections");
      lm->fdp = std::move(*fdp);
      std::vector<Vec2f> pts;
      for (const Landmark2D& l : lm->ibug) pts.push_back(l.position);
      lm->pose = estimateHeadPose(pts, front->width, front->height);
    }
    applyCorrections(fdp_fix, s, lm->fdp);
  }
  timings["front_landmarks"] = msSince(t);
  report["front"] = {
      {"faces_found", lm->faces_found},
      {"face_index", lm->face_index},
      {"detector", lm->face.detector},
      {"face_box", {lm->face.min.x(), lm->face.min.y(), lm->face.max.x(), lm->face.max.y()}},
      {"pose_deg",
       {{"yaw", lm->pose.yaw_deg}, {"pitch", lm->pose.pitch_deg}, {"roll", lm->pose.roll_deg}}},
      {"quality",
       {{"overall", lm->quality.overall},
        {"size", lm->quality.size_score},
        {"blur", lm->quality.blur_score},
        {"exposure", lm->quality.exposure_score},
        {"pose", lm->quality.pose_score}}},
      {"ibug", landmarksJson(lm->ibug)},
      {"fdp", landmarksJson(lm->fdp)}};

  // Profile landmarks and head silhouette.
  t = Clock::now();
  const Downscaled small_profile = downscaleForSegmentation(*profile, m.options.segmentation_rows);
  auto prof = detectProfile(small_profile.image, m.options.profile);
  if (!prof) return inStage(prof.error(), "profile landmarks");
  for (Landmark2D& l : prof->landmarks) l.position /= small_profile.scale;
  prof->head_height_px /= small_profile.scale;
  if (corrections != nullptr && !corrections->profile.empty()) {
    applyCorrections(corrections->profile,
                     float(profile->width) / float(std::max(1, profile_info.width)),
                     prof->landmarks);
    for (const Landmark2D& c : corrections->profile) corrected["profile"].push_back(c.id);
  }
  const Raster<uint8_t> profile_mask_small = prof->mask;  // for the fit and QA
  const float small_profile_scale = small_profile.scale;
  prof->mask = upscaleMask(prof->mask, profile->width, profile->height);
  timings["profile_landmarks"] = msSince(t);
  report["profile"] = {{"facing_left", prof->facing_left},
                       {"segmentation_confidence", prof->segmentation_confidence},
                       {"head_height_px", prof->head_height_px},
                       {"landmarks", landmarksJson(prof->landmarks)}};
  report["corrected_landmarks"] = corrected;

  // Front head mask: silhouette term for the fit, texture mask and QA. Optional: a photo
  // whose head cannot be segmented is still built, without the front silhouette.
  t = Clock::now();
  Raster<uint8_t> front_mask, front_mask_small;
  float front_small_scale = 1.0f;
  if (m.options.front_silhouette) {
    const Downscaled small_front = downscaleForSegmentation(*front, m.options.segmentation_rows);
    const Eigen::AlignedBox2f seed(lm->face.min * small_front.scale,
                                   lm->face.max * small_front.scale);
    auto seg = segmentHead(small_front.image, m.options.profile, {seed});
    if (seg) {
      front_mask_small = std::move(*seg);
      front_small_scale = small_front.scale;
      front_mask = upscaleMask(front_mask_small, front->width, front->height);
    }
  }
  timings["front_mask"] = msSince(t);

  // Fit, in the pixels of the segmentation copies: the silhouette terms' distance transforms
  // cost per pixel, and landmarks keep their sub-pixel positions at any scale.
  t = Clock::now();
  const float front_fit_scale = front_mask_small.empty() ? 1.0f : front_small_scale;
  const float profile_fit_scale = small_profile_scale;
  FitInputs inputs;
  inputs.front.mask = front_mask_small;
  inputs.front.camera = scaledCamera(intrinsicsFor(*front, front_info), front_fit_scale,
                                     int(std::lround(front->width * front_fit_scale)),
                                     int(std::lround(front->height * front_fit_scale)));
  if (!front_mask_small.empty()) {
    inputs.front.camera.width = front_mask_small.width;
    inputs.front.camera.height = front_mask_small.height;
  }
  inputs.front.landmarks = lm->ibug;
  // The front FDP points measured in the photo itself (or placed by a reviewer) constrain the
  // whole fit; the others are the 68 again (copies and means) under slightly different
  // template anchors: they steady the global fit's proportions (without them the cranium can
  // end short of the head top, and the head-top point then pulls a cone) but in the non-rigid
  // stage they would double-count the 68 and pull against them.
  inputs.front.landmarks.insert(inputs.front.landmarks.end(), lm->fdp.begin(), lm->fdp.end());
  for (const Landmark2D& l : lm->fdp)
    if (std::find(fit_fdp.begin(), fit_fdp.end(), l.id) == fit_fdp.end())
      inputs.front.global_only.push_back(l.id);
  for (Landmark2D& l : inputs.front.landmarks) l.position *= front_fit_scale;
  if (!front_mask_small.empty() && findLandmark(inputs.front.landmarks, fdpId(11, 4)) == nullptr) {
    const auto& f = inputs.front.landmarks;
    const float eye_y = 0.5f * (f[36].position.y() + f[45].position.y());
    if (auto top = frontHeadTop(front_mask_small, lm->face.min.x() * front_fit_scale,
                                lm->face.max.x() * front_fit_scale, eye_y, f[8].position.y())) {
      inputs.front.landmarks.push_back(*top);
      Landmark2D in_photo = *top;
      in_photo.position /= front_fit_scale;
      lm->fdp.push_back(in_photo);
      report["front"]["fdp"] = landmarksJson(lm->fdp);
    }
  }
  inputs.profile.camera = scaledCamera(intrinsicsFor(*profile, profile_info), profile_fit_scale,
                                       profile_mask_small.width, profile_mask_small.height);
  // Appearance-only profile points (ear, jaw angle, mouth corner) are priors with low
  // confidence; as hard fitting handles they distort the skull, so only the outline points
  // the detector is sure of constrain the fit.
  for (const Landmark2D& l : prof->landmarks)
    if (l.confidence >= m.options.min_profile_confidence) {
      inputs.profile.landmarks.push_back(l);
      inputs.profile.landmarks.back().position *= profile_fit_scale;
    }
  inputs.profile.mask = profile_mask_small;
  for (const auto& id : corrected["front"]) inputs.front.pinned.push_back(id.get<std::string>());
  for (const auto& id : corrected["profile"])
    inputs.profile.pinned.push_back(id.get<std::string>());
  auto fit = m.options.shape_prior == PipelineOptions::ShapePrior::kOff
                 ? fitHead(m.fit_template, inputs, m.options.fit)
                 : fitHeadWithPrior(
                       m.fit_template, m.shape_model, inputs, m.options.fit, m.options.model_fit,
                       m.options.shape_prior == PipelineOptions::ShapePrior::kModelThenRefine);
  if (!fit) return inStage(fit.error(), "fitting");
  // Back to the photos' pixels.
  fit->front_camera =
      scaledCamera(fit->front_camera, 1.0f / front_fit_scale, front->width, front->height);
  fit->profile_camera =
      scaledCamera(fit->profile_camera, 1.0f / profile_fit_scale, profile->width, profile->height);
  const float view_scale[2] = {front_fit_scale, profile_fit_scale};
  for (int v = 0; v < 2; ++v) {
    fit->landmark_rms_px[v] /= view_scale[v];
    fit->contour_rms_px[v] /= view_scale[v];
  }
  for (ConstraintResidual& r : fit->landmark_residuals) r.pixels /= view_scale[r.view == 0 ? 0 : 1];
  timings["fit"] = msSince(t);

  // Texture.
  t = Clock::now();
  TexturePhoto front_photo{&*front, fit->front_camera, front_mask.empty() ? nullptr : &front_mask};
  TexturePhoto profile_photo{&*profile, fit->profile_camera, &prof->mask};
  if (!fit->has_profile) profile_photo = front_photo;  // no profile registration: front only
  auto tex = m.texture_builder->build(fit->mesh, front_photo, profile_photo);
  if (!tex) return inStage(tex.error(), "texturing");
  timings["texture"] = msSince(t);
  report["texture_cpu_ms"] = {{"visibility", tex->stats.ms_visibility},
                              {"projection", tex->stats.ms_projection},
                              {"seam", tex->stats.ms_seam},
                              {"fill", tex->stats.ms_fill},
                              {"total", tex->stats.cpu_ms_total}};

  // Rig.
  t = Clock::now();
  auto face_rig = rig::buildRig(m.head, fit->mesh, m.options.rig);
  if (!face_rig) return inStage(face_rig.error(), "rig");
  timings["rig"] = msSince(t);

  // GLB: skin faces take the atlas; the eyes keep the template's UVs into the stock eye texture.
  t = Clock::now();
  Mesh out_mesh = fit->mesh;
  std::vector<Vec2f> uvs = tex->corner_uvs;
  const auto template_uvs = m.head.mesh.cornerUvs();
  const auto parts = out_mesh.faceParts();
  for (int f = 0; f < out_mesh.numFaces(); ++f) {
    const std::string& part = out_mesh.partNames()[size_t(parts[size_t(f)])];
    if ((part == "eye_l" || part == "eye_r") && !template_uvs.empty())
      for (int k = 0; k < 3; ++k) uvs[size_t(3 * f + k)] = template_uvs[size_t(3 * f + k)];
  }
  out_mesh.setCornerUvs(uvs);
  rig::RigGltfOptions gopt;
  gopt.jpeg_quality = m.options.jpeg_quality;
  auto scene = rig::rigToGltf(out_mesh, *face_rig, &tex->texture, &m.head.eye_texture, gopt);
  if (!scene) return inStage(scene.error(), "glTF");
  auto glb = writeGlb(*scene);
  if (!glb) return inStage(glb.error(), "glTF");
  {
    std::error_code ec;
    if (outputs.glb.has_parent_path()) fs::create_directories(outputs.glb.parent_path(), ec);
    // Write to a temporary name first so an interrupted build never leaves a half GLB.
    const fs::path tmp = outputs.glb.string() + ".part";
    std::ofstream f(tmp, std::ios::binary);
    f.write(reinterpret_cast<const char*>(glb->data()), std::streamsize(glb->size()));
    f.close();
    if (!f) return makeError(ErrorCode::kIoError, "cannot write " + outputs.glb.string());
    fs::rename(tmp, outputs.glb, ec);
    if (ec)
      return makeError(ErrorCode::kIoError,
                       "cannot write " + outputs.glb.string() + ": " + ec.message());
  }
  timings["glb"] = msSince(t);

  // QA.
  t = Clock::now();
  Json qa;
  const float face_width = std::max(1.0f, lm->quality.face_width_px);
  qa["landmark_rms_px"] = {fit->landmark_rms_px[0], fit->landmark_rms_px[1]};
  qa["landmark_rms_rel_face_width"] = fit->landmark_rms_px[0] / face_width;
  qa["contour_rms_px"] = {fit->contour_rms_px[0], fit->contour_rms_px[1]};
  qa["contour_matches"] = {fit->contour_matches[0], fit->contour_matches[1]};
  qa["seam_delta_e_before"] = tex->stats.seam_delta_e_before;
  qa["seam_delta_e_after"] = tex->stats.seam_delta_e_after;
  qa["texture_coverage"] = {{"front", tex->stats.coverage_front},
                            {"side", tex->stats.coverage_side},
                            {"filled", tex->stats.coverage_filled},
                            {"false_ear", tex->stats.coverage_false_ear},
                            {"stock", tex->stats.coverage_stock}};
  Json residuals = Json::array();
  for (const auto& r : fit->landmark_residuals)
    residuals.push_back(
        Json{{"id", r.id}, {"view", r.view}, {"px", r.pixels}, {"global_only", r.global_only}});
  qa["fit_residuals"] = residuals;
  qa["has_profile_registration"] = fit->has_profile;
  // Silhouette IoU: the fitted head rendered in the photo's camera against the photo's head
  // mask (null where the photo could not be segmented).
  // Both are compared at the segmentation's resolution, where the masks were made.
  double profile_iou = -1.0, front_iou = -1.0;
  RenderOptions mask_only;
  mask_only.shade = false;
  if (!front_mask_small.empty()) {
    auto r = renderMesh(fit->mesh,
                        scaledCamera(fit->front_camera, front_small_scale, front_mask_small.width,
                                     front_mask_small.height),
                        mask_only);
    if (r) front_iou = iou(r->mask, front_mask_small);
  }
  if (fit->has_profile) {
    auto r = renderMesh(fit->mesh,
                        scaledCamera(fit->profile_camera, small_profile_scale,
                                     profile_mask_small.width, profile_mask_small.height),
                        mask_only);
    if (r) profile_iou = iou(r->mask, profile_mask_small);
  }
  qa["silhouette_iou"] = {front_iou >= 0 ? Json(front_iou) : Json(nullptr),
                          profile_iou >= 0 ? Json(profile_iou) : Json(nullptr)};

  // Overall score: the weakest component, with a reason for each weak one.
  Json reasons = Json::array();
  double score = 1.0;
  const auto component = [&](const std::string& name, double value, const std::string& why) {
    value = std::clamp(value, 0.0, 1.0);
    qa["scores"][name] = value;
    score = std::min(score, value);
    if (value < 0.6) reasons.push_back(name + ": " + why);
  };
  component("face_quality", lm->quality.overall,
            "the front photo's face is small, blurred, badly exposed or turned");
  // Good builds miss the detected front landmarks by 1.3..1.6% of the face width (20 ICT heads:
  // the detector's own noise and the template's limits); full marks to 1.2%, 0.6 (where a
  // reason is given) at 2.2%. Within good builds no QA figure follows the true error (Spearman
  // |rho| < 0.3 on those heads): the score flags failures, it does not rank good heads.
  {
    const double rel = fit->landmark_rms_px[0] / face_width;
    char why[160];
    std::snprintf(why, sizeof why,
                  "the fitted head misses the front landmarks by %.1f%% of the face width (good "
                  "builds: 1.3 to 1.6%%)",
                  100.0 * rel);
    component("landmark_fit", 1.0 - (rel - 0.012) / 0.025, why);
  }
  component("seam", 1.0 - (tex->stats.seam_delta_e_after - 2.0) / 6.0,
            "visible colour step at the front/side seam");
  // The skin's colour step between the photos before any blending: 3.9..5.9 on 20 ICT pairs
  // and 7.8 on the demo pair, 4.4..23.4 (median 8.4) when each front came with another
  // person's profile. A large step means the light changed between the shots or the photos
  // show two people; the geometry alone hardly tells (those mismatched pairs scored 0.56..0.69,
  // like true pairs). Full marks up to 10, none from 20.
  component("photo_agreement", 1.0 - (tex->stats.seam_delta_e_before - 10.0) / 10.0,
            "the skin colour differs between the photos (delta E " +
                std::to_string(int(std::lround(tex->stats.seam_delta_e_before))) +
                "): the light changed between them, or they show different people");
  // The photo mask includes hair and neck, which the bald template lacks: 0.75 is already good.
  if (profile_iou >= 0)
    component("silhouette", (profile_iou - 0.5) / 0.25,
              "the fitted head's profile silhouette departs from the photo's");
  if (!fit->has_profile)
    component("profile", 0.3,
              "the profile photo was not registered: depth comes from the template");
  qa["quality"] = score;
  qa["reasons"] = reasons;
  report["qa"] = qa;
  report["fdp_model"] = Json::array();
  for (const auto& p : face_rig->fdp)
    report["fdp_model"].push_back(
        Json{{"id", p.id}, {"x", p.position.x()}, {"y", p.position.y()}, {"z", p.position.z()}});
  // Reference distances in metres; one FAPU is the distance / 1024 (AU is 1e-5 rad).
  report["fapu_reference_m"] = {{"ES0", face_rig->fapu.es0},
                                {"IRISD0", face_rig->fapu.irisd0},
                                {"ENS0", face_rig->fapu.ens0},
                                {"MNS0", face_rig->fapu.mns0},
                                {"MW0", face_rig->fapu.mw0}};
  report["fit"] = {{"front_camera", cameraJson(fit->front_camera)},
                   {"profile_camera", cameraJson(fit->profile_camera)},
                   {"axis_scale", {fit->axis_scale.x(), fit->axis_scale.y(), fit->axis_scale.z()}},
                   {"front_roll_deg", fit->front_roll_deg},
                   {"front_yaw_deg", fit->front_yaw_deg},
                   {"profile_pitch_deg", fit->profile_pitch_deg}};
  timings["qa"] = msSince(t);

  if (m.options.thumbnails && !outputs.thumbnail_dir.empty()) {
    t = Clock::now();
    std::error_code ec;
    fs::create_directories(outputs.thumbnail_dir, ec);
    const std::pair<float, const char*> views[] = {
        {0.0f, "front.png"}, {45.0f, "45.png"}, {90.0f, "side.png"}};
    for (const auto& [yaw, name] : views) {
      auto img =
          thumbnail(out_mesh, tex->texture, m.head.eye_texture, yaw, m.options.thumbnail_size);
      if (!img) return inStage(img.error(), "thumbnails");
      PH_RETURN_IF_ERROR(writeImage(*img, outputs.thumbnail_dir / name));
    }
    timings["thumbnails"] = msSince(t);
  }

  BuildSummary summary;
  summary.quality = score;
  summary.glb_bytes = glb->size();
  summary.wall_ms = msSince(t_start);
  timings["total"] = summary.wall_ms;
  report["output"] = Json{{"glb", outputs.glb.string()},
                          {"glb_bytes", glb->size()},
                          {"morph_targets", face_rig->targets.size()}};
  if (!outputs.report.empty()) {
    std::ofstream f(outputs.report);
    f << report.dump(2) << "\n";
    if (!f) return makeError(ErrorCode::kIoError, "cannot write " + outputs.report.string());
  }
  if (report_out) *report_out = std::move(report);
  if (fitted_mesh) *fitted_mesh = std::move(out_mesh);
  return summary;
}

}  // namespace ph
