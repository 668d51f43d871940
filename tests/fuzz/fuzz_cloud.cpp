// libFuzzer target for the point-cloud reader (sim/cloud_io, PCD and PLY through PCL after
// skinaid's own header and size checks): the first input byte picks the format (even: .pcd,
// odd: .ply), the rest is the file. ConfigError is the documented failure; anything else (a
// crash inside PCL after the checks passed, an exception other than ConfigError) is a finding.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "fuzz_support.hpp"
#include "skinaid/core/diagnostics.hpp"
#include "skinaid/sim/cloud_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const char* name = data[0] % 2 == 0 ? "scenes/fuzz.pcd" : "scenes/fuzz.ply";
  const auto path = skinaid::fuzz::ScratchDir::get().write(name, data + 1, size - 1);
  try {
    const auto points = skinaid::sim::load_cloud(path);
    for (const auto& p : points) {
      if (!p.allFinite()) std::abort();  // load_cloud drops non-finite points
    }
  } catch (const skinaid::ConfigError&) {
    // documented
  }
  return 0;
}
