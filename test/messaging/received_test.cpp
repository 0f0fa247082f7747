// What a receiver does with hostile input: fields quoted with a bound and escaped, strings beyond
// a length limit refused by path, subscriptions that keep their callbacks' exceptions out of
// LCM's C code, and signed goals (HMAC-SHA-256) that only the key's holder can make.
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include <tandem/messaging/auth.hpp>
#include <tandem/messaging/checked_subscriber.hpp>
#include <tandem/messaging/quote.hpp>

namespace tandem::messaging {
namespace {

TEST(Quote, BoundsAndEscapesAField) {
  EXPECT_EQ(quote("robot_a"), "'robot_a'");
  EXPECT_EQ(quote(""), "''");
  EXPECT_EQ(quote(std::string("a'b\\c\n\x01\xff", 8)), "'a\\x27b\\x5cc\\x0a\\x01\\xff'");
  const std::string huge(16u << 20, 'x');
  const std::string q = quote(huge);
  EXPECT_EQ(q, "'" + std::string(kQuotedBytes, 'x') + "...' (16777216 bytes)");
  EXPECT_EQ(quote("abcdef", 3), "'abc...' (6 bytes)");
  // Every byte escaped takes four: the bound is on the field's bytes shown.
  EXPECT_LE(quote(std::string(1000, '\x07')).size(), 4 * kQuotedBytes + 32);
}

TEST(CheckStringLengths, NamesTheFirstStringBeyondTheLimit) {
  tandem::goal_t g{};
  g.num_robots = 1;
  g.robots.resize(1);
  g.robots[0].robot_id = "robot_a";
  g.robots[0].num_waypoints = 1;
  g.robots[0].waypoints.resize(1);
  g.robots[0].waypoints[0].num_poses = 2;
  g.robots[0].waypoints[0].poses.resize(2);
  g.robots[0].waypoints[0].poses[0].frame = "tool0";
  g.robots[0].waypoints[0].poses[1].frame = std::string(300, 'f');
  EXPECT_EQ(check_string_lengths(g, 300), "");
  const std::string e = check_string_lengths(g, 256);
  EXPECT_NE(e.find("robots[0].waypoints[0].poses[1].frame is a string of 300 bytes, more than "
                   "the limit of 256"),
            std::string::npos)
      << e;
  tandem::robot_state_t s{};
  s.robot_id = std::string(17, 'r');
  EXPECT_NE(check_string_lengths(s, 16).find("robot_id"), std::string::npos);
}

TEST(CheckedSubscriber, RefusesBeyondItsLimitsAndKeepsExceptionsInside) {
  lcm::LCM lcm("memq://");
  std::vector<std::string> errors;
  int delivered = 0;
  CheckedSubscriber<tandem::robot_state_t> sub(
      lcm, "S",
      [&](const tandem::robot_state_t& m, const std::string&) {
        ++delivered;
        if (m.robot_id == "throw") throw std::runtime_error("the handler failed");
      },
      [&](const std::string& e, const std::string&) { errors.push_back(e); },
      DecodeLimits{1000, 8});
  auto send = [&](const tandem::robot_state_t& m) {
    const std::vector<std::uint8_t> bytes = encode_to_vector(m);
    lcm.publish("S", bytes.data(), static_cast<unsigned>(bytes.size()));
    while (lcm.handleTimeout(0) > 0) {
    }
  };
  tandem::robot_state_t m{};
  m.robot_id = "robot_a";
  send(m);
  EXPECT_EQ(delivered, 1);
  m.robot_id = "robot_a_long";
  send(m);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("robot_id is a string of 12 bytes"), std::string::npos) << errors[0];
  m.robot_id = "r";
  m.num_joints = 100;
  m.joint_names.assign(100, "j");
  m.q.assign(100, 0.0);
  m.qd = m.tau = m.q;
  send(m);
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_NE(errors[1].find("exceeds the limit of 1000 bytes"), std::string::npos) << errors[1];
  tandem::robot_state_t t{};
  t.robot_id = "throw";
  send(t);  // would end the process if it went through LCM's C code
  ASSERT_EQ(errors.size(), 3u);
  EXPECT_NE(errors[2].find("handling it threw: the handler failed"), std::string::npos);
}

tandem::goal_t small_goal(int64_t id) {
  tandem::goal_t g{};
  g.utime = 5;
  g.goal_id = id;
  g.command = tandem::goal_t::GOAL;
  return g;
}

TEST(SignedGoal, OnlyTheKeysHolderMakesAGoalThatOpens) {
  const std::vector<std::uint8_t> key(32, 7), other(32, 8);
  const tandem::signed_goal_t s = sign_goal(small_goal(3), 1'700'000'000'000'000, key);
  tandem::goal_t g{};
  EXPECT_EQ(open_signed_goal(s, key, {}, g), "");
  EXPECT_EQ(g.goal_id, 3);
  EXPECT_NE(open_signed_goal(s, other, {}, g).find("not the MAC"), std::string::npos);
  for (const int field : {0, 1, 2}) {
    tandem::signed_goal_t t = s;
    if (field == 0) t.utime += 1;  // signed at another time
    if (field == 1) t.goal[t.goal.size() - 1] ^= 0x10;
    if (field == 2) t.mac[31] ^= 1;
    EXPECT_NE(open_signed_goal(t, key, {}, g).find("not the MAC"), std::string::npos) << field;
  }
  // Signed bytes that are no goal_t: refused after the MAC, by checked decoding.
  tandem::signed_goal_t junk = s;
  junk.goal.assign(12, 0xab);
  junk.num_bytes = 12;
  const std::vector<std::uint8_t> data = [&] {
    std::vector<std::uint8_t> d(std::begin("tandem.signed_goal_t"),
                                std::end("tandem.signed_goal_t") - 1);
    for (int shift = 56; shift >= 0; shift -= 8)
      d.push_back(static_cast<std::uint8_t>(static_cast<std::uint64_t>(junk.utime) >> shift));
    d.insert(d.end(), junk.goal.begin(), junk.goal.end());
    return d;
  }();
  const Mac mac = hmac_sha256(key, data);
  std::copy(mac.begin(), mac.end(), junk.mac);
  EXPECT_NE(open_signed_goal(junk, key, {}, g).find("signed_goal_t.goal: tandem.goal_t"),
            std::string::npos);
}

TEST(SignedGoal, HmacSha256IsRfc4231s) {
  // RFC 4231, test case 2: key "Jefe", data "what do ya want for nothing?".
  const std::string k = "Jefe", d = "what do ya want for nothing?";
  const Mac mac = hmac_sha256({k.begin(), k.end()}, {d.begin(), d.end()});
  std::string hex;
  for (const std::uint8_t b : mac) {
    static const char* digits = "0123456789abcdef";
    hex += digits[b >> 4];
    hex += digits[b & 15];
  }
  EXPECT_EQ(hex, "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843");
}

TEST(SignedGoal, KeysAreHexOfAtLeast16Bytes) {
  std::vector<std::uint8_t> key;
  EXPECT_EQ(parse_key("00112233445566778899aabbccddeeff\n", key), "");
  EXPECT_EQ(key.size(), 16u);
  EXPECT_EQ(key[15], 0xff);
  EXPECT_EQ(parse_key(" 00 11 22 33 44 55 66 77\n88 99 AA BB CC DD EE FF ", key), "");
  EXPECT_EQ(key[10], 0xaa);
  EXPECT_NE(parse_key("0011", key).find("at least 16"), std::string::npos);
  EXPECT_NE(parse_key("001", key).find("odd number"), std::string::npos);
  EXPECT_NE(parse_key("zz112233445566778899aabbccddeeff", key).find("hex digits"),
            std::string::npos);
}

}  // namespace
}  // namespace tandem::messaging
