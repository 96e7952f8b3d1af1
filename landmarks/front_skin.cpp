#include "landmarks/front_skin.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "landmarks/internal/cv_image.h"
#include "landmarks/internal/skin_labels.h"

namespace ph {

namespace {

// Below one eye, between its corners, from a quarter to 60% of the way down to the mouth
// corner: the upper cheek, bare on a bearded face and lit like the rest of the face.
cv::Rect cheekBelow(const Landmarks2D& ibug, int first_eye, int mouth_corner, cv::Size size) {
  float x0 = 1e9f, x1 = -1e9f, eye_y = -1e9f;
  for (int k = first_eye; k < first_eye + 6; ++k) {
    x0 = std::min(x0, ibug[size_t(k)].position.x());
    x1 = std::max(x1, ibug[size_t(k)].position.x());
    eye_y = std::max(eye_y, ibug[size_t(k)].position.y());
  }
  const float drop = ibug[size_t(mouth_corner)].position.y() - eye_y;
  if (!(drop > 2) || !(x1 - x0 > 2)) return {};
  const cv::Point a(int(std::floor(x0)), int(std::floor(eye_y + 0.25f * drop)));
  const cv::Point b(int(std::ceil(x1)), int(std::ceil(eye_y + 0.6f * drop)));
  return cv::Rect(a, b) & cv::Rect({0, 0}, size);
}

}  // namespace

Raster<uint8_t> frontSkinMask(const Image& image, const Raster<uint8_t>& mask,
                              const Landmarks2D& ibug, const ProfileLabelOptions& o) {
  if (ibug.size() < 68 || mask.empty() || mask.width != image.width || mask.height != image.height)
    return {};
  const cv::Mat rgb = internal::toRgbMat(image);
  const cv::Mat m(mask.height, mask.width, CV_8U, const_cast<uint8_t*>(mask.data.data()));
  const cv::Mat inside = m >= 128;
  const cv::Rect cheeks[2] = {cheekBelow(ibug, 36, 48, inside.size()),
                              cheekBelow(ibug, 42, 54, inside.size())};
  const auto skin =
      internal::learnSkin(rgb, inside, cheeks, o.min_reference_pixels, o.min_chroma_spread);
  if (!skin) return {};
  cv::Mat candidates = cv::Mat::zeros(inside.size(), CV_8U);
  for (int y = 0; y < inside.rows; ++y) {
    const uint8_t* in = inside.ptr<uint8_t>(y);
    const cv::Vec3b* px = rgb.ptr<cv::Vec3b>(y);
    uint8_t* c = candidates.ptr<uint8_t>(y);
    for (int x = 0; x < inside.cols; ++x)
      if (in[x] && internal::isSkin(internal::colourOf(px[x]), *skin, o)) c[x] = 255;
  }
  cv::medianBlur(candidates, candidates, 3);
  candidates &= inside;
  // The head's height is about twice the eyes-to-chin distance: the reach's unit (hv).
  const float head_px = 2.0f * std::abs(ibug[8].position.y() -
                                        0.5f * (ibug[36].position.y() + ibug[45].position.y()));
  const cv::Mat parts = internal::faceSkinParts(candidates, int(o.skin_part_reach * head_px), o);
  Raster<uint8_t> out(mask.width, mask.height);
  std::copy(parts.datastart, parts.dataend, out.data.begin());
  return out;
}

}  // namespace ph
