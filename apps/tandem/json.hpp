#pragma once
// Writing JSON at full precision (numbers with 17 significant digits), so that another library
// or solver reads exactly the numbers Tandem used.
#include <Eigen/Core>
#include <cstdio>
#include <string>

namespace tandem::cli::json {

inline void number(std::FILE* f, double v) {
  if (std::isfinite(v))
    std::fprintf(f, "%.17g", v);
  else
    std::fprintf(f, "null");  // JSON has no infinity: an unbounded limit
}

/// A string, escaped: quotes, backslashes and control characters (names come from files).
inline void string(std::FILE* f, const std::string& s) {
  std::fputc('"', f);
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\')
      std::fprintf(f, "\\%c", c);
    else if (u < 0x20 || u == 0x7F)
      std::fprintf(f, "\\u%04x", u);
    else
      std::fputc(c, f);
  }
  std::fputc('"', f);
}

inline void vector(std::FILE* f, const Eigen::Ref<const Eigen::VectorXd>& v) {
  std::fputc('[', f);
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (i) std::fputc(',', f);
    number(f, v[i]);
  }
  std::fputc(']', f);
}

/// Row after row.
inline void matrix(std::FILE* f, const Eigen::Ref<const Eigen::MatrixXd>& m) {
  std::fputc('[', f);
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    if (r) std::fputc(',', f);
    vector(f, m.row(r).transpose());
  }
  std::fputc(']', f);
}

}  // namespace tandem::cli::json
