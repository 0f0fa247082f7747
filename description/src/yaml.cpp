#include "tandem/description/yaml.hpp"

#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include "tandem/dynamics/error.hpp"
#include "tandem/dynamics/read_file.hpp"

namespace tandem::description {
namespace {

// A value from the file as a message quotes it: at most 40 bytes, control bytes escaped.
std::string quoted(const std::string& text) {
  constexpr std::size_t kShown = 40;
  std::string out = "'";
  for (std::size_t i = 0; i < text.size() && i < kShown; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x20 || c == 0x7F) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02X", c);
      out += hex;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out + (text.size() > kShown ? "...'" : "'");
}

std::string kind(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsMap()) return "a map";
  if (node.IsSequence()) return "a sequence";
  return quoted(node.Scalar());
}

}  // namespace

YamlField::YamlField(YAML::Node node, std::string file, std::string path)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {}

YamlField YamlField::load_file(const std::string& file) {
  const std::string text = read_regular_file(file, kMaxYamlBytes, "YAML file");
  try {
    return YamlField(YAML::Load(text), file, "");
  } catch (const YAML::Exception& e) {
    throw Error(file + ": invalid YAML: " + e.what());
  }
}

void YamlField::fail(const std::string& message) const {
  throw Error(file_ + ": field '" + (path_.empty() ? std::string("<root>") : path_) +
              "': " + message);
}

std::string YamlField::describe() const {
  if (path_.empty() && (!node_.IsDefined() || node_.IsNull())) return "nothing (an empty file?)";
  return kind(node_);
}

YamlField YamlField::operator[](const std::string& key) const {
  auto child = optional(key);
  if (!child) fail("missing required key " + quoted(key));
  return *child;
}

std::optional<YamlField> YamlField::optional(const std::string& key) const {
  if (!node_.IsMap()) fail("expected a map with key " + quoted(key) + ", got " + describe());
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
  std::set<std::string> seen;
  for (const auto& kv : node_) {
    if (!kv.first.IsScalar()) fail("a key is " + kind(kv.first) + ", expected a name");
    if (!seen.insert(kv.first.Scalar()).second) fail("duplicate key " + quoted(kv.first.Scalar()));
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
      fail("unknown key " + quoted(key) + " (allowed: " + list + ")");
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
