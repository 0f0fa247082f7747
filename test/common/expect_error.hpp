#pragma once
// Checks that a call throws tandem::Error with a message that says what is wrong.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "tandem/dynamics/error.hpp"

namespace tandem::testing {

/// Expects f() to throw tandem::Error whose message contains every fragment.
template <typename F>
void expect_error(F f, const std::vector<std::string>& fragments) {
  try {
    f();
    ADD_FAILURE() << "expected an error containing '" << fragments.front() << "'";
  } catch (const Error& e) {
    for (const auto& fragment : fragments)
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

}  // namespace tandem::testing
