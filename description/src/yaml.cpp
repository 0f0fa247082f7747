#include "tandem/description/yaml.hpp"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "tandem/dynamics/error.hpp"

namespace tandem::description {

YamlField::YamlField(YAML::Node node, std::string file, std::string path)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {}

YamlField YamlField::load_file(const std::string& file) {
  // A directory or device would make the stream throw std::ios_base::failure, or read forever.
  std::error_code ec;
  const auto status = std::filesystem::status(file, ec);
  if (std::filesystem::exists(status) && !std::filesystem::is_regular_file(status))
    throw Error(file + ": not a regular file");
  try {
    return YamlField(YAML::LoadFile(file), file, "");
  } catch (const YAML::BadFile&) {
    throw Error(file + ": cannot open YAML file");
  } catch (const YAML::Exception& e) {
    throw Error(file + ": invalid YAML: " + e.what());
  }
}

void YamlField::fail(const std::string& message) const {
  throw Error(file_ + ": field '" + (path_.empty() ? std::string("<root>") : path_) +
              "': " + message);
}

std::string YamlField::describe() const {
  if (!node_.IsDefined() || node_.IsNull()) return "nothing";
  if (node_.IsMap()) return "a map";
  if (node_.IsSequence()) return "a sequence";
  return "'" + node_.Scalar() + "'";
}

YamlField YamlField::operator[](const std::string& key) const {
  auto child = optional(key);
  if (!child) fail("missing required key '" + key + "'");
  return *child;
}

std::optional<YamlField> YamlField::optional(const std::string& key) const {
  if (!node_.IsMap()) fail("expected a map with key '" + key + "', got " + describe());
  const YAML::Node child = node_[key];
  if (!child.IsDefined()) return std::nullopt;
  return YamlField(child, file_, path_.empty() ? key : path_ + "." + key);
}

YamlField YamlField::at(size_t i) const {
  if (!node_.IsSequence()) fail("expected a sequence, got " + describe());
  if (i >= node_.size()) fail("index " + std::to_string(i) + " out of range");
  return YamlField(node_[i], file_, path_ + "[" + std::to_string(i) + "]");
}

size_t YamlField::size() const {
  if (!node_.IsSequence()) fail("expected a sequence, got " + describe());
  return node_.size();
}

std::vector<std::string> YamlField::keys() const {
  if (!node_.IsMap()) fail("expected a map, got " + describe());
  std::vector<std::string> out;
  for (const auto& kv : node_) {
    // A map, sequence or null as key ("? [a, b]", "~") would make yaml-cpp throw its own exception.
    if (!kv.first.IsScalar())
      fail("a key is " + YamlField(kv.first, file_, path_).describe() + ", expected a string");
    out.push_back(kv.first.Scalar());
  }
  return out;
}

void YamlField::allow_keys(std::initializer_list<const char*> allowed) const {
  for (const auto& key : keys()) {
    bool ok = false;
    for (const char* a : allowed) ok |= key == a;
    if (!ok) {
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      fail("unknown key '" + key + "' (allowed: " + list + ")");
    }
  }
}

double YamlField::as_double(double min, double max) const {
  double v = 0.0;
  if (!node_.IsScalar() || !YAML::convert<double>::decode(node_, v) || !std::isfinite(v))
    fail("expected a finite number, got " + describe());
  if (v < min || v > max) {
    std::ostringstream s;
    s << "value " << v << " out of range [" << min << ", " << max << "]";
    fail(s.str());
  }
  return v;
}

int YamlField::as_int(int min, int max) const {
  int v = 0;
  if (!node_.IsScalar() || !YAML::convert<int>::decode(node_, v))
    fail("expected an integer, got " + describe());
  if (v < min || v > max)
    fail("value " + std::to_string(v) + " out of range [" + std::to_string(min) + ", " +
         std::to_string(max) + "]");
  return v;
}

bool YamlField::as_bool() const {
  bool v = false;
  if (!node_.IsScalar() || !YAML::convert<bool>::decode(node_, v))
    fail("expected true or false, got " + describe());
  return v;
}

std::string YamlField::as_string() const {
  if (!node_.IsScalar() || node_.Scalar().empty())
    fail("expected a non-empty string, got " + describe());
  return node_.Scalar();
}

std::vector<std::string> YamlField::as_string_list() const {
  std::vector<std::string> out;
  for (size_t i = 0; i < size(); ++i) out.push_back(at(i).as_string());
  return out;
}

Eigen::VectorXd YamlField::as_vector(long n) const {
  if (static_cast<long>(size()) != n)
    fail("expected " + std::to_string(n) + " numbers, got " + std::to_string(size()));
  Eigen::VectorXd v(n);
  for (long i = 0; i < n; ++i) v[i] = at(static_cast<size_t>(i)).as_double();
  return v;
}

}  // namespace tandem::description
