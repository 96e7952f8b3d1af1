#pragma once
// The four taps of a bilinear lookup at continuous pixel coordinates (pixel centres at +0.5),
// clamped to the image: one place for the convention that every sampler shares.

#include <algorithm>
#include <cmath>

namespace ph {

struct BilinearTaps {
  int x0 = 0, x1 = 0, y0 = 0, y1 = 0;        // clamped columns and rows
  float w00 = 1, w10 = 0, w01 = 0, w11 = 0;  // weights of (x0,y0) (x1,y0) (x0,y1) (x1,y1)
};

// width, height >= 1.
inline BilinearTaps bilinearTaps(int width, int height, float px, float py) {
  const float fx = px - 0.5f, fy = py - 0.5f;
  // Truncation is floor for fx >= -1 and much cheaper than std::floor in the renderer's loop.
  const int x0 = fx >= -1.0f ? int(fx + 1.0f) - 1 : int(std::floor(fx));
  const int y0 = fy >= -1.0f ? int(fy + 1.0f) - 1 : int(std::floor(fy));
  const float tx = fx - float(x0), ty = fy - float(y0);
  BilinearTaps t;
  t.x0 = std::clamp(x0, 0, width - 1);
  t.x1 = std::clamp(x0 + 1, 0, width - 1);
  t.y0 = std::clamp(y0, 0, height - 1);
  t.y1 = std::clamp(y0 + 1, 0, height - 1);
  t.w00 = (1 - tx) * (1 - ty);
  t.w10 = tx * (1 - ty);
  t.w01 = (1 - tx) * ty;
  t.w11 = tx * ty;
  return t;
}

}  // namespace ph
