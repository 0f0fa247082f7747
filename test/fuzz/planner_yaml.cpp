// The planner YAML loader (planner/daemon.hpp: load_planner_config), the input in a planner/
// folder beside robots/ as config/ has it.
#include <cstdint>

#include "fuzz_support.hpp"
#include "tandem/dynamics/error.hpp"
#include "tandem/planner/daemon.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    tandem::planner::load_planner_config(
        tandem::fuzz::write_input("planner/input.yaml", data, size));
  } catch (const tandem::Error& e) {
    tandem::fuzz::note_refusal(e.what());
  }
  return 0;
}
