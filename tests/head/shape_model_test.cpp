// The shape-model asset: its format round trip, the installed asset's consistency with the
// template, and (with ../shared) its reproduction of ICT-FaceKit's neutral and modes at the
// transferred points.
#include "head/shape_model.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "core/landmarks.h"
#include "core/mesh.h"
#include "head/template_head.h"

namespace ph {
namespace {

namespace fs = std::filesystem;

fs::path ictDir() {
  const char* env = std::getenv("PHOTOHEAD_SHARED_DIR");
  return fs::path(env ? env : PHOTOHEAD_SHARED_DIR) / "datasets/ict-facekit";
}

TEST(ShapeModel, WriteReadRoundTripWithinFloat16) {
  ShapeModel m;
  std::mt19937 rng(3);
  std::normal_distribution<float> n(0, 0.01f);
  for (int v = 0; v < 50; ++v) m.neutral.emplace_back(n(rng), n(rng), n(rng));
  m.num_identity = 3;
  m.expression_names = {"jawOpen", "mouthSmile_L"};
  m.basis.resize(150, 5);
  for (long i = 0; i < m.basis.size(); ++i) m.basis.data()[i] = n(rng) * float(1 + i % 5);
  const fs::path path = fs::temp_directory_path() / "photohead_shape_model_test.bin";
  ASSERT_TRUE(writeShapeModel(m, path).ok());
  auto r = readShapeModel(path);
  ASSERT_TRUE(r.ok()) << r.error().toString();
  EXPECT_EQ(r->num_identity, 3);
  EXPECT_EQ(r->expression_names, m.expression_names);
  EXPECT_EQ(r->expressionIndex("mouthSmile_L"), 1);
  ASSERT_EQ(r->numVertices(), 50);
  for (int v = 0; v < 50; ++v) EXPECT_EQ(r->neutral[size_t(v)], m.neutral[size_t(v)]);
  for (long c = 0; c < 5; ++c) {
    const float max = m.basis.col(c).cwiseAbs().maxCoeff();
    // float16 keeps 11 significant bits of values scaled to at most 1.
    EXPECT_LE((r->basis.col(c) - m.basis.col(c)).cwiseAbs().maxCoeff(), max * 0x1p-11f);
  }
  // evaluate: neutral + modes + expressions.
  const std::vector<float> w = {1, 0, -2}, e = {0, 0.5f};
  const auto p = r->evaluate(w, e);
  const Eigen::VectorXf off = r->basis.col(0) - 2 * r->basis.col(2) + 0.5f * r->basis.col(4);
  EXPECT_NEAR((p[7] - r->neutral[7] - off.segment<3>(21)).norm(), 0, 1e-6);
  // A truncated file is corrupt, not a crash.
  fs::resize_file(path, fs::file_size(path) - 10);
  auto bad = readShapeModel(path);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().code, ErrorCode::kAssetCorrupt);
  fs::remove(path);
}

TEST(ShapeModel, InstalledAssetFitsTheTemplate) {
  auto model = loadShapeModel();
  ASSERT_TRUE(model.ok()) << model.error().toString();
  auto tmpl = loadTemplateHead();
  ASSERT_TRUE(tmpl.ok()) << tmpl.error().toString();
  ASSERT_EQ(model->numVertices(), tmpl->mesh.numVertices());
  EXPECT_GE(model->num_identity, 10);
  EXPECT_GE(model->expressionIndex("jawOpen"), 0);
  EXPECT_GE(model->expressionIndex("mouthSmile_L"), 0);
  EXPECT_TRUE(model->basis.allFinite());
  // The model's neutral is a head in the template's place: its iBUG points within 15 mm of the
  // template's, its skin's bounding box within 15% per axis.
  Mesh neutral = tmpl->mesh;
  neutral.setPositions(model->neutral);
  for (const FeaturePoint& f : tmpl->ibug)
    EXPECT_LT((f.point.position(neutral) - f.point.position(tmpl->mesh)).norm(), 0.015f) << f.id;
  Eigen::AlignedBox3f a, b;
  for (int v : tmpl->mesh.partVertices("skin")) {
    a.extend(tmpl->mesh.positions()[size_t(v)]);
    b.extend(model->neutral[size_t(v)]);
  }
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(b.sizes()[k] / a.sizes()[k], 1.0f, 0.15f) << k;
  // Variance-ordered modes: the first moves the skin more than the last.
  const long K = model->num_identity;
  EXPECT_GT(model->basis.col(0).norm(), 3 * model->basis.col(K - 1).norm());
}

// ICT's shapes in metres, with the neutral's triangles.
struct IctData {
  std::vector<std::vector<Vec3f>> shapes;  // [0] neutral, then shapes.json's order
  std::vector<std::string> names;
  std::vector<Vec3i> triangles;
  std::vector<int> ibug;
};

IctData readIct() {
  IctData d;
  std::ifstream js(ictDir() / "shapes.json");
  const auto meta = nlohmann::json::parse(js);
  d.names = meta["shapes"].get<std::vector<std::string>>();
  const int nv = meta["vertices"].get<int>();
  std::ifstream in(ictDir() / "shapes.f32", std::ios::binary);
  std::vector<float> buf(size_t(nv) * 3);
  for (size_t s = 0; s < d.names.size(); ++s) {
    in.read(reinterpret_cast<char*>(buf.data()), std::streamsize(buf.size() * 4));
    std::vector<Vec3f> p(static_cast<size_t>(nv));
    for (int v = 0; v < nv; ++v)
      p[size_t(v)] =
          0.01f * Vec3f(buf[3 * size_t(v)], buf[3 * size_t(v) + 1], buf[3 * size_t(v) + 2]);
    d.shapes.push_back(std::move(p));
  }
  std::ifstream vi(ictDir() / "vertex_indices.json");
  d.ibug = nlohmann::json::parse(vi)["idx_to_landmark_verts"].get<std::vector<int>>();
  auto mesh = readMesh(ictDir() / "generic_neutral_mesh.obj");
  if (mesh) d.triangles.assign(mesh->triangles().begin(), mesh->triangles().end());
  return d;
}

// Skin vertices of the asset lie on ICT's neutral (brought into the template's frame by the
// tool's similarity), and their mode and expression offsets are ICT's at those points, within
// the float16 quantisation.
TEST(ShapeModel, ReproducesIctAtTheTransferredPoints) {
  if (!fs::exists(ictDir() / "shapes.f32"))
    GTEST_SKIP() << ictDir() << " not found (../shared absent): no comparison to ICT-FaceKit";
  auto model = loadShapeModel();
  auto tmpl = loadTemplateHead();
  ASSERT_TRUE(model.ok() && tmpl.ok());
  IctData ict = readIct();
  ASSERT_FALSE(ict.triangles.empty());
  // The tool's similarity: ICT's iBUG 17..67 onto the template's.
  Eigen::Matrix3Xf src(3, 51), dst(3, 51);
  for (int i = 17; i < 68; ++i) {
    src.col(i - 17) = ict.shapes[0][size_t(ict.ibug[size_t(i)])];
    dst.col(i - 17) = tmpl->findFeature(ibugId(i))->point.position(tmpl->mesh);
  }
  const Eigen::Matrix4f T = Eigen::umeyama(src, dst, true);
  const Mat3f sR = T.block<3, 3>(0, 0);
  for (auto& s : ict.shapes)
    for (Vec3f& p : s) p = sR * p + T.block<3, 1>(0, 3);
  const auto& n = ict.shapes[0];
  std::vector<Vec3i> skin;
  for (const Vec3i& t : ict.triangles)
    if (t.maxCoeff() <= 11247) skin.push_back(t);
  const std::vector<int> verts = tmpl->mesh.partVertices("skin");
  int on_surface = 0, checked = 0;
  double max_err_ratio = 0;
  for (size_t i = 0; i < verts.size(); i += 17) {
    const Vec3f x = model->neutral[size_t(verts[i])];
    float best = 1e30f;
    Vec3i tri;
    Vec3f at;
    for (const Vec3i& t : skin) {
      const Vec3f c = closestPointOnTriangle(x, n[size_t(t[0])], n[size_t(t[1])], n[size_t(t[2])]);
      if ((c - x).squaredNorm() < best) best = (c - x).squaredNorm(), tri = t, at = c;
    }
    ++checked;
    if (std::sqrt(best) > 1e-4f) continue;  // not a registration handle (boundary, lip gap)
    ++on_surface;
    // Barycentric weights of `at`.
    const Vec3f a = n[size_t(tri[0])], e0 = n[size_t(tri[1])] - a, e1 = n[size_t(tri[2])] - a;
    Eigen::Matrix<float, 3, 2> E;
    E << e0, e1;
    const Eigen::Vector2f uv = E.colPivHouseholderQr().solve(at - a);
    const Vec3f bary(1 - uv.x() - uv.y(), uv.x(), uv.y());
    for (long c = 0; c < model->basis.cols(); ++c) {
      const std::string name =
          c < model->num_identity
              ? "identity" + std::string(c < 10 ? "00" : "0") + std::to_string(c)
              : model->expression_names[size_t(c - model->num_identity)];
      const size_t s =
          size_t(std::find(ict.names.begin(), ict.names.end(), name) - ict.names.begin());
      ASSERT_LT(s, ict.names.size()) << name;
      Vec3f d = Vec3f::Zero();
      for (int k = 0; k < 3; ++k)
        d += bary[k] * (ict.shapes[s][size_t(tri[k])] - n[size_t(tri[k])]);
      const float err = (model->basis.block<3, 1>(3 * long(verts[i]), c) - d).cwiseAbs().maxCoeff();
      const float col_max = model->basis.col(c).cwiseAbs().maxCoeff();
      max_err_ratio = std::max(max_err_ratio, double(err / col_max));
    }
  }
  EXPECT_GT(on_surface, checked * 8 / 10) << "most skin vertices are on ICT's surface";
  // Quantisation: 2^-11 of the column's largest offset, plus float32 rounding of the search.
  EXPECT_LT(max_err_ratio, 1.5 * 0x1p-11);
}

}  // namespace
}  // namespace ph
