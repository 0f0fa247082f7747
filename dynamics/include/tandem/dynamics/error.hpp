#pragma once
// The one exception type of Tandem. Thrown for bad input only (a URDF, YAML file, message or an
// argument of the wrong size at a public API); expected numerical outcomes are returned as
// statuses and programmer errors are assertions.
#include <stdexcept>
#include <string>

namespace tandem {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace tandem
