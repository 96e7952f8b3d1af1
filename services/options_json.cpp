#include "services/options_json.h"

#include <array>
#include <concepts>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/types.h"

namespace ph {
namespace {

using Json = nlohmann::json;

// The number of data members of an aggregate: the longest brace list of values convertible to
// anything that initialises it (each nested struct or vector takes one value).
struct AnyField {
  template <class T>
  operator T() const;
};
template <class T, class... A>
consteval size_t fieldCount() {
  if constexpr (requires { T{std::declval<A>()..., AnyField{}}; })
    return fieldCount<T, A..., AnyField>();
  else
    return sizeof...(A);
}

void toJson(Json& j, const ArapOptions& o);
void fromJson(const Json& j, ArapOptions& o);
void toJson(Json& j, const SoftArapOptions& o);
void fromJson(const Json& j, SoftArapOptions& o);
void toJson(Json& j, const InnerPartOptions& o);
void fromJson(const Json& j, InnerPartOptions& o);
void toJson(Json& j, const LevenbergMarquardtOptions& o);
void fromJson(const Json& j, LevenbergMarquardtOptions& o);
void toJson(Json& j, const FitSolverOptions& o);
void fromJson(const Json& j, FitSolverOptions& o);
void toJson(Json& j, const FitOptions& o);
void fromJson(const Json& j, FitOptions& o);
void toJson(Json& j, const ModelFitOptions& o);
void fromJson(const Json& j, ModelFitOptions& o);
void toJson(Json& j, const CameraPriorOptions& o);
void fromJson(const Json& j, CameraPriorOptions& o);
void toJson(Json& j, const FocalEstimateOptions& o);
void fromJson(const Json& j, FocalEstimateOptions& o);
void toJson(Json& j, const PriorRefineOptions& o);
void fromJson(const Json& j, PriorRefineOptions& o);
void toJson(Json& j, const FaceDetectorOptions& o);
void fromJson(const Json& j, FaceDetectorOptions& o);
void toJson(Json& j, const FaceConfirmOptions& o);
void fromJson(const Json& j, FaceConfirmOptions& o);
void toJson(Json& j, const FrontLandmarksOptions& o);
void fromJson(const Json& j, FrontLandmarksOptions& o);
void toJson(Json& j, const AnthropometricPriors& o);
void fromJson(const Json& j, AnthropometricPriors& o);
void toJson(Json& j, const ProfileSegmentationOptions& o);
void fromJson(const Json& j, ProfileSegmentationOptions& o);
void toJson(Json& j, const ProfileViewOptions& o);
void fromJson(const Json& j, ProfileViewOptions& o);
void toJson(Json& j, const ProfileOutlineOptions& o);
void fromJson(const Json& j, ProfileOutlineOptions& o);
void toJson(Json& j, const ProfileSideOptions& o);
void fromJson(const Json& j, ProfileSideOptions& o);
void toJson(Json& j, const FaceWindow& o);
void fromJson(const Json& j, FaceWindow& o);
void toJson(Json& j, const ProfileEyeOptions& o);
void fromJson(const Json& j, ProfileEyeOptions& o);
void toJson(Json& j, const ProfileSmallHeadOptions& o);
void fromJson(const Json& j, ProfileSmallHeadOptions& o);
void toJson(Json& j, const ProfileLabelOptions& o);
void fromJson(const Json& j, ProfileLabelOptions& o);
void toJson(Json& j, const ProfileConfidences& o);
void fromJson(const Json& j, ProfileConfidences& o);
void toJson(Json& j, const ProfileOptions& o);
void fromJson(const Json& j, ProfileOptions& o);
void toJson(Json& j, const rig::RigShape& o);
void fromJson(const Json& j, rig::RigShape& o);
void toJson(Json& j, const rig::RigOptions& o);
void fromJson(const Json& j, rig::RigOptions& o);
void toJson(Json& j, const AtlasOptions& o);
void fromJson(const Json& j, AtlasOptions& o);
void toJson(Json& j, const TexturePartitionOptions& o);
void fromJson(const Json& j, TexturePartitionOptions& o);
void toJson(Json& j, const TextureSeamOptions& o);
void fromJson(const Json& j, TextureSeamOptions& o);
void toJson(Json& j, const TextureFillOptions& o);
void fromJson(const Json& j, TextureFillOptions& o);
void toJson(Json& j, const TextureDelightOptions& o);
void fromJson(const Json& j, TextureDelightOptions& o);
void toJson(Json& j, const StockPartOptions& o);
void fromJson(const Json& j, StockPartOptions& o);
void toJson(Json& j, const TextureBuilderOptions& o);
void fromJson(const Json& j, TextureBuilderOptions& o);
void toJson(Json& j, const HeadTopOptions& o);
void fromJson(const Json& j, HeadTopOptions& o);
void toJson(Json& j, const BackgroundSpreadOptions& o);
void fromJson(const Json& j, BackgroundSpreadOptions& o);
void toJson(Json& j, const SilhouetteTrustOptions& o);
void fromJson(const Json& j, SilhouetteTrustOptions& o);
void toJson(Json& j, const EyeStateOptions& o);
void fromJson(const Json& j, EyeStateOptions& o);
void toJson(Json& j, const PlausibilityOptions& o);
void fromJson(const Json& j, PlausibilityOptions& o);
void toJson(Json& j, const QaOptions& o);
void fromJson(const Json& j, QaOptions& o);
void toJson(Json& j, const PipelineOptions& o);
void fromJson(const Json& j, PipelineOptions& o);

template <class T>
concept OptionsStruct = requires(Json& j, const T& v) {
  toJson(j, v);
};

template <class T>
Json encode(const T& v) {
  if constexpr (OptionsStruct<T>) {
    Json j;
    toJson(j, v);
    return j;
  } else if constexpr (std::is_enum_v<T>) {
    return static_cast<std::underlying_type_t<T>>(v);
  } else {
    return v;  // numbers, bools, strings
  }
}
template <class S, int R, int C, int O, int MR, int MC>
Json encode(const Eigen::Matrix<S, R, C, O, MR, MC>& v) {
  Json a = Json::array();
  for (int i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}
template <class A, class B>
Json encode(const std::pair<A, B>& v) {
  return Json::array({encode(v.first), encode(v.second)});
}
template <class T, size_t N>
Json encode(const std::array<T, N>& v) {
  Json a = Json::array();
  for (const T& x : v) a.push_back(encode(x));
  return a;
}
template <class T>
Json encode(const std::vector<T>& v) {
  Json a = Json::array();
  for (const T& x : v) a.push_back(encode(x));
  return a;
}

template <class T>
void decode(const Json& j, T& v) {
  if constexpr (OptionsStruct<T>) {
    if (!j.is_object()) throw Json::type_error::create(302, "expected an object", &j);
    fromJson(j, v);
  } else if constexpr (std::is_enum_v<T>) {
    v = static_cast<T>(j.get<std::underlying_type_t<T>>());
  } else {
    j.get_to(v);
  }
}
template <class S, int R, int C, int O, int MR, int MC>
void decode(const Json& j, Eigen::Matrix<S, R, C, O, MR, MC>& v) {
  if (!j.is_array() || int(j.size()) != v.size())
    throw Json::type_error::create(302, "expected an array of " + std::to_string(v.size()), &j);
  for (int i = 0; i < v.size(); ++i) v(i) = j[size_t(i)].get<S>();
}
template <class A, class B>
void decode(const Json& j, std::pair<A, B>& v) {
  if (!j.is_array() || j.size() != 2) throw Json::type_error::create(302, "expected a pair", &j);
  decode(j[0], v.first);
  decode(j[1], v.second);
}
template <class T, size_t N>
void decode(const Json& j, std::array<T, N>& v) {
  if (!j.is_array() || j.size() != N)
    throw Json::type_error::create(302, "expected an array of " + std::to_string(N), &j);
  for (size_t i = 0; i < N; ++i) decode(j[i], v[i]);
}
template <class T>
void decode(const Json& j, std::vector<T>& v) {
  if (!j.is_array()) throw Json::type_error::create(302, "expected an array", &j);
  v.assign(j.size(), T{});
  for (size_t i = 0; i < j.size(); ++i) decode(j[i], v[i]);
}

template <class T>
void put(Json& j, const char* key, const T& v) {
  j[key] = encode(v);
}
template <class T>
void get(const Json& j, const char* key, T& v) {
  if (auto it = j.find(key); it != j.end()) decode(*it, v);
}

// ArapOptions: 3 fields.
static_assert(fieldCount<ArapOptions>() == 3, "ArapOptions: a field is missing below");
void toJson(Json& j, const ArapOptions& o) {
  j = Json::object();
  put(j, "iterations", o.iterations);
  put(j, "tolerance", o.tolerance);
  put(j, "rotation_smoothing", o.rotation_smoothing);
}
void fromJson(const Json& j, ArapOptions& o) {
  get(j, "iterations", o.iterations);
  get(j, "tolerance", o.tolerance);
  get(j, "rotation_smoothing", o.rotation_smoothing);
}

// SoftArapOptions: 8 fields.
static_assert(fieldCount<SoftArapOptions>() == 8, "SoftArapOptions: a field is missing below");
void toJson(Json& j, const SoftArapOptions& o) {
  j = Json::object();
  put(j, "iterations", o.iterations);
  put(j, "regularization", o.regularization);
  put(j, "cotangent", o.cotangent);
  put(j, "min_weight", o.min_weight);
  put(j, "laplacian_detail", o.laplacian_detail);
  put(j, "area_weight_power", o.area_weight_power);
  put(j, "cg_tolerance", o.cg_tolerance);
  put(j, "cg_max_iterations", o.cg_max_iterations);
}
void fromJson(const Json& j, SoftArapOptions& o) {
  get(j, "iterations", o.iterations);
  get(j, "regularization", o.regularization);
  get(j, "cotangent", o.cotangent);
  get(j, "min_weight", o.min_weight);
  get(j, "laplacian_detail", o.laplacian_detail);
  get(j, "area_weight_power", o.area_weight_power);
  get(j, "cg_tolerance", o.cg_tolerance);
  get(j, "cg_max_iterations", o.cg_max_iterations);
}

// InnerPartOptions: 2 fields.
static_assert(fieldCount<InnerPartOptions>() == 2, "InnerPartOptions: a field is missing below");
void toJson(Json& j, const InnerPartOptions& o) {
  j = Json::object();
  put(j, "margin", o.margin);
  put(j, "falloff_rings", o.falloff_rings);
}
void fromJson(const Json& j, InnerPartOptions& o) {
  get(j, "margin", o.margin);
  get(j, "falloff_rings", o.falloff_rings);
}

// LevenbergMarquardtOptions: 8 fields.
static_assert(fieldCount<LevenbergMarquardtOptions>() == 8,
              "LevenbergMarquardtOptions: a field is missing below");
void toJson(Json& j, const LevenbergMarquardtOptions& o) {
  j = Json::object();
  put(j, "max_iterations", o.max_iterations);
  put(j, "max_tries", o.max_tries);
  put(j, "initial_lambda", o.initial_lambda);
  put(j, "lambda_decrease", o.lambda_decrease);
  put(j, "lambda_increase", o.lambda_increase);
  put(j, "min_lambda", o.min_lambda);
  put(j, "diagonal_epsilon", o.diagonal_epsilon);
  put(j, "relative_tolerance", o.relative_tolerance);
}
void fromJson(const Json& j, LevenbergMarquardtOptions& o) {
  get(j, "max_iterations", o.max_iterations);
  get(j, "max_tries", o.max_tries);
  get(j, "initial_lambda", o.initial_lambda);
  get(j, "lambda_decrease", o.lambda_decrease);
  get(j, "lambda_increase", o.lambda_increase);
  get(j, "min_lambda", o.min_lambda);
  get(j, "diagonal_epsilon", o.diagonal_epsilon);
  get(j, "relative_tolerance", o.relative_tolerance);
}

// FitSolverOptions: 4 fields.
static_assert(fieldCount<FitSolverOptions>() == 4, "FitSolverOptions: a field is missing below");
void toJson(Json& j, const FitSolverOptions& o) {
  j = Json::object();
  put(j, "global", o.global);
  put(j, "global_contour_iterations", o.global_contour_iterations);
  put(j, "profile_alignment", o.profile_alignment);
  put(j, "jacobian_step", o.jacobian_step);
}
void fromJson(const Json& j, FitSolverOptions& o) {
  get(j, "global", o.global);
  get(j, "global_contour_iterations", o.global_contour_iterations);
  get(j, "profile_alignment", o.profile_alignment);
  get(j, "jacobian_step", o.jacobian_step);
}

// FitOptions: 50 fields.
static_assert(fieldCount<FitOptions>() == 50, "FitOptions: a field is missing below");
void toJson(Json& j, const FitOptions& o) {
  j = Json::object();
  put(j, "anisotropic", o.anisotropic);
  put(j, "max_log_scale", o.max_log_scale);
  put(j, "global_taper", o.global_taper);
  put(j, "global_taper_prior", o.global_taper_prior);
  put(j, "fix_profile_pose", o.fix_profile_pose);
  put(j, "profile_alignment_min_confidence", o.profile_alignment_min_confidence);
  put(j, "profile_pitch_min_points", o.profile_pitch_min_points);
  put(j, "profile_max_pitch_deg", o.profile_max_pitch_deg);
  put(j, "nonrigid_only_features", o.nonrigid_only_features);
  put(j, "global_contour_rounds", o.global_contour_rounds);
  put(j, "global_contour_weight", o.global_contour_weight);
  put(j, "solver", o.solver);
  put(j, "min_front_landmarks", o.min_front_landmarks);
  put(j, "min_profile_landmarks", o.min_profile_landmarks);
  put(j, "face_height_fallback", o.face_height_fallback);
  put(j, "icp_rounds", o.icp_rounds);
  put(j, "arap", o.arap);
  put(j, "soft_rounds", o.soft_rounds);
  put(j, "soft_weight", o.soft_weight);
  put(j, "soft", o.soft);
  put(j, "soft_contour_weight", o.soft_contour_weight);
  put(j, "soft_region_radius", o.soft_region_radius);
  put(j, "soft_patches", o.soft_patches);
  put(j, "soft_patch_weight", o.soft_patch_weight);
  put(j, "contour_max_distance", o.contour_max_distance);
  put(j, "nonrigid_front_contour", o.nonrigid_front_contour);
  put(j, "nonrigid_profile_contour", o.nonrigid_profile_contour);
  put(j, "contour_stride", o.contour_stride);
  put(j, "contour_normal_max_cos", o.contour_normal_max_cos);
  put(j, "contour_direction_min_px", o.contour_direction_min_px);
  put(j, "contour_direction_min_cos", o.contour_direction_min_cos);
  put(j, "contour_normal_probe", o.contour_normal_probe);
  put(j, "contour_step", o.contour_step);
  put(j, "feature_patch_radius", o.feature_patch_radius);
  put(j, "feature_patch_min_weight", o.feature_patch_min_weight);
  put(j, "symmetry_weight", o.symmetry_weight);
  put(j, "landmark_slide_weight", o.landmark_slide_weight);
  put(j, "landmark_slide_min_cos", o.landmark_slide_min_cos);
  put(j, "landmark_slide_both_views", o.landmark_slide_both_views);
  put(j, "target_regularization", o.target_regularization);
  put(j, "rigid_anchor_count", o.rigid_anchor_count);
  put(j, "rigid_min_anchors", o.rigid_min_anchors);
  put(j, "pinned_landmark_weight", o.pinned_landmark_weight);
  put(j, "use_outline_features", o.use_outline_features);
  put(j, "front_contour_min_height", o.front_contour_min_height);
  put(j, "front_contour_max_height", o.front_contour_max_height);
  put(j, "profile_contour_below_chin", o.profile_contour_below_chin);
  put(j, "max_raster_size", o.max_raster_size);
  put(j, "keep_inner_parts_inside", o.keep_inner_parts_inside);
  put(j, "inner_parts", o.inner_parts);
}
void fromJson(const Json& j, FitOptions& o) {
  get(j, "anisotropic", o.anisotropic);
  get(j, "max_log_scale", o.max_log_scale);
  get(j, "global_taper", o.global_taper);
  get(j, "global_taper_prior", o.global_taper_prior);
  get(j, "fix_profile_pose", o.fix_profile_pose);
  get(j, "profile_alignment_min_confidence", o.profile_alignment_min_confidence);
  get(j, "profile_pitch_min_points", o.profile_pitch_min_points);
  get(j, "profile_max_pitch_deg", o.profile_max_pitch_deg);
  get(j, "nonrigid_only_features", o.nonrigid_only_features);
  get(j, "global_contour_rounds", o.global_contour_rounds);
  get(j, "global_contour_weight", o.global_contour_weight);
  get(j, "solver", o.solver);
  get(j, "min_front_landmarks", o.min_front_landmarks);
  get(j, "min_profile_landmarks", o.min_profile_landmarks);
  get(j, "face_height_fallback", o.face_height_fallback);
  get(j, "icp_rounds", o.icp_rounds);
  get(j, "arap", o.arap);
  get(j, "soft_rounds", o.soft_rounds);
  get(j, "soft_weight", o.soft_weight);
  get(j, "soft", o.soft);
  get(j, "soft_contour_weight", o.soft_contour_weight);
  get(j, "soft_region_radius", o.soft_region_radius);
  get(j, "soft_patches", o.soft_patches);
  get(j, "soft_patch_weight", o.soft_patch_weight);
  get(j, "contour_max_distance", o.contour_max_distance);
  get(j, "nonrigid_front_contour", o.nonrigid_front_contour);
  get(j, "nonrigid_profile_contour", o.nonrigid_profile_contour);
  get(j, "contour_stride", o.contour_stride);
  get(j, "contour_normal_max_cos", o.contour_normal_max_cos);
  get(j, "contour_direction_min_px", o.contour_direction_min_px);
  get(j, "contour_direction_min_cos", o.contour_direction_min_cos);
  get(j, "contour_normal_probe", o.contour_normal_probe);
  get(j, "contour_step", o.contour_step);
  get(j, "feature_patch_radius", o.feature_patch_radius);
  get(j, "feature_patch_min_weight", o.feature_patch_min_weight);
  get(j, "symmetry_weight", o.symmetry_weight);
  get(j, "landmark_slide_weight", o.landmark_slide_weight);
  get(j, "landmark_slide_min_cos", o.landmark_slide_min_cos);
  get(j, "landmark_slide_both_views", o.landmark_slide_both_views);
  get(j, "target_regularization", o.target_regularization);
  get(j, "rigid_anchor_count", o.rigid_anchor_count);
  get(j, "rigid_min_anchors", o.rigid_min_anchors);
  get(j, "pinned_landmark_weight", o.pinned_landmark_weight);
  get(j, "use_outline_features", o.use_outline_features);
  get(j, "front_contour_min_height", o.front_contour_min_height);
  get(j, "front_contour_max_height", o.front_contour_max_height);
  get(j, "profile_contour_below_chin", o.profile_contour_below_chin);
  get(j, "max_raster_size", o.max_raster_size);
  get(j, "keep_inner_parts_inside", o.keep_inner_parts_inside);
  get(j, "inner_parts", o.inner_parts);
}

// CameraPriorOptions: 12 fields.
static_assert(fieldCount<CameraPriorOptions>() == 12,
              "CameraPriorOptions: a field is missing below");
void toJson(Json& j, const CameraPriorOptions& o) {
  j = Json::object();
  put(j, "enabled", o.enabled);
  put(j, "front_max_yaw_deg", o.front_max_yaw_deg);
  put(j, "front_max_elevation_deg", o.front_max_elevation_deg);
  put(j, "front_max_roll_deg", o.front_max_roll_deg);
  put(j, "profile_min_yaw_deg", o.profile_min_yaw_deg);
  put(j, "profile_max_yaw_deg", o.profile_max_yaw_deg);
  put(j, "profile_max_elevation_deg", o.profile_max_elevation_deg);
  put(j, "profile_max_roll_deg", o.profile_max_roll_deg);
  put(j, "softness_deg", o.softness_deg);
  put(j, "yaw_estimate_sigma_deg", o.yaw_estimate_sigma_deg);
  put(j, "use_yaw_estimate", o.use_yaw_estimate);
  put(j, "max_scale_change", o.max_scale_change);
}
void fromJson(const Json& j, CameraPriorOptions& o) {
  get(j, "enabled", o.enabled);
  get(j, "front_max_yaw_deg", o.front_max_yaw_deg);
  get(j, "front_max_elevation_deg", o.front_max_elevation_deg);
  get(j, "front_max_roll_deg", o.front_max_roll_deg);
  get(j, "profile_min_yaw_deg", o.profile_min_yaw_deg);
  get(j, "profile_max_yaw_deg", o.profile_max_yaw_deg);
  get(j, "profile_max_elevation_deg", o.profile_max_elevation_deg);
  get(j, "profile_max_roll_deg", o.profile_max_roll_deg);
  get(j, "softness_deg", o.softness_deg);
  get(j, "yaw_estimate_sigma_deg", o.yaw_estimate_sigma_deg);
  get(j, "use_yaw_estimate", o.use_yaw_estimate);
  get(j, "max_scale_change", o.max_scale_change);
}

// FocalEstimateOptions: 17 fields.
static_assert(fieldCount<FocalEstimateOptions>() == 17,
              "FocalEstimateOptions: a field is missing below");
void toJson(Json& j, const FocalEstimateOptions& o) {
  j = Json::object();
  put(j, "enabled", o.enabled);
  put(j, "prior_35mm", o.prior_35mm);
  put(j, "prior_log_sigma", o.prior_log_sigma);
  put(j, "far_weight", o.far_weight);
  put(j, "far_min_35mm", o.far_min_35mm);
  put(j, "min_35mm", o.min_35mm);
  put(j, "max_35mm", o.max_35mm);
  put(j, "candidates_35mm", o.candidates_35mm);
  put(j, "candidate_rounds", o.candidate_rounds);
  put(j, "prior_weight", o.prior_weight);
  put(j, "shared", o.shared);
  put(j, "restart", o.restart);
  put(j, "select", o.select);
  put(j, "selection_round", o.selection_round);
  put(j, "selection_steps", o.selection_steps);
  put(j, "selection_penalty", o.selection_penalty);
  put(j, "max_selected_35mm", o.max_selected_35mm);
}
void fromJson(const Json& j, FocalEstimateOptions& o) {
  get(j, "enabled", o.enabled);
  get(j, "prior_35mm", o.prior_35mm);
  get(j, "prior_log_sigma", o.prior_log_sigma);
  get(j, "far_weight", o.far_weight);
  get(j, "far_min_35mm", o.far_min_35mm);
  get(j, "min_35mm", o.min_35mm);
  get(j, "max_35mm", o.max_35mm);
  get(j, "candidates_35mm", o.candidates_35mm);
  get(j, "candidate_rounds", o.candidate_rounds);
  get(j, "prior_weight", o.prior_weight);
  get(j, "shared", o.shared);
  get(j, "restart", o.restart);
  get(j, "select", o.select);
  get(j, "selection_round", o.selection_round);
  get(j, "selection_steps", o.selection_steps);
  get(j, "selection_penalty", o.selection_penalty);
  get(j, "max_selected_35mm", o.max_selected_35mm);
}

// PriorRefineOptions: 8 fields.
static_assert(fieldCount<PriorRefineOptions>() == 8,
              "PriorRefineOptions: a field is missing below");
void toJson(Json& j, const PriorRefineOptions& o) {
  j = Json::object();
  put(j, "icp_rounds", o.icp_rounds);
  put(j, "soft_rounds", o.soft_rounds);
  put(j, "symmetry_weight", o.symmetry_weight);
  put(j, "landmark_slide_weight", o.landmark_slide_weight);
  put(j, "silhouettes", o.silhouettes);
  put(j, "outline_features", o.outline_features);
  put(j, "placed_only", o.placed_only);
  put(j, "model_only_features", o.model_only_features);
}
void fromJson(const Json& j, PriorRefineOptions& o) {
  get(j, "icp_rounds", o.icp_rounds);
  get(j, "soft_rounds", o.soft_rounds);
  get(j, "symmetry_weight", o.symmetry_weight);
  get(j, "landmark_slide_weight", o.landmark_slide_weight);
  get(j, "silhouettes", o.silhouettes);
  get(j, "outline_features", o.outline_features);
  get(j, "placed_only", o.placed_only);
  get(j, "model_only_features", o.model_only_features);
}

// ModelFitOptions: 31 fields.
static_assert(fieldCount<ModelFitOptions>() == 31, "ModelFitOptions: a field is missing below");
void toJson(Json& j, const ModelFitOptions& o) {
  j = Json::object();
  put(j, "identity_modes", o.identity_modes);
  put(j, "fit_expressions", o.fit_expressions);
  put(j, "rounds", o.rounds);
  put(j, "landmark_sigma", o.landmark_sigma);
  put(j, "contour_sigma", o.contour_sigma);
  put(j, "contour_weight", o.contour_weight);
  put(j, "max_contour_points", o.max_contour_points);
  put(j, "huber", o.huber);
  put(j, "expression_prior", o.expression_prior);
  put(j, "contour_max_distance", o.contour_max_distance);
  put(j, "use_outline_features", o.use_outline_features);
  put(j, "slide_outline_features", o.slide_outline_features);
  put(j, "outline_search_radius", o.outline_search_radius);
  put(j, "outline_anchor_sigma_scale", o.outline_anchor_sigma_scale);
  put(j, "slide_contour_features", o.slide_contour_features);
  put(j, "excluded_features", o.excluded_features);
  put(j, "front_anchor_offset_m", o.front_anchor_offset_m);
  put(j, "profile_sigma_scale", o.profile_sigma_scale);
  put(j, "unconfirmed_profile_sigma_scale", o.unconfirmed_profile_sigma_scale);
  put(j, "max_raster_size", o.max_raster_size);
  put(j, "profile_contour_below_chin", o.profile_contour_below_chin);
  put(j, "contour_max_facing", o.contour_max_facing);
  put(j, "contour_normal_offset", o.contour_normal_offset);
  put(j, "camera_steps", o.camera_steps);
  put(j, "camera_min_observations", o.camera_min_observations);
  put(j, "camera_jacobian_step", o.camera_jacobian_step);
  put(j, "camera_translation_step_scale", o.camera_translation_step_scale);
  put(j, "camera_damping", o.camera_damping);
  put(j, "camera_prior", o.camera_prior);
  put(j, "focal", o.focal);
  put(j, "refine", o.refine);
}
void fromJson(const Json& j, ModelFitOptions& o) {
  get(j, "identity_modes", o.identity_modes);
  get(j, "fit_expressions", o.fit_expressions);
  get(j, "rounds", o.rounds);
  get(j, "landmark_sigma", o.landmark_sigma);
  get(j, "contour_sigma", o.contour_sigma);
  get(j, "contour_weight", o.contour_weight);
  get(j, "max_contour_points", o.max_contour_points);
  get(j, "huber", o.huber);
  get(j, "expression_prior", o.expression_prior);
  get(j, "contour_max_distance", o.contour_max_distance);
  get(j, "use_outline_features", o.use_outline_features);
  get(j, "slide_outline_features", o.slide_outline_features);
  get(j, "outline_search_radius", o.outline_search_radius);
  get(j, "outline_anchor_sigma_scale", o.outline_anchor_sigma_scale);
  get(j, "slide_contour_features", o.slide_contour_features);
  get(j, "excluded_features", o.excluded_features);
  get(j, "front_anchor_offset_m", o.front_anchor_offset_m);
  get(j, "profile_sigma_scale", o.profile_sigma_scale);
  get(j, "unconfirmed_profile_sigma_scale", o.unconfirmed_profile_sigma_scale);
  get(j, "max_raster_size", o.max_raster_size);
  get(j, "profile_contour_below_chin", o.profile_contour_below_chin);
  get(j, "contour_max_facing", o.contour_max_facing);
  get(j, "contour_normal_offset", o.contour_normal_offset);
  get(j, "camera_steps", o.camera_steps);
  get(j, "camera_min_observations", o.camera_min_observations);
  get(j, "camera_jacobian_step", o.camera_jacobian_step);
  get(j, "camera_translation_step_scale", o.camera_translation_step_scale);
  get(j, "camera_damping", o.camera_damping);
  get(j, "camera_prior", o.camera_prior);
  get(j, "focal", o.focal);
  get(j, "refine", o.refine);
}

// FaceDetectorOptions: 7 fields.
static_assert(fieldCount<FaceDetectorOptions>() == 7,
              "FaceDetectorOptions: a field is missing below");
void toJson(Json& j, const FaceDetectorOptions& o) {
  j = Json::object();
  put(j, "method", o.method);
  put(j, "score_threshold", o.score_threshold);
  put(j, "nms_overlap", o.nms_overlap);
  put(j, "cascade_max_side", o.cascade_max_side);
  put(j, "tiles", o.tiles);
  put(j, "tile_fraction", o.tile_fraction);
  put(j, "fallback_score_threshold", o.fallback_score_threshold);
}
void fromJson(const Json& j, FaceDetectorOptions& o) {
  get(j, "method", o.method);
  get(j, "score_threshold", o.score_threshold);
  get(j, "nms_overlap", o.nms_overlap);
  get(j, "cascade_max_side", o.cascade_max_side);
  get(j, "tiles", o.tiles);
  get(j, "tile_fraction", o.tile_fraction);
  get(j, "fallback_score_threshold", o.fallback_score_threshold);
}

// FaceConfirmOptions: 7 fields.
static_assert(fieldCount<FaceConfirmOptions>() == 7,
              "FaceConfirmOptions: a field is missing below");
void toJson(Json& j, const FaceConfirmOptions& o) {
  j = Json::object();
  put(j, "enabled", o.enabled);
  put(j, "shift", o.shift);
  put(j, "max_drift", o.max_drift);
  put(j, "min_eye_distance", o.min_eye_distance);
  put(j, "max_eye_distance", o.max_eye_distance);
  put(j, "turned_nose_offset", o.turned_nose_offset);
  put(j, "max_candidates", o.max_candidates);
}
void fromJson(const Json& j, FaceConfirmOptions& o) {
  get(j, "enabled", o.enabled);
  get(j, "shift", o.shift);
  get(j, "max_drift", o.max_drift);
  get(j, "min_eye_distance", o.min_eye_distance);
  get(j, "max_eye_distance", o.max_eye_distance);
  get(j, "turned_nose_offset", o.turned_nose_offset);
  get(j, "max_candidates", o.max_candidates);
}

// FrontLandmarksOptions: 23 fields.
static_assert(fieldCount<FrontLandmarksOptions>() == 23,
              "FrontLandmarksOptions: a field is missing below");
void toJson(Json& j, const FrontLandmarksOptions& o) {
  j = Json::object();
  put(j, "detector", o.detector);
  put(j, "confirm", o.confirm);
  put(j, "centrality_weight", o.centrality_weight);
  put(j, "comparable_face_area", o.comparable_face_area);
  put(j, "pick_largest_face", o.pick_largest_face);
  put(j, "min_face_fraction", o.min_face_fraction);
  put(j, "min_face_px", o.min_face_px);
  put(j, "max_yaw_deg", o.max_yaw_deg);
  put(j, "facemark_lbf_model", o.facemark_lbf_model);
  put(j, "crop_scale", o.crop_scale);
  put(j, "recrop", o.recrop);
  put(j, "recrop_scale", o.recrop_scale);
  put(j, "recrop_passes", o.recrop_passes);
  put(j, "placement_single_crop", o.placement_single_crop);
  put(j, "mirror_average", o.mirror_average);
  put(j, "jitter_crops", o.jitter_crops);
  put(j, "jitter_amount", o.jitter_amount);
  put(j, "refine_jaw", o.refine_jaw);
  put(j, "jaw_search_in", o.jaw_search_in);
  put(j, "jaw_search_out", o.jaw_search_out);
  put(j, "jaw_max_shift", o.jaw_max_shift);
  put(j, "jaw_first_point", o.jaw_first_point);
  put(j, "find_pupils", o.find_pupils);
}
void fromJson(const Json& j, FrontLandmarksOptions& o) {
  get(j, "detector", o.detector);
  get(j, "confirm", o.confirm);
  get(j, "centrality_weight", o.centrality_weight);
  get(j, "comparable_face_area", o.comparable_face_area);
  get(j, "pick_largest_face", o.pick_largest_face);
  get(j, "min_face_fraction", o.min_face_fraction);
  get(j, "min_face_px", o.min_face_px);
  get(j, "max_yaw_deg", o.max_yaw_deg);
  get(j, "facemark_lbf_model", o.facemark_lbf_model);
  get(j, "crop_scale", o.crop_scale);
  get(j, "recrop", o.recrop);
  get(j, "recrop_scale", o.recrop_scale);
  get(j, "recrop_passes", o.recrop_passes);
  get(j, "placement_single_crop", o.placement_single_crop);
  get(j, "mirror_average", o.mirror_average);
  get(j, "jitter_crops", o.jitter_crops);
  get(j, "jitter_amount", o.jitter_amount);
  get(j, "refine_jaw", o.refine_jaw);
  get(j, "jaw_search_in", o.jaw_search_in);
  get(j, "jaw_search_out", o.jaw_search_out);
  get(j, "jaw_max_shift", o.jaw_max_shift);
  get(j, "jaw_first_point", o.jaw_first_point);
  get(j, "find_pupils", o.find_pupils);
}

// AnthropometricPriors: 29 fields.
static_assert(fieldCount<AnthropometricPriors>() == 29,
              "AnthropometricPriors: a field is missing below");
void toJson(Json& j, const AnthropometricPriors& o) {
  j = Json::object();
  put(j, "nose_tip_height", o.nose_tip_height);
  put(j, "nasion_above_tip_min", o.nasion_above_tip_min);
  put(j, "nasion_above_tip_max", o.nasion_above_tip_max);
  put(j, "glabella_above_nasion_min", o.glabella_above_nasion_min);
  put(j, "glabella_above_nasion_max", o.glabella_above_nasion_max);
  put(j, "upper_lip_below_tip", o.upper_lip_below_tip);
  put(j, "lower_lip_below_tip", o.lower_lip_below_tip);
  put(j, "pogonion_below_tip", o.pogonion_below_tip);
  put(j, "lip_height_tolerance", o.lip_height_tolerance);
  put(j, "facial_line_dead_zone_deg", o.facial_line_dead_zone_deg);
  put(j, "menton_direction_deg", o.menton_direction_deg);
  put(j, "neck_below_menton", o.neck_below_menton);
  put(j, "forehead_above_glabella", o.forehead_above_glabella);
  put(j, "mouth_corner_behind_stomion", o.mouth_corner_behind_stomion);
  put(j, "mouth_corner_below_stomion", o.mouth_corner_below_stomion);
  put(j, "face_fraction_of_head", o.face_fraction_of_head);
  put(j, "nasion_behind_tip", o.nasion_behind_tip);
  put(j, "nasion_above_tip", o.nasion_above_tip);
  put(j, "tragion_behind_nasion", o.tragion_behind_nasion);
  put(j, "tragion_below_nasion", o.tragion_below_nasion);
  put(j, "ear_length", o.ear_length);
  put(j, "ear_width_ratio", o.ear_width_ratio);
  put(j, "ear_lean_deg", o.ear_lean_deg);
  put(j, "ear_center_behind_tragion", o.ear_center_behind_tragion);
  put(j, "otobasion_above_center", o.otobasion_above_center);
  put(j, "gonion_below_tragion", o.gonion_below_tragion);
  put(j, "gonion_forward_of_tragion", o.gonion_forward_of_tragion);
  put(j, "canthus_lateral_of_nasion", o.canthus_lateral_of_nasion);
  put(j, "canthus_behind_nasion", o.canthus_behind_nasion);
}
void fromJson(const Json& j, AnthropometricPriors& o) {
  get(j, "nose_tip_height", o.nose_tip_height);
  get(j, "nasion_above_tip_min", o.nasion_above_tip_min);
  get(j, "nasion_above_tip_max", o.nasion_above_tip_max);
  get(j, "glabella_above_nasion_min", o.glabella_above_nasion_min);
  get(j, "glabella_above_nasion_max", o.glabella_above_nasion_max);
  get(j, "upper_lip_below_tip", o.upper_lip_below_tip);
  get(j, "lower_lip_below_tip", o.lower_lip_below_tip);
  get(j, "pogonion_below_tip", o.pogonion_below_tip);
  get(j, "lip_height_tolerance", o.lip_height_tolerance);
  get(j, "facial_line_dead_zone_deg", o.facial_line_dead_zone_deg);
  get(j, "menton_direction_deg", o.menton_direction_deg);
  get(j, "neck_below_menton", o.neck_below_menton);
  get(j, "forehead_above_glabella", o.forehead_above_glabella);
  get(j, "mouth_corner_behind_stomion", o.mouth_corner_behind_stomion);
  get(j, "mouth_corner_below_stomion", o.mouth_corner_below_stomion);
  get(j, "face_fraction_of_head", o.face_fraction_of_head);
  get(j, "nasion_behind_tip", o.nasion_behind_tip);
  get(j, "nasion_above_tip", o.nasion_above_tip);
  get(j, "tragion_behind_nasion", o.tragion_behind_nasion);
  get(j, "tragion_below_nasion", o.tragion_below_nasion);
  get(j, "ear_length", o.ear_length);
  get(j, "ear_width_ratio", o.ear_width_ratio);
  get(j, "ear_lean_deg", o.ear_lean_deg);
  get(j, "ear_center_behind_tragion", o.ear_center_behind_tragion);
  get(j, "otobasion_above_center", o.otobasion_above_center);
  get(j, "gonion_below_tragion", o.gonion_below_tragion);
  get(j, "gonion_forward_of_tragion", o.gonion_forward_of_tragion);
  get(j, "canthus_lateral_of_nasion", o.canthus_lateral_of_nasion);
  get(j, "canthus_behind_nasion", o.canthus_behind_nasion);
}

// ProfileSegmentationOptions: 47 fields.
static_assert(fieldCount<ProfileSegmentationOptions>() == 47,
              "ProfileSegmentationOptions: a field is missing below");
void toJson(Json& j, const ProfileSegmentationOptions& o) {
  j = Json::object();
  put(j, "skin_ycrcb_min", o.skin_ycrcb_min);
  put(j, "skin_ycrcb_max", o.skin_ycrcb_max);
  put(j, "skin_hsv_min", o.skin_hsv_min);
  put(j, "skin_hsv_max", o.skin_hsv_max);
  put(j, "wide_skin_ycrcb_min", o.wide_skin_ycrcb_min);
  put(j, "wide_skin_hsv_min", o.wide_skin_hsv_min);
  put(j, "wide_skin_hsv_max", o.wide_skin_hsv_max);
  put(j, "skin_open_px", o.skin_open_px);
  put(j, "colour_step", o.colour_step);
  put(j, "frame_run_min_px", o.frame_run_min_px);
  put(j, "frame_run_divisor", o.frame_run_divisor);
  put(j, "frame_part_weight", o.frame_part_weight);
  put(j, "seed_overlap_weight", o.seed_overlap_weight);
  put(j, "join_reach_px", o.join_reach_px);
  put(j, "join_max_chroma", o.join_max_chroma);
  put(j, "ambiguous_part_divisor", o.ambiguous_part_divisor);
  put(j, "min_core_area", o.min_core_area);
  put(j, "grow_reach", o.grow_reach);
  put(j, "grow_reach_min_px", o.grow_reach_min_px);
  put(j, "hair_ring_px", o.hair_ring_px);
  put(j, "hair_rows", o.hair_rows);
  put(j, "hair_max_luma", o.hair_max_luma);
  put(j, "border_band_min_px", o.border_band_min_px);
  put(j, "border_band_divisor", o.border_band_divisor);
  put(j, "border_keep_px", o.border_keep_px);
  put(j, "sure_erode_px", o.sure_erode_px);
  put(j, "coarse_open_px", o.coarse_open_px);
  put(j, "leak_radius", o.leak_radius);
  put(j, "leak_radius_min_px", o.leak_radius_min_px);
  put(j, "bay_min_head_px", o.bay_min_head_px);
  put(j, "bay_shrink", o.bay_shrink);
  put(j, "bay_close", o.bay_close);
  put(j, "bay_dark_luma", o.bay_dark_luma);
  put(j, "bay_min_dark_share", o.bay_min_dark_share);
  put(j, "refine_band_work_px", o.refine_band_work_px);
  put(j, "refine_pad_bands", o.refine_pad_bands);
  put(j, "refine_window_bands", o.refine_window_bands);
  put(j, "edge_min_points", o.edge_min_points);
  put(j, "edge_samples", o.edge_samples);
  put(j, "edge_tangent_span", o.edge_tangent_span);
  put(j, "edge_probe_px", o.edge_probe_px);
  put(j, "edge_full_contrast", o.edge_full_contrast);
  put(j, "cascade_rows", o.cascade_rows);
  put(j, "cascade_scale_factor", o.cascade_scale_factor);
  put(j, "cascade_min_neighbors", o.cascade_min_neighbors);
  put(j, "cascade_min_face_divisor", o.cascade_min_face_divisor);
  put(j, "max_box_fill", o.max_box_fill);
}
void fromJson(const Json& j, ProfileSegmentationOptions& o) {
  get(j, "skin_ycrcb_min", o.skin_ycrcb_min);
  get(j, "skin_ycrcb_max", o.skin_ycrcb_max);
  get(j, "skin_hsv_min", o.skin_hsv_min);
  get(j, "skin_hsv_max", o.skin_hsv_max);
  get(j, "wide_skin_ycrcb_min", o.wide_skin_ycrcb_min);
  get(j, "wide_skin_hsv_min", o.wide_skin_hsv_min);
  get(j, "wide_skin_hsv_max", o.wide_skin_hsv_max);
  get(j, "skin_open_px", o.skin_open_px);
  get(j, "colour_step", o.colour_step);
  get(j, "frame_run_min_px", o.frame_run_min_px);
  get(j, "frame_run_divisor", o.frame_run_divisor);
  get(j, "frame_part_weight", o.frame_part_weight);
  get(j, "seed_overlap_weight", o.seed_overlap_weight);
  get(j, "join_reach_px", o.join_reach_px);
  get(j, "join_max_chroma", o.join_max_chroma);
  get(j, "ambiguous_part_divisor", o.ambiguous_part_divisor);
  get(j, "min_core_area", o.min_core_area);
  get(j, "grow_reach", o.grow_reach);
  get(j, "grow_reach_min_px", o.grow_reach_min_px);
  get(j, "hair_ring_px", o.hair_ring_px);
  get(j, "hair_rows", o.hair_rows);
  get(j, "hair_max_luma", o.hair_max_luma);
  get(j, "border_band_min_px", o.border_band_min_px);
  get(j, "border_band_divisor", o.border_band_divisor);
  get(j, "border_keep_px", o.border_keep_px);
  get(j, "sure_erode_px", o.sure_erode_px);
  get(j, "coarse_open_px", o.coarse_open_px);
  get(j, "leak_radius", o.leak_radius);
  get(j, "leak_radius_min_px", o.leak_radius_min_px);
  get(j, "bay_min_head_px", o.bay_min_head_px);
  get(j, "bay_shrink", o.bay_shrink);
  get(j, "bay_close", o.bay_close);
  get(j, "bay_dark_luma", o.bay_dark_luma);
  get(j, "bay_min_dark_share", o.bay_min_dark_share);
  get(j, "refine_band_work_px", o.refine_band_work_px);
  get(j, "refine_pad_bands", o.refine_pad_bands);
  get(j, "refine_window_bands", o.refine_window_bands);
  get(j, "edge_min_points", o.edge_min_points);
  get(j, "edge_samples", o.edge_samples);
  get(j, "edge_tangent_span", o.edge_tangent_span);
  get(j, "edge_probe_px", o.edge_probe_px);
  get(j, "edge_full_contrast", o.edge_full_contrast);
  get(j, "cascade_rows", o.cascade_rows);
  get(j, "cascade_scale_factor", o.cascade_scale_factor);
  get(j, "cascade_min_neighbors", o.cascade_min_neighbors);
  get(j, "cascade_min_face_divisor", o.cascade_min_face_divisor);
  get(j, "max_box_fill", o.max_box_fill);
}

// ProfileViewOptions: 23 fields.
static_assert(fieldCount<ProfileViewOptions>() == 23,
              "ProfileViewOptions: a field is missing below");
void toJson(Json& j, const ProfileViewOptions& o) {
  j = Json::object();
  put(j, "head_length_rows", o.head_length_rows);
  put(j, "head_height_per_length", o.head_height_per_length);
  put(j, "crop_rows", o.crop_rows);
  put(j, "crop_neck", o.crop_neck);
  put(j, "crop_run", o.crop_run);
  put(j, "crop_max_rows", o.crop_max_rows);
  put(j, "nose_band_top", o.nose_band_top);
  put(j, "nose_band_bottom", o.nose_band_bottom);
  put(j, "protrusion_sigma", o.protrusion_sigma);
  put(j, "protrusion_sigma_min_px", o.protrusion_sigma_min_px);
  put(j, "skin_inset", o.skin_inset);
  put(j, "skin_inset_min_px", o.skin_inset_min_px);
  put(j, "skin_max_chroma", o.skin_max_chroma);
  put(j, "skin_min_lightness", o.skin_min_lightness);
  put(j, "skin_reach", o.skin_reach);
  put(j, "skin_reach_min_px", o.skin_reach_min_px);
  put(j, "skin_run_px", o.skin_run_px);
  put(j, "lead_step", o.lead_step);
  put(j, "lead_max", o.lead_max);
  put(j, "lead_hold_divisor", o.lead_hold_divisor);
  put(j, "lead_min_px", o.lead_min_px);
  put(j, "lead_min", o.lead_min);
  put(j, "lead_margin", o.lead_margin);
}
void fromJson(const Json& j, ProfileViewOptions& o) {
  get(j, "head_length_rows", o.head_length_rows);
  get(j, "head_height_per_length", o.head_height_per_length);
  get(j, "crop_rows", o.crop_rows);
  get(j, "crop_neck", o.crop_neck);
  get(j, "crop_run", o.crop_run);
  get(j, "crop_max_rows", o.crop_max_rows);
  get(j, "nose_band_top", o.nose_band_top);
  get(j, "nose_band_bottom", o.nose_band_bottom);
  get(j, "protrusion_sigma", o.protrusion_sigma);
  get(j, "protrusion_sigma_min_px", o.protrusion_sigma_min_px);
  get(j, "skin_inset", o.skin_inset);
  get(j, "skin_inset_min_px", o.skin_inset_min_px);
  get(j, "skin_max_chroma", o.skin_max_chroma);
  get(j, "skin_min_lightness", o.skin_min_lightness);
  get(j, "skin_reach", o.skin_reach);
  get(j, "skin_reach_min_px", o.skin_reach_min_px);
  get(j, "skin_run_px", o.skin_run_px);
  get(j, "lead_step", o.lead_step);
  get(j, "lead_max", o.lead_max);
  get(j, "lead_hold_divisor", o.lead_hold_divisor);
  get(j, "lead_min_px", o.lead_min_px);
  get(j, "lead_min", o.lead_min);
  get(j, "lead_margin", o.lead_margin);
}

// ProfileOutlineOptions: 37 fields.
static_assert(fieldCount<ProfileOutlineOptions>() == 37,
              "ProfileOutlineOptions: a field is missing below");
void toJson(Json& j, const ProfileOutlineOptions& o) {
  j = Json::object();
  put(j, "crown_flat", o.crown_flat);
  put(j, "walk_turn_back", o.walk_turn_back);
  put(j, "walk_min_steps", o.walk_min_steps);
  put(j, "chain_side_points", o.chain_side_points);
  put(j, "smooth", o.smooth);
  put(j, "smooth_min_px", o.smooth_min_px);
  put(j, "face_rows_top", o.face_rows_top);
  put(j, "face_rows_bottom", o.face_rows_bottom);
  put(j, "skin_min_luma", o.skin_min_luma);
  put(j, "skull_search", o.skull_search);
  put(j, "skull_run_px", o.skull_run_px);
  put(j, "nose_step", o.nose_step);
  put(j, "nose_rows_top", o.nose_rows_top);
  put(j, "nose_rows_bottom", o.nose_rows_bottom);
  put(j, "nose_candidate_share", o.nose_candidate_share);
  put(j, "nose_tip_window", o.nose_tip_window);
  put(j, "min_head_height_px", o.min_head_height_px);
  put(j, "lip_search", o.lip_search);
  put(j, "lip_window", o.lip_window);
  put(j, "lip_prominence", o.lip_prominence);
  put(j, "flat_lip_prominence", o.flat_lip_prominence);
  put(j, "crest_dip", o.crest_dip);
  put(j, "prominence_weight", o.prominence_weight);
  put(j, "prominence_unit", o.prominence_unit);
  put(j, "height_tolerances", o.height_tolerances);
  put(j, "chin_search", o.chin_search);
  put(j, "chin_turn_back", o.chin_turn_back);
  put(j, "menton_search", o.menton_search);
  put(j, "menton_neck", o.menton_neck);
  put(j, "neck_row_tolerance_px", o.neck_row_tolerance_px);
  put(j, "hair_inset", o.hair_inset);
  put(j, "hair_run", o.hair_run);
  put(j, "hair_run_min", o.hair_run_min);
  put(j, "hair_min_lab", o.hair_min_lab);
  put(j, "hair_check", o.hair_check);
  put(j, "hair_share", o.hair_share);
  put(j, "hair_min_above_glabella", o.hair_min_above_glabella);
}
void fromJson(const Json& j, ProfileOutlineOptions& o) {
  get(j, "crown_flat", o.crown_flat);
  get(j, "walk_turn_back", o.walk_turn_back);
  get(j, "walk_min_steps", o.walk_min_steps);
  get(j, "chain_side_points", o.chain_side_points);
  get(j, "smooth", o.smooth);
  get(j, "smooth_min_px", o.smooth_min_px);
  get(j, "face_rows_top", o.face_rows_top);
  get(j, "face_rows_bottom", o.face_rows_bottom);
  get(j, "skin_min_luma", o.skin_min_luma);
  get(j, "skull_search", o.skull_search);
  get(j, "skull_run_px", o.skull_run_px);
  get(j, "nose_step", o.nose_step);
  get(j, "nose_rows_top", o.nose_rows_top);
  get(j, "nose_rows_bottom", o.nose_rows_bottom);
  get(j, "nose_candidate_share", o.nose_candidate_share);
  get(j, "nose_tip_window", o.nose_tip_window);
  get(j, "min_head_height_px", o.min_head_height_px);
  get(j, "lip_search", o.lip_search);
  get(j, "lip_window", o.lip_window);
  get(j, "lip_prominence", o.lip_prominence);
  get(j, "flat_lip_prominence", o.flat_lip_prominence);
  get(j, "crest_dip", o.crest_dip);
  get(j, "prominence_weight", o.prominence_weight);
  get(j, "prominence_unit", o.prominence_unit);
  get(j, "height_tolerances", o.height_tolerances);
  get(j, "chin_search", o.chin_search);
  get(j, "chin_turn_back", o.chin_turn_back);
  get(j, "menton_search", o.menton_search);
  get(j, "menton_neck", o.menton_neck);
  get(j, "neck_row_tolerance_px", o.neck_row_tolerance_px);
  get(j, "hair_inset", o.hair_inset);
  get(j, "hair_run", o.hair_run);
  get(j, "hair_run_min", o.hair_run_min);
  get(j, "hair_min_lab", o.hair_min_lab);
  get(j, "hair_check", o.hair_check);
  get(j, "hair_share", o.hair_share);
  get(j, "hair_min_above_glabella", o.hair_min_above_glabella);
}

// ProfileSideOptions: 17 fields.
static_assert(fieldCount<ProfileSideOptions>() == 17,
              "ProfileSideOptions: a field is missing below");
void toJson(Json& j, const ProfileSideOptions& o) {
  j = Json::object();
  put(j, "lip_line_reach", o.lip_line_reach);
  put(j, "lip_line_reach_min_px", o.lip_line_reach_min_px);
  put(j, "lip_trace_start", o.lip_trace_start);
  put(j, "lip_trace_end", o.lip_trace_end);
  put(j, "lip_line_min_dark", o.lip_line_min_dark);
  put(j, "lip_line_contrast", o.lip_line_contrast);
  put(j, "lip_line_follow", o.lip_line_follow);
  put(j, "lip_line_max_gap", o.lip_line_max_gap);
  put(j, "lip_min_length", o.lip_min_length);
  put(j, "lip_prior_tolerance", o.lip_prior_tolerance);
  put(j, "ear_reach", o.ear_reach);
  put(j, "ear_steps", o.ear_steps);
  put(j, "ear_scales", o.ear_scales);
  put(j, "ear_prior_pull", o.ear_prior_pull);
  put(j, "ear_seen_gain", o.ear_seen_gain);
  put(j, "ear_inset_px", o.ear_inset_px);
  put(j, "min_face_height_px", o.min_face_height_px);
}
void fromJson(const Json& j, ProfileSideOptions& o) {
  get(j, "lip_line_reach", o.lip_line_reach);
  get(j, "lip_line_reach_min_px", o.lip_line_reach_min_px);
  get(j, "lip_trace_start", o.lip_trace_start);
  get(j, "lip_trace_end", o.lip_trace_end);
  get(j, "lip_line_min_dark", o.lip_line_min_dark);
  get(j, "lip_line_contrast", o.lip_line_contrast);
  get(j, "lip_line_follow", o.lip_line_follow);
  get(j, "lip_line_max_gap", o.lip_line_max_gap);
  get(j, "lip_min_length", o.lip_min_length);
  get(j, "lip_prior_tolerance", o.lip_prior_tolerance);
  get(j, "ear_reach", o.ear_reach);
  get(j, "ear_steps", o.ear_steps);
  get(j, "ear_scales", o.ear_scales);
  get(j, "ear_prior_pull", o.ear_prior_pull);
  get(j, "ear_seen_gain", o.ear_seen_gain);
  get(j, "ear_inset_px", o.ear_inset_px);
  get(j, "min_face_height_px", o.min_face_height_px);
}

// FaceWindow: 4 fields.
static_assert(fieldCount<FaceWindow>() == 4, "FaceWindow: a field is missing below");
void toJson(Json& j, const FaceWindow& o) {
  j = Json::object();
  put(j, "a0", o.a0);
  put(j, "a1", o.a1);
  put(j, "d0", o.d0);
  put(j, "d1", o.d1);
}
void fromJson(const Json& j, FaceWindow& o) {
  get(j, "a0", o.a0);
  get(j, "a1", o.a1);
  get(j, "d0", o.d0);
  get(j, "d1", o.d1);
}

// ProfileSmallHeadOptions: 4 fields.
static_assert(fieldCount<ProfileSmallHeadOptions>() == 4,
              "ProfileSmallHeadOptions: a field is missing below");
void toJson(Json& j, const ProfileSmallHeadOptions& o) {
  j = Json::object();
  put(j, "enabled", o.enabled);
  put(j, "search_rows", o.search_rows);
  put(j, "min_core_rows", o.min_core_rows);
  put(j, "crop_sides", o.crop_sides);
}
void fromJson(const Json& j, ProfileSmallHeadOptions& o) {
  get(j, "enabled", o.enabled);
  get(j, "search_rows", o.search_rows);
  get(j, "min_core_rows", o.min_core_rows);
  get(j, "crop_sides", o.crop_sides);
}

// ProfileEyeOptions: 22 fields.
static_assert(fieldCount<ProfileEyeOptions>() == 22, "ProfileEyeOptions: a field is missing below");
void toJson(Json& j, const ProfileEyeOptions& o) {
  j = Json::object();
  put(j, "min_face_height_px", o.min_face_height_px);
  put(j, "skin_window", o.skin_window);
  put(j, "skin_min_pixels", o.skin_min_pixels);
  put(j, "skin_min_intensity", o.skin_min_intensity);
  put(j, "skin_min_chroma", o.skin_min_chroma);
  put(j, "inside_erode_px", o.inside_erode_px);
  put(j, "extreme_band", o.extreme_band);
  put(j, "eye_window", o.eye_window);
  put(j, "white_min_intensity", o.white_min_intensity);
  put(j, "white_max_chroma", o.white_max_chroma);
  put(j, "white_min_side", o.white_min_side);
  put(j, "white_max_window_divisor", o.white_max_window_divisor);
  put(j, "eye_top_default", o.eye_top_default);
  put(j, "brow_window", o.brow_window);
  put(j, "brow_eye_gap", o.brow_eye_gap);
  put(j, "brow_max_intensity", o.brow_max_intensity);
  put(j, "brow_close_px", o.brow_close_px);
  put(j, "brow_min_area", o.brow_min_area);
  put(j, "brow_min_length", o.brow_min_length);
  put(j, "brow_max_arch", o.brow_max_arch);
  put(j, "brow_max_arch_ratio", o.brow_max_arch_ratio);
  put(j, "brow_edge_clear", o.brow_edge_clear);
}
void fromJson(const Json& j, ProfileEyeOptions& o) {
  get(j, "min_face_height_px", o.min_face_height_px);
  get(j, "skin_window", o.skin_window);
  get(j, "skin_min_pixels", o.skin_min_pixels);
  get(j, "skin_min_intensity", o.skin_min_intensity);
  get(j, "skin_min_chroma", o.skin_min_chroma);
  get(j, "inside_erode_px", o.inside_erode_px);
  get(j, "extreme_band", o.extreme_band);
  get(j, "eye_window", o.eye_window);
  get(j, "white_min_intensity", o.white_min_intensity);
  get(j, "white_max_chroma", o.white_max_chroma);
  get(j, "white_min_side", o.white_min_side);
  get(j, "white_max_window_divisor", o.white_max_window_divisor);
  get(j, "eye_top_default", o.eye_top_default);
  get(j, "brow_window", o.brow_window);
  get(j, "brow_eye_gap", o.brow_eye_gap);
  get(j, "brow_max_intensity", o.brow_max_intensity);
  get(j, "brow_close_px", o.brow_close_px);
  get(j, "brow_min_area", o.brow_min_area);
  get(j, "brow_min_length", o.brow_min_length);
  get(j, "brow_max_arch", o.brow_max_arch);
  get(j, "brow_max_arch_ratio", o.brow_max_arch_ratio);
  get(j, "brow_edge_clear", o.brow_edge_clear);
}

// ProfileLabelOptions: 11 fields.
static_assert(fieldCount<ProfileLabelOptions>() == 11,
              "ProfileLabelOptions: a field is missing below");
void toJson(Json& j, const ProfileLabelOptions& o) {
  j = Json::object();
  put(j, "min_reference_pixels", o.min_reference_pixels);
  put(j, "min_chroma_spread", o.min_chroma_spread);
  put(j, "skin_max_spreads", o.skin_max_spreads);
  put(j, "skin_max_chroma", o.skin_max_chroma);
  put(j, "skin_min_lightness", o.skin_min_lightness);
  put(j, "hair_max_lightness", o.hair_max_lightness);
  put(j, "min_skin_part", o.min_skin_part);
  put(j, "skin_part_reach", o.skin_part_reach);
  put(j, "outline_window", o.outline_window);
  put(j, "yaw_min_deg", o.yaw_min_deg);
  put(j, "yaw_max_deg", o.yaw_max_deg);
}
void fromJson(const Json& j, ProfileLabelOptions& o) {
  get(j, "min_reference_pixels", o.min_reference_pixels);
  get(j, "min_chroma_spread", o.min_chroma_spread);
  get(j, "skin_max_spreads", o.skin_max_spreads);
  get(j, "skin_max_chroma", o.skin_max_chroma);
  get(j, "skin_min_lightness", o.skin_min_lightness);
  get(j, "hair_max_lightness", o.hair_max_lightness);
  get(j, "min_skin_part", o.min_skin_part);
  get(j, "skin_part_reach", o.skin_part_reach);
  get(j, "outline_window", o.outline_window);
  get(j, "yaw_min_deg", o.yaw_min_deg);
  get(j, "yaw_max_deg", o.yaw_max_deg);
}

// ProfileConfidences: 19 fields.
static_assert(fieldCount<ProfileConfidences>() == 19,
              "ProfileConfidences: a field is missing below");
void toJson(Json& j, const ProfileConfidences& o) {
  j = Json::object();
  put(j, "nasion", o.nasion);
  put(j, "glabella", o.glabella);
  put(j, "lip", o.lip);
  put(j, "lip_fallback", o.lip_fallback);
  put(j, "subnasale_fallback", o.subnasale_fallback);
  put(j, "stomion", o.stomion);
  put(j, "chin", o.chin);
  put(j, "receding_chin", o.receding_chin);
  put(j, "menton", o.menton);
  put(j, "neck", o.neck);
  put(j, "hairline", o.hairline);
  put(j, "forehead", o.forehead);
  put(j, "mouth_corner", o.mouth_corner);
  put(j, "mouth_corner_prior", o.mouth_corner_prior);
  put(j, "eye", o.eye);
  put(j, "ear_seen", o.ear_seen);
  put(j, "ear_prior", o.ear_prior);
  put(j, "jaw_angle", o.jaw_angle);
  put(j, "on_hair", o.on_hair);
}
void fromJson(const Json& j, ProfileConfidences& o) {
  get(j, "nasion", o.nasion);
  get(j, "glabella", o.glabella);
  get(j, "lip", o.lip);
  get(j, "lip_fallback", o.lip_fallback);
  get(j, "subnasale_fallback", o.subnasale_fallback);
  get(j, "stomion", o.stomion);
  get(j, "chin", o.chin);
  get(j, "receding_chin", o.receding_chin);
  get(j, "menton", o.menton);
  get(j, "neck", o.neck);
  get(j, "hairline", o.hairline);
  get(j, "forehead", o.forehead);
  get(j, "mouth_corner", o.mouth_corner);
  get(j, "mouth_corner_prior", o.mouth_corner_prior);
  get(j, "eye", o.eye);
  get(j, "ear_seen", o.ear_seen);
  get(j, "ear_prior", o.ear_prior);
  get(j, "jaw_angle", o.jaw_angle);
  get(j, "on_hair", o.on_hair);
}

// ProfileOptions: 21 fields.
static_assert(fieldCount<ProfileOptions>() == 21, "ProfileOptions: a field is missing below");
void toJson(Json& j, const ProfileOptions& o) {
  j = Json::object();
  put(j, "work_height", o.work_height);
  put(j, "grabcut_iterations", o.grabcut_iterations);
  put(j, "refine_edges", o.refine_edges);
  put(j, "refine_band_px", o.refine_band_px);
  put(j, "use_cascade", o.use_cascade);
  put(j, "min_head_fraction", o.min_head_fraction);
  put(j, "min_confidence", o.min_confidence);
  put(j, "max_symmetry", o.max_symmetry);
  put(j, "min_nose_protrusion", o.min_nose_protrusion);
  put(j, "crop_margin_px", o.crop_margin_px);
  put(j, "retry_wide_skin", o.retry_wide_skin);
  put(j, "facing_eye_check", o.facing_eye_check);
  put(j, "segmentation", o.segmentation);
  put(j, "small_head", o.small_head);
  put(j, "view", o.view);
  put(j, "outline", o.outline);
  put(j, "side", o.side);
  put(j, "eye", o.eye);
  put(j, "labels", o.labels);
  put(j, "confidence", o.confidence);
  put(j, "priors", o.priors);
}
void fromJson(const Json& j, ProfileOptions& o) {
  get(j, "work_height", o.work_height);
  get(j, "grabcut_iterations", o.grabcut_iterations);
  get(j, "refine_edges", o.refine_edges);
  get(j, "refine_band_px", o.refine_band_px);
  get(j, "use_cascade", o.use_cascade);
  get(j, "min_head_fraction", o.min_head_fraction);
  get(j, "min_confidence", o.min_confidence);
  get(j, "max_symmetry", o.max_symmetry);
  get(j, "min_nose_protrusion", o.min_nose_protrusion);
  get(j, "crop_margin_px", o.crop_margin_px);
  get(j, "retry_wide_skin", o.retry_wide_skin);
  get(j, "facing_eye_check", o.facing_eye_check);
  get(j, "segmentation", o.segmentation);
  get(j, "small_head", o.small_head);
  get(j, "view", o.view);
  get(j, "outline", o.outline);
  get(j, "side", o.side);
  get(j, "eye", o.eye);
  get(j, "labels", o.labels);
  get(j, "confidence", o.confidence);
  get(j, "priors", o.priors);
}

// RigShape: 16 fields.
static_assert(fieldCount<rig::RigShape>() == 16, "RigShape: a field is missing below");
void toJson(Json& j, const rig::RigShape& o) {
  j = Json::object();
  put(j, "lip_middle_radius", o.lip_middle_radius);
  put(j, "lip_midpoint_radius", o.lip_midpoint_radius);
  put(j, "lip_corner_radius", o.lip_corner_radius);
  put(j, "chin_radius", o.chin_radius);
  put(j, "lip_vertical", o.lip_vertical);
  put(j, "lip_corner_vertical", o.lip_corner_vertical);
  put(j, "brow_radius", o.brow_radius);
  put(j, "brow_vertical", o.brow_vertical);
  put(j, "cheek_radius", o.cheek_radius);
  put(j, "nostril_radius", o.nostril_radius);
  put(j, "nose_radius", o.nose_radius);
  put(j, "eye_radius", o.eye_radius);
  put(j, "head_pivot_below_chin", o.head_pivot_below_chin);
  put(j, "head_pivot_behind_jaw", o.head_pivot_behind_jaw);
  put(j, "jaw_pivot_ahead_of_ears", o.jaw_pivot_ahead_of_ears);
  put(j, "jaw_pivot_behind_chin", o.jaw_pivot_behind_chin);
}
void fromJson(const Json& j, rig::RigShape& o) {
  get(j, "lip_middle_radius", o.lip_middle_radius);
  get(j, "lip_midpoint_radius", o.lip_midpoint_radius);
  get(j, "lip_corner_radius", o.lip_corner_radius);
  get(j, "chin_radius", o.chin_radius);
  get(j, "lip_vertical", o.lip_vertical);
  get(j, "lip_corner_vertical", o.lip_corner_vertical);
  get(j, "brow_radius", o.brow_radius);
  get(j, "brow_vertical", o.brow_vertical);
  get(j, "cheek_radius", o.cheek_radius);
  get(j, "nostril_radius", o.nostril_radius);
  get(j, "nose_radius", o.nose_radius);
  get(j, "eye_radius", o.eye_radius);
  get(j, "head_pivot_below_chin", o.head_pivot_below_chin);
  get(j, "head_pivot_behind_jaw", o.head_pivot_behind_jaw);
  get(j, "jaw_pivot_ahead_of_ears", o.jaw_pivot_ahead_of_ears);
  get(j, "jaw_pivot_behind_chin", o.jaw_pivot_behind_chin);
}

// RigOptions: 5 fields.
static_assert(fieldCount<rig::RigOptions>() == 5, "RigOptions: a field is missing below");
void toJson(Json& j, const rig::RigOptions& o) {
  j = Json::object();
  put(j, "translation_amplitude", o.translation_amplitude);
  put(j, "tongue_roll_amplitude", o.tongue_roll_amplitude);
  put(j, "pupil_amplitude", o.pupil_amplitude);
  put(j, "min_delta", o.min_delta);
  put(j, "shape", o.shape);
}
void fromJson(const Json& j, rig::RigOptions& o) {
  get(j, "translation_amplitude", o.translation_amplitude);
  get(j, "tongue_roll_amplitude", o.tongue_roll_amplitude);
  get(j, "pupil_amplitude", o.pupil_amplitude);
  get(j, "min_delta", o.min_delta);
  get(j, "shape", o.shape);
}

// AtlasOptions: 11 fields.
static_assert(fieldCount<AtlasOptions>() == 11, "AtlasOptions: a field is missing below");
void toJson(Json& j, const AtlasOptions& o) {
  j = Json::object();
  put(j, "size", o.size);
  put(j, "gutter_px", o.gutter_px);
  put(j, "gutter_divisor", o.gutter_divisor);
  put(j, "allow_rotation", o.allow_rotation);
  put(j, "use_mask_packing", o.use_mask_packing);
  put(j, "back_cut_deg", o.back_cut_deg);
  put(j, "part_density", o.part_density);
  put(j, "box_search_steps", o.box_search_steps);
  put(j, "mask_search_start", o.mask_search_start);
  put(j, "mask_search_steps", o.mask_search_steps);
  put(j, "mask_search_stop_ratio", o.mask_search_stop_ratio);
}
void fromJson(const Json& j, AtlasOptions& o) {
  get(j, "size", o.size);
  get(j, "gutter_px", o.gutter_px);
  get(j, "gutter_divisor", o.gutter_divisor);
  get(j, "allow_rotation", o.allow_rotation);
  get(j, "use_mask_packing", o.use_mask_packing);
  get(j, "back_cut_deg", o.back_cut_deg);
  get(j, "part_density", o.part_density);
  get(j, "box_search_steps", o.box_search_steps);
  get(j, "mask_search_start", o.mask_search_start);
  get(j, "mask_search_steps", o.mask_search_steps);
  get(j, "mask_search_stop_ratio", o.mask_search_stop_ratio);
}

// TexturePartitionOptions: 6 fields.
static_assert(fieldCount<TexturePartitionOptions>() == 6,
              "TexturePartitionOptions: a field is missing below");
void toJson(Json& j, const TexturePartitionOptions& o) {
  j = Json::object();
  put(j, "front_regions", o.front_regions);
  put(j, "ear_regions", o.ear_regions);
  put(j, "smoothing_passes", o.smoothing_passes);
  put(j, "to_front_fraction", o.to_front_fraction);
  put(j, "to_side_fraction", o.to_side_fraction);
  put(j, "min_neighbours", o.min_neighbours);
}
void fromJson(const Json& j, TexturePartitionOptions& o) {
  get(j, "front_regions", o.front_regions);
  get(j, "ear_regions", o.ear_regions);
  get(j, "smoothing_passes", o.smoothing_passes);
  get(j, "to_front_fraction", o.to_front_fraction);
  get(j, "to_side_fraction", o.to_side_fraction);
  get(j, "min_neighbours", o.min_neighbours);
}

// TextureSeamOptions: 4 fields.
static_assert(fieldCount<TextureSeamOptions>() == 4,
              "TextureSeamOptions: a field is missing below");
void toJson(Json& j, const TextureSeamOptions& o) {
  j = Json::object();
  put(j, "log_offset", o.log_offset);
  put(j, "stats_stride", o.stats_stride);
  put(j, "min_observations", o.min_observations);
  put(j, "link_samples_per_cell", o.link_samples_per_cell);
}
void fromJson(const Json& j, TextureSeamOptions& o) {
  get(j, "log_offset", o.log_offset);
  get(j, "stats_stride", o.stats_stride);
  get(j, "min_observations", o.min_observations);
  get(j, "link_samples_per_cell", o.link_samples_per_cell);
}

// TextureFillOptions: 1 fields.
static_assert(fieldCount<TextureFillOptions>() == 1,
              "TextureFillOptions: a field is missing below");
void toJson(Json& j, const TextureFillOptions& o) {
  j = Json::object();
  put(j, "min_seen_fraction", o.min_seen_fraction);
}
void fromJson(const Json& j, TextureFillOptions& o) {
  get(j, "min_seen_fraction", o.min_seen_fraction);
}

// TextureDelightOptions: 7 fields.
static_assert(fieldCount<TextureDelightOptions>() == 7,
              "TextureDelightOptions: a field is missing below");
void toJson(Json& j, const TextureDelightOptions& o) {
  j = Json::object();
  put(j, "sample_stride", o.sample_stride);
  put(j, "iterations", o.iterations);
  put(j, "first_reject", o.first_reject);
  put(j, "reject", o.reject);
  put(j, "min_samples", o.min_samples);
  put(j, "min_gain", o.min_gain);
  put(j, "max_gain", o.max_gain);
}
void fromJson(const Json& j, TextureDelightOptions& o) {
  get(j, "sample_stride", o.sample_stride);
  get(j, "iterations", o.iterations);
  get(j, "first_reject", o.first_reject);
  get(j, "reject", o.reject);
  get(j, "min_samples", o.min_samples);
  get(j, "min_gain", o.min_gain);
  get(j, "max_gain", o.max_gain);
}

// StockPartOptions: 6 fields.
static_assert(fieldCount<StockPartOptions>() == 6, "StockPartOptions: a field is missing below");
void toJson(Json& j, const StockPartOptions& o) {
  j = Json::object();
  put(j, "teeth", o.teeth);
  put(j, "tongue", o.tongue);
  put(j, "eye", o.eye);
  put(j, "mouth_opening", o.mouth_opening);
  put(j, "mouth_back", o.mouth_back);
  put(j, "mouth_shade_rate", o.mouth_shade_rate);
}
void fromJson(const Json& j, StockPartOptions& o) {
  get(j, "teeth", o.teeth);
  get(j, "tongue", o.tongue);
  get(j, "eye", o.eye);
  get(j, "mouth_opening", o.mouth_opening);
  get(j, "mouth_back", o.mouth_back);
  get(j, "mouth_shade_rate", o.mouth_shade_rate);
}

// TextureBuilderOptions: 17 fields.
static_assert(fieldCount<TextureBuilderOptions>() == 17,
              "TextureBuilderOptions: a field is missing below");
void toJson(Json& j, const TextureBuilderOptions& o) {
  j = Json::object();
  put(j, "atlas", o.atlas);
  put(j, "min_view_cos", o.min_view_cos);
  put(j, "depth_tolerance", o.depth_tolerance);
  put(j, "depth_slope_px", o.depth_slope_px);
  put(j, "split_angle_deg", o.split_angle_deg);
  put(j, "partition", o.partition);
  put(j, "visibility_px", o.visibility_px);
  put(j, "mask_inset_px", o.mask_inset_px);
  put(j, "solve_cell_px", o.solve_cell_px);
  put(j, "solve_grid", o.solve_grid);
  put(j, "seam_blend", o.seam_blend);
  put(j, "seam", o.seam);
  put(j, "false_ear_fill", o.false_ear_fill);
  put(j, "fill", o.fill);
  put(j, "delight", o.delight);
  put(j, "delight_fit", o.delight_fit);
  put(j, "stock", o.stock);
}
void fromJson(const Json& j, TextureBuilderOptions& o) {
  get(j, "atlas", o.atlas);
  get(j, "min_view_cos", o.min_view_cos);
  get(j, "depth_tolerance", o.depth_tolerance);
  get(j, "depth_slope_px", o.depth_slope_px);
  get(j, "split_angle_deg", o.split_angle_deg);
  get(j, "partition", o.partition);
  get(j, "visibility_px", o.visibility_px);
  get(j, "mask_inset_px", o.mask_inset_px);
  get(j, "solve_cell_px", o.solve_cell_px);
  get(j, "solve_grid", o.solve_grid);
  get(j, "seam_blend", o.seam_blend);
  get(j, "seam", o.seam);
  get(j, "false_ear_fill", o.false_ear_fill);
  get(j, "fill", o.fill);
  get(j, "delight", o.delight);
  get(j, "delight_fit", o.delight_fit);
  get(j, "stock", o.stock);
}

// HeadTopOptions: 4 fields.
static_assert(fieldCount<HeadTopOptions>() == 4, "HeadTopOptions: a field is missing below");
void toJson(Json& j, const HeadTopOptions& o) {
  j = Json::object();
  put(j, "face_inset", o.face_inset);
  put(j, "cropped_rows", o.cropped_rows);
  put(j, "min_above_eyes", o.min_above_eyes);
  put(j, "confidence", o.confidence);
}
void fromJson(const Json& j, HeadTopOptions& o) {
  get(j, "face_inset", o.face_inset);
  get(j, "cropped_rows", o.cropped_rows);
  get(j, "min_above_eyes", o.min_above_eyes);
  get(j, "confidence", o.confidence);
}

// BackgroundSpreadOptions: 3 fields.
static_assert(fieldCount<BackgroundSpreadOptions>() == 3,
              "BackgroundSpreadOptions: a field is missing below");
void toJson(Json& j, const BackgroundSpreadOptions& o) {
  j = Json::object();
  put(j, "band_inner", o.band_inner);
  put(j, "band_outer", o.band_outer);
  put(j, "min_samples", o.min_samples);
}
void fromJson(const Json& j, BackgroundSpreadOptions& o) {
  get(j, "band_inner", o.band_inner);
  get(j, "band_outer", o.band_outer);
  get(j, "min_samples", o.min_samples);
}

// SilhouetteTrustOptions: 5 fields.
static_assert(fieldCount<SilhouetteTrustOptions>() == 5,
              "SilhouetteTrustOptions: a field is missing below");
void toJson(Json& j, const SilhouetteTrustOptions& o) {
  j = Json::object();
  put(j, "plain_spread", o.plain_spread);
  put(j, "busy_spread", o.busy_spread);
  put(j, "front_max_sigma_scale", o.front_max_sigma_scale);
  put(j, "profile_max_sigma_scale", o.profile_max_sigma_scale);
  put(j, "band", o.band);
}
void fromJson(const Json& j, SilhouetteTrustOptions& o) {
  get(j, "plain_spread", o.plain_spread);
  get(j, "busy_spread", o.busy_spread);
  get(j, "front_max_sigma_scale", o.front_max_sigma_scale);
  get(j, "profile_max_sigma_scale", o.profile_max_sigma_scale);
  get(j, "band", o.band);
}

// EyeStateOptions: 3 fields.
static_assert(fieldCount<EyeStateOptions>() == 3, "EyeStateOptions: a field is missing below");
void toJson(Json& j, const EyeStateOptions& o) {
  j = Json::object();
  put(j, "closed_aspect", o.closed_aspect);
  put(j, "max_open_fraction", o.max_open_fraction);
  put(j, "skin_distance", o.skin_distance);
}
void fromJson(const Json& j, EyeStateOptions& o) {
  get(j, "closed_aspect", o.closed_aspect);
  get(j, "max_open_fraction", o.max_open_fraction);
  get(j, "skin_distance", o.skin_distance);
}

// PlausibilityOptions: 15 fields.
static_assert(fieldCount<PlausibilityOptions>() == 15,
              "PlausibilityOptions: a field is missing below");
void toJson(Json& j, const PlausibilityOptions& o) {
  j = Json::object();
  put(j, "enabled", o.enabled);
  put(j, "conservative_fallback", o.conservative_fallback);
  put(j, "conservative_quality", o.conservative_quality);
  put(j, "conservative_sigma_scale", o.conservative_sigma_scale);
  put(j, "max_intersecting_faces", o.max_intersecting_faces);
  put(j, "max_eye_offset", o.max_eye_offset);
  put(j, "max_mouth_gap", o.max_mouth_gap);
  put(j, "min_head_length", o.min_head_length);
  put(j, "max_head_length", o.max_head_length);
  put(j, "min_head_breadth", o.min_head_breadth);
  put(j, "max_head_breadth", o.max_head_breadth);
  put(j, "min_cephalic_index", o.min_cephalic_index);
  put(j, "max_cephalic_index", o.max_cephalic_index);
  put(j, "min_height_ratio", o.min_height_ratio);
  put(j, "max_height_ratio", o.max_height_ratio);
}
void fromJson(const Json& j, PlausibilityOptions& o) {
  get(j, "enabled", o.enabled);
  get(j, "conservative_fallback", o.conservative_fallback);
  get(j, "conservative_quality", o.conservative_quality);
  get(j, "conservative_sigma_scale", o.conservative_sigma_scale);
  get(j, "max_intersecting_faces", o.max_intersecting_faces);
  get(j, "max_eye_offset", o.max_eye_offset);
  get(j, "max_mouth_gap", o.max_mouth_gap);
  get(j, "min_head_length", o.min_head_length);
  get(j, "max_head_length", o.max_head_length);
  get(j, "min_head_breadth", o.min_head_breadth);
  get(j, "max_head_breadth", o.max_head_breadth);
  get(j, "min_cephalic_index", o.min_cephalic_index);
  get(j, "max_cephalic_index", o.max_cephalic_index);
  get(j, "min_height_ratio", o.min_height_ratio);
  get(j, "max_height_ratio", o.max_height_ratio);
}

// QaOptions: 20 fields.
static_assert(fieldCount<QaOptions>() == 20, "QaOptions: a field is missing below");
void toJson(Json& j, const QaOptions& o) {
  j = Json::object();
  put(j, "error_intercept_mm", o.error_intercept_mm);
  put(j, "error_per_face_departure_mm", o.error_per_face_departure_mm);
  put(j, "error_per_landmark_rel", o.error_per_landmark_rel);
  put(j, "error_per_eye_offset_mm", o.error_per_eye_offset_mm);
  put(j, "error_per_mouth_gap", o.error_per_mouth_gap);
  put(j, "quality_full_mm", o.quality_full_mm);
  put(j, "quality_span_mm", o.quality_span_mm);
  put(j, "reason_below", o.reason_below);
  put(j, "landmark_full", o.landmark_full);
  put(j, "landmark_span", o.landmark_span);
  put(j, "seam_full", o.seam_full);
  put(j, "seam_span", o.seam_span);
  put(j, "photo_agreement_full", o.photo_agreement_full);
  put(j, "photo_agreement_span", o.photo_agreement_span);
  put(j, "silhouette_zero", o.silhouette_zero);
  put(j, "silhouette_span", o.silhouette_span);
  put(j, "unregistered_profile", o.unregistered_profile);
  put(j, "unconfirmed_profile", o.unconfirmed_profile);
  put(j, "eyes", o.eyes);
  put(j, "plausibility", o.plausibility);
}
void fromJson(const Json& j, QaOptions& o) {
  get(j, "error_intercept_mm", o.error_intercept_mm);
  get(j, "error_per_face_departure_mm", o.error_per_face_departure_mm);
  get(j, "error_per_landmark_rel", o.error_per_landmark_rel);
  get(j, "error_per_eye_offset_mm", o.error_per_eye_offset_mm);
  get(j, "error_per_mouth_gap", o.error_per_mouth_gap);
  get(j, "quality_full_mm", o.quality_full_mm);
  get(j, "quality_span_mm", o.quality_span_mm);
  get(j, "reason_below", o.reason_below);
  get(j, "landmark_full", o.landmark_full);
  get(j, "landmark_span", o.landmark_span);
  get(j, "seam_full", o.seam_full);
  get(j, "seam_span", o.seam_span);
  get(j, "photo_agreement_full", o.photo_agreement_full);
  get(j, "photo_agreement_span", o.photo_agreement_span);
  get(j, "silhouette_zero", o.silhouette_zero);
  get(j, "silhouette_span", o.silhouette_span);
  get(j, "unregistered_profile", o.unregistered_profile);
  get(j, "unconfirmed_profile", o.unconfirmed_profile);
  get(j, "eyes", o.eyes);
  get(j, "plausibility", o.plausibility);
}

// PipelineOptions: 30 fields.
static_assert(fieldCount<PipelineOptions>() == 30, "PipelineOptions: a field is missing below");
void toJson(Json& j, const PipelineOptions& o) {
  j = Json::object();
  put(j, "texture_size", o.texture_size);
  put(j, "threads", o.threads);
  put(j, "pick_largest_face", o.pick_largest_face);
  put(j, "decode_dimension", o.decode_dimension);
  put(j, "max_pixels", o.max_pixels);
  put(j, "thumbnails", o.thumbnails);
  put(j, "thumbnail_size", o.thumbnail_size);
  put(j, "jpeg_quality", o.jpeg_quality);
  put(j, "segmentation_rows", o.segmentation_rows);
  put(j, "front_silhouette", o.front_silhouette);
  put(j, "front_mask_min_face_share", o.front_mask_min_face_share);
  put(j, "front_silhouette_skin", o.front_silhouette_skin);
  put(j, "profile_silhouette_skin", o.profile_silhouette_skin);
  put(j, "silhouette_trust", o.silhouette_trust);
  put(j, "front_only_fallback", o.front_only_fallback);
  put(j, "greyscale_max_spread", o.greyscale_max_spread);
  put(j, "front_only_on_unread_profile", o.front_only_on_unread_profile);
  put(j, "front_only_on_greyscale", o.front_only_on_greyscale);
  put(j, "blank_max_luma_sd", o.blank_max_luma_sd);
  put(j, "min_profile_confidence", o.min_profile_confidence);
  put(j, "front_fit_fdp", o.front_fit_fdp);
  put(j, "front", o.front);
  put(j, "profile", o.profile);
  put(j, "fit", o.fit);
  put(j, "shape_prior", o.shape_prior);
  put(j, "model_fit", o.model_fit);
  put(j, "rig", o.rig);
  put(j, "texture", o.texture);
  put(j, "head_top", o.head_top);
  put(j, "qa", o.qa);
}
void fromJson(const Json& j, PipelineOptions& o) {
  get(j, "texture_size", o.texture_size);
  get(j, "threads", o.threads);
  get(j, "pick_largest_face", o.pick_largest_face);
  get(j, "decode_dimension", o.decode_dimension);
  get(j, "max_pixels", o.max_pixels);
  get(j, "thumbnails", o.thumbnails);
  get(j, "thumbnail_size", o.thumbnail_size);
  get(j, "jpeg_quality", o.jpeg_quality);
  get(j, "segmentation_rows", o.segmentation_rows);
  get(j, "front_silhouette", o.front_silhouette);
  get(j, "front_mask_min_face_share", o.front_mask_min_face_share);
  get(j, "front_silhouette_skin", o.front_silhouette_skin);
  get(j, "profile_silhouette_skin", o.profile_silhouette_skin);
  get(j, "silhouette_trust", o.silhouette_trust);
  get(j, "front_only_fallback", o.front_only_fallback);
  get(j, "greyscale_max_spread", o.greyscale_max_spread);
  get(j, "front_only_on_unread_profile", o.front_only_on_unread_profile);
  get(j, "front_only_on_greyscale", o.front_only_on_greyscale);
  get(j, "blank_max_luma_sd", o.blank_max_luma_sd);
  get(j, "min_profile_confidence", o.min_profile_confidence);
  get(j, "front_fit_fdp", o.front_fit_fdp);
  get(j, "front", o.front);
  get(j, "profile", o.profile);
  get(j, "fit", o.fit);
  get(j, "shape_prior", o.shape_prior);
  get(j, "model_fit", o.model_fit);
  get(j, "rig", o.rig);
  get(j, "texture", o.texture);
  get(j, "head_top", o.head_top);
  get(j, "qa", o.qa);
}

}  // namespace

Json pipelineOptionsToJson(const PipelineOptions& options) {
  Json j;
  toJson(j, options);
  return j;
}

Status pipelineOptionsFromJson(const Json& json, PipelineOptions* options) {
  if (!json.is_object())
    return makeError(ErrorCode::kParseError, "pipeline options: expected a JSON object");
  PipelineOptions o = *options;
  try {
    fromJson(json, o);
  } catch (const Json::exception& e) {
    return makeError(ErrorCode::kParseError, std::string("pipeline options: ") + e.what());
  }
  *options = std::move(o);
  return Status::success();
}

}  // namespace ph
