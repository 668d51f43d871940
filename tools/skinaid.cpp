// skinaid: one program, subcommands in cmd_*.cpp.
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "skinaid/core/diagnostics.hpp"

namespace skinaid::tools {

std::string calib_dir() {
  if (const char* env = std::getenv("SKINAID_CALIB_DIR"); env && *env) return env;
  std::error_code ec;
  if (std::filesystem::is_directory(SKINAID_DEFAULT_CALIB_DIR, ec))
    return SKINAID_DEFAULT_CALIB_DIR;
  return SKINAID_INSTALLED_CALIB_DIR;
}

void make_directories(const std::string& path) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) throw std::runtime_error("cannot create directory " + path + ": " + ec.message());
}

std::vector<double> parse_list(const std::string& text) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  int index = 0;
  while (std::getline(ss, item, ',')) {
    ++index;
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    while (used < item.size() && std::isspace(static_cast<unsigned char>(item[used]))) ++used;
    if (item.empty() || used != item.size() || !std::isfinite(v)) {
      throw std::invalid_argument("item " + std::to_string(index) + " '" + item +
                                  "' is not a finite number");
    }
    out.push_back(v);
  }
  return out;
}

}  // namespace skinaid::tools

int main(int argc, char** argv) {
  CLI::App app{"skinaid: adaptive skin-based aid for tele-assistance (Stoelen et al. 2016)"};
  app.require_subcommand(1);
  skinaid::tools::add_model_commands(app);
  skinaid::tools::add_skin_commands(app);
  skinaid::tools::add_sensor_commands(app);
  skinaid::tools::add_audio_commands(app);
  skinaid::tools::add_replay_command(app);
  skinaid::tools::add_scene_commands(app);
  skinaid::tools::add_simulate_command(app);
  skinaid::tools::add_experiment_command(app);
  skinaid::tools::add_perceive_command(app);
  skinaid::tools::add_servo_command(app);
  skinaid::tools::add_calibrate_commands(app);
  skinaid::tools::add_hw_commands(app);
  skinaid::tools::add_security_commands(app);
  skinaid::tools::add_station_commands(app);
  skinaid::tools::add_soak_command(app);
  skinaid::tools::add_report_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const skinaid::ConfigError& e) {
    std::cerr << "skinaid: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "skinaid: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
