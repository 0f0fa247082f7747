// An octomap_t as the daemon receives it (planner/obstacle_map.hpp: obstacle_map_from_message):
// the input is the message's data, an OctoMap .bt or .ot file's bytes; the other fields are made
// to agree with it (binary from its first line, resolution from its 'res' line) so that the tree
// reader and the map build are reached, with the daemon's default limits and a self filter ball.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "fuzz_support.hpp"
#include "octomap_check.hpp"
#include "tandem/dynamics/error.hpp"
#include "tandem/planner/replanner.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  tandem::octomap_t msg{};
  msg.utime = 1;
  msg.frame = "world";
  msg.id = "OcTree";
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  msg.binary = bytes.starts_with("# Octomap OcTree binary file") ? 1 : 0;
  msg.resolution = 0.05;
  if (const std::size_t res = bytes.find("\nres "); res != std::string_view::npos)
    msg.resolution = std::strtod(std::string(bytes.substr(res + 5, 32)).c_str(), nullptr);
  msg.data.assign(data, data + size);
  msg.num_bytes = static_cast<std::int32_t>(size);
  tandem::planner::SelfFilter filter;
  filter.balls.push_back({Eigen::Vector3d(0.5, 0.0, 1.0), 0.3});
  try {
    tandem::fuzz::check_obstacle_map(*tandem::planner::obstacle_map_from_message(
        msg, tandem::planner::ReplannerSettings{}.maps, filter));
  } catch (const tandem::Error& e) {
    tandem::fuzz::note_refusal(e.what());
  }
  return 0;
}
