// Profile photo: the stages of detectProfile in order (landmarks/internal/profile_stages.h),
// the options' checks and the result's JSON.
#include "landmarks/profile_landmarks.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>

#include "landmarks/internal/cv_image.h"
#include "landmarks/internal/profile_stages.h"

namespace ph {

namespace {

// INVALID_ARGUMENT unless lo <= v <= hi (NaN fails too).
template <typename T>
Status inRange(const char* name, T v, T lo, T hi) {
  if (v >= lo && v <= hi) return {};
  return makeError(ErrorCode::kInvalidArgument, std::string(name) + " must be " +
                                                    std::to_string(lo) + ".." + std::to_string(hi));
}

// Field `f` of the struct being checked within [lo, hi].
#define PH_CHECK_FIELD(f, lo, hi)                                     \
  PH_RETURN_IF_ERROR(inRange(#f, std::remove_cvref_t<decltype(f)>(f), \
                             std::remove_cvref_t<decltype(f)>(lo),    \
                             std::remove_cvref_t<decltype(f)>(hi)))

// A face-frame window with a0 < a1 and d0 < d1, within 1 F of the nasion.
Status checkWindow(const char* name, const FaceWindow& w) {
  if (w.a0 >= -1 && w.a0 < w.a1 && w.a1 <= 1 && w.d0 >= -1 && w.d0 < w.d1 && w.d1 <= 1) return {};
  return makeError(ErrorCode::kInvalidArgument,
                   std::string(name) + " must have -1 <= a0 < a1 <= 1 and -1 <= d0 < d1 <= 1");
}

}  // namespace

Status AnthropometricPriors::check() const {
  PH_CHECK_FIELD(nose_tip_height, 0.3, 0.9);
  PH_CHECK_FIELD(nasion_above_tip_min, 0, 0.5);
  PH_CHECK_FIELD(nasion_above_tip_max, nasion_above_tip_min, 0.5);
  PH_CHECK_FIELD(glabella_above_nasion_min, 0, 0.3);
  PH_CHECK_FIELD(glabella_above_nasion_max, glabella_above_nasion_min, 0.3);
  PH_CHECK_FIELD(upper_lip_below_tip, 0, 0.5);
  PH_CHECK_FIELD(lower_lip_below_tip, upper_lip_below_tip, 0.5);
  PH_CHECK_FIELD(pogonion_below_tip, lower_lip_below_tip, 0.6);
  PH_CHECK_FIELD(lip_height_tolerance, 0.001, 0.2);
  PH_CHECK_FIELD(facial_line_dead_zone_deg, 0, 45);
  PH_CHECK_FIELD(menton_direction_deg, 0, 80);
  PH_CHECK_FIELD(neck_below_menton, 0, 1);
  PH_CHECK_FIELD(forehead_above_glabella, 0, 0.5);
  PH_CHECK_FIELD(mouth_corner_behind_stomion, 0, 0.3);
  PH_CHECK_FIELD(mouth_corner_below_stomion, -0.1, 0.1);
  PH_CHECK_FIELD(face_fraction_of_head, 0.2, 0.9);
  PH_CHECK_FIELD(nasion_behind_tip, 0, 1);
  PH_CHECK_FIELD(nasion_above_tip, 0, 1);
  PH_CHECK_FIELD(tragion_behind_nasion, 0.2, 1.5);
  PH_CHECK_FIELD(tragion_below_nasion, -0.5, 1);
  PH_CHECK_FIELD(ear_length, 0.1, 1);
  PH_CHECK_FIELD(ear_width_ratio, 0.1, 1.5);
  PH_CHECK_FIELD(ear_lean_deg, -45, 45);
  PH_CHECK_FIELD(ear_center_behind_tragion, -0.5, 0.5);
  PH_CHECK_FIELD(otobasion_above_center, 0, 0.5);
  PH_CHECK_FIELD(gonion_below_tragion, 0, 1.5);
  PH_CHECK_FIELD(gonion_forward_of_tragion, -0.5, 0.5);
  PH_CHECK_FIELD(canthus_lateral_of_nasion, 0.05, 1);
  PH_CHECK_FIELD(canthus_behind_nasion, 0, 1);
  return {};
}

Status ProfileSegmentationOptions::check() const {
  for (int c = 0; c < 3; ++c) {
    PH_CHECK_FIELD(skin_ycrcb_min[c], 0, 255);
    PH_CHECK_FIELD(skin_ycrcb_max[c], skin_ycrcb_min[c], 255);
    PH_CHECK_FIELD(skin_hsv_min[c], 0, 255);
    PH_CHECK_FIELD(skin_hsv_max[c], skin_hsv_min[c], 255);
    PH_CHECK_FIELD(wide_skin_ycrcb_min[c], 0, skin_ycrcb_max[c]);
    PH_CHECK_FIELD(wide_skin_hsv_min[c], 0, 255);
    PH_CHECK_FIELD(wide_skin_hsv_max[c], wide_skin_hsv_min[c], 255);
  }
  PH_CHECK_FIELD(skin_open_px, 1, 31);
  PH_CHECK_FIELD(colour_step, 1, 442);
  PH_CHECK_FIELD(frame_run_min_px, 0, 1000);
  PH_CHECK_FIELD(frame_run_divisor, 1, 1000);
  PH_CHECK_FIELD(frame_part_weight, 0, 1);
  PH_CHECK_FIELD(seed_overlap_weight, 0, 100);
  PH_CHECK_FIELD(join_reach_px, 1, 63);
  PH_CHECK_FIELD(join_max_chroma, 0, 255);
  PH_CHECK_FIELD(ambiguous_part_divisor, 1, 100);
  PH_CHECK_FIELD(min_core_area, 0, 1);
  PH_CHECK_FIELD(grow_reach, 0, 2);
  PH_CHECK_FIELD(grow_reach_min_px, 0, 100);
  PH_CHECK_FIELD(hair_ring_px, 1, 63);
  PH_CHECK_FIELD(hair_rows, 0, 1);
  PH_CHECK_FIELD(hair_max_luma, 0, 1);
  PH_CHECK_FIELD(border_band_min_px, 1, 100);
  PH_CHECK_FIELD(border_band_divisor, 1, 1000);
  PH_CHECK_FIELD(border_keep_px, 1, 63);
  PH_CHECK_FIELD(sure_erode_px, 1, 63);
  PH_CHECK_FIELD(coarse_open_px, 1, 63);
  PH_CHECK_FIELD(leak_radius, 0, 0.2);
  PH_CHECK_FIELD(leak_radius_min_px, 1, 100);
  PH_CHECK_FIELD(bay_min_head_px, 0, 100000);
  PH_CHECK_FIELD(bay_shrink, 1, 16);
  PH_CHECK_FIELD(bay_close, 0, 0.2);
  PH_CHECK_FIELD(bay_dark_luma, 0, 1);
  PH_CHECK_FIELD(bay_min_dark_share, 0, 1);
  PH_CHECK_FIELD(refine_band_work_px, 0, 16);
  PH_CHECK_FIELD(refine_pad_bands, 0, 16);
  PH_CHECK_FIELD(refine_window_bands, 1, 16);
  PH_CHECK_FIELD(edge_min_points, 3, 100000);
  PH_CHECK_FIELD(edge_samples, 1, 100000);
  PH_CHECK_FIELD(edge_tangent_span, 1, 100);
  PH_CHECK_FIELD(edge_probe_px, 0.5, 100);
  PH_CHECK_FIELD(edge_full_contrast, 1, 442);
  PH_CHECK_FIELD(cascade_rows, 24, 4096);
  PH_CHECK_FIELD(cascade_scale_factor, 1.01, 2);
  PH_CHECK_FIELD(cascade_min_neighbors, 0, 100);
  PH_CHECK_FIELD(cascade_min_face_divisor, 1, 100);
  PH_CHECK_FIELD(max_box_fill, 0, 1);
  return {};
}

Status ProfileViewOptions::check() const {
  PH_CHECK_FIELD(head_length_rows, 0.05, 1);
  PH_CHECK_FIELD(head_height_per_length, 0.5, 3);
  PH_CHECK_FIELD(crop_rows, 0, 2);
  PH_CHECK_FIELD(crop_neck, 0, 0.5);
  PH_CHECK_FIELD(crop_run, 0, 1);
  PH_CHECK_FIELD(crop_max_rows, 16, 100000);
  PH_CHECK_FIELD(nose_band_top, 0, 1);
  PH_CHECK_FIELD(nose_band_bottom, nose_band_top, 2);
  PH_CHECK_FIELD(protrusion_sigma, 0, 1);
  PH_CHECK_FIELD(protrusion_sigma_min_px, 0.5, 100);
  PH_CHECK_FIELD(skin_inset, 0, 0.2);
  PH_CHECK_FIELD(skin_inset_min_px, 0, 100);
  PH_CHECK_FIELD(skin_max_chroma, 0, 255);
  PH_CHECK_FIELD(skin_min_lightness, 0, 1);
  PH_CHECK_FIELD(skin_reach, 0, 1);
  PH_CHECK_FIELD(skin_reach_min_px, 1, 1000);
  PH_CHECK_FIELD(skin_run_px, 1, 100);
  PH_CHECK_FIELD(lead_step, 0, 0.25);
  PH_CHECK_FIELD(lead_max, 0, 1);
  PH_CHECK_FIELD(lead_hold_divisor, 1, 100);
  PH_CHECK_FIELD(lead_min_px, 0, 100);
  PH_CHECK_FIELD(lead_min, 0, 0.5);
  PH_CHECK_FIELD(lead_margin, 1, 10);
  return {};
}

Status ProfileOutlineOptions::check() const {
  PH_CHECK_FIELD(crown_flat, 0, 0.1);
  PH_CHECK_FIELD(walk_turn_back, 0.01, 1);
  PH_CHECK_FIELD(walk_min_steps, 0, 10000);
  PH_CHECK_FIELD(chain_side_points, 1, 100000);
  PH_CHECK_FIELD(smooth, 0, 0.1);
  PH_CHECK_FIELD(smooth_min_px, 0.1, 50);
  PH_CHECK_FIELD(face_rows_top, 0, 1);
  PH_CHECK_FIELD(face_rows_bottom, face_rows_top, 2);
  PH_CHECK_FIELD(skin_min_luma, 0, 1);
  PH_CHECK_FIELD(skull_search, 0, 1);
  PH_CHECK_FIELD(skull_run_px, 0, 100);
  PH_CHECK_FIELD(nose_step, 0, 0.25);
  PH_CHECK_FIELD(nose_rows_top, 0, 1);
  PH_CHECK_FIELD(nose_rows_bottom, nose_rows_top, 1);
  PH_CHECK_FIELD(nose_candidate_share, 0, 1);
  PH_CHECK_FIELD(nose_tip_window, 0, 4);
  PH_CHECK_FIELD(min_head_height_px, 1, 1000);
  PH_CHECK_FIELD(lip_search, 0.1, 1);
  PH_CHECK_FIELD(lip_window, 0, 0.1);
  PH_CHECK_FIELD(lip_prominence, 0, 0.1);
  PH_CHECK_FIELD(flat_lip_prominence, 0, lip_prominence);
  PH_CHECK_FIELD(crest_dip, 0, 0.1);
  PH_CHECK_FIELD(prominence_weight, 0, 100);
  PH_CHECK_FIELD(prominence_unit, 1e-4, 1);
  PH_CHECK_FIELD(height_tolerances, 1, 10);
  PH_CHECK_FIELD(chin_search, 0, 1);
  PH_CHECK_FIELD(chin_turn_back, 0, 1);
  PH_CHECK_FIELD(menton_search, 0, 1);
  PH_CHECK_FIELD(menton_neck, 0, 1);
  PH_CHECK_FIELD(neck_row_tolerance_px, 0, 100);
  PH_CHECK_FIELD(hair_inset, 0, 0.2);
  PH_CHECK_FIELD(hair_run, 0, 0.2);
  PH_CHECK_FIELD(hair_run_min, 1, 100);
  PH_CHECK_FIELD(hair_min_lab, 0, 442);
  PH_CHECK_FIELD(hair_check, 0, 0.5);
  PH_CHECK_FIELD(hair_share, 0, 1);
  PH_CHECK_FIELD(hair_min_above_glabella, 0, 0.5);
  return {};
}

Status ProfileSideOptions::check() const {
  PH_CHECK_FIELD(lip_line_reach, 0, 0.2);
  PH_CHECK_FIELD(lip_line_reach_min_px, 1, 100);
  PH_CHECK_FIELD(lip_trace_start, 0, 0.5);
  PH_CHECK_FIELD(lip_trace_end, lip_trace_start, 0.5);
  PH_CHECK_FIELD(lip_line_min_dark, 0, 255);
  PH_CHECK_FIELD(lip_line_contrast, 0, 1);
  PH_CHECK_FIELD(lip_line_follow, 0, 1);
  PH_CHECK_FIELD(lip_line_max_gap, 0, 100);
  PH_CHECK_FIELD(lip_min_length, 0, 0.5);
  PH_CHECK_FIELD(lip_prior_tolerance, 0, 0.5);
  PH_CHECK_FIELD(ear_reach, 0, 0.5);
  PH_CHECK_FIELD(ear_steps, 1, 100);
  for (const float s : ear_scales) PH_RETURN_IF_ERROR(inRange("ear_scales", s, 0.25f, 4.0f));
  PH_CHECK_FIELD(ear_prior_pull, 0, 1);
  PH_CHECK_FIELD(ear_seen_gain, 0, 100);
  PH_CHECK_FIELD(ear_inset_px, 1, 63);
  PH_CHECK_FIELD(min_face_height_px, 1, 1000);
  return {};
}

Status ProfileSmallHeadOptions::check() const {
  PH_CHECK_FIELD(search_rows, 100, 4000);
  PH_CHECK_FIELD(min_core_rows, 4, 4000);
  PH_CHECK_FIELD(crop_sides, 1.5f, 10.0f);
  return {};
}

Status ProfileEyeOptions::check() const {
  PH_CHECK_FIELD(min_face_height_px, 1, 10000);
  PH_RETURN_IF_ERROR(checkWindow("skin_window", skin_window));
  PH_CHECK_FIELD(skin_min_pixels, 1, 100000);
  PH_CHECK_FIELD(skin_min_intensity, 0, 255);
  PH_CHECK_FIELD(skin_min_chroma, 0, 1);
  PH_CHECK_FIELD(inside_erode_px, 1, 63);
  PH_CHECK_FIELD(extreme_band, 0, 0.2);
  PH_RETURN_IF_ERROR(checkWindow("eye_window", eye_window));
  PH_CHECK_FIELD(white_min_intensity, 0, 2);
  PH_CHECK_FIELD(white_max_chroma, 0, 2);
  PH_CHECK_FIELD(white_min_side, 0, 0.5);
  PH_CHECK_FIELD(white_max_window_divisor, 1, 1000);
  PH_CHECK_FIELD(eye_top_default, -1, 1);
  PH_RETURN_IF_ERROR(checkWindow("brow_window", brow_window));
  PH_CHECK_FIELD(brow_eye_gap, 0, 0.5);
  PH_CHECK_FIELD(brow_max_intensity, 0, 1);
  PH_CHECK_FIELD(brow_close_px, 1, 63);
  PH_CHECK_FIELD(brow_min_area, 0, 0.1);
  PH_CHECK_FIELD(brow_min_length, 0, 1);
  PH_CHECK_FIELD(brow_max_arch, 0, 1);
  PH_CHECK_FIELD(brow_max_arch_ratio, 0, 10);
  PH_CHECK_FIELD(brow_edge_clear, 0, 0.5);
  return {};
}

Status ProfileLabelOptions::check() const {
  PH_CHECK_FIELD(min_reference_pixels, 1, 100000);
  PH_CHECK_FIELD(min_chroma_spread, 0.0001, 0.2);
  PH_CHECK_FIELD(skin_max_spreads, 0.5, 20);
  PH_CHECK_FIELD(skin_max_chroma, 0.001, 1);
  PH_CHECK_FIELD(skin_min_lightness, 0, 1);
  PH_CHECK_FIELD(hair_max_lightness, 0, 1);
  PH_CHECK_FIELD(min_skin_part, 0, 1);
  PH_CHECK_FIELD(skin_part_reach, 0, 0.2);
  PH_CHECK_FIELD(outline_window, 0, 0.1);
  PH_CHECK_FIELD(yaw_min_deg, 0, 90);
  PH_CHECK_FIELD(yaw_max_deg, 90, 180);
  return {};
}

Status ProfileConfidences::check() const {
  for (const float f : {nasion, glabella, lip, lip_fallback, subnasale_fallback, stomion, chin,
                        receding_chin, menton, neck, hairline, forehead, mouth_corner,
                        mouth_corner_prior, eye, ear_seen, ear_prior, jaw_angle, on_hair})
    PH_RETURN_IF_ERROR(inRange("confidence factors", f, 0.0f, 1.0f));
  return {};
}

#undef PH_CHECK_FIELD

Status ProfileOptions::check() const {
  if (work_height < 64 || work_height > 2048)
    return makeError(ErrorCode::kInvalidArgument, "work_height must be 64..2048");
  if (grabcut_iterations < 1 || grabcut_iterations > 20)
    return makeError(ErrorCode::kInvalidArgument, "grabcut_iterations must be 1..20");
  if (refine_band_px < 1 || refine_band_px > 64)
    return makeError(ErrorCode::kInvalidArgument, "refine_band_px must be 1..64");
  if (!(min_head_fraction > 0 && min_head_fraction < 1))
    return makeError(ErrorCode::kInvalidArgument, "min_head_fraction must be in (0, 1)");
  if (!(min_confidence >= 0 && min_confidence <= 1))
    return makeError(ErrorCode::kInvalidArgument, "min_confidence must be 0..1");
  if (!(max_symmetry > 0 && max_symmetry <= 1))
    return makeError(ErrorCode::kInvalidArgument, "max_symmetry must be in (0, 1]");
  if (!(min_nose_protrusion >= 0 && min_nose_protrusion < 0.5f))
    return makeError(ErrorCode::kInvalidArgument, "min_nose_protrusion must be in [0, 0.5)");
  if (crop_margin_px < 0 || crop_margin_px > 64)
    return makeError(ErrorCode::kInvalidArgument, "crop_margin_px must be 0..64");
  PH_RETURN_IF_ERROR(segmentation.check());
  PH_RETURN_IF_ERROR(small_head.check());
  PH_RETURN_IF_ERROR(view.check());
  PH_RETURN_IF_ERROR(outline.check());
  PH_RETURN_IF_ERROR(side.check());
  PH_RETURN_IF_ERROR(eye.check());
  PH_RETURN_IF_ERROR(labels.check());
  PH_RETURN_IF_ERROR(confidence.check());
  PH_RETURN_IF_ERROR(priors.check());
  return {};
}

namespace {

// The canonical results back in the photo's own pixels.
ProfileResult toPhotoResult(const cv::Mat& rgb, const internal::ProfileSegmentation& seg,
                            const internal::ProfileView& view,
                            const internal::ProfileOutline& outline,
                            const internal::ProfileMidline& mid,
                            const internal::ProfileLabels& labels, int radius,
                            const internal::ProfileYaw& yaw, Landmarks2D lm) {
  const int W = rgb.cols, H = rgb.rows;
  ProfileResult result;
  result.facing_left = view.facing_left;
  result.segmentation_confidence = seg.confidence;
  result.head_height_px = mid.head_h;
  result.yaw_deg = yaw.yaw_deg;
  result.yaw_confidence = yaw.confidence;
  auto toPhoto = [&](Vec2f p) {
    if (view.facing_left) p.x() = float(W) - p.x();
    return p;
  };
  for (Landmark2D& l : lm) l.position = toPhoto(l.position);
  result.landmarks = std::move(lm);
  const int i_end = mid.neck_row >= 0 ? mid.neck_row : int(outline.front.size()) - 1;
  for (int i = 0; i <= i_end; ++i) {
    const Vec2f& p = outline.front[size_t(i)];
    result.outline.push_back(toPhoto(p));
    result.outline_labels.push_back(
        OutlineLabel(internal::labelAt(labels, outline.mask, p, radius)));
  }
  result.mask = Raster<uint8_t>(W, H);
  std::copy(seg.mask.datastart, seg.mask.dataend, result.mask.data.begin());
  cv::Mat skin = labels.labels == internal::kLabelSkin;
  if (view.facing_left) cv::flip(skin, skin, 1);
  result.skin_mask = Raster<uint8_t>(W, H);
  std::copy(skin.datastart, skin.dataend, result.skin_mask.data.begin());
  return result;
}

}  // namespace

namespace {

// The stages after the view check, with the face taken to point the way `view` says.
Expected<ProfileResult> readFacing(const cv::Mat& rgb, const internal::ProfileSegmentation& seg,
                                   const internal::ProfileView& view, const ProfileOptions& o) {
  const internal::ProfileOutline outline = internal::canonicalOutline(rgb, seg, view, o);
  auto mid = internal::findMidline(outline, view, o);
  if (!mid) return mid.error();
  Landmarks2D lm;
  internal::addMidlinePoints(outline, *mid, seg.confidence, o, lm);
  internal::addSidePoints(outline, *mid, view.facing_left, seg.confidence, o, lm);
  const internal::ProfileLabels labels = internal::labelProfile(outline, *mid, o);
  const int radius = std::max(2, int(o.labels.outline_window * view.hb));
  // The top and back of the skull on hair are the hair's outline, not the skull's.
  for (Landmark2D& l : lm)
    if ((l.id == fdpId(11, 4) || l.id == fdpId(11, 6)) &&
        internal::labelAt(labels, outline.mask, l.position, radius) == internal::kLabelHair)
      l.confidence *= o.confidence.on_hair;
  const internal::ProfileYaw yaw = internal::estimateYaw(outline, *mid, lm, view.facing_left, o);
  return toPhotoResult(rgb, seg, view, outline, *mid, labels, radius, yaw, std::move(lm));
}

// One read of the profile photo with the skin bounds of `o`.
Expected<ProfileResult> readProfile(const cv::Mat& rgb, const ProfileOptions& o) {
  const internal::ScopedRngSeed rng_seed;  // each read as if alone
  auto seg = internal::segmentProfile(rgb, o);
  if (!seg) return seg.error();
  auto view = internal::checkProfileView(rgb, *seg, o);
  if (!view) return view.error();
  auto read = readFacing(rgb, *seg, *view, o);
  // The outline's protrusions decide the facing, and an ear, a tuft of hair or a bun behind
  // the head can out-protrude the nose. The visible eye sits on the face's side only, so a
  // read that finds no eye is checked against the other facing, which wins if it finds one.
  if (!o.facing_eye_check || (read && read->yaw_confidence > 0)) return read;
  internal::ProfileView flipped = *view;
  flipped.facing_left = !view->facing_left;
  auto other = readFacing(rgb, *seg, flipped, o);
  if (other && other->yaw_confidence > 0) return other;
  return read;
}

// The second read's options: the wide skin bounds.
ProfileOptions wideSkin(const ProfileOptions& o) {
  ProfileOptions wide = o;
  wide.segmentation.skin_ycrcb_min = o.segmentation.wide_skin_ycrcb_min;
  wide.segmentation.skin_hsv_min = o.segmentation.wide_skin_hsv_min;
  wide.segmentation.skin_hsv_max = o.segmentation.wide_skin_hsv_max;
  return wide;
}

// A read of a crop around the skin part that smallHeadCandidate finds, mapped back to the
// photo; only a crop smaller than the photo is worth it.
Expected<ProfileResult> readSmallHead(const cv::Mat& rgb, const ProfileOptions& o) {
  const std::optional<cv::Rect> core = internal::smallHeadCandidate(rgb, o);
  if (!core) return makeError(ErrorCode::kNoHead, "no small head-like skin region");
  const int side = int(o.small_head.crop_sides * float(std::max(core->width, core->height)));
  const cv::Point centre(core->x + core->width / 2, core->y + core->height / 2);
  const cv::Rect crop = cv::Rect(centre.x - side / 2, centre.y - side / 2, side, side) &
                        cv::Rect(0, 0, rgb.cols, rgb.rows);
  if (crop.height >= rgb.rows * 9 / 10 || crop.width < 32 || crop.height < 32)
    return makeError(ErrorCode::kNoHead, "no small head-like skin region");
  auto r = readProfile(rgb(crop).clone(), o);
  if (!r) return r.error();
  // A crop read whose face side shows no eye took skin-coloured clothes or background for a
  // face in half the realistic photos where it ran; with the eye seen, none did.
  if (!(r->yaw_confidence > 0))
    return makeError(ErrorCode::kNoHead, "a small head-like region without a visible eye");
  const Vec2f offset(float(crop.x), float(crop.y));
  for (Landmark2D& l : r->landmarks) l.position += offset;
  for (Vec2f& p : r->outline) p += offset;
  auto paste = [&](const Raster<uint8_t>& part) {
    Raster<uint8_t> full(rgb.cols, rgb.rows, 0);
    for (int y = 0; y < part.height; ++y)
      for (int x = 0; x < part.width; ++x) full.at(x + crop.x, y + crop.y) = part.at(x, y);
    return full;
  };
  r->mask = paste(r->mask);
  r->skin_mask = paste(r->skin_mask);
  return r;
}

}  // namespace

Expected<ProfileResult> detectProfile(const Image& image, const ProfileOptions& o) {
  PH_RETURN_IF_ERROR(o.check());
  if (image.empty() || image.width < 32 || image.height < 32 ||
      (image.channels != 1 && image.channels != 3 && image.channels != 4))
    return makeError(ErrorCode::kInvalidArgument,
                     "the profile image is empty or has an unsupported layout");
  const cv::Mat rgb = internal::toRgbMat(image);  // read-only view
  auto first = readProfile(rgb, o);
  // Only a read that found no head is retried: a cropped head or a front view read again with
  // wider bounds took skin-coloured background (leaves, stripes) for the head.
  if (first || first.error().code != ErrorCode::kNoHead) return first;
  if (o.retry_wide_skin)
    if (auto second = readProfile(rgb, wideSkin(o))) return second;
  if (o.small_head.enabled)
    if (auto small = readSmallHead(rgb, o)) return small;
  return first;  // the first read's error is the one to explain
}

std::string profileResultJson(const ProfileResult& r, bool include_outline) {
  nlohmann::json j;
  j["view"] = "profile";
  j["facing"] = r.facing_left ? "left" : "right";
  j["segmentation_confidence"] = r.segmentation_confidence;
  j["head_height_px"] = r.head_height_px;
  j["yaw_deg"] = r.yaw_deg;
  j["yaw_confidence"] = r.yaw_confidence;
  j["landmarks"] = nlohmann::json::object();
  for (const Landmark2D& l : r.landmarks)
    j["landmarks"][l.id] = {
        {"x", l.position.x()}, {"y", l.position.y()}, {"confidence", l.confidence}};
  if (include_outline) {
    nlohmann::json o = nlohmann::json::array();
    for (const Vec2f& p : r.outline) o.push_back({p.x(), p.y()});
    j["outline"] = o;
    static const char* names[] = {"skin", "hair", "other"};
    nlohmann::json labels = nlohmann::json::array();
    for (const OutlineLabel l : r.outline_labels) labels.push_back(names[int(l)]);
    j["outline_labels"] = labels;
  }
  return j.dump(2);
}

}  // namespace ph
