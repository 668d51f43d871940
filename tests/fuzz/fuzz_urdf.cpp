// libFuzzer target for the URDF model loader (model/urdf_loader over urdfdom): the input is URDF
// XML, loaded from memory (load_urdf_string) twice, once with the default chain (root to the
// single leaf) and once with the explicit chain base_link -> tcp of the calib/robots models.
// ConfigError is the documented failure; anything else is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "skinaid/core/diagnostics.hpp"
#include "skinaid/model/urdf_loader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string xml(reinterpret_cast<const char*>(data), size);
  for (const skinaid::model::ChainSpec& spec :
       {skinaid::model::ChainSpec{}, skinaid::model::ChainSpec{"base_link", "tcp"}}) {
    try {
      (void)skinaid::model::load_urdf_string(xml, "fuzz.urdf", spec);
    } catch (const skinaid::ConfigError&) {
      // documented
    }
  }
  return 0;
}
