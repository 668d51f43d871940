#pragma once
//! \file library_path.hpp
//! Internal to skinaid::hw: which shared library a driver's vendor function was loaded from
//! (dladdr), so drivers can report whether e.g. Debian's fakenect or a test repository's
//! libOpenNI2 is the one in use.

#include <dlfcn.h>

#include <cstring>
#include <string>

namespace skinaid::hw::detail {

//! Path of the shared object holding function `fn` as the loader opened it (symlinks not
//! resolved); empty when dladdr cannot tell.
template <class Fn>
std::string library_of(Fn* fn) {
  Dl_info info{};
  void* addr = nullptr;
  static_assert(sizeof(fn) == sizeof(addr), "function and object pointers differ in size");
  std::memcpy(&addr, &fn, sizeof(addr));
  if (dladdr(addr, &info) == 0 || info.dli_fname == nullptr) return {};
  return info.dli_fname;
}

}  // namespace skinaid::hw::detail
