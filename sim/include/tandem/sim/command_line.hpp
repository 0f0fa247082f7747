#pragma once
// The command lines of tandem and tandem-sim: their numbers are parsed here, so that "x", "3x",
// "1e999" or a count out of range is refused naming the option and the text (never read as 0 or
// left to an exception nobody catches), and their mains end every error alike: one line on
// stderr and exit status 2 (0: done, 1: the run failed, 2: bad input or usage).
#include <cstdint>
#include <iostream>
#include <limits>
#include <string>

namespace tandem::sim {

/// A finite number. Throws tandem::Error "OPTION: 'TEXT' is not a number".
double parse_number(const std::string& text, const std::string& option);

/// A decimal integer in [min, max]. Throws tandem::Error "OPTION: 'TEXT' is not an integer"
/// (with the range when it is one, but outside it).
std::int64_t parse_integer(const std::string& text, const std::string& option,
                           std::int64_t min = std::numeric_limits<std::int64_t>::min(),
                           std::int64_t max = std::numeric_limits<std::int64_t>::max());

/// What a program's main returns: body's status, or 2 after "PROGRAM: MESSAGE" on stderr for
/// any exception (tandem::Error names the file, field or argument at fault).
template <typename Body>
int guarded_main(const std::string& program, Body&& body) noexcept {
  try {
    return body();
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << "\n";
  } catch (...) {
    std::cerr << program << ": an unknown exception\n";
  }
  return 2;
}

}  // namespace tandem::sim
