// Checked decoding of every message type (messaging/checked.hpp): the first byte chooses the type
// (its index in AllMessages, modulo their number), the rest is the wire bytes. decode_checked
// must never throw, crash or over-allocate, and what it accepts must encode back to exactly the
// bytes it came from (Tandem's types have no field, such as a boolean, that two byte patterns
// decode to).
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <tuple>
#include <utility>

#include "fuzz_support.hpp"
#include "tandem/messaging/checked.hpp"

namespace {

using Types = tandem::messaging::AllMessages<std::tuple>;

template <class T>
void decode_and_check(const std::uint8_t* data, int size) {
  T msg{};
  if (const std::string error = tandem::messaging::decode_checked(data, size, msg);
      !error.empty()) {
    tandem::fuzz::note_refusal(error.c_str());
    return;
  }
  const std::vector<std::uint8_t> again = tandem::messaging::encode_to_vector(msg);
  if (again.size() != static_cast<std::size_t>(size) ||
      std::memcmp(again.data(), data, again.size()) != 0)
    std::abort();  // accepted bytes that do not round-trip
}

template <std::size_t... I>
void dispatch(std::size_t type, const std::uint8_t* data, int size, std::index_sequence<I...>) {
  ((type == I ? decode_and_check<std::tuple_element_t<I, Types>>(data, size) : void()), ...);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1 || size - 1 > static_cast<std::size_t>(tandem::messaging::kMaxMessageBytes))
    return 0;
  constexpr std::size_t n = std::tuple_size_v<Types>;
  dispatch(data[0] % n, data + 1, static_cast<int>(size - 1), std::make_index_sequence<n>{});
  return 0;
}
