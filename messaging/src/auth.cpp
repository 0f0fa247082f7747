#include "tandem/messaging/auth.hpp"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>

#include <cctype>
#include <stdexcept>

namespace tandem::messaging {
namespace {

constexpr std::string_view kDomain = "tandem.signed_goal_t";
constexpr std::size_t kMinKeyBytes = 16;

// What the MAC covers: the domain, utime big-endian, the goal's bytes.
std::vector<std::uint8_t> signed_bytes(std::int64_t utime, const std::vector<std::uint8_t>& goal) {
  std::vector<std::uint8_t> data(kDomain.begin(), kDomain.end());
  for (int shift = 56; shift >= 0; shift -= 8)
    data.push_back(static_cast<std::uint8_t>(static_cast<std::uint64_t>(utime) >> shift));
  data.insert(data.end(), goal.begin(), goal.end());
  return data;
}

}  // namespace

Mac hmac_sha256(const std::vector<std::uint8_t>& key, const std::vector<std::uint8_t>& data) {
  Mac mac{};
  unsigned length = 0;
  if (HMAC(EVP_sha256(), key.data(), static_cast<int>(key.size()), data.data(), data.size(),
           mac.data(), &length) == nullptr ||
      length != mac.size())
    throw std::runtime_error("OpenSSL's HMAC-SHA-256 failed");
  return mac;
}

std::string parse_key(std::string_view text, std::vector<std::uint8_t>& key) {
  std::vector<std::uint8_t> bytes;
  int high = -1;
  for (const char c : text) {
    if (std::isspace(static_cast<unsigned char>(c))) continue;
    if (!std::isxdigit(static_cast<unsigned char>(c)))
      return "the key must be hex digits (openssl rand -hex 32), found another character";
    const int v = std::isdigit(static_cast<unsigned char>(c))
                      ? c - '0'
                      : std::tolower(static_cast<unsigned char>(c)) - 'a' + 10;
    if (high < 0) {
      high = v;
    } else {
      bytes.push_back(static_cast<std::uint8_t>(high * 16 + v));
      high = -1;
    }
  }
  if (high >= 0) return "the key has an odd number of hex digits";
  if (bytes.size() < kMinKeyBytes)
    return "the key has " + std::to_string(bytes.size()) + " bytes, at least " +
           std::to_string(kMinKeyBytes) + " are needed (openssl rand -hex 32)";
  key = std::move(bytes);
  return "";
}

tandem::signed_goal_t sign_goal(const tandem::goal_t& goal, std::int64_t utime,
                                const std::vector<std::uint8_t>& key) {
  tandem::signed_goal_t msg{};
  msg.utime = utime;
  msg.goal = encode_to_vector(goal);
  msg.num_bytes = static_cast<std::int32_t>(msg.goal.size());
  const Mac mac = hmac_sha256(key, signed_bytes(utime, msg.goal));
  std::copy(mac.begin(), mac.end(), msg.mac);
  return msg;
}

std::string open_signed_goal(const tandem::signed_goal_t& msg, const std::vector<std::uint8_t>& key,
                             const DecodeLimits& limits, tandem::goal_t& goal) {
  const Mac mac = hmac_sha256(key, signed_bytes(msg.utime, msg.goal));
  if (CRYPTO_memcmp(mac.data(), msg.mac, mac.size()) != 0)
    return "signed_goal_t.mac: not the MAC of this goal under the planner's key";
  tandem::goal_t decoded{};
  std::string error =
      decode_checked(msg.goal.data(), static_cast<int>(msg.goal.size()), decoded, limits.max_bytes);
  if (error.empty()) error = check_string_lengths(decoded, limits.max_string_bytes);
  if (!error.empty()) return "signed_goal_t.goal: " + error;
  goal = std::move(decoded);
  return "";
}

}  // namespace tandem::messaging
