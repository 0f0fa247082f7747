#pragma once
// Message fields quoted in status messages and logs. A field comes from the network: quoted
// whole, a long one makes a status larger than the encoder takes, and control bytes in it would
// reach a terminal. quote() bounds and escapes it.
#include <cstddef>
#include <string>
#include <string_view>

namespace tandem::messaging {

/// The most of a field quote() shows by default, in bytes.
inline constexpr std::size_t kQuotedBytes = 64;

/// `text` in single quotes, its bytes outside printable ASCII (and the quote and backslash) as
/// \xNN; beyond `max_bytes` of it, "..." and its length in bytes follow the quote:
/// quote("robot_a") is 'robot_a', a 16 MiB id 'xxxx...' (16777216 bytes).
std::string quote(std::string_view text, std::size_t max_bytes = kQuotedBytes);

}  // namespace tandem::messaging
