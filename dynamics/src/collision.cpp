#include "tandem/dynamics/collision.hpp"

namespace tandem::dynamics {

bool same_or_adjacent_bodies(const Model& model, int frame_a, int frame_b) {
  const int a = model.frame(frame_a).body, b = model.frame(frame_b).body;
  if (a == b) return true;
  if (a >= 0 && model.joint(a).parent == b) return true;
  return b >= 0 && model.joint(b).parent == a;
}

}  // namespace tandem::dynamics
