#pragma once
// Building a Model from URDF (urdfdom). Revolute, continuous, prismatic, fixed and planar joints
// are represented; fixed joints are merged into their parent body and keep their link as a frame;
// a planar joint becomes three joints <name>_x, <name>_y (prismatic) and <name>_yaw (revolute).
#include <memory>
#include <string>

#include "tandem/dynamics/model.hpp"

namespace tandem::dynamics {

/// Builds a model from a URDF file. Throws tandem::Error naming the file and the element
/// (link, joint) at fault for malformed XML, unsupported joints (floating, mimic) or invalid
/// inertias (negative mass, inertia not positive definite or violating the triangle inequality).
std::shared_ptr<const Model> build_model_from_urdf_file(const std::string& path);

/// The same from URDF text; `source` names it in error messages.
std::shared_ptr<const Model> build_model_from_urdf_string(const std::string& xml,
                                                          const std::string& source = "<string>");

}  // namespace tandem::dynamics
