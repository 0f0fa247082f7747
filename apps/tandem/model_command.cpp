#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "tandem/description/robot.hpp"
#include "tandem/dynamics/error.hpp"
#include "tandem/dynamics/urdf.hpp"

namespace tandem::cli {
namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

void print_model(const dynamics::Model& model) {
  std::printf("model '%s' (%s): %d DOF, total mass %.3f kg\n", model.name().c_str(),
              model.source().c_str(), model.nq(), model.total_mass());
  std::printf("  %-3s %-22s %-10s %-18s %12s %12s %10s %10s %9s\n", "#", "joint", "type", "parent",
              "lower", "upper", "velocity", "effort", "mass[kg]");
  for (int i = 0; i < model.nq(); ++i) {
    const auto& j = model.joint(i);
    const char* type = j.type == dynamics::JointType::kPrismatic ? "prismatic"
                       : j.continuous                            ? "continuous"
                                                                 : "revolute";
    const std::string parent = j.parent < 0 ? "world" : model.joint(j.parent).name;
    std::printf("  %-3d %-22s %-10s %-18s %12.4f %12.4f %10.3f %10.1f %9.3f\n", i, j.name.c_str(),
                type, parent.c_str(), j.lower, j.upper, j.velocity_limit, j.effort_limit,
                model.inertias()[static_cast<size_t>(i)].mass);
  }
  std::printf("  frames (%zu):", model.frames().size());
  for (const auto& f : model.frames()) std::printf(" %s", f.name.c_str());
  std::printf("\n");
}

}  // namespace

void print_model_file(const std::string& file) {
  if (ends_with(file, ".yaml") || ends_with(file, ".yml")) {
    const auto robot = description::load_robot_description(file);
    std::printf("robot '%s' (%s)\n", robot.name.c_str(), file.c_str());
    print_model(*robot.model);
    std::printf("  TCP frames:");
    for (int f : robot.tcp_frames) std::printf(" %s", robot.model->frame(f).name.c_str());
    std::printf("\n  acceleration limits:");
    for (int j = 0; j < robot.model->nv(); ++j) std::printf(" %.3g", robot.acceleration_limits[j]);
    size_t spheres = 0;
    for (const auto& g : robot.collision.self_groups) spheres += g.spheres.size();
    std::printf("\n  self-collision: %zu groups, %zu spheres, %zu checked group pairs\n",
                robot.collision.self_groups.size(), spheres, robot.collision.self_pairs.size());
    std::printf("  inter-robot: %zu groups\n", robot.collision.inter_robot_groups.size());
    return;
  }
  print_model(*dynamics::build_model_from_urdf_file(file));
}

int model_command(const Args& args) {
  if (args.size() != 1) {
    std::cerr << "usage: tandem model FILE.urdf|FILE.yaml\n";
    return 2;
  }
  print_model_file(args[0]);
  return 0;
}

}  // namespace tandem::cli
