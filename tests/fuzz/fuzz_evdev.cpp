// libFuzzer target for the evdev record decoder (hw/evdev_input, raw `struct input_event`
// streams as from a pipe or a recording): the first input byte picks the configuration (the
// gamepad layout, or one without a dead-man button and with inverted, narrow axes), the rest is
// the stream, read from a file. Every poll must return kOk, kCorrupt or kIoError with a finite
// sample inside the configured scale, and the stream must end with kIoError.
#include <fcntl.h>
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "fuzz_support.hpp"
#include "skinaid/core/clock.hpp"
#include "skinaid/core/diagnostics.hpp"
#include "skinaid/hw/evdev_input.hpp"

namespace {

skinaid::hw::EvdevConfig config(int variant) {
  skinaid::hw::EvdevConfig c = skinaid::hw::EvdevConfig::gamepad();
  if (variant == 1) {
    c.enable_button = 0;
    for (auto& a : c.axes) {
      a.invert = !a.invert;
      a.min = -3;
      a.max = 4;
      a.flat = 1;
    }
  }
  return c;
}

void check(bool ok) {
  if (!ok) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const skinaid::hw::EvdevConfig c = config(data[0] % 2);
  const auto path = skinaid::fuzz::ScratchDir::get().write("events.bin", data + 1, size - 1);
  const int fd = ::open(path.c_str(), O_RDONLY);
  check(fd >= 0);
  {
    skinaid::SimClock clock(1.0);
    auto input = skinaid::hw::EvdevInput::from_event_stream(fd, c, clock, "fuzz");
    double limit = 0.0;
    for (const auto& a : c.axes) limit = std::fmax(limit, std::fabs(a.scale));
    // Each poll reads what is available; a regular file is all there at once, so a few polls
    // reach the end. Bounded: at least one record per poll or the end.
    const std::size_t max_polls = 4 + (size - 1) / sizeof(input_event);
    bool ended = false;
    for (std::size_t i = 0; i < max_polls && !ended; ++i) {
      skinaid::hw::InputSample s;
      const skinaid::Status st = input.poll(s);
      check(st == skinaid::Status::kOk || st == skinaid::Status::kCorrupt ||
            st == skinaid::Status::kIoError);
      const double v[] = {s.dP.x(), s.dP.y(), s.dP.z(), s.pitch, s.yaw};
      for (double x : v) check(std::isfinite(x) && std::fabs(x) <= limit * (1 + 1e-12));
      ended = st == skinaid::Status::kIoError;
      (void)clock.advance(0.01);
    }
    check(ended);
  }
  ::close(fd);
  return 0;
}
