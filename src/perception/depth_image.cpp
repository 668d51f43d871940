#include "skinaid/perception/depth_image.hpp"

#include <cmath>
#include <limits>

namespace skinaid::perception {

DepthImage::DepthImage(int w, int h)
    : width(w),
      height(h),
      data(static_cast<std::size_t>(w) * static_cast<std::size_t>(h),
           std::numeric_limits<float>::quiet_NaN()) {}

std::size_t DepthImage::valid_count() const noexcept {
  std::size_t n = 0;
  for (float z : data) n += std::isfinite(z) ? 1 : 0;
  return n;
}

}  // namespace skinaid::perception
