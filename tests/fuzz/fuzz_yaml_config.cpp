// libFuzzer target for the YAML configuration loaders. The first input byte picks the loader
// (modulo the number of loaders), the rest is the file, written into the scratch copy of calib/
// next to the files of its kind so relative references resolve. Every loader documents
// ConfigError as its only failure; any other exception, a crash or a sanitizer report is a
// finding. Loaders reached:
//   aid parameters (aid/params), robot configuration (model/robot_config), robot and operator
//   station configurations (net/station_config), command-validity parameters
//   (net/command_validity), hardware skin maps against the asibot5-exp2 and viper850 signal
//   tables (hw/hardware_skin) and the Si1143 map that follows them (net/si1143_skin), sensor
//   response models (skin/response), skin placement specs (skin/generate), depth camera models
//   (perception/camera), operator populations (sim/operator) and hybrid input parameters
//   (hw/input_device) and experiment configurations (sim/experiment; the loader only, the
//   experiment is not run).
#include <cstddef>
#include <cstdint>
#include <string>

#include "../../src/net/si1143_skin.hpp"
#include "fuzz_support.hpp"
#include "skinaid/aid/params.hpp"
#include "skinaid/core/diagnostics.hpp"
#include "skinaid/hw/hardware_skin.hpp"
#include "skinaid/hw/input_device.hpp"
#include "skinaid/model/robot_config.hpp"
#include "skinaid/net/command_validity.hpp"
#include "skinaid/net/station_config.hpp"
#include "skinaid/perception/camera.hpp"
#include "skinaid/sim/experiment.hpp"
#include "skinaid/sim/operator.hpp"
#include "skinaid/skin/generate.hpp"
#include "skinaid/skin/layout_io.hpp"
#include "skinaid/skin/response.hpp"

namespace {

using skinaid::fuzz::ScratchDir;

// Signal tables of the two layouts that have hardware-skin files in calib/hw/.
const skinaid::hw::SignalTable& signals(bool viper) {
  static const skinaid::hw::SignalTable exp2 = skinaid::hw::signal_table(skinaid::skin::load_layout(
      (ScratchDir::get().root() / "calib/skins/asibot5-exp2.yaml").string()));
  static const skinaid::hw::SignalTable viper850 =
      skinaid::hw::signal_table(skinaid::skin::load_layout(
          (ScratchDir::get().root() / "calib/skins/viper850.yaml").string()));
  return viper ? viper850 : exp2;
}

enum Loader {
  kAidParams,
  kRobotConfig,
  kRobotStation,
  kOperatorStation,
  kCommandValidity,
  kHardwareSkinExp2,
  kHardwareSkinViper,
  kResponseModel,
  kSkinSpec,
  kCameraModel,
  kPopulation,
  kHybridParams,
  kExperiment,
  kLoaderCount
};

void run(int loader, const std::string& path) {
  using namespace skinaid;
  switch (loader) {
    case kAidParams:
      (void)aid::load_aid_params(path);
      break;
    case kRobotConfig:
      (void)model::load_robot_config(path);
      break;
    case kRobotStation:
      (void)net::load_robot_station_params(path);
      break;
    case kOperatorStation:
      (void)net::load_operator_station_params(path);
      break;
    case kCommandValidity:
      (void)net::load_command_validity_params(path);
      break;
    case kHardwareSkinExp2:
      (void)hw::load_hardware_skin(path, signals(false));
      break;
    case kHardwareSkinViper: {
      const hw::HardwareSkinConfig config = hw::load_hardware_skin(path, signals(true));
      (void)net::load_si1143_map(path, config, signals(true).proximity_names);
      break;
    }
    case kResponseModel:
      (void)skin::load_response_model(path);
      break;
    case kSkinSpec:
      (void)skin::generate_layout(path, "fuzz");
      break;
    case kCameraModel:
      (void)perception::load_camera_model(path);
      break;
    case kPopulation:
      (void)sim::load_population(path);
      break;
    case kHybridParams:
      (void)hw::load_hybrid_params(path);
      break;
    case kExperiment:
      (void)sim::load_experiment_config(path);
      break;
  }
}

// Where each loader's files live in calib/ (relative references resolve from there).
const char* dir_of(int loader) {
  switch (loader) {
    case kAidParams:
      return "calib/aid";
    case kRobotConfig:
      return "calib/robots";
    case kHardwareSkinExp2:
    case kHardwareSkinViper:
      return "calib/hw";
    case kResponseModel:
      return "calib/sensors";
    case kSkinSpec:
      return "calib/skins";
    case kCameraModel:
      return "calib/cameras";
    case kPopulation:
      return "calib/operators";
    case kExperiment:
      return "calib/experiments";
    default:
      return "calib/stations";
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  (void)signals(false);  // load the layouts once, before the first input
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const int loader = data[0] % kLoaderCount;
  const std::string path =
      ScratchDir::get().write(std::string(dir_of(loader)) + "/fuzz.yaml", data + 1, size - 1);
  try {
    run(loader, path);
  } catch (const skinaid::ConfigError&) {
    // documented: bad input is reported, not crashed on
  }
  return 0;
}
