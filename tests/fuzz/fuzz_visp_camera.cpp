// libFuzzer target for the ViSP XML camera reader (vision/camera_sim: load_visp_camera over
// vpXmlParserCamera). The first input byte picks the camera asked for (the names and sizes of
// calib/cameras/*.xml) and the projection model (with or without distortion); the rest is the
// XML file. ConfigError is the documented failure; anything else is a finding.
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "skinaid/core/diagnostics.hpp"
#include "skinaid/vision/camera_sim.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* const kNames[] = {"hand_rgb", "hand_rgb_distorted", "static_rgb"};
  const char* name = kNames[data[0] % 3];
  const auto model = (data[0] / 3) % 2 == 0 ? vpCameraParameters::perspectiveProjWithoutDistortion
                                            : vpCameraParameters::perspectiveProjWithDistortion;
  const auto path =
      skinaid::fuzz::ScratchDir::get().write("calib/cameras/fuzz.xml", data + 1, size - 1);
  try {
    (void)skinaid::vision::load_visp_camera(path, name, 640, 480, model);
  } catch (const skinaid::ConfigError&) {
    // documented
  }
  return 0;
}
