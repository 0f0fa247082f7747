#pragma once
// Schema-checked YAML reading. Every accessor knows the file and the field path, so a missing
// key, an unknown key or a value out of range throws tandem::Error saying where and what was
// expected (OCS2's silent fallback to defaults is what this avoids). A value of the wrong kind (a
// map or sequence for a number, a key that is not a name, a duplicate key) is such an error too,
// never a yaml-cpp exception, and values are quoted at most 40 bytes long.
#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cstddef>
#include <initializer_list>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace tandem::description {

/// The largest YAML file read (the shipped ones are a few kB): yaml-cpp's nodes take about 100
/// times the bytes of their text.
constexpr std::size_t kMaxYamlBytes = 1u << 20;

class YamlField {
 public:
  YamlField(YAML::Node node, std::string file, std::string path);
  /// Parses a file (a regular file of at most kMaxYamlBytes); syntax errors name the file and
  /// line.
  static YamlField load_file(const std::string& file);

  /// A required key of a map.
  YamlField operator[](const std::string& key) const;
  /// An optional key of a map.
  std::optional<YamlField> optional(const std::string& key) const;
  /// Element i of a sequence.
  YamlField at(size_t i) const;
  /// Number of elements of a sequence (throws if not a sequence).
  size_t size() const;
  /// Keys of a map in file order (throws if not a map).
  std::vector<std::string> keys() const;
  /// Throws on any key not in `allowed` (typos must not pass silently).
  void allow_keys(std::initializer_list<const char*> allowed) const;

  double as_double(double min = -std::numeric_limits<double>::infinity(),
                   double max = std::numeric_limits<double>::infinity()) const;
  int as_int(int min = std::numeric_limits<int>::min(),
             int max = std::numeric_limits<int>::max()) const;
  bool as_bool() const;
  std::string as_string() const;
  std::vector<std::string> as_string_list() const;
  /// A sequence of exactly n finite numbers.
  Eigen::VectorXd as_vector(long n) const;

  /// Throws tandem::Error "FILE: field 'PATH': MESSAGE".
  [[noreturn]] void fail(const std::string& message) const;

  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  const YAML::Node& node() const { return node_; }

 private:
  std::string describe() const;
  YAML::Node node_;
  std::string file_;
  std::string path_;
};

}  // namespace tandem::description
