#pragma once
//! \file depth_image.hpp
//! A depth image as every depth source delivers it (the simulated renderer in sim/depth_render.hpp,
//! the Kinect driver in hw/kinect.hpp, fakenect replays).
//!
//! Layout: row-major float depths [m], `data[v * width + u]` for column u, row v; NaN marks an
//! invalid pixel (no return, out of range, dropped on a black, shiny or transparent surface).
//! Depth is z in the camera frame (camera.hpp), not the ray length.

#include <cstddef>
#include <vector>

namespace skinaid::perception {

//! A depth image: row-major depths [m], NaN = invalid.
struct DepthImage {
  int width = 0;            //!< [px]
  int height = 0;           //!< [px]
  std::vector<float> data;  //!< width * height depths [m], row-major, NaN = invalid

  DepthImage() = default;
  //! A w x h image with every pixel invalid (NaN).
  DepthImage(int w, int h);
  //! Depth at column u, row v [m] (no bounds check).
  float at(int u, int v) const noexcept {
    return data[static_cast<std::size_t>(v) * static_cast<std::size_t>(width) +
                static_cast<std::size_t>(u)];
  }
  float& at(int u, int v) noexcept {
    return data[static_cast<std::size_t>(v) * static_cast<std::size_t>(width) +
                static_cast<std::size_t>(u)];
  }
  //! Number of finite (valid) pixels.
  std::size_t valid_count() const noexcept;
};

}  // namespace skinaid::perception
