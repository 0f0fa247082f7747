#pragma once
// Building a Model from URDF (urdfdom). Revolute, continuous, prismatic, fixed and planar joints
// are represented; fixed joints are merged into their parent body and keep their link as a frame;
// a planar joint becomes three joints <name>_x, <name>_y (prismatic) and <name>_yaw (revolute).
//
// What a URDF may hold is bounded, so that no file can exhaust the stack or the memory: the file
// at most kMaxUrdfBytes, XML elements nested at most kMaxXmlDepth deep, at most kMaxUrdfLinks
// links and kMaxUrdfDofs degrees of freedom. The tree is walked without recursion, so its depth is
// bounded by the number of links alone.
#include <cstddef>
#include <memory>
#include <string>

#include "tandem/dynamics/model.hpp"

namespace tandem::dynamics {

constexpr std::size_t kMaxUrdfBytes = 16u << 20;
constexpr int kMaxXmlDepth = 100;
constexpr int kMaxUrdfLinks = 4096;
constexpr int kMaxUrdfDofs = 1024;

/// Builds a model from a URDF file (a regular file, read_file.hpp). Throws tandem::Error naming
/// the file and the element (link, joint) at fault for malformed XML, what urdfdom refuses (it
/// logs an error), a graph of links that is not a tree (a link the child of two joints, links not
/// connected to the root), a model beyond the limits above, unsupported joints (floating, mimic),
/// invalid inertias (negative or non-finite mass, inertia not positive definite or violating the
/// triangle inequality) and invalid limits (non-finite, lower > upper, negative velocity or
/// effort, planar joints' too).
std::shared_ptr<const Model> build_model_from_urdf_file(const std::string& path);

/// The same from URDF text; `source` names it in error messages.
std::shared_ptr<const Model> build_model_from_urdf_string(const std::string& xml,
                                                          const std::string& source = "<string>");

}  // namespace tandem::dynamics
