#pragma once
//! \file fuzz_support.hpp
//! Shared pieces of the file-parser fuzz targets: a per-process scratch directory that mirrors
//! the repository's calib/ and scenes/ trees (so relative references in a fuzzed file, such as
//! `robot: ../robots/asibot5.urdf`, reach real files and the fuzzer gets past them), and
//! writing one fuzz input to a file in it. Loaders are then called on that file; the target
//! catches only the exceptions the loader documents (ConfigError), so anything else — a crash,
//! a sanitizer report, another exception type escaping the loader — ends the run as a finding.
//! SKINAID_SOURCE_DIR (the repository root) is defined by tests/fuzz/CMakeLists.txt.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace skinaid::fuzz {

class ScratchDir {
 public:
  //! Creates /tmp/skinaid-fuzz-<pid>-XXXXXX with copies of calib/ and scenes/; removed at exit.
  static ScratchDir& get() {
    static ScratchDir* dir = new ScratchDir();  // lives for the whole run
    return *dir;
  }
  const std::filesystem::path& root() const { return root_; }

  //! Writes `size` bytes to `<root>/<rel>` (overwritten each call) and returns the path.
  std::string write(const std::string& rel, const std::uint8_t* data, std::size_t size) const {
    const std::filesystem::path p = root_ / rel;
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    out.close();
    if (!out) std::abort();  // the scratch directory must be writable
    return p.string();
  }

 private:
  ScratchDir() {
    std::string templ = (std::filesystem::temp_directory_path() /
                         ("skinaid-fuzz-" + std::to_string(::getpid()) + "-XXXXXX"))
                            .string();
    if (::mkdtemp(templ.data()) == nullptr) std::abort();
    root_ = templ;
    namespace fs = std::filesystem;
    const fs::path src = SKINAID_SOURCE_DIR;
    for (const char* tree : {"calib", "scenes"})
      fs::copy(src / tree, root_ / tree, fs::copy_options::recursive);
    static std::filesystem::path* to_remove = &root_;
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(*to_remove, ec);
    });
  }
  std::filesystem::path root_;
};

}  // namespace skinaid::fuzz
