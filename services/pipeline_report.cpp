// Pipeline::build's QA scores and report sections (docs/report.md).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "render/renderer.h"
#include "services/internal/pipeline_stages.h"
#include "services/internal/plausibility.h"

namespace ph::services_internal {

namespace {

using Json = nlohmann::json;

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

// Silhouette IoU of the fitted head rendered in a photo's camera against that photo's head
// mask, at the segmentation's resolution where the mask was made; -1 when there is none.
double silhouetteIou(const Mesh& mesh, const Camera& photo_camera, float small_scale,
                     const Raster<uint8_t>& small_mask) {
  RenderOptions mask_only;
  mask_only.shade = false;
  auto r =
      renderMesh(mesh, scaledCamera(photo_camera, small_scale, small_mask.width, small_mask.height),
                 mask_only);
  return r ? iou(r->mask, small_mask) : -1.0;
}

// The figures the report lists besides the scores.
Json qaFigures(const BuildRecord& r, float face_width) {
  const FitResult& fit = r.fit;
  const TextureStats& st = r.texture.stats;
  Json qa;
  qa["landmark_rms_px"] = {fit.landmark_rms_px[0], fit.landmark_rms_px[1]};
  qa["landmark_rms_rel_face_width"] = fit.landmark_rms_px[0] / face_width;
  qa["contour_rms_px"] = {fit.contour_rms_px[0], fit.contour_rms_px[1]};
  qa["contour_matches"] = {fit.contour_matches[0], fit.contour_matches[1]};
  qa["seam_delta_e_before"] = st.seam_delta_e_before;
  qa["seam_delta_e_after"] = st.seam_delta_e_after;
  qa["seam_delta_e_transferred"] = st.seam_delta_e_transferred;
  qa["texture_coverage"] = {{"front", st.coverage_front},
                            {"side", st.coverage_side},
                            {"filled", st.coverage_filled},
                            {"false_ear", st.coverage_false_ear},
                            {"stock", st.coverage_stock}};
  Json residuals = Json::array();
  for (const auto& c : fit.landmark_residuals)
    residuals.push_back(
        Json{{"id", c.id}, {"view", c.view}, {"px", c.pixels}, {"global_only", c.global_only}});
  qa["fit_residuals"] = residuals;
  qa["has_profile_registration"] = fit.has_profile;
  return qa;
}

// Observable signals of how hard the pair was (docs/report.md `qa.signals`): what the quality
// score is calibrated on, kept in full so that a new score can be measured on kept reports.
Json signalsJson(const BuildRecord& r) {
  const FrontLandmarks& lm = r.front.landmarks;
  Json s;
  s["landmark_drift"] = lm.drift;
  double conf = 0;
  for (const Landmark2D& l : lm.ibug) conf += l.confidence;
  s["landmark_confidence_mean"] = lm.ibug.empty() ? 0.0 : conf / double(lm.ibug.size());
  const Camera& c = r.fit.front_camera;
  // Camera distance in the model's metres: a close camera's perspective is the fit's hardest.
  s["front_distance_m"] = c.position().norm();
  s["face_width_px"] = lm.quality.face_width_px;
  s["face_fraction"] = lm.quality.face_width_px / float(std::max(1, std::min(c.width, c.height)));
  if (r.stage1) {
    const ModelFitResult& m = *r.stage1;
    double n2 = 0;
    for (float w : m.identity) n2 += double(w) * w;
    s["identity_norm"] = std::sqrt(n2);  // Mahalanobis: the coefficients have unit variance
    s["identity_modes"] = m.identity.size();
    s["identity"] = m.identity;
    double e = 0;
    for (float w : m.expression) e += w;
    s["expression_sum"] = e;
    s["expression"] = m.expression;
  }
  const EyeState& eyes = r.front.eyes;
  s["eyes"] = {{"aspect", {eyes.aspect[0], eyes.aspect[1]}},
               {"non_skin_fraction", {eyes.non_skin_fraction[0], eyes.non_skin_fraction[1]}},
               {"closed", {eyes.closed[0], eyes.closed[1]}}};
  return s;
}

// QaOptions' predicted error and the quality from it; qa.predicted_error_mm into `qa`.
double qualityFromPrediction(const BuildRecord& r, float face_width, const QaOptions& o, Json* qa) {
  double eye_offset_mm = 0, mouth_gap = 0, departure_mm = 0;
  if (r.plausibility && r.plausibility->figures.contains("eye_offset_mm")) {
    const Json& f = r.plausibility->figures;
    eye_offset_mm =
        std::max(f["eye_offset_mm"][0].get<double>(), f["eye_offset_mm"][1].get<double>());
    mouth_gap = f["mouth_gap"].get<double>();
    departure_mm = f["face_departure_mm"].get<double>();
  }
  const double rel = r.fit.landmark_rms_px[0] / face_width;
  const double predicted = o.error_intercept_mm + o.error_per_face_departure_mm * departure_mm +
                           o.error_per_landmark_rel * rel +
                           o.error_per_eye_offset_mm * eye_offset_mm +
                           o.error_per_mouth_gap * mouth_gap;
  (*qa)["predicted_error_mm"] = predicted;
  return std::clamp(1.0 - (predicted - o.quality_full_mm) / o.quality_span_mm, 0.0, 1.0);
}

}  // namespace

QaResult assessBuild(const BuildRecord& r, const QaOptions& o) {
  const FitResult& fit = r.fit;
  const FrontMask& front_mask = r.front_mask;
  const TextureStats& st = r.texture.stats;
  const FaceQuality& face = r.front.landmarks.quality;
  const float face_width = std::max(1.0f, face.face_width_px);
  QaResult out;
  Json& qa = out.qa;
  qa = qaFigures(r, face_width);
  qa["signals"] = signalsJson(r);
  const double front_iou =
      front_mask.small.empty()
          ? -1.0
          : silhouetteIou(fit.mesh, fit.front_camera, front_mask.small_scale, front_mask.small);
  const double profile_iou =
      fit.has_profile
          ? silhouetteIou(fit.mesh, fit.profile_camera, r.profile.small_scale, r.profile.mask_small)
          : -1.0;
  qa["silhouette_iou"] = {front_iou >= 0 ? Json(front_iou) : Json(nullptr),
                          profile_iou >= 0 ? Json(profile_iou) : Json(nullptr)};

  // Each component gets a score and, when weak, a reason; the quality comes from the predicted
  // error (see QaOptions).
  Json reasons = Json::array();
  double score = qualityFromPrediction(r, face_width, o, &qa);
  const auto component = [&](const std::string& name, double value, const std::string& why) {
    value = std::clamp(value, 0.0, 1.0);
    qa["scores"][name] = value;
    if (value < o.reason_below) reasons.push_back(name + ": " + why);
  };
  component("face_quality", face.overall,
            "the front photo's face is small, blurred, badly exposed or turned");
  const double rel = fit.landmark_rms_px[0] / face_width;
  char why[160];
  std::snprintf(why, sizeof why,
                "the fitted head misses the front landmarks by %.1f%% of the face width (clean "
                "renders: 1.3 to 1.6%%, realistic photos 2 to 4.5%%)",
                100.0 * rel);
  component("landmark_fit", 1.0 - (rel - o.landmark_full) / o.landmark_span, why);
  component("seam", 1.0 - (st.seam_delta_e_after - o.seam_full) / o.seam_span,
            "visible colour step at the front/side seam");
  // A colour step between the photos that a global colour transfer does not remove (a change of
  // light or white balance would be removed) means they show two people or a misplaced texture.
  component("photo_agreement",
            1.0 - (st.seam_delta_e_transferred - o.photo_agreement_full) / o.photo_agreement_span,
            "the skin differs between the photos beyond a change of light (delta E " +
                std::to_string(int(std::lround(st.seam_delta_e_transferred))) +
                " after a colour transfer): they may show different people");
  if (profile_iou >= 0)
    component("silhouette", (profile_iou - o.silhouette_zero) / o.silhouette_span,
              "the fitted head's profile silhouette departs from the photo's");
  if (!r.profile.fallback_error.empty())
    component("profile", o.unregistered_profile,
              "the profile photo could not be read (" + r.profile.fallback_error +
                  "): the head was built from the front photo alone, depth from the shape prior");
  else if (!fit.has_profile)
    component("profile", o.unregistered_profile,
              "the profile photo was not registered: depth comes from the shape prior");
  else if (r.stage1 && r.stage1->profile_unconfirmed)
    component("profile", o.unconfirmed_profile,
              "the profile photo's outline was read without finding the eye, so the read may be "
              "wrong: it counted for little in the fit, and depth comes mostly from the shape "
              "prior");
  if (const PlausibilityCheck* pc = r.plausibility) {
    qa["plausibility"] = {{"ok", pc->ok && pc->fallback.empty()}, {"figures", pc->figures}};
    if (!pc->fallback.empty()) {
      qa["plausibility"]["fitted_reasons"] = pc->fitted_reasons;
      qa["plausibility"]["fitted_figures"] = pc->fitted_figures;
      score = std::min(score, o.plausibility.conservative_quality);
      for (const std::string& why : pc->fitted_reasons)
        reasons.push_back("plausibility: " + why + " (replaced by the conservative fit, " +
                          pc->fallback + ")");
    }
  }
  qa["quality"] = score;
  qa["reasons"] = reasons;
  out.quality = score;
  return out;
}

void addBuildReport(const BuildRecord& r, const QaResult& qa, const std::string& glb_path,
                    Json* report_out) {
  Json& report = *report_out;
  const DecodedPhotos& p = r.photos;
  report["photos"] = {{"front",
                       {{"width", p.front_info.width},
                        {"height", p.front_info.height},
                        {"decoded_width", p.front.width},
                        {"decode_scale", p.front_info.decode_scale},
                        {"focal_35mm", p.front_info.focal_length_35mm}}},
                      {"profile",
                       {{"width", p.profile_info.width},
                        {"height", p.profile_info.height},
                        {"decoded_width", p.profile.width},
                        {"decode_scale", p.profile_info.decode_scale},
                        {"focal_35mm", p.profile_info.focal_length_35mm}}}};
  const FrontLandmarks& lm = r.front.landmarks;
  report["front"] = {
      {"faces_found", lm.faces_found},
      {"face_index", lm.face_index},
      {"detector", lm.face.detector},
      {"face_box", {lm.face.min.x(), lm.face.min.y(), lm.face.max.x(), lm.face.max.y()}},
      {"pose_deg",
       {{"yaw", lm.pose.yaw_deg}, {"pitch", lm.pose.pitch_deg}, {"roll", lm.pose.roll_deg}}},
      {"quality",
       {{"overall", lm.quality.overall},
        {"size", lm.quality.size_score},
        {"blur", lm.quality.blur_score},
        {"exposure", lm.quality.exposure_score},
        {"pose", lm.quality.pose_score}}},
      {"ibug", landmarksJson(lm.ibug)},
      {"fdp", landmarksJson(lm.fdp)}};
  const ProfileResult& prof = r.profile.result;
  report["profile"] = {{"facing_left", prof.facing_left},
                       {"segmentation_confidence", prof.segmentation_confidence},
                       {"head_height_px", prof.head_height_px},
                       {"yaw_deg", prof.yaw_deg},
                       {"yaw_confidence", prof.yaw_confidence},
                       {"landmarks", landmarksJson(prof.landmarks)}};
  if (!r.profile.fallback_error.empty())
    report["fallback"] = {{"front_only", true}, {"profile_error", r.profile.fallback_error}};
  if (r.plausibility && !r.plausibility->fallback.empty())
    report["fallback"]["conservative_fit"] = {{"shape", r.plausibility->fallback},
                                              {"reasons", r.plausibility->fitted_reasons}};
  report["corrected_landmarks"] = {{"front", r.front.corrected}, {"profile", r.profile.corrected}};
  const TextureStats& st = r.texture.stats;
  report["texture_cpu_ms"] = {{"visibility", st.ms_visibility},
                              {"projection", st.ms_projection},
                              {"seam", st.ms_seam},
                              {"fill", st.ms_fill},
                              {"total", st.cpu_ms_total}};
  report["qa"] = qa.qa;
  report["fdp_model"] = Json::array();
  for (const auto& f : r.rig.fdp)
    report["fdp_model"].push_back(
        Json{{"id", f.id}, {"x", f.position.x()}, {"y", f.position.y()}, {"z", f.position.z()}});
  // Reference distances in metres; one FAPU is the distance / 1024 (AU is 1e-5 rad).
  const rig::Fapu& u = r.rig.fapu;
  report["fapu_reference_m"] = {
      {"ES0", u.es0}, {"IRISD0", u.irisd0}, {"ENS0", u.ens0}, {"MNS0", u.mns0}, {"MW0", u.mw0}};
  const FitResult& fit = r.fit;
  report["fit"] = {{"front_camera", cameraJson(fit.front_camera)},
                   {"profile_camera", cameraJson(fit.profile_camera)},
                   {"axis_scale", {fit.axis_scale.x(), fit.axis_scale.y(), fit.axis_scale.z()}},
                   {"front_roll_deg", fit.front_roll_deg},
                   {"front_yaw_deg", fit.front_yaw_deg},
                   {"profile_pitch_deg", fit.profile_pitch_deg}};
  if (r.stage1) {  // the focal-length estimate of photos without one (FocalEstimateOptions)
    report["fit"]["stage1_focal_35mm"] = {r.stage1->estimated_focal_35mm[0],
                                          r.stage1->estimated_focal_35mm[1]};
    report["fit"]["perspective_evidence"] = r.stage1->perspective_evidence;
    report["fit"]["perspective_penalty"] = r.stage1->perspective_penalty;
    report["fit"]["profile_unconfirmed"] = r.stage1->profile_unconfirmed;
  }
  auto trust = [](const SilhouetteTrust& t) {
    return Json{{"background_spread", t.background_spread ? Json(*t.background_spread) : Json()},
                {"sigma_scale", t.sigma_scale}};
  };
  report["fit"]["silhouette_trust"] = {{"front", trust(r.front_mask.trust)},
                                       {"profile", trust(r.profile.trust)}};
  report["output"] = Json{{"glb", glb_path},
                          {"glb_bytes", r.glb.bytes.size()},
                          {"morph_targets", r.rig.targets.size()}};
}

}  // namespace ph::services_internal
