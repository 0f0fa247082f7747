// The scenario loader (planner/scenario.hpp: load_scenario), the input in a scenarios/ folder
// beside robots/ and maps/ as config/ has it. Loading builds the robots' models and the map; it
// solves nothing.
#include <cstdint>

#include "fuzz_support.hpp"
#include "tandem/dynamics/error.hpp"
#include "tandem/planner/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    tandem::planner::load_scenario(tandem::fuzz::write_input("scenarios/input.yaml", data, size));
  } catch (const tandem::Error& e) {
    tandem::fuzz::note_refusal(e.what());
  }
  return 0;
}
