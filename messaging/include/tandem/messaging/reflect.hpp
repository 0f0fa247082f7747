#pragma once

#include <cstdint>
#include <string_view>

namespace tandem::messaging {

// One dimension of an array field: a constant (count empty) or the value of an earlier field.
struct Dim {
  std::string_view count;  // name of the count field; empty for a constant dimension
  std::int64_t size;       // the constant, or the count field's value in the visited message
};

// Field lists of the message types, generated from the .lcm files by tandem_lcm_reflect_gen into
// <tandem/lcmtypes/reflect/TYPE.hpp>. Every specialisation has
//   static constexpr std::string_view name;     // "tandem.robot_state_t"
//   static constexpr std::uint64_t base_hash;   // lcm-gen's hash of the struct's own fields
//   template <class M, class V> static void visit(M& msg, V&& v);
// where visit calls v(field_name, msg.field, std::array<Dim, N>{...}) for every field in wire
// order (N = 0 for a scalar) and M is the message type, const or not.
template <class T>
struct Reflect;

template <class T>
concept Message = requires {
  Reflect<T>::name;
  T::getHash();
};

}  // namespace tandem::messaging
