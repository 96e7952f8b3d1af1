#include "fitting/fit.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fitting/arap_deformer.h"
#include "fitting/soft_deformer.h"
#include "tests/fitting/synthetic.h"

namespace ph {
namespace {

// The "person": the template scaled per axis, with a chin bump and a nose bump, both symmetric.
std::vector<Vec3f> personShape(const test::SyntheticHead& h, float asym = 0.0f) {
  const auto rest = h.tmpl.mesh.positions();
  std::vector<Vec3f> p(rest.begin(), rest.end());
  const Vec3f scale(1.08f, 0.95f, 1.06f);
  auto bump = [](const Vec3f& x, const Vec3f& c, float sigma) {
    return std::exp(-(x - c).squaredNorm() / (2 * sigma * sigma));
  };
  for (int v = 0; v < h.head_vertices; ++v) {
    const Vec3f x = rest[size_t(v)];
    const Vec3f n = x.normalized();
    float d = 0.012f * bump(x, Vec3f(0, -0.08f, 0.06f), 0.03f) +
              0.01f * bump(x, Vec3f(0, 0, 0.1f), 0.02f);
    d += asym * bump(x, Vec3f(0.07f, -0.02f, 0.07f), 0.025f);
    p[size_t(v)] = scale.cwiseProduct(x + d * n);
  }
  // The eyeball moves with the head's scaling of its centre but keeps its shape.
  Vec3f c = Vec3f::Zero();
  for (int v = h.head_vertices; v < int(p.size()); ++v) c += rest[size_t(v)];
  c /= float(int(p.size()) - h.head_vertices);
  for (int v = h.head_vertices; v < int(p.size()); ++v)
    p[size_t(v)] = scale.cwiseProduct(c) + (rest[size_t(v)] - c);
  return p;
}

TEST(FitOptions, DefaultsAreValidAndBadValuesAreRejected) {
  EXPECT_TRUE(FitOptions{}.check().ok());
  EXPECT_TRUE(ArapOptions{}.check().ok());
  auto rejects = [](auto mutate) {
    FitOptions o;
    mutate(o);
    return o.check().code() == ErrorCode::kInvalidArgument;
  };
  EXPECT_TRUE(rejects([](FitOptions& o) { o.icp_rounds = -1; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.icp_rounds = 21; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.arap.iterations = 0; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.arap.tolerance = -1; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.arap.rotation_smoothing = -0.1; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.contour_max_distance = 0; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.contour_stride = 0; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.symmetry_weight = 1.5f; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.feature_patch_radius = NAN; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.max_raster_size = 10; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.global_contour_weight = -1; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.max_log_scale = 2; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.global_taper_prior = -1; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.landmark_slide_weight = NAN; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.contour_normal_max_cos = 0; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.contour_step = 1.5f; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.front_contour_max_height = -0.1f; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.inner_parts.margin = -0.001f; }));
  EXPECT_TRUE(rejects([](FitOptions& o) { o.inner_parts.falloff_rings = -1; }));
}

TEST(ArapDeformer, ControlsReachTargetsAndRigidMotionIsReproduced) {
  const test::SyntheticHead h = test::makeSyntheticHead();
  std::vector<int> roi;
  for (int v = 0; v < h.head_vertices; ++v) roi.push_back(v);
  // A large rotation needs many local/global iterations to converge from the rest shape.
  auto d = ArapDeformer::create(h.tmpl.mesh, roi, ArapOptions{300, 0.0});
  ASSERT_TRUE(d.ok());
  const auto rest = h.tmpl.mesh.positions();
  const std::vector<int> controls = {0, 100, 700, 1500, 2000, h.head_vertices - 1};
  const Mat3f R = Eigen::AngleAxisf(0.3f, Vec3f(1, 2, 3).normalized()).toRotationMatrix();
  const Vec3f t(0.01f, -0.02f, 0.03f);
  std::vector<Vec3f> targets;
  for (int c : controls) targets.push_back(R * rest[size_t(c)] + t);
  ASSERT_TRUE(d->setControls(controls).ok());
  auto out = d->solve(targets);
  ASSERT_TRUE(out.ok());
  double max_err = 0;
  for (int v = 0; v < h.head_vertices; ++v)
    max_err = std::max(max_err, double(((*out)[size_t(v)] - (R * rest[size_t(v)] + t)).norm()));
  EXPECT_LT(max_err, 1e-4);  // 0.1 mm on a 10 cm sphere
  // Outside the ROI nothing moves.
  for (int v = h.head_vertices; v < int(rest.size()); ++v)
    EXPECT_EQ((*out)[size_t(v)], rest[size_t(v)]);
  // Same control set: no new factorisation; a changed set: one more.
  ASSERT_TRUE(d->setControls(controls).ok());
  ASSERT_TRUE(d->solve(targets).ok());
  EXPECT_EQ(d->numFactorizations(), 1);
  std::vector<int> fewer(controls.begin(), controls.end() - 1);
  ASSERT_TRUE(d->setControls(fewer).ok());
  EXPECT_EQ(d->numFactorizations(), 2);
  EXPECT_EQ(d->solve(targets).code(), ErrorCode::kInvalidArgument);  // wrong target count
  EXPECT_EQ(d->setControls(std::vector<int>{1, 1}).code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(d->setControls(std::vector<int>{-3}).code(), ErrorCode::kInvalidArgument);
}

TEST(ArapDeformer, LocalPullStaysLocal) {
  const test::SyntheticHead h = test::makeSyntheticHead();
  const auto rest = h.tmpl.mesh.positions();
  std::vector<int> roi;
  for (int v = 0; v < h.head_vertices; ++v) roi.push_back(v);
  // Hold the back half, pull the front pole outwards by 1 cm.
  const int front = test::nearestVertex(std::vector<Vec3f>(rest.begin(), rest.end()),
                                        h.head_vertices, Vec3f(0, 0, 0.1f));
  std::vector<int> controls = {front};
  std::vector<Vec3f> targets = {rest[size_t(front)] + Vec3f(0, 0, 0.01f)};
  for (int v = 0; v < h.head_vertices; ++v)
    if (rest[size_t(v)].z() < -0.02f) controls.push_back(v), targets.push_back(rest[size_t(v)]);
  const int side = test::nearestVertex(std::vector<Vec3f>(rest.begin(), rest.end()),
                                       h.head_vertices, Vec3f(0.1f, 0, 0));
  // Spokes-and-rims and smoothed-rotation ARAP both honour the handles and stay local.
  for (double smoothing : {0.0, 0.02}) {
    ArapOptions o;
    o.rotation_smoothing = smoothing;
    auto out = deformArap(h.tmpl.mesh, roi, controls, targets, o);
    ASSERT_TRUE(out.ok());
    EXPECT_NEAR((*out)[size_t(front)].z(), 0.11f, 1e-5f) << smoothing;
    EXPECT_NEAR((*out)[size_t(controls[1])].z(), rest[size_t(controls[1])].z(), 1e-6f);
    EXPECT_LT(((*out)[size_t(side)] - rest[size_t(side)]).norm(), 0.003f) << smoothing;
    // The pole's neighbourhood follows it outwards.
    const int near = test::nearestVertex(std::vector<Vec3f>(rest.begin(), rest.end()),
                                         h.head_vertices, Vec3f(0, 0.02f, 0.098f));
    EXPECT_GT((*out)[size_t(near)].z() - rest[size_t(near)].z(), 0.002f) << smoothing;
  }
}

// Image-plane penalty matrices of the two views: the front sees x and y, the side z and y.
const Mat3f kFrontA = Vec3f(1, 1, 0).asDiagonal();
const Mat3f kSideA = Vec3f(0, 1, 1).asDiagonal();

TEST(SoftArapSolver, RestShapeIsAFixedPoint) {
  const test::SyntheticHead h = test::makeSyntheticHead();
  const auto rest = h.tmpl.mesh.positions();
  std::vector<int> roi;
  for (int v = 0; v < h.head_vertices; v += 1)
    if (rest[size_t(v)].z() > -0.05f) roi.push_back(v);  // the back stays fixed
  std::vector<SoftConstraint> cons;
  for (int v = 0; v < h.head_vertices; v += 37)
    cons.push_back({v, v % 2 ? kFrontA : kSideA, rest[size_t(v)]});
  for (bool detail : {false, true}) {
    SoftArapOptions o;
    o.laplacian_detail = detail;
    o.area_weight_power = detail ? 0.5 : 0.0;
    o.iterations = 3;
    auto out = deformSoftArap(h.tmpl.mesh, roi, cons, rest, o);
    ASSERT_TRUE(out.ok()) << out.error().toString();
    double worst = 0;
    for (size_t v = 0; v < rest.size(); ++v)
      worst = std::max(worst, double(((*out)[v] - rest[v]).norm()));
    EXPECT_LT(worst, 1e-6) << detail;  // 1 micrometre on a 10 cm head
  }
}

// Targets from a known rigid motion, each seen in one view only (rank-2 penalties): the
// iterations must recover the motion everywhere, including the unseen coordinates.
TEST(SoftArapSolver, RecoversARigidMotionFromImagePlanePenalties) {
  const test::SyntheticHead h = test::makeSyntheticHead();
  const auto rest = h.tmpl.mesh.positions();
  std::vector<int> roi;
  for (int v = 0; v < h.head_vertices; ++v) roi.push_back(v);
  const Mat3f R = Eigen::AngleAxisf(0.15f, Vec3f(1, 2, 3).normalized()).toRotationMatrix();
  const Vec3f t(0.004f, -0.006f, 0.003f);
  std::vector<SoftConstraint> cons;
  for (int v = 0; v < h.head_vertices; v += 23)
    cons.push_back({v, 10.0f * (v % 2 ? kFrontA : kSideA), R * rest[size_t(v)] + t});
  for (bool detail : {false, true}) {
    SoftArapOptions o;
    o.laplacian_detail = detail;
    o.iterations = 60;
    o.cg_tolerance = 1e-9;
    auto solver = SoftArapSolver::create(h.tmpl.mesh, roi, o);
    ASSERT_TRUE(solver.ok());
    ASSERT_TRUE(solver->setConstraints(cons).ok());
    auto out = solver->solve(rest);
    ASSERT_TRUE(out.ok());
    double worst = 0;
    for (int v = 0; v < h.head_vertices; ++v)
      worst = std::max(worst, double(((*out)[size_t(v)] - (R * rest[size_t(v)] + t)).norm()));
    std::printf("soft %s: rigid motion recovered to %.3f mm\n", detail ? "detail" : "arap",
                1e3 * worst);
    EXPECT_LT(worst, 2e-4) << detail;  // 0.2 mm after a 15 degree turn of a 10 cm sphere
    // Outside the ROI (the eyeball) nothing moves.
    for (int v = h.head_vertices; v < int(rest.size()); ++v)
      EXPECT_EQ((*out)[size_t(v)], rest[size_t(v)]);
    // Re-solving reuses the factorisation; new penalties factorise once more.
    ASSERT_TRUE(solver->solve(rest).ok());
    EXPECT_EQ(solver->numFactorizations(), 1);
    ASSERT_TRUE(solver->setConstraints(std::span(cons).first(cons.size() - 1)).ok());
    EXPECT_EQ(solver->numFactorizations(), 2);
  }
}

// A single image-plane pull: the pulled vertex reaches its target in the seen coordinates (up to
// the softness), and the target's unseen coordinate is ignored instead of pinned (a hard ARAP
// control would pin it).
TEST(SoftArapSolver, PenaltiesAreSoftAndIgnoreUnseenCoordinates) {
  const test::SyntheticHead h = test::makeSyntheticHead();
  const auto rest = h.tmpl.mesh.positions();
  std::vector<Vec3f> pos(rest.begin(), rest.end());
  std::vector<int> roi;
  for (int v = 0; v < h.head_vertices; ++v) roi.push_back(v);
  const int front = test::nearestVertex(pos, h.head_vertices, Vec3f(0, 0, 0.1f));
  auto pull = [&](float target_dz) {
    std::vector<SoftConstraint> cons = {
        {front, 100.0f * kFrontA, pos[size_t(front)] + Vec3f(0, 0.01f, target_dz)}};
    for (int v = 0; v < h.head_vertices; ++v)
      if (pos[size_t(v)].z() < -0.02f) cons.push_back({v, Mat3f::Identity(), pos[size_t(v)]});
    SoftArapOptions o;
    o.laplacian_detail = true;
    o.iterations = 5;
    o.cg_tolerance = 1e-9;
    return deformSoftArap(h.tmpl.mesh, roi, cons, rest, o);
  };
  auto a = pull(0.0f), b = pull(0.05f);  // the second target's depth is 5 cm off
  ASSERT_TRUE(a.ok() && b.ok());
  const Vec3f moved = (*a)[size_t(front)] - pos[size_t(front)];
  EXPECT_GT(moved.y(), 0.008f);  // most of the 1 cm
  EXPECT_LT(moved.y(), 0.0101f);
  EXPECT_NEAR(moved.x(), 0.0f, 1e-4f);
  double worst = 0;
  for (size_t v = 0; v < pos.size(); ++v)
    worst = std::max(worst, double(((*a)[v] - (*b)[v]).norm()));
  EXPECT_LT(worst, 1e-5);
  const int side = test::nearestVertex(pos, h.head_vertices, Vec3f(0.1f, 0, 0));
  EXPECT_LT(((*a)[size_t(side)] - pos[size_t(side)]).norm(), 0.004f);
}

TEST(SoftArapSolver, RejectsBadInputs) {
  const test::SyntheticHead h = test::makeSyntheticHead();
  EXPECT_TRUE(SoftArapOptions{}.check().ok());
  SoftArapOptions bad;
  bad.iterations = 0;
  EXPECT_EQ(SoftArapSolver::create(h.tmpl.mesh, {}, bad).code(), ErrorCode::kInvalidArgument);
  const std::vector<int> out_of_range = {-1};
  EXPECT_EQ(SoftArapSolver::create(h.tmpl.mesh, out_of_range).code(), ErrorCode::kInvalidArgument);
  auto s = SoftArapSolver::create(h.tmpl.mesh, {});
  ASSERT_TRUE(s.ok());
  const auto rest = h.tmpl.mesh.positions();
  EXPECT_EQ(s->solve(rest).code(), ErrorCode::kInvalidArgument);  // before setConstraints
  const std::vector<SoftConstraint> far = {{int(rest.size()), Mat3f::Identity(), Vec3f::Zero()}};
  EXPECT_EQ(s->setConstraints(far).code(), ErrorCode::kInvalidArgument);
  const std::vector<SoftConstraint> nan = {{0, Mat3f::Identity(), Vec3f(NAN, 0, 0)}};
  EXPECT_EQ(s->setConstraints(nan).code(), ErrorCode::kInvalidArgument);
}

struct FitCase {
  test::SyntheticHead h = test::makeSyntheticHead();
  std::vector<Vec3f> person;
  FitInputs inputs;
};

TEST(FitHead, RecoversAKnownDeformation) {
  FitCase c;
  c.person = personShape(c.h);
  c.inputs = test::oracleInputs(c.h, c.person);
  auto fit = fitHead(c.h.tmpl, c.inputs);
  ASSERT_TRUE(fit.ok()) << fit.error().toString();
  const int n = c.h.head_vertices;
  const auto tris = c.h.tmpl.mesh.triangles();
  const int nf = 2 * 64 * 39;  // the head sphere's faces come first
  const float e0 = test::alignedSurfaceError(c.h.tmpl.mesh.positions(), tris, nf, c.person, n);
  const float e1 = test::alignedSurfaceError(fit->global_mesh.positions(), tris, nf, c.person, n);
  const float e2 = test::alignedSurfaceError(fit->mesh.positions(), tris, nf, c.person, n);
  std::printf("mean surface error: unfitted %.2f mm, global %.2f mm, full %.2f mm\n", 1e3 * e0,
              1e3 * e1, 1e3 * e2);
  EXPECT_LT(e1, 0.6f * e0);
  EXPECT_LT(e2, 0.45f * e0);
  EXPECT_LT(e2, 0.002f);  // 2 mm on a 10 cm head with 1 cm bumps
  // The axis scale is relative (its product is 1): compare ratios.
  EXPECT_NEAR(fit->axis_scale.x() / fit->axis_scale.y(), 1.08f / 0.95f, 0.05f);
  EXPECT_LT(fit->landmark_rms_px[0], 1.0f);
  EXPECT_LT(fit->landmark_rms_px[1], 1.0f);
  EXPECT_GT(fit->contour_matches[0], 20);
  EXPECT_GT(fit->contour_matches[1], 20);
  EXPECT_LT(fit->contour_rms_px[0], 1.5f);
  EXPECT_EQ(fit->mesh.numFaces(), c.h.tmpl.mesh.numFaces());
  EXPECT_NEAR(fit->front_roll_deg, 0.0f, 1.0f);
  EXPECT_NEAR(fit->front_yaw_deg, 0.0f, 1.0f);
  EXPECT_NEAR(fit->profile_pitch_deg, 0.0f, 1.0f);
}

// The sphere template's landmarks sit at other proportions than the person's, so the
// landmark-only global fit overestimates the front camera's scale and the silhouettes pull it
// back later. The profile, aligned to the front on the three points both photos show (nasion,
// nose tip, chin), must follow, so the two photos keep one vertical scale, as the true cameras
// do.
TEST(FitHead, ProfileKeepsTheFrontScaleWithThreeSharedPoints) {
  FitCase c;
  c.person = personShape(c.h);
  c.inputs = test::oracleInputs(c.h, c.person);
  Landmarks2D shared;
  for (const Landmark2D& l : c.inputs.profile.landmarks)
    if (l.id == "ibug.27" || l.id == "ibug.30" || l.id == "ibug.8") shared.push_back(l);
  ASSERT_EQ(shared.size(), 3u);
  const Landmarks2D all_profile = c.inputs.profile.landmarks;
  c.inputs.profile.landmarks = shared;
  auto fit = fitHead(c.h.tmpl, c.inputs);
  ASSERT_TRUE(fit.ok()) << fit.error().toString();
  const float ratio = fit->profile_camera.fy / fit->front_camera.fy;
  EXPECT_NEAR(ratio, 1.0f, 0.01f) << "front " << fit->front_camera.fy << " profile "
                                  << fit->profile_camera.fy;
  EXPECT_NEAR(fit->profile_pitch_deg, 0.0f, 1.0f);
  // The profile's vertical offset follows the front's too: the withheld profile points
  // reproject without a vertical bias.
  double bias = 0;
  int n = 0;
  const auto fitted = fit->mesh.positions();
  for (const Landmark2D& l : all_profile)
    for (const FeaturePoint& f : c.h.tmpl.features)
      if (f.id == l.id) {
        bias +=
            fit->profile_camera.project(fitted[size_t(f.point.vertices[0])]).y() - l.position.y();
        ++n;
      }
  ASSERT_GE(n, 8);
  EXPECT_LT(std::abs(bias / n), 0.5) << "mean vertical reprojection offset " << bias / n << " px";
}

TEST(FitHead, RemovesHeadPose) {
  FitCase c;
  c.person = personShape(c.h);
  // The person rolls by 8 and yaws by 6 degrees in the front photo, and pitches by 7 in the
  // profile.
  const Mat3f front_pose = (Eigen::AngleAxisf(8 * 3.14159265f / 180, Vec3f::UnitZ()) *
                            Eigen::AngleAxisf(6 * 3.14159265f / 180, Vec3f::UnitY()))
                               .toRotationMatrix();
  const Mat3f profile_pose =
      Eigen::AngleAxisf(7 * 3.14159265f / 180, Vec3f::UnitX()).toRotationMatrix();
  std::vector<Vec3f> pf, pp;
  for (const Vec3f& p : c.person) pf.push_back(front_pose * p), pp.push_back(profile_pose * p);
  const FitInputs a = test::oracleInputs(c.h, pf), b = test::oracleInputs(c.h, pp);
  c.inputs.front = a.front;
  c.inputs.profile = b.profile;
  auto fit = fitHead(c.h.tmpl, c.inputs);
  ASSERT_TRUE(fit.ok()) << fit.error().toString();
  EXPECT_NEAR(fit->front_roll_deg, 8.0f, 1.5f);
  EXPECT_NEAR(fit->front_yaw_deg, 6.0f, 1.5f);
  EXPECT_NEAR(std::abs(fit->profile_pitch_deg), 7.0f, 1.5f);
  const int nf = 2 * 64 * 39;
  const float e0 = test::alignedSurfaceError(c.h.tmpl.mesh.positions(), c.h.tmpl.mesh.triangles(),
                                             nf, c.person, c.h.head_vertices);
  const float e2 = test::alignedSurfaceError(fit->mesh.positions(), c.h.tmpl.mesh.triangles(), nf,
                                             c.person, c.h.head_vertices);
  std::printf("posed: unfitted %.2f mm, full %.2f mm\n", 1e3 * e0, 1e3 * e2);
  EXPECT_LT(e2, 0.5f * e0);
}

// A head whose width shrinks towards the chin and whose face slopes back towards the top: the
// taper of the global fit must explain it, the plain per-axis scale cannot.
TEST(FitHead, GlobalTaperFitsATaperedHead) {
  FitCase c;
  const auto rest = c.h.tmpl.mesh.positions();
  c.person.assign(rest.begin(), rest.end());
  for (Vec3f& p : c.person) {
    const float t = p.y() / 0.1f;  // -1 .. 1 over the sphere
    p = Vec3f(p.x() * std::exp(0.08f * t), p.y(), p.z() * std::exp(-0.05f * t) - 0.006f * t);
  }
  c.inputs = test::oracleInputs(c.h, c.person);
  FitOptions plain;
  plain.global_taper = false;
  plain.icp_rounds = 0;
  FitOptions taper = plain;
  taper.global_taper = true;
  auto a = fitHead(c.h.tmpl, c.inputs, plain);
  auto b = fitHead(c.h.tmpl, c.inputs, taper);
  ASSERT_TRUE(a.ok() && b.ok());
  const int nf = 2 * 64 * 39;
  const auto tris = c.h.tmpl.mesh.triangles();
  const float ea =
      test::alignedSurfaceError(a->global_mesh.positions(), tris, nf, c.person, c.h.head_vertices);
  const float eb =
      test::alignedSurfaceError(b->global_mesh.positions(), tris, nf, c.person, c.h.head_vertices);
  std::printf("tapered head, global fit: per-axis scale %.2f mm, with taper %.2f mm\n", 1e3 * ea,
              1e3 * eb);
  EXPECT_LT(eb, 0.6f * ea);
}

// A landmark seen only in the front photo (the profile misses it), 4 mm higher on the same sphere:
// with the tangent-plane term the surface stays on the sphere; without it the point is dragged off
// it.
TEST(FitHead, SingleViewLandmarksSlideAlongTheSurface) {
  FitCase c;
  const auto rest = c.h.tmpl.mesh.positions();
  c.person.assign(rest.begin(), rest.end());
  c.inputs = test::oracleInputs(c.h, c.person);
  std::erase_if(c.inputs.profile.landmarks, [](const Landmark2D& l) { return l.id == "ibug.24"; });
  // Move the front landmark of the brow (ibug.24) up by 4 mm in the image.
  for (Landmark2D& l : c.inputs.front.landmarks)
    if (l.id == "ibug.24") l.position.y() -= 4e-3f * c.inputs.front.camera.fx;
  FitOptions fixed_depth;
  fixed_depth.landmark_slide_weight = 0;
  FitOptions slide;
  auto a = fitHead(c.h.tmpl, c.inputs, fixed_depth);
  auto b = fitHead(c.h.tmpl, c.inputs, slide);
  ASSERT_TRUE(a.ok() && b.ok());
  // Distance of the moved vertex from the (true) sphere surface, after the global alignment.
  int v = -1;
  for (const FeaturePoint& f : c.h.tmpl.features)
    if (f.id == "ibug.24") v = f.point.vertices[0];
  ASSERT_GE(v, 0);
  auto off_sphere = [&](const Mesh& m) {
    const auto p = m.positions();
    Vec3f centre = Vec3f::Zero();
    for (int i = 0; i < c.h.head_vertices; ++i) centre += p[size_t(i)];
    centre /= float(c.h.head_vertices);
    double r = 0;
    for (int i = 0; i < c.h.head_vertices; ++i) r += (p[size_t(i)] - centre).norm();
    r /= c.h.head_vertices;
    return std::abs((p[size_t(v)] - centre).norm() - float(r));
  };
  const float da = off_sphere(a->mesh), db = off_sphere(b->mesh);
  std::printf("landmark vertex off the sphere: fixed depth %.2f mm, sliding %.2f mm\n", 1e3 * da,
              1e3 * db);
  EXPECT_LT(db, 0.5f * da);
}

// Near the front silhouette the tangent plane nearly contains the view ray: sliding there would
// turn a small image correction into a long depth spike (seen as a flap under the jaw).
TEST(FitHead, SlidingIsOffNearTheSilhouette) {
  FitCase c;
  const auto rest = c.h.tmpl.mesh.positions();
  c.person.assign(rest.begin(), rest.end());
  // A landmark on the side of the head, its surface turned ~80 degrees from the front camera
  // (like a jaw landmark on the face's outline), seen in the front photo only.
  const std::vector<Vec3f> normals = c.h.tmpl.mesh.vertexNormals();
  const std::string id = "test.side";
  int v = -1;
  float best = 1.0f;
  for (int i = 0; i < c.h.head_vertices; ++i) {
    const Vec3f& n = normals[size_t(i)];
    const float score = std::abs(std::abs(n.z()) - 0.17f) + std::abs(n.y());
    if (n.x() > 0 && n.z() > 0 && score < best) best = score, v = i;
  }
  ASSERT_GE(v, 0);
  FeaturePoint side;
  side.id = id;
  side.point.vertices = Vec3i(v, -1, -1);
  c.h.tmpl.features.push_back(side);
  c.inputs = test::oracleInputs(c.h, c.person);
  ASSERT_TRUE(std::any_of(c.inputs.front.landmarks.begin(), c.inputs.front.landmarks.end(),
                          [&](const Landmark2D& l) { return l.id == id; }));
  const float min_nz = std::abs(normals[size_t(v)].z());
  std::erase_if(c.inputs.profile.landmarks, [&](const Landmark2D& l) { return l.id == id; });
  for (Landmark2D& l : c.inputs.front.landmarks)
    if (l.id == id) l.position.x() -= 3e-3f * c.inputs.front.camera.fx;  // 3 mm sideways
  FitOptions fixed_depth;
  fixed_depth.landmark_slide_weight = 0;
  FitOptions unguarded;
  unguarded.landmark_slide_min_cos = 0;
  auto a = fitHead(c.h.tmpl, c.inputs, fixed_depth);
  auto b = fitHead(c.h.tmpl, c.inputs, unguarded);
  auto d = fitHead(c.h.tmpl, c.inputs);  // defaults
  ASSERT_TRUE(a.ok() && b.ok() && d.ok());
  const float za = a->mesh.positions()[size_t(v)].z();
  const float spike_unguarded = std::abs(b->mesh.positions()[size_t(v)].z() - za);
  const float spike_default = std::abs(d->mesh.positions()[size_t(v)].z() - za);
  std::printf("%s (|n.z| %.2f) depth change from sliding: unguarded %.2f mm, default %.2f mm\n",
              id.c_str(), min_nz, 1e3 * spike_unguarded, 1e3 * spike_default);
  EXPECT_LT(spike_default, 1e-3f);           // under a millimetre
  EXPECT_GT(spike_unguarded, 2.0f * 3e-3f);  // the spike the guard prevents: > 2 x the move
}

// A reviewer's correction that disagrees with the rest of the inputs (the profile and the
// silhouette still show the old nose): pinned, the refit follows it much more closely.
TEST(FitHead, PinnedLandmarksWinAgainstTheOtherInputs) {
  FitCase c;
  c.person = personShape(c.h);
  c.inputs = test::oracleInputs(c.h, c.person);
  Landmark2D* nose = nullptr;
  for (Landmark2D& l : c.inputs.front.landmarks)
    if (l.id == ibugId(30)) nose = &l;
  ASSERT_NE(nose, nullptr);
  const Vec2f corrected = nose->position + Vec2f(0, 0.04f * float(c.inputs.front.camera.height));
  nose->position = corrected;
  auto residual = [&](const FitResult& fit) {
    for (const ConstraintResidual& r : fit.landmark_residuals)
      if (r.id == ibugId(30) && r.view == 0) return r.pixels;
    return 1e9f;
  };
  auto loose = fitHead(c.h.tmpl, c.inputs);
  c.inputs.front.pinned = {ibugId(30)};
  auto pinned = fitHead(c.h.tmpl, c.inputs);
  ASSERT_TRUE(loose.ok() && pinned.ok());
  EXPECT_LT(residual(*pinned), 0.6f * residual(*loose))
      << residual(*pinned) << " px pinned, " << residual(*loose) << " px not";
  FitOptions bad;
  bad.pinned_landmark_weight = 0.5f;
  EXPECT_EQ(bad.check().code(), ErrorCode::kInvalidArgument);
}

// A global-only point shapes the pose and proportions but not the non-rigid stage: a wrong
// one keeps its residual (it is not pulled onto locally) and stays out of the RMS.
TEST(FitHead, GlobalOnlyLandmarksStayOutOfTheNonRigidStage) {
  FitCase c;
  c.person = personShape(c.h);
  c.inputs = test::oracleInputs(c.h, c.person);
  for (Landmark2D& l : c.inputs.front.landmarks)
    if (l.id == ibugId(54)) l.position.x() += 0.05f * float(c.inputs.front.camera.width);
  auto residual = [&](const FitResult& fit) {
    for (const ConstraintResidual& r : fit.landmark_residuals)
      if (r.id == ibugId(54) && r.view == 0) return r;
    return ConstraintResidual{};
  };
  auto full = fitHead(c.h.tmpl, c.inputs);
  c.inputs.front.global_only = {ibugId(54)};
  auto global_only = fitHead(c.h.tmpl, c.inputs);
  ASSERT_TRUE(full.ok() && global_only.ok());
  EXPECT_FALSE(residual(*full).global_only);
  EXPECT_TRUE(residual(*global_only).global_only);
  EXPECT_GT(residual(*global_only).pixels, 1.5f * residual(*full).pixels)
      << residual(*global_only).pixels << " px global only, " << residual(*full).pixels << " px";
  EXPECT_LT(global_only->landmark_rms_px[0], full->landmark_rms_px[0]);
}

TEST(FitHead, PinholeCamerasWork) {
  FitCase c;
  c.person = personShape(c.h);
  c.inputs = test::oracleInputs(c.h, c.person, 256, /*pinhole=*/true);
  auto fit = fitHead(c.h.tmpl, c.inputs);
  ASSERT_TRUE(fit.ok()) << fit.error().toString();
  EXPECT_EQ(fit->front_camera.projection, Projection::kPinhole);
  const int nf = 2 * 64 * 39;
  const float e0 = test::alignedSurfaceError(c.h.tmpl.mesh.positions(), c.h.tmpl.mesh.triangles(),
                                             nf, c.person, c.h.head_vertices);
  const float e2 = test::alignedSurfaceError(fit->mesh.positions(), c.h.tmpl.mesh.triangles(), nf,
                                             c.person, c.h.head_vertices);
  std::printf("pinhole: unfitted %.2f mm, full %.2f mm\n", 1e3 * e0, 1e3 * e2);
  EXPECT_LT(e2, 0.5f * e0);
  EXPECT_LT(fit->landmark_rms_px[0], 1.0f);
}

TEST(FitHead, RigidPartsKeepTheirShape) {
  FitCase c;
  c.person = personShape(c.h);
  c.inputs = test::oracleInputs(c.h, c.person);
  auto fit = fitHead(c.h.tmpl, c.inputs);
  ASSERT_TRUE(fit.ok());
  const auto rest = c.h.tmpl.mesh.positions();
  const auto out = fit->mesh.positions();
  // Every pairwise distance of the eyeball scales by one common factor.
  std::vector<double> ratios;
  for (int a = c.h.head_vertices; a < int(rest.size()); a += 3)
    for (int b = a + 1; b < int(rest.size()); b += 5)
      ratios.push_back((out[size_t(a)] - out[size_t(b)]).norm() /
                       (rest[size_t(a)] - rest[size_t(b)]).norm());
  const double lo = *std::min_element(ratios.begin(), ratios.end());
  const double hi = *std::max_element(ratios.begin(), ratios.end());
  EXPECT_LT(hi / lo - 1.0, 1e-3);
  // And it stays inside the head.
  EXPECT_LT(out[size_t(c.h.head_vertices)].z(), 0.1f);
}

TEST(FitHead, IsDeterministic) {
  FitCase c;
  c.person = personShape(c.h, 0.008f);
  c.inputs = test::oracleInputs(c.h, c.person);
  auto a = fitHead(c.h.tmpl, c.inputs);
  auto b = fitHead(c.h.tmpl, c.inputs);
  ASSERT_TRUE(a.ok() && b.ok());
  const auto pa = a->mesh.positions(), pb = b->mesh.positions();
  for (size_t v = 0; v < pa.size(); ++v)
    ASSERT_TRUE(pa[v].x() == pb[v].x() && pa[v].y() == pb[v].y() && pa[v].z() == pb[v].z()) << v;
}

TEST(FitHead, SymmetricInputsGiveSymmetricOutputAndAsymmetryIsKept) {
  FitCase c;
  c.person = personShape(c.h);
  c.inputs = test::oracleInputs(c.h, c.person);
  auto fit = fitHead(c.h.tmpl, c.inputs);
  ASSERT_TRUE(fit.ok());
  const auto out = fit->mesh.positions();
  double worst = 0, mean = 0;
  for (int v = 0; v < c.h.head_vertices; ++v) {
    const Vec3f m = out[size_t(c.h.tmpl.symmetry[size_t(v)])];
    const double d = (out[size_t(v)] - Vec3f(-m.x(), m.y(), m.z())).norm();
    worst = std::max(worst, d);
    mean += d / c.h.head_vertices;
  }
  std::printf("asymmetry of a symmetric fit: mean %.3f mm, max %.3f mm\n", 1e3 * mean, 1e3 * worst);
  // Pixel-grid rounding of the silhouette correspondences is not mirror-exact; the bound is a
  // small fraction of the 6 mm the fit moves the surface.
  EXPECT_LT(mean, 0.0003);
  EXPECT_LT(worst, 0.003);
  // An asymmetric cheek bump on the person's left shows in the fit (soft prior, not a mirror).
  FitCase d;
  d.person = personShape(d.h, 0.01f);
  d.inputs = test::oracleInputs(d.h, d.person);
  auto afit = fitHead(d.h.tmpl, d.inputs);
  ASSERT_TRUE(afit.ok());
  const auto ap = afit->mesh.positions();
  const int cheek = test::nearestVertex(
      std::vector<Vec3f>(d.h.tmpl.mesh.positions().begin(), d.h.tmpl.mesh.positions().end()),
      d.h.head_vertices, Vec3f(0.07f, -0.02f, 0.07f).normalized() * 0.1f);
  const int other = d.h.tmpl.symmetry[size_t(cheek)];
  EXPECT_GT(ap[size_t(cheek)].x() + ap[size_t(other)].x(), 0.003f);  // left side sticks out more
}

TEST(FitHead, RejectsBadInputs) {
  FitCase c;
  c.person = personShape(c.h);
  c.inputs = test::oracleInputs(c.h, c.person);
  FitInputs few = c.inputs;
  few.front.landmarks.resize(3);
  EXPECT_EQ(fitHead(c.h.tmpl, few).code(), ErrorCode::kInvalidArgument);
  FitInputs bad_mask = c.inputs;
  bad_mask.front.mask = Raster<uint8_t>(10, 10, 0);
  EXPECT_EQ(fitHead(c.h.tmpl, bad_mask).code(), ErrorCode::kInvalidArgument);
  FitOptions o;
  o.icp_rounds = -2;
  EXPECT_EQ(fitHead(c.h.tmpl, c.inputs, o).code(), ErrorCode::kInvalidArgument);
  // Front only (no profile) still fits.
  FitInputs front_only = c.inputs;
  front_only.profile = {};
  auto fit = fitHead(c.h.tmpl, front_only);
  ASSERT_TRUE(fit.ok()) << fit.error().toString();
  EXPECT_FALSE(fit->has_profile);
}

}  // namespace
}  // namespace ph
