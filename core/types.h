#pragma once
// Small math vocabulary shared by every module. Eigen is part of the vocabulary.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace ph {

using Vec2f = Eigen::Vector2f;
using Vec3f = Eigen::Vector3f;
using Vec4f = Eigen::Vector4f;
using Vec2i = Eigen::Vector2i;
using Vec3i = Eigen::Vector3i;
using Mat3f = Eigen::Matrix3f;
using Mat4f = Eigen::Matrix4f;

// A dense 2D grid of T, row-major, top row first (depth maps, masks, triangle ids).
template <typename T>
struct Raster {
  int width = 0;
  int height = 0;
  std::vector<T> data;  // width * height

  Raster() = default;
  Raster(int w, int h, T fill = T{}) : width(w), height(h), data(size_t(w) * size_t(h), fill) {}
  T& at(int x, int y) { return data[size_t(y) * size_t(width) + size_t(x)]; }
  const T& at(int x, int y) const { return data[size_t(y) * size_t(width) + size_t(x)]; }
  bool contains(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }
  bool empty() const { return data.empty(); }
};

}  // namespace ph
