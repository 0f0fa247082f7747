// tandem_lcm_reflect_gen: reads .lcm files and writes, for every struct, a header with
// tandem::messaging::Reflect<T>: the fields in wire order, their array dimensions and lcm-gen's
// per-struct hash. The checked decoder walks the wire format with it, so no layout is ever
// written twice by hand; the hash lets a test prove this parser reads the files as lcm-gen does.
//
// Usage: tandem_lcm_reflect_gen OUT_ROOT FILE.lcm...
//   writes OUT_ROOT/<package path>/lcmtypes/reflect/<struct>.hpp
//
// It understands the subset of the LCM grammar Tandem uses (package, struct, const, comments) and
// refuses the rest (enum) rather than guess.
#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

const std::set<std::string> kPrimitives = {"int8_t", "int16_t", "int32_t", "int64_t", "byte",
                                           "float",  "double",  "string",  "boolean"};
const std::set<std::string> kCountTypes = {"int8_t", "int16_t", "int32_t", "int64_t"};

struct Dimension {
  bool variable = false;
  std::string size;  // the count field's name, or the constant as written (it is hashed as text)
};

struct Member {
  std::string type;  // primitive name or fully qualified struct name
  std::string name;
  std::vector<Dimension> dims;
};

struct Struct {
  std::string package;
  std::string name;
  std::vector<Member> members;
};

class Tokens {
 public:
  Tokens(std::string text, std::string file) : text_(std::move(text)), file_(std::move(file)) {}

  // Returns "" at end of input.
  std::string next() {
    skip_space_and_comments();
    if (pos_ >= text_.size()) return {};
    const char c = text_[pos_];
    if (std::strchr("{}[];,=", c) != nullptr) {
      ++pos_;
      return std::string(1, c);
    }
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !std::isspace(static_cast<unsigned char>(text_[pos_])) &&
           std::strchr("{}[];,=", text_[pos_]) == nullptr && !comment_starts_at(pos_)) {
      ++pos_;
    }
    return text_.substr(start, pos_ - start);
  }

  std::string peek() {
    const std::size_t saved = pos_;
    std::string token = next();
    pos_ = saved;
    return token;
  }

  void expect(const std::string& want) {
    const std::string got = next();
    if (got != want) fail("expected '" + want + "', found '" + got + "'");
  }

  [[noreturn]] void fail(const std::string& what) const {
    const auto line = 1 + std::count(text_.begin(), text_.begin() + static_cast<long>(pos_), '\n');
    throw std::runtime_error(file_ + ":" + std::to_string(line) + ": " + what);
  }

 private:
  bool comment_starts_at(std::size_t p) const {
    return text_.compare(p, 2, "//") == 0 || text_.compare(p, 2, "/*") == 0;
  }

  void skip_space_and_comments() {
    while (pos_ < text_.size()) {
      if (std::isspace(static_cast<unsigned char>(text_[pos_]))) {
        ++pos_;
      } else if (text_.compare(pos_, 2, "//") == 0) {
        pos_ = text_.find('\n', pos_);
        if (pos_ == std::string::npos) pos_ = text_.size();
      } else if (text_.compare(pos_, 2, "/*") == 0) {
        const std::size_t end = text_.find("*/", pos_ + 2);
        if (end == std::string::npos) fail("unterminated comment");
        pos_ = end + 2;
      } else {
        return;
      }
    }
  }

  std::string text_;
  std::string file_;
  std::size_t pos_ = 0;
};

bool is_identifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (const char c : s) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.')) return false;
  }
  return true;
}

const Member* find_member(const Struct& s, const std::string& name) {
  for (const Member& m : s.members) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

void parse_member(Tokens& t, Struct& s, const std::string& type_token) {
  std::string type = type_token;
  if (kPrimitives.count(type) == 0 && type.find('.') == std::string::npos) {
    type = s.package + "." + type;  // as lcm-gen: unqualified struct names are in this package
  }
  while (true) {
    Member m;
    m.type = type;
    m.name = t.next();
    if (!is_identifier(m.name) || m.name.find('.') != std::string::npos) {
      t.fail("bad member name '" + m.name + "'");
    }
    if (find_member(s, m.name) != nullptr) t.fail("duplicate member '" + m.name + "'");
    while (t.peek() == "[") {
      t.next();
      Dimension d;
      d.size = t.next();
      if (std::isdigit(static_cast<unsigned char>(d.size[0]))) {
        if (std::stol(d.size, nullptr, 0) <= 0) t.fail("constant array size must be > 0");
      } else {
        d.variable = true;
        const Member* count = find_member(s, d.size);
        if (count == nullptr || !count->dims.empty() || kCountTypes.count(count->type) == 0) {
          t.fail("array size '" + d.size + "' must be an integer field declared before '" + m.name +
                 "'");
        }
      }
      t.expect("]");
      m.dims.push_back(d);
    }
    s.members.push_back(m);
    const std::string sep = t.next();
    if (sep == ";") return;
    if (sep != ",") t.fail("expected ',' or ';' after '" + m.name + "'");
  }
}

Struct parse_struct(Tokens& t, const std::string& package) {
  Struct s;
  s.package = package;
  s.name = t.next();
  if (!is_identifier(s.name) || s.name.find('.') != std::string::npos) {
    t.fail("bad struct name '" + s.name + "'");
  }
  t.expect("{");
  while (true) {
    const std::string token = t.next();
    if (token == "}") break;
    if (token.empty()) t.fail("end of file inside struct " + s.name);
    if (token == "const") {  // constants are not on the wire and not in the hash
      while (t.next() != ";") {
      }
      continue;
    }
    if (token == "struct" || token == "enum") t.fail("nested " + token + " is not supported");
    if (!is_identifier(token)) t.fail("bad type '" + token + "'");
    parse_member(t, s, token);
  }
  // An empty struct has no wire bytes, so nothing would bound an array of them.
  if (s.members.empty()) t.fail("struct " + s.name + " has no fields");
  for (const Member& m : s.members) {
    if (m.type == s.package + "." + s.name) t.fail("recursive struct " + s.name);
  }
  return s;
}

std::vector<Struct> parse_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read");
  std::stringstream text;
  text << in.rdbuf();
  Tokens t(text.str(), path);
  std::string package;
  std::vector<Struct> structs;
  while (true) {
    const std::string token = t.next();
    if (token.empty()) break;
    if (token == "package") {
      package = t.next();
      if (!is_identifier(package)) t.fail("bad package name '" + package + "'");
      t.expect(";");
    } else if (token == "struct") {
      structs.push_back(parse_struct(t, package));
    } else {
      t.fail("expected 'package' or 'struct', found '" + token + "'");
    }
  }
  if (structs.empty()) throw std::runtime_error(path + ": no struct");
  return structs;
}

// lcm-gen's lcm_struct_hash(), bit for bit: the name of the struct is not hashed, the names,
// primitive types and dimensions of its members are.
std::int64_t hash_update(std::int64_t v, char c) {
  return ((v << 8) ^ (v >> 55)) + c;
}

std::int64_t hash_string_update(std::int64_t v, const std::string& s) {
  v = hash_update(v, static_cast<char>(s.size()));
  for (const char c : s) v = hash_update(v, c);
  return v;
}

std::uint64_t struct_hash(const Struct& s) {
  std::int64_t v = 0x12345678;
  for (const Member& m : s.members) {
    v = hash_string_update(v, m.name);
    if (kPrimitives.count(m.type) != 0) v = hash_string_update(v, m.type);
    v = hash_update(v, static_cast<char>(m.dims.size()));
    for (const Dimension& d : m.dims) {
      v = hash_update(v, d.variable ? 1 : 0);  // lcm-gen's LCM_CONST = 0, LCM_VAR = 1
      v = hash_string_update(v, d.size);
    }
  }
  return static_cast<std::uint64_t>(v);
}

std::string replace_all(std::string s, char from, const std::string& to) {
  std::string out;
  for (const char c : s) out += c == from ? to : std::string(1, c);
  return out;
}

std::string cpp_type(const std::string& qualified) {
  return "::" + replace_all(qualified, '.', "::");
}

std::string header_path(const std::string& qualified) {  // "tandem.pose_t" -> tandem/pose_t.hpp
  return replace_all(qualified, '.', "/") + ".hpp";
}

std::string reflect_header_path(const std::string& package, const std::string& name) {
  return replace_all(package, '.', "/") + "/lcmtypes/reflect/" + name + ".hpp";
}

std::string emit(const Struct& s, const std::string& lcm_file) {
  const std::string qualified = s.package + "." + s.name;
  std::set<std::string> nested;
  for (const Member& m : s.members) {
    if (kPrimitives.count(m.type) == 0) nested.insert(m.type);
  }
  std::ostringstream o;
  o << "// Generated by tandem_lcm_reflect_gen from " << lcm_file << ": do not edit.\n"
    << "#pragma once\n\n#include <array>\n#include <cstdint>\n#include <string_view>\n\n"
    << "#include <" << header_path(qualified) << ">\n#include <tandem/messaging/reflect.hpp>\n";
  for (const std::string& n : nested) {
    const auto dot = n.rfind('.');
    o << "#include <" << reflect_header_path(n.substr(0, dot), n.substr(dot + 1)) << ">\n";
  }
  char hash[32];
  std::snprintf(hash, sizeof hash, "0x%016llxULL", static_cast<unsigned long long>(struct_hash(s)));
  o << "\nnamespace tandem::messaging {\n\ntemplate <>\nstruct Reflect<" << cpp_type(qualified)
    << "> {\n  static constexpr std::string_view name = \"" << qualified << "\";\n"
    << "  static constexpr std::uint64_t base_hash = " << hash << ";\n\n"
    << "  template <class M, class V>\n  static void visit(M& m, V&& v) {\n";
  for (const Member& m : s.members) {
    o << "    v(\"" << m.name << "\", m." << m.name << ", std::array<Dim, " << m.dims.size()
      << ">{";
    for (std::size_t i = 0; i < m.dims.size(); ++i) {
      const Dimension& d = m.dims[i];
      o << (i ? ", " : "") << "Dim{"
        << (d.variable ? "\"" + d.size + "\", m." + d.size : "{}, " + d.size) << "}";
    }
    o << "});\n";
  }
  o << "  }\n};\n\n}  // namespace tandem::messaging\n";
  return o.str();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: tandem_lcm_reflect_gen OUT_ROOT FILE.lcm...\n";
    return 2;
  }
  try {
    const std::filesystem::path root = argv[1];
    for (int i = 2; i < argc; ++i) {
      const std::string file = argv[i];
      for (const Struct& s : parse_file(file)) {
        const std::filesystem::path out = root / reflect_header_path(s.package, s.name);
        std::filesystem::create_directories(out.parent_path());
        std::ofstream stream(out);
        stream << emit(s, std::filesystem::path(file).filename().string());
        if (!stream.flush()) throw std::runtime_error(out.string() + ": cannot write");
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "tandem_lcm_reflect_gen: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
