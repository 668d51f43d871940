// libFuzzer target for operator input scripts (hw/input_device: load_input_csv, the CSV format
// InputRecorder writes and ScriptedInput replays). A script that loads is replayed through
// ScriptedInput on a simulated clock: every poll must return a defined status, and the script
// must end (kIoError) after its last row. ConfigError is the documented failure of the loader.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <utility>
#include <vector>

#include "fuzz_support.hpp"
#include "skinaid/core/clock.hpp"
#include "skinaid/core/diagnostics.hpp"
#include "skinaid/hw/input_device.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path =
      skinaid::fuzz::ScratchDir::get().write("calib/stations/fuzz-script.csv", data, size);
  std::vector<skinaid::hw::InputSample> rows;
  try {
    rows = skinaid::hw::load_input_csv(path);
  } catch (const skinaid::ConfigError&) {
    return 0;  // documented
  }
  if (rows.empty()) return 0;
  const double t_end = rows.back().t;
  skinaid::SimClock clock(rows.front().t);
  skinaid::hw::ScriptedInput input(std::move(rows), clock);
  skinaid::hw::InputSample s;
  for (int i = 0; i < 64; ++i) {
    (void)input.poll(s);
    if (clock.now() >= t_end) break;
    const double step = (t_end - clock.now()) / 8.0;
    if (!(step > 0.0) || clock.advance(step) != skinaid::Status::kOk) break;
  }
  if (clock.set(std::nextafter(t_end, INFINITY)) == skinaid::Status::kOk &&
      input.poll(s) != skinaid::Status::kIoError)
    std::abort();  // past the last row (end_hold 0) the script has ended
  return 0;
}
