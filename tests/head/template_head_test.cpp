// The template head's annotations checked against its geometry.
#include "head/template_head.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/assets.h"
#include "head/template_format.h"

namespace ph {
namespace {

class TemplateHeadTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto t = loadTemplateHead();
    if (t)
      head_ = new TemplateHead(std::move(*t));
    else
      error_ = t.error().toString();
  }
  static void TearDownTestSuite() {
    delete head_;
    head_ = nullptr;
  }
  void SetUp() override {
    if (!head_) GTEST_SKIP() << "template head not installed: " << error_;
  }
  const TemplateHead& h() const { return *head_; }
  Vec3f P(int v) const { return h().mesh.positions()[size_t(v)]; }
  Vec3f fdp(const std::string& id) const {
    const FeaturePoint* f = h().findFeature(id);
    EXPECT_NE(f, nullptr) << id;
    return f ? f->point.position(h().mesh) : Vec3f::Zero();
  }
  static Vec3f mirror(const Vec3f& p) { return Vec3f(-p.x(), p.y(), p.z()); }
  bool inRegion(const std::string& name, int v) const {
    const auto& r = h().region(name);
    return std::find(r.begin(), r.end(), v) != r.end();
  }

  static TemplateHead* head_;
  static std::string error_;
};
TemplateHead* TemplateHeadTest::head_ = nullptr;
std::string TemplateHeadTest::error_;

TEST_F(TemplateHeadTest, PartsAndCounts) {
  for (const char* part : {"skin", "mouth_cavity", "eye_l", "eye_r"})
    EXPECT_GE(h().mesh.partIndex(part), 0) << part;
  // Regression guard for the derivation (head/derive_template.cpp): changing it requires
  // re-annotating, see head/annotations/README.md.
  EXPECT_EQ(h().mesh.numVertices(), 4931);
  EXPECT_EQ(h().mesh.numFaces(), 9736);
  // Every face is in a part and every vertex is used.
  std::vector<int> used(size_t(h().mesh.numVertices()), 0);
  for (const Vec3i& t : h().mesh.triangles())
    for (int k = 0; k < 3; ++k) used[size_t(t[k])] = 1;
  EXPECT_EQ(std::count(used.begin(), used.end(), 0), 0);
}

TEST_F(TemplateHeadTest, AnnotationsMatchTheInstalledGeometry) {
  // The committed annotations name the geometry they were made for.
  std::ifstream in(std::string(PHOTOHEAD_SOURCE_DIR) + "/head/annotations/fdp.json");
  ASSERT_TRUE(in);
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["geometry_hash"].get<std::string>(),
            head_internal::hashToHex(head_internal::geometryHash(h().mesh)));
}

TEST_F(TemplateHeadTest, DerivationIsDeterministic) {
  auto zae = findAsset("source/human.zae");
  if (!zae) GTEST_SKIP() << zae.error().toString();
  const auto dir = std::filesystem::temp_directory_path() /
                   ("photohead_head_test_" + std::to_string(::getpid()));
  const std::string cmd = std::string(PHOTOHEAD_DERIVE_TOOL) + " --source " + zae->string() +
                          " --out " + dir.string() + " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  auto mesh = head_internal::readTemplateObj(dir / "head.obj");
  ASSERT_TRUE(mesh) << mesh.error().toString();
  EXPECT_EQ(head_internal::geometryHash(*mesh), head_internal::geometryHash(h().mesh));
  std::filesystem::remove_all(dir);
}

TEST_F(TemplateHeadTest, MetresYUpFaceForward) {
  const float height = fdp("fdp.11.4").y() - fdp("fdp.2.1").y();
  EXPECT_GT(height, 0.2f);
  EXPECT_LT(height, 0.3f);
  // Face along +Z: the nose tip is in front of the back of the skull and of the ears.
  EXPECT_GT(fdp("fdp.9.3").z(), fdp("fdp.11.6").z() + 0.15f);
  EXPECT_GT(fdp("fdp.9.3").z(), fdp("fdp.10.1").z());
  // Person's left = +X.
  EXPECT_GT(fdp("fdp.3.5").x(), 0.02f);
  EXPECT_LT(fdp("fdp.3.6").x(), -0.02f);
  EXPECT_GT(fdp("fdp.3.5").y(), fdp("fdp.9.3").y());
}

TEST_F(TemplateHeadTest, UvsPresentAndInUnitSquare) {
  ASSERT_TRUE(h().mesh.hasUvs());
  for (const Vec2f& uv : h().mesh.cornerUvs()) {
    ASSERT_GE(uv.x(), 0.f);
    ASSERT_LE(uv.x(), 1.f);
    ASSERT_GE(uv.y(), 0.f);
    ASSERT_LE(uv.y(), 1.f);
  }
  EXPECT_FALSE(h().skin_texture.empty());
  EXPECT_FALSE(h().eye_texture.empty());
}

TEST_F(TemplateHeadTest, SymmetryMapMirrorsWithinOneMillimetre) {
  ASSERT_EQ(int(h().symmetry.size()), h().mesh.numVertices());
  float worst = 0;
  for (int v = 0; v < h().mesh.numVertices(); ++v) {
    const int m = h().symmetry[size_t(v)];
    ASSERT_GE(m, 0);
    worst = std::max(worst, (mirror(P(m)) - P(v)).norm());
    EXPECT_EQ(h().symmetry[size_t(m)], v) << "not an involution at " << v;
  }
  EXPECT_LT(worst, 0.001f);
}

TEST_F(TemplateHeadTest, FdpPairsMirror) {
  const std::vector<std::pair<std::string, std::string>> pairs = {
      {"2.4", "2.5"},   {"2.6", "2.7"},   {"2.8", "2.9"},   {"2.11", "2.12"}, {"2.13", "2.14"},
      {"3.1", "3.2"},   {"3.3", "3.4"},   {"3.5", "3.6"},   {"3.7", "3.12"},  {"3.11", "3.8"},
      {"3.9", "3.10"},  {"3.13", "3.14"}, {"4.1", "4.2"},   {"4.3", "4.4"},   {"4.5", "4.6"},
      {"5.1", "5.2"},   {"5.3", "5.4"},   {"8.3", "8.4"},   {"8.5", "8.6"},   {"8.7", "8.8"},
      {"8.10", "8.9"},  {"9.1", "9.2"},   {"9.5", "9.4"},   {"9.7", "9.6"},   {"9.13", "9.14"},
      {"10.1", "10.2"}, {"10.3", "10.4"}, {"10.5", "10.6"}, {"10.7", "10.8"}, {"10.9", "10.10"},
      {"11.3", "11.2"}};
  for (const auto& [l, r] : pairs) {
    const Vec3f pl = fdp("fdp." + l), pr = fdp("fdp." + r);
    EXPECT_LT((mirror(pl) - pr).norm(), 0.001f) << l << " / " << r;
    EXPECT_GT(pl.x(), 0.f) << l << " should be on the person's left (+X)";
  }
  for (const char* mid : {"2.1", "2.2", "2.3", "2.10", "8.1", "8.2", "9.3", "9.12", "9.15", "11.1",
                          "11.4", "11.6", "7.1"})
    EXPECT_LT(std::abs(fdp(std::string("fdp.") + mid).x()), 0.001f) << mid;
}

TEST_F(TemplateHeadTest, FdpGroupsAndIds) {
  std::set<std::string> ids;
  for (const FeaturePoint& f : h().fdp) {
    int g = 0, i = 0;
    ASSERT_EQ(std::sscanf(f.id.c_str(), "fdp.%d.%d", &g, &i), 2) << f.id;
    EXPECT_GE(g, 2);
    EXPECT_LE(g, 11);
    EXPECT_TRUE(ids.insert(f.id).second) << "duplicate " << f.id;
    EXPECT_NEAR(f.point.weights.sum(), 1.f, 1e-5f) << f.id;
  }
  EXPECT_GE(ids.size(), 70u);
}

TEST_F(TemplateHeadTest, ChinIsTheLowestPointOfTheFaceMidline) {
  const Vec3f chin = fdp("fdp.2.1");
  for (int v : h().profile_outline) {
    ASSERT_LT(std::abs(P(v).x()), 1e-5f) << "profile vertex off the midline";
    if (P(v).z() >= chin.z()) EXPECT_GE(P(v).y(), chin.y() - 1e-6f) << "vertex " << v;
  }
  EXPECT_LT(chin.y(), fdp("fdp.2.10").y());
  // The menton is the chin's bottom, not a point of the neck.
  EXPECT_GT(chin.y(), fdp("fdp.2.10").y() - 0.03f);
  EXPECT_GT(chin.z(), fdp("fdp.9.3").z() - 0.05f);
  EXPECT_LT(fdp("fdp.2.10").y(), fdp("fdp.8.2").y());
  EXPECT_LT(fdp("fdp.8.2").y(), fdp("fdp.2.3").y() + 1e-6f);
  EXPECT_LT(fdp("fdp.2.2").y(), fdp("fdp.8.1").y());
  EXPECT_LT(fdp("fdp.8.1").y(), fdp("fdp.9.15").y());
  EXPECT_LT(fdp("fdp.9.15").y(), fdp("fdp.9.3").y());
}

TEST_F(TemplateHeadTest, NoseTipIsTheMostForwardPoint) {
  const float tip = fdp("fdp.9.3").z();
  for (const Vec3f& p : h().mesh.positions()) EXPECT_LE(p.z(), tip + 1e-6f);
}

TEST_F(TemplateHeadTest, EyeCornersLieOnTheEyelids) {
  for (const char* id : {"fdp.3.7", "fdp.3.11"}) {
    const int v = h().findFeature(id)->point.vertices[0];
    EXPECT_TRUE(inRegion("eyelid_upper_l", v) || inRegion("eyelid_lower_l", v)) << id;
  }
  for (const char* id : {"fdp.3.8", "fdp.3.12"}) {
    const int v = h().findFeature(id)->point.vertices[0];
    EXPECT_TRUE(inRegion("eyelid_upper_r", v) || inRegion("eyelid_lower_r", v)) << id;
  }
  EXPECT_TRUE(inRegion("eyelid_upper_l", h().findFeature("fdp.3.1")->point.vertices[0]));
  EXPECT_TRUE(inRegion("eyelid_lower_l", h().findFeature("fdp.3.3")->point.vertices[0]));
  // Outer (3.7) corner is lateral to the inner (3.11) one; upper lid above lower.
  EXPECT_GT(fdp("fdp.3.7").x(), fdp("fdp.3.11").x());
  EXPECT_GT(fdp("fdp.3.1").y(), fdp("fdp.3.3").y());
  EXPECT_GT(fdp("fdp.3.13").y(), fdp("fdp.3.1").y());
  EXPECT_LT(fdp("fdp.3.9").y(), fdp("fdp.3.3").y());
}

TEST_F(TemplateHeadTest, PupilsLieOnTheEyesInFrontOfTheEyeballCentres) {
  const struct {
    const char* id;
    const char* part;
    Vec3f centre;
  } eyes[] = {{"fdp.3.5", "eye_l", h().eyeball_center_l},
              {"fdp.3.6", "eye_r", h().eyeball_center_r}};
  const int eye_l = h().mesh.partIndex("eye_l");
  ASSERT_GE(eye_l, 0);
  for (const auto& e : eyes) {
    const FeaturePoint* f = h().findFeature(e.id);
    ASSERT_NE(f, nullptr);
    const auto part_vertices = h().mesh.partVertices(e.part);
    for (int k = 0; k < 3; ++k)
      if (f->point.vertices[k] >= 0)
        EXPECT_TRUE(
            std::binary_search(part_vertices.begin(), part_vertices.end(), f->point.vertices[k]))
            << e.id;
    const Vec3f p = f->point.position(h().mesh);
    EXPECT_NEAR((p - e.centre).norm(), h().eyeball_radius, 0.002f) << e.id;
    EXPECT_GT(p.z() - e.centre.z(), 0.9f * h().eyeball_radius) << e.id;
    EXPECT_LT((p - e.centre).head<2>().norm(), 0.002f) << e.id;
  }
  EXPECT_GT(h().eyeball_radius, 0.01f);
  EXPECT_LT(h().eyeball_radius, 0.016f);
}

TEST_F(TemplateHeadTest, RegionsExistAndAreDisjointWhereTheyMustBe) {
  for (const char* name : {"lips_upper", "lips_lower", "eyelid_upper_l", "eyelid_upper_r",
                           "eyelid_lower_l", "eyelid_lower_r", "eye_l", "eye_r", "brow_l", "brow_r",
                           "nose", "ear_l", "ear_r", "jaw", "scalp", "neck", "mouth_cavity"}) {
    ASSERT_TRUE(h().regions.count(name)) << name;
    EXPECT_FALSE(h().region(name).empty()) << name;
  }
  auto disjoint = [&](const char* a, const char* b) {
    std::set<int> s(h().region(a).begin(), h().region(a).end());
    for (int v : h().region(b)) EXPECT_FALSE(s.count(v)) << a << " and " << b << " share " << v;
  };
  disjoint("lips_upper", "lips_lower");
  disjoint("ear_l", "ear_r");
  disjoint("eye_l", "eye_r");
  disjoint("brow_l", "eyelid_upper_l");
  disjoint("nose", "lips_upper");
  disjoint("scalp", "nose");
  // Left regions are the mirrors of right regions.
  for (const auto& [l, r] :
       std::vector<std::pair<const char*, const char*>>{{"ear_l", "ear_r"},
                                                        {"brow_l", "brow_r"},
                                                        {"eyelid_upper_l", "eyelid_upper_r"},
                                                        {"eye_l", "eye_r"}}) {
    std::set<int> rs(h().region(r).begin(), h().region(r).end());
    for (int v : h().region(l)) EXPECT_TRUE(rs.count(h().symmetry[size_t(v)])) << l << " " << v;
  }
  // The mouth cavity region is the mouth_cavity part.
  EXPECT_EQ(h().region("mouth_cavity"), h().mesh.partVertices("mouth_cavity"));
}

TEST_F(TemplateHeadTest, Ibug68) {
  ASSERT_EQ(h().ibug.size(), 68u);
  for (int k = 0; k < 68; ++k) EXPECT_EQ(h().ibug[size_t(k)].id, ibugId(k));
  auto ib = [&](int k) { return h().ibug[size_t(k)].point.position(h().mesh); };
  // Mirror pairs of the 68-point scheme.
  const std::vector<std::pair<int, int>> pairs = {
      {0, 16},  {4, 12},  {7, 9},   {17, 26}, {21, 22}, {31, 35}, {36, 45}, {39, 42},
      {37, 44}, {41, 46}, {48, 54}, {50, 52}, {59, 55}, {60, 64}, {61, 63}, {67, 65}};
  for (auto [r, l] : pairs) {
    EXPECT_LT((mirror(ib(r)) - ib(l)).norm(), 0.001f) << r << "/" << l;
    EXPECT_LT(ib(r).x(), ib(l).x()) << "ibug " << r << " is on the person's right (-X)";
  }
  // The jaw runs from the right over the chin (8 = menton) to the left.
  EXPECT_LT((ib(8) - fdp("fdp.2.1")).norm(), 1e-6f);
  // (2 mm tolerance: this chin is flat-bottomed, its frontal contour dips slightly below the
  // menton beside the midline.)
  for (int k = 0; k < 8; ++k) EXPECT_GT(ib(k).y(), ib(k + 1).y() - 0.003f) << k;
  EXPECT_LT((ib(30) - fdp("fdp.9.3")).norm(), 1e-6f);
  // Jaw points lie on the frontal outline.
  std::set<int> outline(h().front_outline.begin(), h().front_outline.end());
  for (int k = 0; k <= 16; ++k)
    EXPECT_TRUE(outline.count(h().ibug[size_t(k)].point.vertices[0])) << k;
}

TEST_F(TemplateHeadTest, OutlinesAreOnTheSilhouettes) {
  ASSERT_GT(h().front_outline.size(), 40u);
  ASSERT_GT(h().profile_outline.size(), 60u);
  // Frontal outline: nothing of the skin (ears aside) lies further out at the same height.
  std::set<int> ears(h().region("ear_l").begin(), h().region("ear_l").end());
  ears.insert(h().region("ear_r").begin(), h().region("ear_r").end());
  const auto skin = h().mesh.partVertices("skin");
  for (int v : h().front_outline) {
    const Vec3f p = P(v);
    // Above the mouth the outline is the outer silhouette; below it, the jaw's occluding
    // contour lies in front of the (wider) neck.
    if (std::abs(p.x()) < 0.02f || p.y() < fdp("fdp.8.3").y()) continue;
    float beyond = 0;
    for (int w : skin) {
      const Vec3f q = P(w);
      if (ears.count(w) || std::abs(q.y() - p.y()) > 0.002f || q.x() * p.x() <= 0 ||
          q.z() < p.z() - 0.03f)
        continue;
      beyond = std::max(beyond, std::abs(q.x()) - std::abs(p.x()));
    }
    EXPECT_LT(beyond, 0.006f) << "outline vertex " << v << " is inside the silhouette";
  }
}

TEST_F(TemplateHeadTest, FdpPositionsFollowADeformedCopy) {
  Mesh moved = h().mesh;
  for (Vec3f& p : moved.positions()) p += Vec3f(0.01f, -0.02f, 0.03f);
  const Landmarks3D a = h().fdpPositions(h().mesh), b = h().fdpPositions(moved);
  ASSERT_EQ(a.size(), h().fdp.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].id, h().fdp[i].id);
    EXPECT_LT((b[i].position - a[i].position - Vec3f(0.01f, -0.02f, 0.03f)).norm(), 1e-5f);
  }
  EXPECT_EQ(h().findFeature("nope"), nullptr);
  EXPECT_NE(h().findFeature("ibug.30"), nullptr);
}

}  // namespace
}  // namespace ph
