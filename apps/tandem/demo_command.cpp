#include <cstdio>
#include <iostream>

#include "commands.hpp"

namespace tandem::cli {

// Until the planner lands, the demo shows what is built: both robots loaded from their URDF and
// YAML and printed.
int demo_command(const Args& args) {
  std::string config = TANDEM_CONFIG_DIR;
  for (size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--config" && i + 1 < args.size()) {
      config = args[++i];
    } else {
      std::cerr << "usage: tandem demo [--config DIR]\n";
      return 2;
    }
  }
  for (const char* robot : {"robot_a", "robot_b"}) {
    print_model_file(config + "/robots/" + robot + ".yaml");
    std::printf("\n");
  }
  return 0;
}

}  // namespace tandem::cli
