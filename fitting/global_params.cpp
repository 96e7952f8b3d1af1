#include "fitting/internal/global_params.h"

namespace ph::fitting_internal {
namespace {

Mat3f rotX(double a) { return Eigen::AngleAxisf(float(a), Vec3f::UnitX()).toRotationMatrix(); }
Mat3f rotY(double a) { return Eigen::AngleAxisf(float(a), Vec3f::UnitY()).toRotationMatrix(); }
Mat3f rotZ(double a) { return Eigen::AngleAxisf(float(a), Vec3f::UnitZ()).toRotationMatrix(); }

}  // namespace

using enum GlobalParam;

Vec3f GlobalParams::axisScale() const {
  const GlobalParams& p = *this;
  return Vec3f(float(std::exp(p[kLogScaleX])), float(std::exp(-p[kLogScaleX] - p[kLogScaleZ])),
               float(std::exp(p[kLogScaleZ])));
}

Vec3f GlobalParams::warp(const Vec3f& x) const {
  const GlobalParams& p = *this;
  const double t = (x.y() - y0) / face_h;
  const Vec3f s(float(std::exp(p[kLogScaleX] + p[kTaperX] * t)),
                float(std::exp(-p[kLogScaleX] - p[kLogScaleZ] + p[kTaperY] * t)),
                float(std::exp(p[kLogScaleZ] + p[kTaperZ] * t)));
  Vec3f out = s.cwiseProduct(x);
  out.z() += float(p[kShearZ] * t * face_h);
  return out;
}

Eigen::VectorXd packParams(const GlobalParams& P, std::span<const GlobalParam> free) {
  Eigen::VectorXd x(long(free.size()));
  for (size_t c = 0; c < free.size(); ++c) x[long(c)] = P[free[c]];
  return x;
}

void unpackParams(const Eigen::VectorXd& x, std::span<const GlobalParam> free, GlobalParams* P) {
  for (size_t c = 0; c < free.size(); ++c) (*P)[free[c]] = x[long(c)];
}

Camera buildCamera(const ViewSetup& vs, const GlobalParams& P, int view) {
  Camera cam = vs.intrinsics;
  Mat3f head;
  double logscale, tx, ty;
  if (view == kFront) {
    head = rotZ(P[kFrontRoll]) * rotY(P[kFrontYaw]);
    logscale = P[kFrontLogScale], tx = P[kFrontTx], ty = P[kFrontTy];
  } else {
    head = rotX(P[kProfilePitch]);
    if (P.tie_profile) {
      logscale = P[kFrontLogScale] + P.tie_log_ratio, tx = P[kProfileTx];
      ty = P.tie_ty ? P.tie_ty_gain * P[kFrontTy] + P.tie_ty_offset : P[kProfileTy];
    } else {
      logscale = P[kProfileLogScale], tx = P[kProfileTx], ty = P[kProfileTy];
    }
  }
  cam.rotation = vs.base * head;
  if (cam.projection == Projection::kOrthographic) {
    cam.fx = cam.fy = float(std::exp(logscale));
    cam.cx = float(tx);
    cam.cy = float(ty);
    cam.translation = Vec3f(0, 0, vs.depth);
  } else {
    cam.translation = Vec3f(float(tx), float(ty), float(std::exp(logscale)));
  }
  return cam;
}

}  // namespace ph::fitting_internal
