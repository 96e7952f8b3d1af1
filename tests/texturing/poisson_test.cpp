#include "texturing/poisson.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace ph {
namespace {

GridGraph fullGrid(int w, int h) {
  GridGraph g;
  g.width = w;
  g.height = h;
  g.label.assign(size_t(w) * h, 0);
  return g;
}

std::vector<uint8_t> borderMask(int w, int h) {
  std::vector<uint8_t> fixed(size_t(w) * h, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (x == 0 || y == 0 || x == w - 1 || y == h - 1) fixed[y * w + x] = 1;
  return fixed;
}

// A linear function is discretely harmonic: fixing it on the border must reproduce it inside.
TEST(Poisson, LaplaceReproducesLinearFunction) {
  for (auto solver : {PoissonOptions::Solver::kLdlt, PoissonOptions::Solver::kConjugateGradient}) {
    const int w = 23, h = 17;
    GridGraph g = fullGrid(w, h);
    const auto fixed = borderMask(w, h);
    std::vector<float> v(size_t(w) * h * 2, 0.0f);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        if (fixed[y * w + x]) {
          v[2 * (y * w + x)] = 2.0f * x + 3.0f * y;
          v[2 * (y * w + x) + 1] = -x + 0.5f * y + 7.0f;
        }
    PoissonOptions opt;
    opt.solver = solver;
    opt.tolerance = 1e-10;
    auto stats = solvePoisson(g, fixed, 2, v, {}, opt);
    ASSERT_TRUE(stats.ok());
    EXPECT_EQ(stats->unknowns, (w - 2) * (h - 2));
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        EXPECT_NEAR(v[2 * (y * w + x)], 2.0f * x + 3.0f * y, 1e-3);
        EXPECT_NEAR(v[2 * (y * w + x) + 1], -x + 0.5f * y + 7.0f, 1e-3);
      }
  }
}

// Seamless cloning of a source that differs from the target by a constant gives the target.
TEST(Poisson, GuidanceFieldRemovesConstantOffset) {
  const int w = 30, h = 20;
  GridGraph g = fullGrid(w, h);
  const auto fixed = borderMask(w, h);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<float> target(size_t(w) * h), source(target.size()), v(target.size()),
      div(target.size(), 0.0f);
  for (size_t i = 0; i < target.size(); ++i) {
    target[i] = u(rng);
    source[i] = target[i] + 5.0f;
    v[i] = fixed[i] ? target[i] : 0.0f;
  }
  for (int c = 0; c < w * h; ++c)
    g.forEachNeighbor(c, [&](int nb) { div[c] += source[c] - source[nb]; });
  ASSERT_TRUE(solvePoisson(g, fixed, 1, v, div).ok());
  for (size_t i = 0; i < target.size(); ++i) EXPECT_NEAR(v[i], target[i], 1e-4);
}

// Different labels (UV charts) are not connected unless a link joins them.
TEST(Poisson, LabelsSeparateChartsAndLinksJoinThem) {
  const int w = 20, h = 5;
  GridGraph g = fullGrid(w, h);
  std::vector<uint8_t> fixed(size_t(w) * h, 0);
  std::vector<float> v(size_t(w) * h, 0.0f);
  for (int y = 0; y < h; ++y) {
    for (int x = 10; x < w; ++x) g.label[y * w + x] = 1;
    fixed[y * w] = 1;  // left chart's left column: 0
    fixed[y * w + w - 1] = 1;
    v[y * w + w - 1] = 10.0f;  // right chart's right column: 10
  }
  std::vector<float> separate = v;
  ASSERT_TRUE(solvePoisson(g, fixed, 1, separate).ok());
  for (int y = 0; y < h; ++y) {
    EXPECT_NEAR(separate[y * w + 9], 0.0f, 1e-5);  // Neumann: constant per chart
    EXPECT_NEAR(separate[y * w + 10], 10.0f, 1e-5);
  }
  for (int y = 0; y < h; ++y) g.links.push_back({y * w + 9, y * w + 10});
  g.buildLinkIndex();
  std::vector<float> linked = v;
  ASSERT_TRUE(solvePoisson(g, fixed, 1, linked).ok());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) EXPECT_NEAR(linked[y * w + x], 10.0f * x / (w - 1), 1e-4);
}

TEST(Poisson, UnanchoredComponentsAreLeftAlone) {
  const int w = 8, h = 4;
  GridGraph g = fullGrid(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 4; x < w; ++x) g.label[y * w + x] = 1;
  std::vector<uint8_t> fixed(size_t(w) * h, 0);
  fixed[0] = 1;
  std::vector<float> v(size_t(w) * h, 3.0f);
  v[0] = 1.0f;
  auto stats = solvePoisson(g, fixed, 1, v);
  ASSERT_TRUE(stats.ok());
  EXPECT_EQ(stats->unknowns, 15);
  EXPECT_EQ(stats->unanchored, 16);
  EXPECT_NEAR(v[1], 1.0f, 1e-5);
  EXPECT_EQ(v[w - 1], 3.0f);
}

TEST(Poisson, RejectsBadInput) {
  GridGraph g = fullGrid(4, 4);
  std::vector<uint8_t> fixed(16, 0);
  std::vector<float> v(15, 0.0f);
  EXPECT_EQ(solvePoisson(g, fixed, 1, v).code(), ErrorCode::kInvalidArgument);
  PoissonOptions bad;
  bad.tolerance = 0.0;
  EXPECT_EQ(bad.check().code(), ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace ph
