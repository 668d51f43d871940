#pragma once
// Helpers of the record-stream fuzz targets (fuzz_command_gate, fuzz_time_sync): read a field
// from the input, and trap (a crash for libFuzzer) when an invariant fails.
#include <cstdint>
#include <cstring>

namespace skinaid::fuzz {

//! The next sizeof(T) bytes of the record as a T (any bit pattern); advances p.
template <typename T>
T take(const std::uint8_t*& p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  p += sizeof v;
  return v;
}

//! An invariant: trap when it does not hold.
inline void require(bool ok) {
  if (!ok) __builtin_trap();
}

}  // namespace skinaid::fuzz
