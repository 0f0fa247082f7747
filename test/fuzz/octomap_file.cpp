// An OctoMap .bt or .ot file as a scenario names it (planner/obstacle_map.hpp:
// load_obstacle_map), with the daemon's voxel limit: the default one (20 M) is bounded, but a
// 76-byte file reaches it and takes a minute under ASan, which would stall every fuzzing job.
#include <cstdint>

#include "fuzz_support.hpp"
#include "octomap_check.hpp"
#include "tandem/dynamics/error.hpp"
#include "tandem/planner/replanner.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string file = tandem::fuzz::write_input("maps_input.bt", data, size);
  try {
    tandem::fuzz::check_obstacle_map(
        *tandem::planner::load_obstacle_map(file, tandem::planner::ReplannerSettings{}.maps));
  } catch (const tandem::Error& e) {
    tandem::fuzz::note_refusal(e.what());
  }
  return 0;
}
