#pragma once
//! \file sim_format.hpp
//! The frame file served by the test-only OpenNI2 device driver (sim_driver.cpp) and written by
//! the tests: what the emulated depth camera "sees". Little-endian, no padding:
//!
//!   char[8]  magic "SKONI2S1"
//!   u32      width, height [px], fps [Hz], pixel_format (OniPixelFormat: 100 = 1 mm, 101 = 100 um)
//!   u32      frame count (>= 1), has_colour (0/1), registration supported (0/1), mode count
//!   f32      horizontal and vertical field of view [rad]
//!   u32      min and max pixel value (ONI_STREAM_PROPERTY_MIN_VALUE / MAX_VALUE) [pixel units]
//!   mode count x { u32 pixel_format, width, height, fps }: the depth modes offered; the frames
//!            are in (pixel_format, width, height, fps), which must be one of them
//!   frames x width*height u16 depth pixels (0 = no depth), row-major
//!   if has_colour: frames x width*height*3 u8 RGB888
//!
//! The device streams the frames at `fps` (a device-clock thread), looping forever: frame index
//! i (from 1) carries frame (i - 1) % count and timestamp (i - 1) * 1e6 / fps [us].

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace skinaid::test::oni_sim {

inline constexpr char kMagic[8] = {'S', 'K', 'O', 'N', 'I', '2', 'S', '1'};
//! URI scheme the driver accepts: "skinaid-sim://<path of a frame file>".
inline constexpr const char* kUriPrefix = "skinaid-sim://";
//! Environment variable: a frame file the driver announces at initialisation (so that
//! openni::ANY_DEVICE and enumerateDevices find it).
inline constexpr const char* kEnvFile = "SKINAID_OPENNI2_SIM";

struct Mode {
  std::uint32_t pixel_format = 100;
  std::uint32_t width = 0, height = 0, fps = 0;
};

struct Sequence {
  std::uint32_t width = 0, height = 0, fps = 30, pixel_format = 100;
  bool colour = false;
  bool registration = false;
  float hfov = 0.0f, vfov = 0.0f;  //!< [rad]
  std::uint32_t min_value = 0, max_value = 10000;
  std::vector<Mode> modes;                        //!< offered depth modes
  std::vector<std::vector<std::uint16_t>> depth;  //!< frames, width*height each
  std::vector<std::vector<std::uint8_t>> rgb;     //!< frames, 3*width*height each (if colour)
};

namespace detail {
inline void put(std::FILE* f, const void* p, std::size_t n, bool& ok) {
  ok = ok && std::fwrite(p, 1, n, f) == n;
}
inline void get(std::FILE* f, void* p, std::size_t n, bool& ok) {
  ok = ok && std::fread(p, 1, n, f) == n;
}
}  // namespace detail

//! Write `s` to `path`; false on an I/O error or an inconsistent sequence.
inline bool write_sequence(const std::string& path, const Sequence& s) {
  const std::size_t px = static_cast<std::size_t>(s.width) * s.height;
  if (s.depth.empty() || (s.colour && s.rgb.size() != s.depth.size())) return false;
  for (const auto& d : s.depth)
    if (d.size() != px) return false;
  for (const auto& c : s.rgb)
    if (c.size() != 3 * px) return false;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return false;
  bool ok = true;
  using detail::put;
  const std::uint32_t head[] = {s.width,
                                s.height,
                                s.fps,
                                s.pixel_format,
                                static_cast<std::uint32_t>(s.depth.size()),
                                s.colour ? 1u : 0u,
                                s.registration ? 1u : 0u,
                                static_cast<std::uint32_t>(s.modes.size())};
  put(f, kMagic, 8, ok);
  put(f, head, sizeof(head), ok);
  put(f, &s.hfov, 4, ok);
  put(f, &s.vfov, 4, ok);
  put(f, &s.min_value, 4, ok);
  put(f, &s.max_value, 4, ok);
  for (const Mode& m : s.modes) {
    const std::uint32_t v[] = {m.pixel_format, m.width, m.height, m.fps};
    put(f, v, sizeof(v), ok);
  }
  for (const auto& d : s.depth) put(f, d.data(), 2 * px, ok);
  if (s.colour)
    for (const auto& c : s.rgb) put(f, c.data(), 3 * px, ok);
  ok = std::fclose(f) == 0 && ok;
  return ok;
}

//! Read a file written by write_sequence; false (s unspecified) when it is not one.
inline bool read_sequence(const std::string& path, Sequence& s) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return false;
  bool ok = true;
  using detail::get;
  char magic[8] = {};
  std::uint32_t head[8] = {};
  get(f, magic, 8, ok);
  ok = ok && std::memcmp(magic, kMagic, 8) == 0;
  get(f, head, sizeof(head), ok);
  get(f, &s.hfov, 4, ok);
  get(f, &s.vfov, 4, ok);
  get(f, &s.min_value, 4, ok);
  get(f, &s.max_value, 4, ok);
  s.width = head[0];
  s.height = head[1];
  s.fps = head[2];
  s.pixel_format = head[3];
  const std::uint32_t frames = head[4];
  s.colour = head[5] != 0;
  s.registration = head[6] != 0;
  const std::uint32_t nmodes = head[7];
  ok = ok && s.width > 0 && s.width <= 4096 && s.height > 0 && s.height <= 4096 && frames > 0 &&
       frames <= 10000 && nmodes <= 64 && s.fps > 0;
  s.modes.assign(ok ? nmodes : 0, Mode{});
  for (Mode& m : s.modes) {
    std::uint32_t v[4] = {};
    get(f, v, sizeof(v), ok);
    m = Mode{v[0], v[1], v[2], v[3]};
  }
  const std::size_t px = static_cast<std::size_t>(s.width) * s.height;
  s.depth.assign(ok ? frames : 0, std::vector<std::uint16_t>(ok ? px : 0));
  for (auto& d : s.depth) get(f, d.data(), 2 * px, ok);
  s.rgb.assign(ok && s.colour ? frames : 0, std::vector<std::uint8_t>(ok ? 3 * px : 0));
  for (auto& c : s.rgb) get(f, c.data(), 3 * px, ok);
  std::fclose(f);
  return ok;
}

}  // namespace skinaid::test::oni_sim
