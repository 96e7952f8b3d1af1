#pragma once
// The global fit's 15 parameters by name, their mapping to and from a solver vector, the
// global shape model they define and the cameras they give. Internal to photohead_fitting.

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <span>
#include <vector>

#include "core/camera.h"
#include "core/types.h"

namespace ph::fitting_internal {

inline constexpr int kFront = 0;
inline constexpr int kProfile = 1;

// Indices of the global parameters. The anisotropic scale has two degrees of freedom (log scales
// of x and z; y's is -x - z, so the overall size stays with the cameras). Taper parameters change
// the x, y, z log scales per face height up the face; kShearZ moves z forward per face height up
// the face (forehead slope against chin).
enum class GlobalParam : int {
  kLogScaleX = 0,
  kLogScaleZ,
  kFrontRoll,
  kFrontYaw,
  kFrontLogScale,  // orthographic: log pixels per unit; pinhole: log camera distance
  kFrontTx,        // orthographic: pixels; pinhole: model units
  kFrontTy,
  kProfilePitch,
  kProfileLogScale,
  kProfileTx,
  kProfileTy,
  kTaperX,
  kTaperY,
  kTaperZ,
  kShearZ,
  kCount
};
inline constexpr int kNumGlobalParams = int(GlobalParam::kCount);
inline constexpr std::array<GlobalParam, 4> kTaperParams = {
    GlobalParam::kTaperX, GlobalParam::kTaperY, GlobalParam::kTaperZ, GlobalParam::kShearZ};

// One view's camera scale and offset parameters.
struct ViewParams {
  GlobalParam log_scale, tx, ty;
};
inline constexpr ViewParams viewParams(int view) {
  return view == kFront
             ? ViewParams{GlobalParam::kFrontLogScale, GlobalParam::kFrontTx, GlobalParam::kFrontTy}
             : ViewParams{GlobalParam::kProfileLogScale, GlobalParam::kProfileTx,
                          GlobalParam::kProfileTy};
}

// Pose and global shape; see buildCamera and warp.
struct GlobalParams {
  std::array<double, kNumGlobalParams> values{};
  double& operator[](GlobalParam k) { return values[size_t(k)]; }
  double operator[](GlobalParam k) const { return values[size_t(k)]; }

  float y0 = 0, face_h = 1;  // template height and face height the taper is measured from
  // Once the profile is aligned to the front (landmarks both photos show), its scale follows
  // the front camera's (profile log scale = front log scale + tie_log_ratio), so that the
  // silhouette rounds, which refine the front's scale, keep the two photos at one vertical scale.
  // With only three shared points the profile's vertical offset is weakly held by the landmarks
  // and drifts with the silhouettes, so it follows too (profile ty = tie_ty_gain * front ty +
  // tie_ty_offset); with four or more the joint fit keeps it, as freezing it biased the front
  // yaw on a posed head.
  bool tie_profile = false, tie_ty = false;
  double tie_log_ratio = 0, tie_ty_gain = 1, tie_ty_offset = 0;

  Vec3f axisScale() const;
  // The global shape model applied to a template point.
  Vec3f warp(const Vec3f& x) const;
};

// The solver vector of the parameters `free`, in that order, and back.
Eigen::VectorXd packParams(const GlobalParams& P, std::span<const GlobalParam> free);
void unpackParams(const Eigen::VectorXd& x, std::span<const GlobalParam> free, GlobalParams* P);

// A photo's fixed camera set-up.
struct ViewSetup {
  Camera intrinsics;
  Mat3f base = Mat3f::Identity();  // world -> camera for the nominal view
  float depth = 10.0f;             // orthographic camera distance (any positive value)
  bool present = false;
};

Camera buildCamera(const ViewSetup& vs, const GlobalParams& P, int view);

}  // namespace ph::fitting_internal
