// libFuzzer target for the scene loader (sim/scene, scenes/README.md): the input is a scene file
// written to the scratch copy of scenes/fridge/, so `cloud: cabbage.pcd` references resolve.
// ConfigError is the documented failure; anything else is a finding.
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "skinaid/core/diagnostics.hpp"
#include "skinaid/sim/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = skinaid::fuzz::ScratchDir::get().write("scenes/fridge/fuzz.yaml", data, size);
  try {
    (void)skinaid::sim::load_scene(path);
  } catch (const skinaid::ConfigError&) {
    // documented
  }
  return 0;
}
