#pragma once

// Checked encoding and decoding of Tandem's LCM messages.
//
// Messages come from the network, and lcm-gen 1.3.1's C++ decode trusts the counts it reads: a
// negative count makes std::vector::resize throw, a huge one allocates up to 16 GiB before the
// truncation is noticed, a string length of 0 throws, and a reused object keeps stale elements
// where a count is 0. Its encode indexes vectors with the count fields, so a count larger than
// its vector reads out of bounds.
//
// decode_checked() therefore first walks the bytes with the message's schema and only then lets
// the generated code decode, into a fresh object. The schema is not written by hand:
// tandem_lcm_reflect_gen turns each .lcm file into a Reflect<T> field list at build time (see
// reflect.hpp), and the walk and the in-memory checks are generic over it. A test compares the
// fingerprint computed from those field lists with lcm-gen's, so the two cannot drift apart.

#include <array>
#include <cstdint>
#include <cstring>
#include <exception>
#include <iterator>
#include <stdexcept>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include <tandem/lcmtypes/all.hpp>
#include <tandem/messaging/reflect.hpp>

namespace tandem::messaging {

// The largest message decode_checked() accepts and encode_to_vector() produces by default. It
// bounds what a hostile message can make a receiver allocate: every array must fit in the bytes
// that remain (an outer dimension in the message's size), so a decoded message takes at most
// about 32 bytes of memory per wire byte (a test checks this for every type).
inline constexpr int kMaxMessageBytes = 16 * 1024 * 1024;

// Decodes one message of type T from data[0, size). Returns "" and sets out on success; otherwise
// returns what was wrong (naming the type and field) and leaves out untouched. Never throws for
// malformed input and never allocates much more than the message could hold.
template <Message T>
std::string decode_checked(const void* data, int size, T& out, int max_bytes = kMaxMessageBytes);

// Checks a message before it is encoded: every count field non-negative and equal to the size of
// its vectors, no NUL inside a string (the wire format ends strings at the first NUL), and the
// encoded size within max_bytes. Returns "" if the message can be encoded faithfully.
template <Message T>
std::string validate(const T& msg, int max_bytes = kMaxMessageBytes);

// Encodes a message with its fingerprint. Throws std::invalid_argument with validate()'s message
// if the message is inconsistent, instead of letting the generated encode read out of bounds.
template <Message T>
std::vector<std::uint8_t> encode_to_vector(const T& msg, int max_bytes = kMaxMessageBytes);

// Returns "" when every string of a (decoded) message is at most max_bytes long, else names the
// first that is not: a receiver's own bound on names and ids, tighter than the message's size.
template <Message T>
std::string check_string_lengths(const T& msg, std::size_t max_bytes);

// What a receiver accepts: a message's size and the length of each of its strings.
struct DecodeLimits {
  int max_bytes = kMaxMessageBytes;
  std::size_t max_string_bytes = static_cast<std::size_t>(kMaxMessageBytes);
};

// T's fingerprint computed from the generated field lists as lcm-gen computes it; equal to
// T::getHash() when tandem_lcm_reflect_gen read the .lcm file as lcm-gen did.
template <Message T>
std::uint64_t reflected_fingerprint();

namespace detail {

// The path to the field being checked and the first error, for the wire walk and validate().
class Report {
 public:
  explicit Report(std::string_view type) : type_(type) {}
  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }

  void push(std::string_view field, std::int64_t index = -1) { path_.push_back({field, index}); }
  void pop() { path_.pop_back(); }

  // "robots[1].waypoints[0]" + "." + field; the current path alone for an empty field.
  std::string where(std::string_view field) const;
  // Keeps the first error only: later ones are consequences.
  void fail(const std::string& what);

 private:
  struct Step {
    std::string_view field;
    std::int64_t index;
  };
  std::string_view type_;
  std::vector<Step> path_;
  std::string error_;
};

// Integer fields read so far in one struct: the values of its counts.
using Counts = std::vector<std::pair<std::string_view, std::int64_t>>;

// A cursor over the wire bytes that refuses to read past the end.
class Wire : public Report {
 public:
  Wire(const void* data, int size, std::string_view type);
  std::int64_t remaining() const { return size_ - pos_; }

  bool fingerprint(std::uint64_t expected);
  bool integer(std::string_view field, int width, std::int64_t& value);
  bool skip(std::string_view field, std::int64_t bytes);
  bool string(std::string_view field);
  bool end();
  bool enter();  // a depth limit, in case a recursive type ever slips through
  void leave() { --depth_; }

  std::int64_t count(const Counts& counts, std::string_view name);
  // Rejects negative counts and arrays that cannot fit in what remains, before anything is
  // allocated: leaf_size is the smallest wire size of one element.
  bool check_dims(std::string_view field, const Dim* dims, const std::int64_t* n, std::size_t k,
                  std::int64_t leaf_size);

 private:
  const std::uint8_t* data_;
  std::int64_t size_;
  std::int64_t pos_ = 0;
  int depth_ = 0;
};

template <class T>
struct Leaf {
  using type = T;
};
template <class T, class A>
struct Leaf<std::vector<T, A>> : Leaf<T> {};
template <class T, std::size_t N>
struct Leaf<T[N]> : Leaf<T> {};
// The element type of a field: double for double, std::vector<std::vector<double>> or double[3].
template <class T>
using leaf_t = typename Leaf<std::remove_cvref_t<T>>::type;

template <class T>
struct IsVector : std::false_type {};
template <class T, class A>
struct IsVector<std::vector<T, A>> : std::true_type {};

// lcm-gen maps every primitive but string to the arithmetic C++ type of its wire size.
template <class L>
constexpr bool kFixedSize = std::is_arithmetic_v<L>;

// A default message whose visit yields the field types and the constant dimensions.
template <Message T>
const T& blank() {
  static const T msg{};
  return msg;
}

template <Message T>
std::int64_t min_wire_size();

template <class L>
std::int64_t min_leaf_size() {
  if constexpr (std::is_same_v<L, std::string>) {
    return 5;  // int32 length, then at least the NUL
  } else if constexpr (kFixedSize<L>) {
    return sizeof(L);
  } else {
    return min_wire_size<L>();
  }
}

// Wire size of T without fingerprint when every variable count is 0.
template <Message T>
std::int64_t min_wire_size() {
  static const std::int64_t size = [] {
    std::int64_t total = 0;
    Reflect<T>::visit(blank<T>(), [&](std::string_view, const auto& member, const auto& dims) {
      std::int64_t n = 1;
      for (const Dim& d : dims) n = d.count.empty() ? n * d.size : 0;
      total += n * min_leaf_size<leaf_t<decltype(member)>>();
    });
    return total;
  }();
  return size;
}

template <Message T>
void walk(Wire& w);

template <class L>
void walk_one(Wire& w, std::string_view field) {
  if constexpr (std::is_same_v<L, std::string>) {
    w.string(field);
  } else {
    if (!field.empty()) w.push(field);
    walk<L>(w);
    if (!field.empty()) w.pop();
  }
}

template <class L, std::size_t K>
void walk_level(Wire& w, std::string_view field, const std::array<std::int64_t, K>& n,
                std::size_t level) {
  for (std::int64_t i = 0; i < n[level] && w.ok(); ++i) {
    w.push(level == 0 ? field : std::string_view{}, i);
    if (level + 1 < K) {
      walk_level<L>(w, field, n, level + 1);
    } else {
      walk_one<L>(w, {});
    }
    w.pop();
  }
}

template <Message T>
void walk(Wire& w) {
  if (!w.enter()) return;
  Counts counts;
  Reflect<T>::visit(blank<T>(), [&](std::string_view name, const auto& member, const auto& dims) {
    if (!w.ok()) return;
    using L = leaf_t<decltype(member)>;
    constexpr std::size_t k = std::tuple_size_v<std::remove_cvref_t<decltype(dims)>>;
    if constexpr (k == 0) {
      if constexpr (std::is_integral_v<L>) {
        std::int64_t value = 0;
        if (w.integer(name, sizeof(L), value)) counts.emplace_back(name, value);
      } else if constexpr (kFixedSize<L>) {
        w.skip(name, sizeof(L));
      } else {
        walk_one<L>(w, name);
      }
    } else {
      std::array<std::int64_t, k> n{};
      for (std::size_t i = 0; i < k; ++i) {
        n[i] = dims[i].count.empty() ? dims[i].size : w.count(counts, dims[i].count);
      }
      if (!w.ok() || !w.check_dims(name, dims.data(), n.data(), k, min_leaf_size<L>())) return;
      if constexpr (kFixedSize<L>) {
        std::int64_t elements = 1;
        for (const std::int64_t e : n) elements *= e;  // fits: check_dims bounded it by the size
        w.skip(name, elements * static_cast<std::int64_t>(sizeof(L)));
      } else {
        walk_level<L>(w, name, n, 0);
      }
    }
  });
  w.leave();
}

std::string describe_size_mismatch(const Report& r, std::string_view field, std::size_t actual,
                                   const Dim& dim);

template <Message T>
void check(const T& msg, Report& r, std::int64_t& bytes);

// One level of a field: a vector sized by dims[0], a C array, or a leaf.
template <class V>
void check_value(const V& value, std::string_view field, const Dim* dims, Report& r,
                 std::int64_t& bytes) {
  if constexpr (IsVector<V>::value || std::is_array_v<V>) {
    if constexpr (IsVector<V>::value) {
      if (value.size() != static_cast<std::uint64_t>(dims[0].size)) {
        return r.fail(describe_size_mismatch(r, field, value.size(), dims[0]));
      }
    }
    using E = std::remove_cvref_t<decltype(value[0])>;
    if constexpr (kFixedSize<E>) {
      bytes += static_cast<std::int64_t>(sizeof(value[0]) * std::size(value));
    } else {
      for (std::size_t i = 0; i < std::size(value) && r.ok(); ++i) {
        r.push(field, static_cast<std::int64_t>(i));
        check_value(value[i], {}, dims + 1, r, bytes);
        r.pop();
      }
    }
  } else if constexpr (std::is_same_v<V, std::string>) {
    if (std::memchr(value.data(), '\0', value.size()) != nullptr) {
      return r.fail("field " + r.where(field) + " contains a NUL byte");
    }
    bytes += 5 + static_cast<std::int64_t>(value.size());
  } else if constexpr (kFixedSize<V>) {
    bytes += sizeof(V);
  } else {
    if (!field.empty()) r.push(field);
    check(value, r, bytes);
    if (!field.empty()) r.pop();
  }
}

template <Message T>
void check(const T& msg, Report& r, std::int64_t& bytes) {
  Reflect<T>::visit(msg, [&](std::string_view name, const auto& member, const auto& dims) {
    if (!r.ok()) return;
    for (const Dim& d : dims) {
      if (d.size < 0) {
        return r.fail("field " + r.where(d.count) + " = " + std::to_string(d.size) +
                      " is negative");
      }
    }
    check_value(member, name, dims.data(), r, bytes);
  });
}

// Encoded size (with fingerprint) if msg is consistent, else -1 with the error in r.
template <Message T>
std::int64_t checked_encoded_size(const T& msg, Report& r, int max_bytes) {
  std::int64_t bytes = 8;
  check(msg, r, bytes);
  if (r.ok() && bytes > max_bytes) {
    r.fail("message of " + std::to_string(bytes) + " bytes exceeds the limit of " +
           std::to_string(max_bytes) + " bytes");
  }
  return r.ok() ? bytes : -1;
}

std::string prefixed(std::string_view type, const std::string& what);

template <Message T>
void check_strings(const T& msg, Report& r, std::size_t max_bytes);

template <class V>
void check_strings_of(const V& value, std::string_view field, Report& r, std::size_t max_bytes) {
  if constexpr (IsVector<V>::value || std::is_array_v<V>) {
    if constexpr (!kFixedSize<std::remove_cvref_t<decltype(value[0])>>) {
      for (std::size_t i = 0; i < std::size(value) && r.ok(); ++i) {
        r.push(field, static_cast<std::int64_t>(i));
        check_strings_of(value[i], {}, r, max_bytes);
        r.pop();
      }
    }
  } else if constexpr (std::is_same_v<V, std::string>) {
    if (value.size() > max_bytes) {
      r.fail("field " + r.where(field) + " is a string of " + std::to_string(value.size()) +
             " bytes, more than the limit of " + std::to_string(max_bytes));
    }
  } else if constexpr (!kFixedSize<V>) {
    if (!field.empty()) r.push(field);
    check_strings(value, r, max_bytes);
    if (!field.empty()) r.pop();
  }
}

template <Message T>
void check_strings(const T& msg, Report& r, std::size_t max_bytes) {
  Reflect<T>::visit(msg, [&](std::string_view name, const auto& member, const auto&) {
    if (r.ok()) check_strings_of(member, name, r, max_bytes);
  });
}

}  // namespace detail

template <Message T>
std::string check_string_lengths(const T& msg, std::size_t max_bytes) {
  detail::Report r(Reflect<T>::name);
  detail::check_strings(msg, r, max_bytes);
  return r.error();
}

template <Message T>
std::string validate(const T& msg, int max_bytes) {
  detail::Report r(Reflect<T>::name);
  detail::checked_encoded_size(msg, r, max_bytes);
  return r.error();
}

template <Message T>
std::vector<std::uint8_t> encode_to_vector(const T& msg, int max_bytes) {
  detail::Report r(Reflect<T>::name);
  const std::int64_t size = detail::checked_encoded_size(msg, r, max_bytes);
  if (!r.ok()) throw std::invalid_argument(r.error());
  // The generated size and encode agree with the field lists once the message is consistent.
  if (msg.getEncodedSize() != size) {
    throw std::logic_error(detail::prefixed(Reflect<T>::name, "lcm-gen's size disagrees"));
  }
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(size));
  if (msg.encode(buf.data(), 0, static_cast<int>(size)) != size) {
    throw std::logic_error(detail::prefixed(Reflect<T>::name, "lcm-gen's encode failed"));
  }
  return buf;
}

template <Message T>
std::string decode_checked(const void* data, int size, T& out, int max_bytes) {
  constexpr std::string_view type = Reflect<T>::name;
  if (size < 0 || (data == nullptr && size > 0)) {
    return detail::prefixed(type, "invalid buffer of " + std::to_string(size) + " bytes");
  }
  if (size > max_bytes) {
    return detail::prefixed(type, "message of " + std::to_string(size) +
                                      " bytes exceeds the limit of " + std::to_string(max_bytes) +
                                      " bytes");
  }
  detail::Wire w(data, size, type);
  if (w.fingerprint(static_cast<std::uint64_t>(T::getHash()))) detail::walk<T>(w);
  if (w.ok()) w.end();
  if (!w.ok()) return w.error();

  // The bytes are well-formed for T; decode into a fresh object (see the top of this file).
  T msg{};
  int decoded = -1;
  try {
    decoded = msg.decode(data, 0, size);
  } catch (const std::exception& e) {
    return detail::prefixed(type, std::string("generated decode threw: ") + e.what());
  }
  if (decoded != size) {
    return detail::prefixed(type, "generated decode read " + std::to_string(decoded) + " of " +
                                      std::to_string(size) + " bytes");
  }
  if (std::string error = validate(msg, max_bytes); !error.empty()) return error;
  out = std::move(msg);
  return {};
}

template <Message T>
std::uint64_t reflected_fingerprint() {
  // As lcm-gen's _computeHash: the struct's own hash plus that of every struct-typed field,
  // rotated left by one.
  std::uint64_t hash = Reflect<T>::base_hash;
  Reflect<T>::visit(detail::blank<T>(), [&](std::string_view, const auto& member, const auto&) {
    using L = detail::leaf_t<decltype(member)>;
    if constexpr (!std::is_same_v<L, std::string> && !detail::kFixedSize<L>) {
      hash += reflected_fingerprint<L>();
    }
  });
  return (hash << 1) + (hash >> 63);
}

}  // namespace tandem::messaging
