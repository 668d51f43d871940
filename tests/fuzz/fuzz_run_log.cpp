// libFuzzer target for the CSV run-log reader (core/run_log_reader): the input is a run log. A
// log that loads must be internally consistent (values() holds rows() x columns() numbers, every
// column is found by name). ConfigError is the documented failure; anything else is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "fuzz_support.hpp"
#include "skinaid/core/diagnostics.hpp"
#include "skinaid/core/run_log_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = skinaid::fuzz::ScratchDir::get().write("run.csv", data, size);
  try {
    const skinaid::RunLog log = skinaid::RunLog::load(path);
    const std::size_t cols = log.columns().size();
    if (log.values().size() != log.rows() * cols) std::abort();
    for (std::size_t c = 0; c < cols; ++c) {
      if (log.column(log.columns()[c].name) != static_cast<int>(c)) std::abort();
    }
  } catch (const skinaid::ConfigError&) {
    // documented
  }
  return 0;
}
