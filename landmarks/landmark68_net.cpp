#include "landmarks/landmark68_net.h"

#include <algorithm>
#include <string>
#include <vector>

#include "core/assets.h"
#include "landmarks/internal/tfjs_weights.h"

namespace ph {
namespace {

// A feature map, height x width x channels, channels fastest (TF's NHWC without N).
struct Tensor {
  int h = 0, w = 0, c = 0;
  std::vector<float> v;
  Tensor() = default;
  Tensor(int h_, int w_, int c_) : h(h_), w(w_), c(c_), v(size_t(h_) * w_ * c_, 0.0f) {}
  float* at(int y, int x) { return &v[(size_t(y) * w + x) * c]; }
  const float* at(int y, int x) const { return &v[(size_t(y) * w + x) * c]; }
};

// TF "SAME" padding puts the odd pixel at the bottom/right: for a 3x3 kernel, stride 2 on an
// even size the padding is (0, 1), for stride 1 it is (1, 1).
int samePadBefore(int in, int stride, int k) {
  const int out = (in + stride - 1) / stride;
  const int total = std::max(0, (out - 1) * stride + k - in);
  return total / 2;
}

struct Conv3x3 {  // full 3x3 convolution; filters [3][3][cin][cout]
  int cin = 0, cout = 0;
  std::vector<float> filters, bias;
};
struct SeparableConv {  // depthwise 3x3 [3][3][c] then pointwise [cin][cout], bias [cout]
  int cin = 0, cout = 0;
  std::vector<float> depthwise, pointwise, bias;
};
struct DenseBlock {
  Conv3x3 first;        // only for dense0
  SeparableConv conv0;  // for dense1..3
  SeparableConv conv1, conv2, conv3;
  bool has_full_first = false;
};

Tensor conv3x3Stride2(const Tensor& in, const Conv3x3& p) {
  const int stride = 2;
  Tensor out((in.h + 1) / 2, (in.w + 1) / 2, p.cout);
  const int py = samePadBefore(in.h, stride, 3), px = samePadBefore(in.w, stride, 3);
  for (int y = 0; y < out.h; ++y)
    for (int x = 0; x < out.w; ++x) {
      float* o = out.at(y, x);
      std::copy(p.bias.begin(), p.bias.end(), o);
      for (int ky = 0; ky < 3; ++ky) {
        const int iy = y * stride + ky - py;
        if (iy < 0 || iy >= in.h) continue;
        for (int kx = 0; kx < 3; ++kx) {
          const int ix = x * stride + kx - px;
          if (ix < 0 || ix >= in.w) continue;
          const float* src = in.at(iy, ix);
          const float* f = &p.filters[size_t(ky * 3 + kx) * p.cin * p.cout];
          for (int ci = 0; ci < p.cin; ++ci) {
            const float s = src[ci];
            const float* fc = f + size_t(ci) * p.cout;
            for (int co = 0; co < p.cout; ++co) o[co] += s * fc[co];
          }
        }
      }
    }
  return out;
}

Tensor separable(const Tensor& in, const SeparableConv& p, int stride) {
  const int oh = (in.h + stride - 1) / stride, ow = (in.w + stride - 1) / stride;
  const int py = samePadBefore(in.h, stride, 3), px = samePadBefore(in.w, stride, 3);
  const int c = p.cin;
  Tensor out(oh, ow, p.cout);
  std::vector<float> dw(c);  // depthwise result of one output pixel
  for (int y = 0; y < oh; ++y)
    for (int x = 0; x < ow; ++x) {
      std::fill(dw.begin(), dw.end(), 0.0f);
      for (int ky = 0; ky < 3; ++ky) {
        const int iy = y * stride + ky - py;
        if (iy < 0 || iy >= in.h) continue;
        for (int kx = 0; kx < 3; ++kx) {
          const int ix = x * stride + kx - px;
          if (ix < 0 || ix >= in.w) continue;
          const float* src = in.at(iy, ix);
          const float* f = &p.depthwise[size_t(ky * 3 + kx) * c];
          for (int ci = 0; ci < c; ++ci) dw[ci] += src[ci] * f[ci];
        }
      }
      float* o = out.at(y, x);
      std::copy(p.bias.begin(), p.bias.end(), o);
      for (int ci = 0; ci < c; ++ci) {
        const float s = dw[ci];
        const float* f = &p.pointwise[size_t(ci) * p.cout];
        for (int co = 0; co < p.cout; ++co) o[co] += s * f[co];
      }
    }
  return out;
}

void addInPlace(Tensor& a, const Tensor& b) {
  for (size_t i = 0; i < a.v.size(); ++i) a.v[i] += b.v[i];
}
void reluInPlace(Tensor& a) {
  for (float& x : a.v) x = std::max(x, 0.0f);
}

// face-api's denseBlock4: out1 = relu(conv0(x)); out_k = sepconv_k(relu(out1 + ... + out_{k-1}))
// and the block's result is relu(out1 + out2 + out3 + out4).
Tensor denseBlock(const Tensor& x, const DenseBlock& b) {
  Tensor out1 = b.has_full_first ? conv3x3Stride2(x, b.first) : separable(x, b.conv0, 2);
  reluInPlace(out1);
  Tensor sum = out1;  // running out1 + out2 + ...
  Tensor out2 = separable(out1, b.conv1, 1);
  addInPlace(sum, out2);
  Tensor in3 = sum;
  reluInPlace(in3);
  Tensor out3 = separable(in3, b.conv2, 1);
  addInPlace(sum, out3);
  Tensor in4 = sum;
  reluInPlace(in4);
  Tensor out4 = separable(in4, b.conv3, 1);
  addInPlace(sum, out4);
  reluInPlace(sum);
  return sum;
}

}  // namespace

struct Landmark68Net::Weights {
  DenseBlock dense[4];
  std::vector<float> fc_weights;  // [256][136]
  std::vector<float> fc_bias;     // [136]
};

namespace {

Status take(internal::TfjsWeights& w, const std::string& name, const std::vector<int>& shape,
            std::vector<float>& dst) {
  auto it = w.find(name);
  if (it == w.end())
    return makeError(ErrorCode::kAssetCorrupt, "landmark model lacks tensor " + name);
  if (it->second.shape != shape)
    return makeError(ErrorCode::kAssetCorrupt,
                     "landmark model tensor " + name + " has an unexpected shape");
  dst = std::move(it->second.values);
  return {};
}

Status takeSeparable(internal::TfjsWeights& w, const std::string& prefix, int cin, int cout,
                     SeparableConv& p) {
  p.cin = cin;
  p.cout = cout;
  PH_RETURN_IF_ERROR(take(w, prefix + "/depthwise_filter", {3, 3, cin, 1}, p.depthwise));
  PH_RETURN_IF_ERROR(take(w, prefix + "/pointwise_filter", {1, 1, cin, cout}, p.pointwise));
  return take(w, prefix + "/bias", {cout}, p.bias);
}

}  // namespace

Expected<Landmark68Net> Landmark68Net::load() {
  auto manifest = findAsset("models/face-api/face_landmark_68_model-weights_manifest.json");
  if (!manifest) return manifest.error();
  return loadFrom(*manifest);
}

Expected<Landmark68Net> Landmark68Net::loadFrom(const std::filesystem::path& manifest) {
  auto raw = internal::loadTfjsWeights(manifest);
  if (!raw) {
    if (raw.code() == ErrorCode::kIoError)
      return makeError(ErrorCode::kAssetMissing, raw.error().message);
    return makeError(ErrorCode::kAssetCorrupt, raw.error().message);
  }
  auto weights = std::make_shared<Weights>();
  const int channels[4] = {32, 64, 128, 256};
  for (int b = 0; b < 4; ++b) {
    DenseBlock& d = weights->dense[b];
    const std::string prefix = "dense" + std::to_string(b);
    const int c = channels[b];
    if (b == 0) {
      d.has_full_first = true;
      d.first.cin = 3;
      d.first.cout = c;
      PH_RETURN_IF_ERROR(take(*raw, prefix + "/conv0/filters", {3, 3, 3, c}, d.first.filters));
      PH_RETURN_IF_ERROR(take(*raw, prefix + "/conv0/bias", {c}, d.first.bias));
    } else {
      PH_RETURN_IF_ERROR(takeSeparable(*raw, prefix + "/conv0", channels[b - 1], c, d.conv0));
    }
    PH_RETURN_IF_ERROR(takeSeparable(*raw, prefix + "/conv1", c, c, d.conv1));
    PH_RETURN_IF_ERROR(takeSeparable(*raw, prefix + "/conv2", c, c, d.conv2));
    PH_RETURN_IF_ERROR(takeSeparable(*raw, prefix + "/conv3", c, c, d.conv3));
  }
  PH_RETURN_IF_ERROR(take(*raw, "fc/weights", {256, 2 * kPoints}, weights->fc_weights));
  PH_RETURN_IF_ERROR(take(*raw, "fc/bias", {2 * kPoints}, weights->fc_bias));
  Landmark68Net net;
  net.weights_ = std::move(weights);
  return net;
}

Landmark68Net::Points Landmark68Net::predict(const uint8_t* rgb) const {
  // face-api subtracts the ImageNet-style mean RGB, then divides by 255.
  constexpr float kMean[3] = {122.782f, 117.001f, 104.298f};
  Tensor x(kInputSize, kInputSize, 3);
  for (size_t i = 0; i < x.v.size(); ++i) x.v[i] = (float(rgb[i]) - kMean[i % 3]) / 255.0f;

  for (const DenseBlock& b : weights_->dense) x = denseBlock(x, b);  // ends 7 x 7 x 256

  // avgPool 7x7, stride 2, VALID on a 7x7 map is the global mean.
  std::vector<float> pooled(size_t(x.c), 0.0f);
  for (int y = 0; y < x.h; ++y)
    for (int xx = 0; xx < x.w; ++xx) {
      const float* s = x.at(y, xx);
      for (int c = 0; c < x.c; ++c) pooled[c] += s[c];
    }
  for (float& p : pooled) p /= float(x.h * x.w);

  std::vector<float> out = weights_->fc_bias;  // 136: x0, y0, x1, y1 ... in [0, 1]
  for (int c = 0; c < x.c; ++c) {
    const float* wrow = &weights_->fc_weights[size_t(c) * out.size()];
    for (size_t k = 0; k < out.size(); ++k) out[k] += pooled[c] * wrow[k];
  }
  Points pts;
  for (int i = 0; i < kPoints; ++i) pts[i] = Vec2f(out[2 * i], out[2 * i + 1]) * float(kInputSize);
  return pts;
}

}  // namespace ph
