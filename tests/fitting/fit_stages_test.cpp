// The fit's stages on their own (fitting/internal/): parameter mapping, global fit, rigid groups,
// silhouette targets.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "fitting/fit.h"
#include "fitting/internal/fit_context.h"
#include "fitting/internal/global_fit.h"
#include "fitting/internal/global_params.h"
#include "fitting/internal/rigid_groups.h"
#include "fitting/silhouette.h"
#include "tests/fitting/synthetic.h"

namespace ph {
namespace {

using namespace fitting_internal;
using enum GlobalParam;

float radians(float deg) { return deg * std::numbers::pi_v<float> / 180; }

TEST(GlobalParams, PackAndUnpackRoundTripByName) {
  GlobalParams P;
  for (int k = 0; k < kNumGlobalParams; ++k) P.values[size_t(k)] = 0.1 * (k + 1);
  const std::vector<GlobalParam> free = {kShearZ, kFrontTx, kLogScaleX, kProfilePitch};
  const Eigen::VectorXd x = packParams(P, free);
  ASSERT_EQ(x.size(), 4);
  EXPECT_DOUBLE_EQ(x[0], P[kShearZ]);
  EXPECT_DOUBLE_EQ(x[1], P[kFrontTx]);
  EXPECT_DOUBLE_EQ(x[2], P[kLogScaleX]);
  EXPECT_DOUBLE_EQ(x[3], P[kProfilePitch]);
  GlobalParams Q;
  unpackParams(x, free, &Q);
  for (int k = 0; k < kNumGlobalParams; ++k) {
    const GlobalParam p = GlobalParam(k);
    const bool is_free = std::find(free.begin(), free.end(), p) != free.end();
    EXPECT_DOUBLE_EQ(Q[p], is_free ? P[p] : 0.0) << k;
  }
}

TEST(GlobalParams, NamesMeanWhatTheySay) {
  GlobalParams P;
  P[kLogScaleX] = std::log(1.2);
  P[kLogScaleZ] = std::log(0.9);
  const Vec3f s = P.axisScale();
  EXPECT_NEAR(s.x(), 1.2f, 1e-6f);
  EXPECT_NEAR(s.z(), 0.9f, 1e-6f);
  EXPECT_NEAR(s.x() * s.y() * s.z(), 1.0f, 1e-6f);  // the overall size stays with the cameras
  EXPECT_TRUE(P.warp(Vec3f(1, 2, 3)).isApprox(s.cwiseProduct(Vec3f(1, 2, 3)), 1e-6f));
  // Taper and shear act per face height above y0, and not at y0.
  P.y0 = 0.5f, P.face_h = 2.0f;
  P[kTaperX] = 0.1, P[kShearZ] = 0.05;
  EXPECT_TRUE(P.warp(Vec3f(1, 0.5f, 1)).isApprox(s.cwiseProduct(Vec3f(1, 0.5f, 1)), 1e-6f));
  const Vec3f up = P.warp(Vec3f(1, 2.5f, 1));  // one face height up
  EXPECT_NEAR(up.x(), s.x() * std::exp(0.1f), 1e-5f);
  EXPECT_NEAR(up.z(), s.z() + 0.05f * 2.0f, 1e-5f);
  // Camera parameters per view.
  ViewSetup vs;
  vs.intrinsics = Camera::orbitOrthographic(0, 0, Vec3f::Zero(), 1, 200, 200);
  P[kFrontLogScale] = std::log(300.0), P[kFrontTx] = 90, P[kFrontTy] = 110;
  P[kProfileLogScale] = std::log(250.0), P[kProfileTx] = 80, P[kProfileTy] = 70;
  const Camera front = buildCamera(vs, P, kFront), profile = buildCamera(vs, P, kProfile);
  EXPECT_NEAR(front.fx, 300.0f, 1e-3f);
  EXPECT_EQ(front.cx, 90.0f);
  EXPECT_EQ(front.cy, 110.0f);
  EXPECT_NEAR(profile.fx, 250.0f, 1e-3f);
  EXPECT_EQ(profile.cy, 70.0f);
  // Tied: the profile's scale and vertical offset follow the front's.
  P.tie_profile = P.tie_ty = true;
  P.tie_log_ratio = std::log(0.5), P.tie_ty_gain = 0.5, P.tie_ty_offset = 10;
  const Camera tied = buildCamera(vs, P, kProfile);
  EXPECT_NEAR(tied.fx, 150.0f, 1e-3f);
  EXPECT_NEAR(tied.cy, 0.5f * 110 + 10, 1e-4f);
  EXPECT_EQ(viewParams(kProfile).tx, kProfileTx);
}

// The person is the template scaled per axis, posed by a known roll and yaw in the front photo
// and a known pitch in the profile: exact landmarks must give back exactly that scale and pose.
TEST(GlobalFit, RecoversAKnownAnisotropicScaleAndPoseFromExactLandmarks) {
  const test::SyntheticHead h = test::makeSyntheticHead();
  const auto rest = h.tmpl.mesh.positions();
  const Vec3f scale(1.10f, 0.92f, 1.05f);
  const Mat3f front_pose = (Eigen::AngleAxisf(radians(8), Vec3f::UnitZ()) *
                            Eigen::AngleAxisf(radians(6), Vec3f::UnitY()))
                               .toRotationMatrix();
  const Mat3f profile_pose = Eigen::AngleAxisf(radians(7), Vec3f::UnitX()).toRotationMatrix();
  std::vector<Vec3f> pf, pp;
  for (const Vec3f& p : rest)
    pf.push_back(front_pose * scale.cwiseProduct(p)),
        pp.push_back(profile_pose * scale.cwiseProduct(p));
  FitInputs in;
  in.front = test::oracleInputs(h, pf).front;
  in.profile = test::oracleInputs(h, pp).profile;
  in.front.mask = {}, in.profile.mask = {};  // landmarks only
  for (bool taper : {false, true}) {
    FitOptions o;
    o.global_taper = taper;
    auto ctx = setupFit(h.tmpl, in, o);
    ASSERT_TRUE(ctx.ok()) << ctx.error().toString();
    ASSERT_TRUE(ctx->has_profile);
    const GlobalFit g = runGlobalFit(*ctx);
    const GlobalParams& P = g.params;
    const Vec3f truth = scale / std::cbrt(scale.prod());
    EXPECT_TRUE(P.axisScale().isApprox(truth, 1e-4f)) << P.axisScale().transpose();
    EXPECT_NEAR(P[kFrontRoll], radians(8), 1e-4);
    EXPECT_NEAR(P[kFrontYaw], radians(6), 1e-4);
    EXPECT_NEAR(std::abs(P[kProfilePitch]), radians(7), 1e-4);
    for (GlobalParam t : kTaperParams) EXPECT_NEAR(P[t], 0.0, 1e-4) << int(t);
    // Every landmark reprojects onto its pixel.
    for (const FeatureMatch& m : ctx->matches) {
      const Vec3f x = evalPoint(h.tmpl.features[size_t(m.feature)].point, g.positions);
      EXPECT_LT((g.cameras[size_t(m.view)].project(x).head<2>() - m.pixel).norm(), 0.01f)
          << m.id << " view " << m.view;
    }
  }
}

// The profile camera from points the front placed, whose depths the profile alone decides: a known
// pitch, scale and offset are recovered whatever those depths are; with three points the head is
// taken as level.
TEST(GlobalFit, ProfileAlignmentRecoversAKnownProfileCamera) {
  ViewSetup vs;
  vs.intrinsics = Camera::orbitOrthographic(90, 0, Vec3f::Zero(), 1, 256, 256);
  vs.base = vs.intrinsics.rotation;
  vs.present = true;
  const std::vector<Vec3f> points = {{0, 0.09f, 0.02f}, {0, 0, 0.1f},           {0, -0.08f, 0.07f},
                                     {0, 0.03f, 0.09f}, {0.02f, -0.04f, 0.08f}, {0, 0.05f, -0.1f}};
  const double depth_error[] = {0.01, -0.02, 0.015, 0.0, -0.01, 0.02};
  for (bool level : {false, true}) {
    GlobalParams truth;
    truth[kProfilePitch] = level ? 0.0 : radians(9);
    truth[kProfileLogScale] = std::log(900.0);
    truth[kProfileTx] = 131, truth[kProfileTy] = 122;
    const Camera cam = buildCamera(vs, truth, kProfile);
    const size_t n = level ? 3 : points.size();
    std::vector<Vec3f> front(points.begin(), points.begin() + long(n));
    std::vector<Vec2f> pixels;
    for (size_t i = 0; i < n; ++i) {
      // The front's depth is off; the profile sees the true point.
      pixels.push_back(cam.project(front[i]).head<2>());
      front[i].z() += float(depth_error[i]);
    }
    GlobalParams P;
    P[kProfilePitch] = radians(3);
    P[kProfileLogScale] = std::log(800.0);
    P[kProfileTx] = 128, P[kProfileTy] = 128;
    alignProfileToFront(front, pixels, vs, FitOptions{}, &P);
    EXPECT_NEAR(P[kProfilePitch], truth[kProfilePitch], 1e-5) << level;
    EXPECT_NEAR(P[kProfileLogScale], truth[kProfileLogScale], 1e-5) << level;
    // A common depth shift of the points moves the image along the depth axis, so the offset is
    // known up to that direction only.
    const Vec2f depth_dir = (cam.project(Vec3f(0, 0, 1)) - cam.project(Vec3f::Zero())).head<2>();
    const Vec2f offset(float(P[kProfileTx] - truth[kProfileTx]),
                       float(P[kProfileTy] - truth[kProfileTy]));
    EXPECT_NEAR(offset.x() * depth_dir.normalized().y() - offset.y() * depth_dir.normalized().x(),
                0.0f, 1e-3f)
        << level;
    // And the camera found explains every profile pixel with some depth.
    const Camera found = buildCamera(vs, P, kProfile);
    for (size_t i = 0; i < n; ++i) {
      const Vec2f d = pixels[i] - found.project(front[i]).head<2>();
      const Vec2f along = depth_dir.normalized() * d.dot(depth_dir.normalized());
      EXPECT_LT((d - along).norm(), 1e-3f) << i;
    }
  }
}

// Three separate spheres: a deformable head and two rigid "eyeballs".
struct ThreeSpheres {
  std::vector<Vec3f> pos;
  std::vector<Vec3i> tris;
  int b_begin = 0, c_begin = 0;  // first vertices of the two small spheres
  std::vector<char> rigid;
};
ThreeSpheres threeSpheres() {
  ThreeSpheres s;
  test::addSphere(s.pos, s.tris, 12, 16, 0.1f, Vec3f::Zero());
  s.b_begin = int(s.pos.size());
  test::addSphere(s.pos, s.tris, 6, 8, 0.01f, Vec3f(-0.03f, 0.02f, 0.07f));
  s.c_begin = int(s.pos.size());
  test::addSphere(s.pos, s.tris, 6, 8, 0.01f, Vec3f(0.03f, 0.02f, 0.07f));
  s.rigid.assign(s.pos.size(), 0);
  std::fill(s.rigid.begin() + s.b_begin, s.rigid.end(), 1);
  return s;
}

TEST(RigidGroups, FindsTheKnownComponentsAndTheirNearestAnchors) {
  const ThreeSpheres s = threeSpheres();
  const std::vector<RigidGroup> groups = buildRigidGroups(s.rigid, s.pos, s.tris, 40);
  ASSERT_EQ(groups.size(), 2u);
  const int ranges[2][2] = {{s.b_begin, s.c_begin}, {s.c_begin, int(s.pos.size())}};
  for (int g = 0; g < 2; ++g) {
    std::vector<int> expected;
    for (int v = ranges[g][0]; v < ranges[g][1]; ++v) expected.push_back(v);
    EXPECT_EQ(groups[size_t(g)].vertices, expected);
    ASSERT_EQ(groups[size_t(g)].anchors.size(), 40u);
    Vec3f c = Vec3f::Zero();
    for (int v : expected) c += s.pos[size_t(v)];
    c /= float(expected.size());
    float farthest_anchor = 0;
    for (int a : groups[size_t(g)].anchors) {
      EXPECT_FALSE(s.rigid[size_t(a)]);
      farthest_anchor = std::max(farthest_anchor, (s.pos[size_t(a)] - c).norm());
    }
    const auto& anchors = groups[size_t(g)].anchors;
    for (int v = 0; v < s.b_begin; ++v) {
      if (std::find(anchors.begin(), anchors.end(), v) == anchors.end()) {
        EXPECT_GE((s.pos[size_t(v)] - c).norm(), farthest_anchor) << v;
      }
    }
  }
}

TEST(RigidGroups, FollowTheSimilarityOfTheirAnchors) {
  const ThreeSpheres s = threeSpheres();
  const std::vector<RigidGroup> groups = buildRigidGroups(s.rigid, s.pos, s.tris, 40);
  const Mat3f R = Eigen::AngleAxisf(0.4f, Vec3f(1, -2, 0.5f).normalized()).toRotationMatrix();
  const float k = 1.3f;
  const Vec3f t(0.01f, -0.02f, 0.005f);
  std::vector<Vec3f> current = s.pos;  // the deformable head moves, the rigid parts lag behind
  for (int v = 0; v < s.b_begin; ++v) current[size_t(v)] = k * (R * s.pos[size_t(v)]) + t;
  placeRigid(groups, s.pos, current, 4);
  for (int v = s.b_begin; v < int(s.pos.size()); ++v)
    EXPECT_LT((current[size_t(v)] - (k * (R * s.pos[size_t(v)]) + t)).norm(), 1e-5f) << v;
  // Too few anchors: the group stays put.
  std::vector<Vec3f> still = s.pos;
  placeRigid(groups, s.pos, still, 41);
  EXPECT_EQ(still, s.pos);
}

TEST(RigidGroups, DeformablePiecesWithoutHandlesFollow) {
  ThreeSpheres s = threeSpheres();
  // Only the first small sphere is rigid; the second is a deformable piece without a handle.
  std::fill(s.rigid.begin() + s.c_begin, s.rigid.end(), 0);
  const int handles[] = {0, 5};  // on the big sphere
  const DeformableSplit split = splitDeformable(s.rigid, s.tris, handles);
  std::vector<int> big;
  for (int v = 0; v < s.b_begin; ++v) big.push_back(v);
  EXPECT_EQ(split.roi, big);
  for (int v = 0; v < int(s.pos.size()); ++v)
    EXPECT_EQ(split.follow[size_t(v)], v >= s.b_begin) << v;
}

TEST(FitOptions, NewFieldsAreChecked) {
  auto rejects = [](auto mutate) {
    FitOptions o;
    mutate(o);
    return o.check().code() == ErrorCode::kInvalidArgument;
  };
  EXPECT_TRUE(rejects([](FitOptions& o) { o.profile_pitch_min_points = 3; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.min_front_landmarks = 3; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.min_profile_landmarks = 2; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.face_height_fallback = 0; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.face_height_fallback = 1.5f; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.contour_direction_min_px = -1; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.contour_direction_min_cos = 1.1f; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.contour_normal_probe = 0; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.feature_patch_min_weight = -0.1f; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.target_regularization = NAN; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.target_regularization = 0.5f; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.rigid_anchor_count = 2; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.rigid_min_anchors = 2; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.rigid_min_anchors = 41; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.solver.global_contour_iterations = -1; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.solver.jacobian_step = 0; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.solver.global.max_tries = 0; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.solver.profile_alignment.initial_lambda = -1; }));
  // Today's values stay valid.
  FitOptions o;
  o.profile_pitch_min_points = 4, o.rigid_min_anchors = o.rigid_anchor_count;
  EXPECT_TRUE(o.check().ok());
}

// A disc whose upper half is hair: points inside the disc are drawn only to the skin half's
// boundary, points outside to any boundary; without labels every boundary is a target.
TEST(ContourTarget, HairBoundaryOnlyHoldsPointsOutsideTheMask) {
  Raster<uint8_t> mask(100, 100), skin(100, 100);
  for (int y = 0; y < 100; ++y)
    for (int x = 0; x < 100; ++x) {
      const bool in = (x - 50) * (x - 50) + (y - 50) * (y - 50) <= 40 * 40;
      mask.at(x, y) = in ? 255 : 0;
      skin.at(x, y) = in && y >= 50 ? 255 : 0;
    }
  const ContourTarget plain = buildContourTarget(mask);
  const ContourTarget labelled = buildContourTarget(mask, skin);
  ASSERT_FALSE(plain.empty());
  EXPECT_EQ(plain.points.size(), labelled.points.size());
  const Vec2f under_hair(50.5f, 14.5f), above_hair(50.5f, 5.5f), above_chin(50.5f, 86.5f);
  ASSERT_NE(plain.nearestTo(under_hair), nullptr);
  EXPECT_EQ(labelled.nearestTo(under_hair), nullptr) << "the skull under the hair is free";
  const Vec2f* pulled = labelled.nearestTo(above_hair);
  ASSERT_NE(pulled, nullptr) << "a point outside the hair's outline is pulled in";
  EXPECT_NEAR(pulled->y(), 10.0f, 1.0f);
  const Vec2f* chin = labelled.nearestTo(above_chin);
  ASSERT_NE(chin, nullptr) << "the skin's outline is the head's";
  EXPECT_NEAR(chin->y(), 90.0f, 1.0f);
  EXPECT_EQ(*chin, *plain.nearestTo(above_chin));
  // A skin raster of another size is ignored rather than misread.
  EXPECT_NE(buildContourTarget(mask, Raster<uint8_t>(50, 50)).nearestTo(under_hair), nullptr);
  // So is one without any skin: a labelling that found none says nothing.
  EXPECT_NE(buildContourTarget(mask, Raster<uint8_t>(100, 100)).nearestTo(under_hair), nullptr);
}

}  // namespace
}  // namespace ph
