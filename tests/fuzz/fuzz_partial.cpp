// libFuzzer target for the partial results of sharded experiment runs (sim/experiment_shard:
// merge_partials reading <dir>/partial.json, files that come back from cluster nodes). The
// input is the partial.json of a one-shard run; the configuration it names is
// calib/experiments/exp1.yaml of the scratch tree, so a well-formed partial gets as far as the
// fingerprint check. ConfigError is the documented failure; anything else is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "skinaid/core/diagnostics.hpp"
#include "skinaid/sim/experiment.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto& dir = skinaid::fuzz::ScratchDir::get();
  (void)dir.write("calib/partial.json", data, size);
  try {
    (void)skinaid::sim::merge_partials({(dir.root() / "calib").string()});
  } catch (const skinaid::ConfigError&) {
    // documented
  }
  return 0;
}
