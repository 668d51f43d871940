// libFuzzer target for the skin layout reader (skin/layout_io): the input is a layout file in
// the scratch copy of calib/skins/ (so `robot: ../robots/asibot5.urdf` resolves). A layout that
// loads is then checked against its robot (load_layout_checked) and its sensor types resolved
// against calib/sensors (load_layout_responses). ConfigError is the documented failure.
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "skinaid/core/diagnostics.hpp"
#include "skinaid/skin/layout_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto& dir = skinaid::fuzz::ScratchDir::get();
  const auto path = dir.write("calib/skins/fuzz.yaml", data, size);
  try {
    const skinaid::skin::SkinLayout layout = skinaid::skin::load_layout(path);
    (void)skinaid::skin::load_layout_responses(layout, (dir.root() / "calib/sensors").string());
    (void)skinaid::skin::load_layout_checked(path);
  } catch (const skinaid::ConfigError&) {
    // documented
  }
  return 0;
}
