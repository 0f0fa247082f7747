#include "tandem/sim/command_line.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "tandem/dynamics/error.hpp"

namespace tandem::sim {

double parse_number(const std::string& text, const std::string& option) {
  char* end = nullptr;
  const double x = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || !std::isfinite(x))
    throw Error(option + ": '" + text + "' is not a number");
  return x;
}

std::int64_t parse_integer(const std::string& text, const std::string& option, std::int64_t min,
                           std::int64_t max) {
  char* end = nullptr;
  errno = 0;
  const long long x = std::strtoll(text.c_str(), &end, 10);
  if (end == text.c_str() || *end != '\0' || errno == ERANGE)
    throw Error(option + ": '" + text + "' is not an integer");
  if (x < min || x > max)
    throw Error(option + ": " + text + " is out of range [" + std::to_string(min) + ", " +
                std::to_string(max) + "]");
  return x;
}

}  // namespace tandem::sim
