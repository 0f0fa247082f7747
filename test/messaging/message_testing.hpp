#pragma once

// Generic test helpers over the generated field lists: random messages, a flat field-by-field
// view for comparisons, and access to count fields by name.

#include <bit>
#include <cstdint>
#include <cstdio>
#include <random>
#include <set>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <vector>

#include <tandem/messaging/checked.hpp>

namespace tandem::messaging::testing {

using detail::IsVector;

// Calls f.template operator()<T>() for every message type.
template <class F>
void for_each_message(F&& f) {
  [&]<class... T>(std::tuple<T...>*) {
    (f.template operator()<T>(), ...);
  }(static_cast<AllMessages<std::tuple>*>(nullptr));
}

template <Message T>
std::string short_name() {
  const std::string_view name = Reflect<T>::name;
  return std::string(name.substr(name.rfind('.') + 1));
}

// The fields of T that are array counts.
template <Message T>
std::set<std::string, std::less<>> count_fields() {
  std::set<std::string, std::less<>> names;
  Reflect<T>::visit(detail::blank<T>(), [&](std::string_view, const auto&, const auto& dims) {
    for (const Dim& d : dims) {
      if (!d.count.empty()) names.emplace(d.count);
    }
  });
  return names;
}

template <Message T>
void set_integer(T& msg, std::string_view field, std::int64_t value) {
  Reflect<T>::visit(msg, [&](std::string_view name, auto& member, const auto&) {
    using M = std::remove_cvref_t<decltype(member)>;
    if constexpr (std::is_integral_v<M>) {
      if (name == field) member = static_cast<M>(value);
    }
  });
}

template <Message T>
std::int64_t get_integer(const T& msg, std::string_view field) {
  std::int64_t value = 0;
  Reflect<T>::visit(msg, [&](std::string_view name, const auto& member, const auto&) {
    if constexpr (std::is_integral_v<std::remove_cvref_t<decltype(member)>>) {
      if (name == field) value = member;
    }
  });
  return value;
}

// Random content: counts min_count..max_count and arrays sized to match; integers and
// floating-point values with random bits (NaN and infinities included: the comparison is bitwise);
// strings of any byte but NUL.
class RandomFiller {
 public:
  explicit RandomFiller(std::mt19937_64& rng, int max_count = 3, int min_count = 0)
      : rng_(rng), min_(min_count), max_(max_count) {}

  template <Message T>
  void fill(T& msg) {
    const auto counts = count_fields<T>();
    Reflect<T>::visit(msg, [&](std::string_view name, auto& member, const auto& dims) {
      if constexpr (std::tuple_size_v<std::remove_cvref_t<decltype(dims)>> == 0) {
        if (counts.contains(name)) {
          if constexpr (std::is_integral_v<std::remove_cvref_t<decltype(member)>>) {
            member = static_cast<std::remove_cvref_t<decltype(member)>>(pick(min_, max_));
          }
          return;
        }
      }
      fill_value(member, dims.data());
    });
  }

 private:
  std::int64_t pick(std::int64_t lo, std::int64_t hi) {
    return std::uniform_int_distribution<std::int64_t>(lo, hi)(rng_);
  }

  template <class V>
  void fill_value(V& value, const Dim* dims) {
    if constexpr (IsVector<V>::value) {
      value.resize(static_cast<std::size_t>(dims[0].size));
      for (auto& e : value) fill_value(e, dims + 1);
    } else if constexpr (std::is_array_v<V>) {
      for (auto& e : value) fill_value(e, dims + 1);
    } else if constexpr (std::is_same_v<V, std::string>) {
      value.resize(static_cast<std::size_t>(pick(0, 8)));
      for (char& c : value) c = static_cast<char>(pick(1, 255));
    } else if constexpr (std::is_floating_point_v<V>) {
      using Bits = std::conditional_t<sizeof(V) == 8, std::uint64_t, std::uint32_t>;
      // Half of the values plain numbers, half arbitrary bit patterns.
      value = pick(0, 1) ? static_cast<V>(std::uniform_real_distribution<double>(-1e3, 1e3)(rng_))
                         : std::bit_cast<V>(static_cast<Bits>(rng_()));
    } else if constexpr (std::is_integral_v<V>) {
      value = static_cast<V>(rng_());
    } else {
      fill(value);
    }
  }

  std::mt19937_64& rng_;
  int min_;
  int max_;
};

// Every leaf as "path=value", in wire order; floating-point values by their bits.
template <Message T>
void flatten(const T& msg, const std::string& prefix, std::vector<std::string>& out);

template <class V>
void flatten_value(const V& value, const std::string& path, std::vector<std::string>& out) {
  if constexpr (IsVector<V>::value || std::is_array_v<V>) {
    out.push_back(path + ".size=" + std::to_string(std::size(value)));
    for (std::size_t i = 0; i < std::size(value); ++i) {
      flatten_value(value[i], path + "[" + std::to_string(i) + "]", out);
    }
  } else if constexpr (std::is_same_v<V, std::string>) {
    std::string hex;
    for (const char c : value) {
      char b[4];
      std::snprintf(b, sizeof b, "%02x", static_cast<unsigned char>(c));
      hex += b;
    }
    out.push_back(path + "=\"" + hex + "\"");
  } else if constexpr (std::is_floating_point_v<V>) {
    using Bits = std::conditional_t<sizeof(V) == 8, std::uint64_t, std::uint32_t>;
    out.push_back(path + "=bits:" + std::to_string(std::bit_cast<Bits>(value)));
  } else if constexpr (std::is_integral_v<V>) {
    out.push_back(path + "=" + std::to_string(static_cast<std::int64_t>(value)));
  } else {
    flatten(value, path + ".", out);
  }
}

template <Message T>
void flatten(const T& msg, const std::string& prefix, std::vector<std::string>& out) {
  Reflect<T>::visit(msg, [&](std::string_view name, const auto& member, const auto&) {
    flatten_value(member, prefix + std::string(name), out);
  });
}

template <Message T>
std::vector<std::string> flatten(const T& msg) {
  std::vector<std::string> out;
  flatten(msg, "", out);
  return out;
}

}  // namespace tandem::messaging::testing
