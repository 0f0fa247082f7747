#include <tandem/messaging/checked.hpp>

#include <cinttypes>
#include <cstdio>
#include <limits>

namespace tandem::messaging::detail {

namespace {

constexpr int kMaxDepth = 32;  // Tandem's types nest 4 deep

std::int64_t saturating_mul(std::int64_t a, std::int64_t b) {  // for a, b >= 0
  constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
  return (a != 0 && b > kMax / a) ? kMax : a * b;
}

std::string hex(std::uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "0x%016" PRIx64, v);
  return buf;
}

}  // namespace

std::string prefixed(std::string_view type, const std::string& what) {
  std::string out(type);
  out += ": ";
  out += what;
  return out;
}

std::string Report::where(std::string_view field) const {
  std::string out;
  for (const Step& s : path_) {
    if (!s.field.empty()) {
      if (!out.empty()) out += '.';
      out += s.field;
    }
    if (s.index >= 0) out += "[" + std::to_string(s.index) + "]";
  }
  if (!field.empty()) {
    if (!out.empty()) out += '.';
    out += field;
  }
  return out;
}

void Report::fail(const std::string& what) {
  if (ok()) error_ = prefixed(type_, what);
}

std::string describe_size_mismatch(const Report& r, std::string_view field, std::size_t actual,
                                   const Dim& dim) {
  std::string out = "field " + r.where(field) + " has " + std::to_string(actual) + " elements but ";
  if (dim.count.empty()) return out + "the type fixes " + std::to_string(dim.size);
  return out + std::string(dim.count) + " = " + std::to_string(dim.size);
}

Wire::Wire(const void* data, int size, std::string_view type)
    : Report(type), data_(static_cast<const std::uint8_t*>(data)), size_(size) {}

bool Wire::fingerprint(std::uint64_t expected) {
  std::int64_t got = 0;
  if (!integer("fingerprint", 8, got)) return false;
  if (static_cast<std::uint64_t>(got) != expected) {
    fail("wrong fingerprint " + hex(static_cast<std::uint64_t>(got)) + ", expected " +
         hex(expected) + " (another type, or another version of this one)");
    return false;
  }
  return true;
}

bool Wire::skip(std::string_view field, std::int64_t bytes) {
  if (bytes > remaining()) {
    fail("truncated: field " + where(field) + " needs " + std::to_string(bytes) +
         " bytes at offset " + std::to_string(pos_) + ", " + std::to_string(remaining()) +
         " remain");
    return false;
  }
  pos_ += bytes;
  return true;
}

bool Wire::integer(std::string_view field, int width, std::int64_t& value) {
  const std::int64_t at = pos_;
  if (!skip(field, width)) return false;
  std::uint64_t v = 0;
  for (int i = 0; i < width; ++i) v = (v << 8) | data_[at + i];
  // Sign-extend from width bytes; LCM integers are two's complement, big-endian.
  if (width < 8 && (v >> (8 * width - 1)) != 0) v |= ~std::uint64_t{0} << (8 * width);
  value = static_cast<std::int64_t>(v);
  return true;
}

bool Wire::string(std::string_view field) {
  std::int64_t length = 0;
  if (!integer(field, 4, length)) return false;
  if (length < 1) {
    // The length counts the terminating NUL; lcm-gen's decode throws on 0 and misreads < 0.
    fail("field " + where(field) + " has string length " + std::to_string(length) +
         " (at least 1: the NUL)");
    return false;
  }
  const std::int64_t at = pos_;
  if (!skip(field, length)) return false;
  const auto* s = data_ + at;
  if (s[length - 1] != 0) {
    fail("field " + where(field) + " is not NUL-terminated");
    return false;
  }
  // Other languages' decoders would cut the string at an inner NUL and C++'s would not.
  if (std::memchr(s, 0, static_cast<std::size_t>(length - 1)) != nullptr) {
    fail("field " + where(field) + " contains a NUL byte");
    return false;
  }
  return true;
}

bool Wire::end() {
  if (pos_ != size_) {
    fail(std::to_string(size_ - pos_) + " trailing bytes after the message (at offset " +
         std::to_string(pos_) + " of " + std::to_string(size_) + ")");
    return false;
  }
  return true;
}

bool Wire::enter() {
  if (++depth_ > kMaxDepth) {
    fail("nested more than " + std::to_string(kMaxDepth) + " levels deep");
    return false;
  }
  return true;
}

std::int64_t Wire::count(const Counts& counts, std::string_view name) {
  for (const auto& [field, value] : counts) {
    if (field == name) return value;
  }
  fail("count field " + where(name) + " not read before its array");  // generator guarantees it
  return 0;
}

bool Wire::check_dims(std::string_view field, const Dim* dims, const std::int64_t* n, std::size_t k,
                      std::int64_t leaf_size) {
  std::string shape = where(field);
  for (std::size_t i = 0; i < k; ++i) {
    if (n[i] < 0) {
      fail("field " + where(dims[i].count) + " = " + std::to_string(n[i]) + " is negative");
      return false;
    }
    shape += "[";
    shape += dims[i].count.empty() ? std::to_string(n[i])
                                   : std::string(dims[i].count) + " = " + std::to_string(n[i]);
    shape += "]";
  }
  std::int64_t bytes = leaf_size;
  for (std::size_t i = 0; i < k; ++i) bytes = saturating_mul(bytes, n[i]);
  if (bytes > remaining()) {
    fail("truncated or count too large: field " + shape + " needs at least " +
         std::to_string(bytes) + " bytes but only " + std::to_string(remaining()) + " remain");
    return false;
  }
  // With an inner dimension of 0 the bytes prove nothing, yet the outer vectors are allocated.
  std::int64_t outer = 1;
  for (std::size_t i = 0; i + 1 < k; ++i) {
    outer = saturating_mul(outer, n[i]);
    if (outer > size_) {
      fail("field " + shape + " has more elements than the message has bytes");
      return false;
    }
  }
  return true;
}

}  // namespace tandem::messaging::detail
