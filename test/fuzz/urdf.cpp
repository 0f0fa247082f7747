// The URDF loader (dynamics/urdf.hpp: build_model_from_urdf_string), then the algorithms on what
// it built: a model it accepts must place, differentiate and invert at a state within its limits.
#include <algorithm>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "tandem/dynamics/aba.hpp"
#include "tandem/dynamics/error.hpp"
#include "tandem/dynamics/kinematics.hpp"
#include "tandem/dynamics/rnea.hpp"
#include "tandem/dynamics/urdf.hpp"
#include "tandem/dynamics/workspace.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::shared_ptr<const tandem::dynamics::Model> model;
  try {
    model = tandem::dynamics::build_model_from_urdf_string(
        std::string(reinterpret_cast<const char*>(data), size), "input.urdf");
  } catch (const tandem::Error& e) {
    tandem::fuzz::note_refusal(e.what());
    return 0;
  }
  using namespace tandem::dynamics;
  Workspace ws(*model);
  // 0 moved into the limits (a slider's range may exclude it).
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(model->nq())
                                .cwiseMax(model->lower_limits())
                                .cwiseMin(model->upper_limits());
  const Eigen::VectorXd qd = Eigen::VectorXd::Constant(model->nv(), 0.1);
  forward_kinematics(*model, ws, q);
  for (int f = 0; f < static_cast<int>(model->frames().size()); ++f)
    frame_jacobian(*model, ws, f, ReferenceFrame::kLocalWorldAligned);
  const Eigen::VectorXd tau = rnea(*model, ws, q, qd, Eigen::VectorXd::Zero(model->nv()));
  crba(*model, ws, q);
  aba(*model, ws, q, qd, tau);
  return 0;
}
