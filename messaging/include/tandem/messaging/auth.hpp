#pragma once
// Signed goals: a goal_t wrapped in a signed_goal_t with an HMAC-SHA-256 (OpenSSL) under a key the
// sender and the planner share, so that a process on the network without the key cannot command
// the robots. The MAC covers the goal's encoded bytes as sent and the signing time, which the
// receiver checks against replays (PlannerDaemon: later than the last goal it took, within a
// window of its own clock).
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "tandem/goal_t.hpp"
#include "tandem/messaging/checked.hpp"
#include "tandem/signed_goal_t.hpp"

namespace tandem::messaging {

using Mac = std::array<std::uint8_t, 32>;

/// HMAC-SHA-256 of `data` under `key`.
Mac hmac_sha256(const std::vector<std::uint8_t>& key, const std::vector<std::uint8_t>& data);

/// The key of a key file's text: hex digits, two a byte, whitespace ignored (`openssl rand -hex
/// 32`), at least 16 bytes. Returns "" and sets key, or says what is wrong.
std::string parse_key(std::string_view text, std::vector<std::uint8_t>& key);

/// `goal` signed at `utime` (us, the signer's wall clock) with `key`.
tandem::signed_goal_t sign_goal(const tandem::goal_t& goal, std::int64_t utime,
                                const std::vector<std::uint8_t>& key);

/// Checks msg's MAC under `key` (in constant time) and decodes its goal within `limits`: "" and
/// the goal in `goal`, or what is wrong. The replay check (utime) is the receiver's.
std::string open_signed_goal(const tandem::signed_goal_t& msg, const std::vector<std::uint8_t>& key,
                             const DecodeLimits& limits, tandem::goal_t& goal);

}  // namespace tandem::messaging
