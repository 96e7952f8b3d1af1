#include "landmarks/internal/tfjs_weights.h"

#include <cstring>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

namespace ph::internal {
namespace {

Expected<std::vector<uint8_t>> readBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return makeError(ErrorCode::kIoError, "cannot read " + path.string());
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), {});
}

size_t bytesPerElement(const std::string& dtype) {
  if (dtype == "uint8") return 1;
  if (dtype == "uint16" || dtype == "float16") return 2;
  if (dtype == "float32" || dtype == "int32") return 4;
  return 0;
}

}  // namespace

Expected<TfjsWeights> loadTfjsWeights(const std::filesystem::path& manifest) {
  auto text = readBytes(manifest);
  if (!text) return text.error();
  nlohmann::json groups = nlohmann::json::parse(text->begin(), text->end(), nullptr, false);
  if (groups.is_discarded() || !groups.is_array())
    return makeError(ErrorCode::kParseError, manifest.string() + ": not a TF.js weights manifest");

  TfjsWeights weights;
  try {
    for (const auto& group : groups) {
      // A group's shards are one byte stream split into files.
      std::vector<uint8_t> stream;
      for (const auto& p : group.at("paths")) {
        auto shard = readBytes(manifest.parent_path() / p.get<std::string>());
        if (!shard) return shard.error();
        stream.insert(stream.end(), shard->begin(), shard->end());
      }
      size_t offset = 0;
      for (const auto& w : group.at("weights")) {
        TfjsTensor t;
        size_t count = 1;
        for (const auto& d : w.at("shape")) {
          t.shape.push_back(d.get<int>());
          count *= size_t(t.shape.back());
        }
        std::string dtype = w.at("dtype").get<std::string>();
        float scale = 1.0f, min = 0.0f;
        if (w.contains("quantization")) {
          const auto& q = w.at("quantization");
          dtype = q.at("dtype").get<std::string>();
          scale = q.at("scale").get<float>();
          min = q.at("min").get<float>();
        }
        const size_t elem = bytesPerElement(dtype);
        if (elem == 0 || dtype == "float16")
          return makeError(ErrorCode::kParseError,
                           manifest.string() + ": unsupported dtype " + dtype);
        if (offset + count * elem > stream.size())
          return makeError(ErrorCode::kParseError, manifest.string() + ": shards end inside " +
                                                       w.at("name").get<std::string>());
        t.values.resize(count);
        const uint8_t* src = stream.data() + offset;
        for (size_t i = 0; i < count; ++i) {
          if (dtype == "uint8") {
            t.values[i] = float(src[i]) * scale + min;
          } else if (dtype == "uint16") {
            uint16_t q;
            std::memcpy(&q, src + 2 * i, 2);  // little-endian, as TF.js writes it
            t.values[i] = float(q) * scale + min;
          } else if (dtype == "float32") {
            std::memcpy(&t.values[i], src + 4 * i, 4);
          } else {  // int32
            int32_t v;
            std::memcpy(&v, src + 4 * i, 4);
            t.values[i] = float(v);
          }
        }
        offset += count * elem;
        weights[w.at("name").get<std::string>()] = std::move(t);
      }
    }
  } catch (const nlohmann::json::exception& e) {
    return makeError(ErrorCode::kParseError, manifest.string() + ": " + e.what());
  }
  return weights;
}

}  // namespace ph::internal
