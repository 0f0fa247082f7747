#pragma once
// Always-on argument checks at public APIs (Drake's DRAKE_THROW_UNLESS): a wrong size is bad
// input from the caller, so it throws tandem::Error naming the argument, never asserts.
#include <string>

#include "tandem/dynamics/error.hpp"

namespace tandem {

inline void check_size(const char* function, const char* argument, long actual, long expected) {
  if (actual != expected) {
    throw Error(std::string(function) + ": argument '" + argument + "' has size " +
                std::to_string(actual) + ", expected " + std::to_string(expected));
  }
}

}  // namespace tandem
