// The command lines' numbers and mains (tandem, tandem-sim): every bad value refused naming the
// option and the text, every exception ending main with status 2.
#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>

#include "expect_error.hpp"
#include "tandem/dynamics/error.hpp"
#include "tandem/sim/command_line.hpp"

namespace tandem::sim {
namespace {

TEST(CommandLine, NumbersAreFiniteAndWhole) {
  EXPECT_DOUBLE_EQ(parse_number("-1.5e-3", "--x"), -1.5e-3);
  for (const char* bad : {"", "x", "1.5x", "1,5", "nan", "inf", "1e999", " "})
    testing::expect_error([&] { parse_number(bad, "--x"); },
                          {"--x: '" + std::string(bad) + "' is not a number"});
}

TEST(CommandLine, IntegersAreWholeAndWithinTheirRange) {
  EXPECT_EQ(parse_integer("-42", "--n"), -42);
  EXPECT_EQ(parse_integer("9223372036854775807", "--n"), std::numeric_limits<std::int64_t>::max());
  for (const char* bad : {"", "x", "3x", "1.0", "1e3", "9223372036854775808", "0x10"})
    testing::expect_error([&] { parse_integer(bad, "--n"); },
                          {"--n: '" + std::string(bad) + "' is not an integer"});
  testing::expect_error([] { parse_integer("0", "--repeat", 1, 10); },
                        {"--repeat: 0 is out of range [1, 10]"});
  testing::expect_error([] { parse_integer("-1", "--seed", 0, 4294967295); },
                        {"--seed: -1 is out of range [0, 4294967295]"});
}

TEST(CommandLine, MainEndsEveryExceptionWithStatusTwo) {
  EXPECT_EQ(guarded_main("p", [] { return 1; }), 1);
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(guarded_main("p", []() -> int { throw Error("file.yaml: field 'x': bad"); }), 2);
  EXPECT_EQ(guarded_main("p", []() -> int { throw std::runtime_error("other"); }), 2);
  EXPECT_EQ(guarded_main("p", []() -> int { throw 42; }), 2);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(),
            "p: file.yaml: field 'x': bad\np: other\np: an unknown exception\n");
}

}  // namespace
}  // namespace tandem::sim
