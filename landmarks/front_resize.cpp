#include "landmarks/internal/front_resize.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>

namespace ph::internal {

void resizeDown(const cv::Mat& src, cv::Mat& dst, cv::Size size) {
  const double factor = std::min(double(src.cols) / std::max(1, size.width),
                                 double(src.rows) / std::max(1, size.height));
  if (factor <= 1.0) {
    cv::resize(src, dst, size, 0, 0, cv::INTER_LINEAR);
    return;
  }
  if (factor <= 6.0) {
    cv::resize(src, dst, size, 0, 0, cv::INTER_AREA);
    return;
  }
  cv::Mat mid;
  cv::resize(src, mid, cv::Size(4 * size.width, 4 * size.height), 0, 0, cv::INTER_LINEAR);
  cv::resize(mid, dst, size, 0, 0, cv::INTER_AREA);
}

}  // namespace ph::internal
