// The robot YAML loader (description/robot.hpp: load_robot_description), the input next to the
// shipped robot YAMLs and URDFs so that the URDF it names is found.
#include <cstdint>

#include "fuzz_support.hpp"
#include "tandem/description/robot.hpp"
#include "tandem/dynamics/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    tandem::description::load_robot_description(
        tandem::fuzz::write_input("robots/input.yaml", data, size));
  } catch (const tandem::Error& e) {
    tandem::fuzz::note_refusal(e.what());
  }
  return 0;
}
