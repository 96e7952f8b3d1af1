#include "head/shape_model.h"

#include <algorithm>
#include <cstring>
#include <fstream>

#include "core/assets.h"

namespace ph {
namespace {

constexpr char kMagic[4] = {'P', 'H', 'S', 'M'};
constexpr uint32_t kVersion = 1;
constexpr size_t kNameBytes = 32;
// More would not be a head model but a corrupt header (the derived asset has ~5k vertices).
constexpr uint32_t kMaxVertices = 1u << 20;
constexpr uint32_t kMaxColumns = 1024;

Error corrupt(const std::filesystem::path& path, const std::string& what) {
  return makeError(ErrorCode::kAssetCorrupt, "shape model " + path.string() + ": " + what);
}

template <class T>
bool readPod(std::istream& in, T* out, size_t count = 1) {
  in.read(reinterpret_cast<char*>(out), std::streamsize(sizeof(T) * count));
  return bool(in);
}

template <class T>
void writePod(std::ostream& out, const T* data, size_t count = 1) {
  out.write(reinterpret_cast<const char*>(data), std::streamsize(sizeof(T) * count));
}

}  // namespace

int ShapeModel::expressionIndex(const std::string& name) const {
  const auto it = std::find(expression_names.begin(), expression_names.end(), name);
  return it == expression_names.end() ? -1 : int(it - expression_names.begin());
}

std::vector<Vec3f> ShapeModel::evaluate(std::span<const float> identity,
                                        std::span<const float> expression) const {
  Eigen::VectorXf w = Eigen::VectorXf::Zero(basis.cols());
  for (size_t k = 0; k < identity.size() && long(k) < num_identity; ++k) w[long(k)] = identity[k];
  for (size_t e = 0; e < expression.size() && long(e) < numExpressions(); ++e)
    w[num_identity + long(e)] = expression[e];
  const Eigen::VectorXf offsets = basis * w;
  std::vector<Vec3f> out = neutral;
  for (size_t v = 0; v < out.size(); ++v) out[v] += offsets.segment<3>(3 * long(v));
  return out;
}

Expected<ShapeModel> readShapeModel(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return makeError(ErrorCode::kIoError, "cannot open " + path.string());
  char magic[4];
  uint32_t header[4];
  if (!readPod(in, magic, 4) || std::memcmp(magic, kMagic, 4) != 0)
    return corrupt(path, "not a shape model (bad magic)");
  if (!readPod(in, header, 4)) return corrupt(path, "truncated header");
  const auto [version, nv, k, e] = header;
  if (version != kVersion) return corrupt(path, "unsupported version " + std::to_string(version));
  if (nv == 0 || nv > kMaxVertices || k + e > kMaxColumns) return corrupt(path, "bad sizes");
  ShapeModel model;
  model.num_identity = int(k);
  for (uint32_t i = 0; i < e; ++i) {
    char name[kNameBytes];
    if (!readPod(in, name, kNameBytes) || name[kNameBytes - 1] != 0)
      return corrupt(path, "bad expression name");
    model.expression_names.emplace_back(name);
  }
  model.neutral.resize(nv);
  std::vector<float> flat(size_t(nv) * 3);
  if (!readPod(in, flat.data(), flat.size())) return corrupt(path, "truncated neutral");
  for (size_t v = 0; v < nv; ++v)
    model.neutral[v] = Vec3f(flat[3 * v], flat[3 * v + 1], flat[3 * v + 2]);
  model.basis.resize(long(nv) * 3, long(k + e));
  std::vector<Eigen::half> column(size_t(nv) * 3);
  for (uint32_t c = 0; c < k + e; ++c) {
    float scale = 0;
    if (!readPod(in, &scale) || !readPod(in, column.data(), column.size()))
      return corrupt(path, "truncated column " + std::to_string(c));
    for (size_t i = 0; i < column.size(); ++i)
      model.basis(long(i), long(c)) = float(column[i]) * scale;
  }
  if (in.peek() != std::char_traits<char>::eof()) return corrupt(path, "trailing bytes");
  return model;
}

Status writeShapeModel(const ShapeModel& model, const std::filesystem::path& path) {
  const size_t nv = model.neutral.size();
  if (nv == 0 || model.basis.rows() != long(nv) * 3 || model.num_identity < 0 ||
      model.basis.cols() != model.num_identity + model.numExpressions())
    return makeError(ErrorCode::kInvalidArgument, "shape model sizes are inconsistent");
  for (const std::string& n : model.expression_names)
    if (n.size() >= kNameBytes)
      return makeError(ErrorCode::kInvalidArgument, "expression name too long: " + n);
  std::ofstream out(path, std::ios::binary);
  if (!out) return makeError(ErrorCode::kIoError, "cannot write " + path.string());
  writePod(out, kMagic, 4);
  const uint32_t header[4] = {kVersion, uint32_t(nv), uint32_t(model.num_identity),
                              uint32_t(model.numExpressions())};
  writePod(out, header, 4);
  for (const std::string& n : model.expression_names) {
    char name[kNameBytes] = {};
    std::memcpy(name, n.data(), n.size());
    writePod(out, name, kNameBytes);
  }
  for (const Vec3f& p : model.neutral) writePod(out, p.data(), 3);
  std::vector<Eigen::half> column(nv * 3);
  for (long c = 0; c < model.basis.cols(); ++c) {
    // Scaled to a maximum of 1, where float16 keeps 11 significant bits.
    const float scale = std::max(model.basis.col(c).cwiseAbs().maxCoeff(), 1e-30f);
    for (size_t i = 0; i < column.size(); ++i)
      column[i] = Eigen::half(model.basis(long(i), c) / scale);
    writePod(out, &scale);
    writePod(out, column.data(), column.size());
  }
  if (!out) return makeError(ErrorCode::kIoError, "cannot write " + path.string());
  return Status::success();
}

Expected<ShapeModel> loadShapeModel() {
  auto path = findAsset("shape_model/shape_model.bin");
  if (!path) return path.error();
  return readShapeModel(*path);
}

}  // namespace ph
