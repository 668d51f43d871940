// libFuzzer target for the aid weight-set reader (aid/weight_set, format skinaid-weights): the
// input is a weight file; one that loads is written back and read again, which must succeed.
// ConfigError is the documented failure of load_weight_set; anything else is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "fuzz_support.hpp"
#include "skinaid/aid/weight_set.hpp"
#include "skinaid/core/diagnostics.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto& dir = skinaid::fuzz::ScratchDir::get();
  const auto path = dir.write("calib/aid/fuzz.weights.yaml", data, size);
  skinaid::aid::WeightSet set;
  try {
    set = skinaid::aid::load_weight_set(path);
  } catch (const skinaid::ConfigError&) {
    return 0;  // documented
  }
  // A set that was accepted must survive a write/read round trip.
  const std::string copy = (dir.root() / "calib/aid/fuzz-copy.weights.yaml").string();
  skinaid::aid::save_weight_set(set, copy);
  const skinaid::aid::WeightSet again = skinaid::aid::load_weight_set(copy);
  if (again.links.size() != set.links.size()) std::abort();
  return 0;
}
