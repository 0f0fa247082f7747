// An OctoMap .bt or .ot file as a scenario names it (planner/obstacle_map.hpp:
// load_obstacle_map), with the default limits.
#include <cstdint>

#include "fuzz_support.hpp"
#include "octomap_check.hpp"
#include "tandem/dynamics/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string file = tandem::fuzz::write_input("maps_input.bt", data, size);
  try {
    tandem::fuzz::check_obstacle_map(*tandem::planner::load_obstacle_map(file));
  } catch (const tandem::Error&) {
  }
  return 0;
}
