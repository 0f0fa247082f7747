// Round trips and malformed input for every message type, through the generic field lists.
#include <chrono>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <tandem/messaging/checked.hpp>

#include "allocation_probe.hpp"
#include "message_testing.hpp"

namespace tandem::messaging {
namespace {

using testing::count_fields;
using testing::flatten;
using testing::for_each_message;
using testing::get_integer;
using testing::RandomFiller;
using testing::set_integer;
using testing::short_name;

constexpr int kMessagesPerType = 40;

template <Message T>
T random_message(std::mt19937_64& rng, int max_count = 3) {
  T msg{};
  RandomFiller(rng, max_count).fill(msg);
  return msg;
}

// lcm-gen's encode without our checks, into a buffer of the given size; for building malformed
// bytes. Only safe when no count exceeds its vector.
template <Message T>
std::vector<std::uint8_t> raw_encode(const T& msg, int capacity) {
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(capacity));
  const int n = msg.encode(buf.data(), 0, capacity);
  EXPECT_EQ(n, capacity) << Reflect<T>::name;
  return buf;
}

std::size_t first_difference(const std::vector<std::uint8_t>& a,
                             const std::vector<std::uint8_t>& b) {
  std::size_t at = 0;
  while (at < a.size() && at < b.size() && a[at] == b[at]) ++at;
  return at;
}

void write_int32(std::vector<std::uint8_t>& bytes, std::size_t at, std::int32_t value) {
  const auto v = static_cast<std::uint32_t>(value);
  for (std::size_t b = 0; b < 4; ++b)
    bytes.at(at + b) = static_cast<std::uint8_t>(v >> (24 - 8 * b));
}

std::string decode_error_of(const auto& bytes, auto& out) {
  return decode_checked(bytes.data(), static_cast<int>(bytes.size()), out);
}

TEST(CheckedDecode, FingerprintOfFieldListsMatchesLcmGen) {
  for_each_message([]<class T>() {
    EXPECT_EQ(reflected_fingerprint<T>(), static_cast<std::uint64_t>(T::getHash()))
        << Reflect<T>::name
        << ": tandem_lcm_reflect_gen and lcm-gen read the .lcm file differently";
  });
}

// What kMaxMessageBytes promises: an element costs at most 32 bytes of memory per wire byte it
// needs at least (a std::string 32 per 5, an outer std::vector 24 per byte of message).
TEST(CheckedDecode, MemoryPerWireByteIsBounded) {
  for_each_message([]<class T>() {
    EXPECT_LE(sizeof(T), 32 * static_cast<std::size_t>(detail::min_wire_size<T>()))
        << Reflect<T>::name;
  });
  EXPECT_LE(sizeof(std::string), 32u * 5u);
  EXPECT_LE(sizeof(std::vector<double>), 32u);
}

TEST(CheckedDecode, RandomRoundTripFieldByField) {
  std::mt19937_64 rng(20240611);
  for_each_message([&]<class T>() {
    SCOPED_TRACE(Reflect<T>::name);
    for (int i = 0; i < kMessagesPerType; ++i) {
      const T sent = random_message<T>(rng);
      ASSERT_EQ(validate(sent), "");
      const std::vector<std::uint8_t> bytes = encode_to_vector(sent);
      T received{};
      ASSERT_EQ(decode_error_of(bytes, received), "");
      const auto a = flatten(sent);
      const auto b = flatten(received);
      ASSERT_EQ(a.size(), b.size());
      for (std::size_t f = 0; f < a.size(); ++f) ASSERT_EQ(a[f], b[f]);
      EXPECT_EQ(encode_to_vector(received), bytes);
    }
  });
}

TEST(CheckedDecode, EveryTruncationIsRejected) {
  std::mt19937_64 rng(7);
  for_each_message([&]<class T>() {
    SCOPED_TRACE(Reflect<T>::name);
    for (int i = 0; i < 5; ++i) {
      const std::vector<std::uint8_t> bytes = encode_to_vector(random_message<T>(rng));
      T out = random_message<T>(rng);
      const auto before = flatten(out);
      for (std::size_t len = 0; len < bytes.size(); ++len) {
        const std::string error = decode_checked(bytes.data(), static_cast<int>(len), out);
        ASSERT_NE(error, "") << "accepted " << len << " of " << bytes.size() << " bytes";
        ASSERT_EQ(error.rfind(std::string(Reflect<T>::name) + ": ", 0), 0u) << error;
      }
      EXPECT_EQ(flatten(out), before) << "a failed decode changed its output";
    }
  });
}

TEST(CheckedDecode, WrongFingerprintIsRejected) {
  std::mt19937_64 rng(11);
  for_each_message([&]<class T>() {
    SCOPED_TRACE(Reflect<T>::name);
    const std::vector<std::uint8_t> good = encode_to_vector(random_message<T>(rng));
    for (int byte = 0; byte < 8; ++byte) {
      std::vector<std::uint8_t> bad = good;
      bad[static_cast<std::size_t>(byte)] ^= 0x10;
      T out{};
      EXPECT_NE(decode_error_of(bad, out).find("wrong fingerprint"), std::string::npos);
    }
  });
  // Another type's bytes.
  tandem::heartbeat_t beat{};
  beat.process = "planner";
  tandem::robot_state_t state{};
  EXPECT_NE(decode_error_of(encode_to_vector(beat), state).find("wrong fingerprint"),
            std::string::npos);
}

TEST(CheckedDecode, TrailingBytesAreRejected) {
  std::mt19937_64 rng(13);
  for_each_message([&]<class T>() {
    SCOPED_TRACE(Reflect<T>::name);
    std::vector<std::uint8_t> bytes = encode_to_vector(random_message<T>(rng));
    for (int extra = 1; extra <= 3; ++extra) {
      bytes.push_back(0);
      T out{};
      EXPECT_NE(decode_error_of(bytes, out).find("trailing bytes"), std::string::npos);
    }
  });
}

// A message whose counts are all 0 except `field`, encoded by lcm-gen with `field` = value.
// Safe: with every vector empty lcm-gen's encode reads no element whatever the counts.
template <Message T>
std::vector<std::uint8_t> bytes_with_count(std::string_view field, std::int64_t value) {
  T msg{};
  const int size = msg.getEncodedSize();
  set_integer(msg, field, value);
  return raw_encode(msg, size);
}

TEST(CheckedDecode, NegativeCountsAreRejected) {
  for_each_message([&]<class T>() {
    for (const std::string& field : count_fields<T>()) {
      SCOPED_TRACE(std::string(Reflect<T>::name) + "." + field);
      const auto bytes = bytes_with_count<T>(field, -3);
      T out{};
      // lcm-gen's own decode would throw std::length_error from std::vector::resize here.
      EXPECT_EQ(decode_error_of(bytes, out),
                std::string(Reflect<T>::name) + ": field " + field + " = -3 is negative");
    }
  });
}

TEST(CheckedDecode, HugeCountsAreRejectedQuicklyWithoutAllocating) {
  {  // the probe sees allocations
    tandem::testing::reset_largest_allocation();
    const std::vector<double> big(1 << 17);
    ASSERT_GE(tandem::testing::largest_allocation(), big.size() * sizeof(double));
  }
  for_each_message([&]<class T>() {
    for (const std::string& field : count_fields<T>()) {
      SCOPED_TRACE(std::string(Reflect<T>::name) + "." + field);
      // Find the count's bytes by encoding two values, then write a huge count there.
      auto bytes = bytes_with_count<T>(field, 0);
      const std::size_t at = first_difference(bytes, bytes_with_count<T>(field, -1));
      ASSERT_LE(at + 4, bytes.size());
      for (const std::int32_t huge : {std::numeric_limits<std::int32_t>::max(), 1 << 20}) {
        write_int32(bytes, at, huge);
        T out{};
        tandem::testing::reset_largest_allocation();
        const auto start = std::chrono::steady_clock::now();
        const std::string error = decode_error_of(bytes, out);
        const auto elapsed = std::chrono::steady_clock::now() - start;
        EXPECT_NE(error.find(field + " = " + std::to_string(huge)), std::string::npos) << error;
        EXPECT_NE(error.find("remain"), std::string::npos) << error;
        EXPECT_LT(tandem::testing::largest_allocation(), 4096u);
        EXPECT_LT(elapsed, std::chrono::milliseconds(50));
      }
    }
  });
}

TEST(CheckedDecode, NestedCountErrorsNameTheirPath) {
  tandem::goal_t goal{};
  goal.num_robots = 2;
  goal.robots.resize(2);
  goal.robots[1].num_waypoints = 1;
  goal.robots[1].waypoints.resize(1);
  const int size = goal.getEncodedSize();
  goal.robots[1].waypoints[0].num_poses = -1;  // no poses either way: lcm-gen encodes none
  const auto bytes = raw_encode(goal, size);
  tandem::goal_t out{};
  EXPECT_EQ(decode_error_of(bytes, out),
            "tandem.goal_t: field robots[1].waypoints[0].num_poses = -1 is negative");

  // lcm-gen's encode would read the empty t for a positive count: mark with -1, then patch.
  tandem::trajectory_t plan{};
  plan.num_robots = 1;
  plan.robots.resize(1);
  const int plan_size = plan.getEncodedSize();
  auto plan_bytes = raw_encode(plan, plan_size);
  plan.robots[0].num_knots = -1;
  const std::size_t at = first_difference(plan_bytes, raw_encode(plan, plan_size));
  write_int32(plan_bytes, at, 1000000);
  tandem::trajectory_t plan_out{};
  EXPECT_EQ(decode_error_of(plan_bytes, plan_out),
            "tandem.trajectory_t: truncated or count too large: field robots[0].t[num_knots = "
            "1000000] needs at least 8000000 bytes but only 0 remain");
}

TEST(CheckedDecode, MalformedStringsAreRejected) {
  tandem::heartbeat_t beat{};
  beat.process = "sim";
  const std::vector<std::uint8_t> good = encode_to_vector(beat);
  const std::size_t length_at = 8 + 8;  // fingerprint, utime
  auto with_length = [&](std::int32_t length) {
    std::vector<std::uint8_t> bytes = good;
    write_int32(bytes, length_at, length);
    return bytes;
  };
  tandem::heartbeat_t out{};
  // lcm-gen's decode would throw std::length_error on 0 (it assigns length - 1 characters).
  EXPECT_NE(decode_error_of(with_length(0), out).find("string length 0"), std::string::npos);
  EXPECT_NE(decode_error_of(with_length(-5), out).find("string length -5"), std::string::npos);
  EXPECT_NE(decode_error_of(with_length(1 << 30), out).find("truncated"), std::string::npos);

  std::vector<std::uint8_t> unterminated = good;
  unterminated[length_at + 4 + 3] = 'x';  // "sim\0" -> "simx"
  EXPECT_NE(decode_error_of(unterminated, out).find("not NUL-terminated"), std::string::npos);
  std::vector<std::uint8_t> inner_nul = good;
  inner_nul[length_at + 4 + 1] = 0;  // "s\0m\0"
  EXPECT_EQ(decode_error_of(inner_nul, out),
            "tandem.heartbeat_t: field process contains a NUL byte");
}

TEST(CheckedDecode, OversizedMessagesAreRejected) {
  tandem::octomap_t map{};
  map.num_bytes = 2000;
  map.data.assign(2000, 0xab);
  const std::vector<std::uint8_t> bytes = encode_to_vector(map);
  tandem::octomap_t out{};
  EXPECT_EQ(decode_checked(bytes.data(), static_cast<int>(bytes.size()), out, 1000),
            "tandem.octomap_t: message of " + std::to_string(bytes.size()) +
                " bytes exceeds the limit of 1000 bytes");
  EXPECT_THROW(encode_to_vector(map, 1000), std::invalid_argument);
  EXPECT_EQ(decode_checked(bytes.data(), -1, out), "tandem.octomap_t: invalid buffer of -1 bytes");
}

// lcm-gen's encode trusts the count fields: a count above its vector's size reads out of bounds,
// one below silently drops elements, a negative one writes a message no receiver accepts.
// encode_to_vector() refuses all three, naming the field; validate() says why without throwing.
TEST(CheckedDecode, CountsThatDisagreeWithTheirVectorsAreNotEncoded) {
  std::mt19937_64 rng(17);
  for_each_message([&]<class T>() {
    for (const std::string& field : count_fields<T>()) {
      SCOPED_TRACE(std::string(Reflect<T>::name) + "." + field);
      T msg{};
      RandomFiller(rng, 3, 1).fill(msg);  // every count at least 1
      for (const std::int64_t delta : {+1, -1}) {
        T bad = msg;
        const std::int64_t count = get_integer(bad, field);
        set_integer(bad, field, count + delta);
        const std::string error = validate(bad);
        EXPECT_NE(error.find(field + " = " + std::to_string(count + delta)), std::string::npos)
            << error;
        EXPECT_NE(error.find("elements but"), std::string::npos) << error;
        EXPECT_THROW(encode_to_vector(bad), std::invalid_argument);
      }
      T negative = msg;
      set_integer(negative, field, -1);
      EXPECT_EQ(validate(negative),
                std::string(Reflect<T>::name) + ": field " + field + " = -1 is negative");
      EXPECT_THROW(encode_to_vector(negative), std::invalid_argument);
    }
  });

  tandem::robot_state_t state{};
  state.num_joints = 1;
  state.joint_names = {"a", "b"};
  state.q = {1.0};
  state.qd = {2.0};
  state.tau = {3.0};
  EXPECT_EQ(validate(state),
            "tandem.robot_state_t: field joint_names has 2 elements but "
            "num_joints = 1");
  state.joint_names = {std::string("a\0b", 3)};
  EXPECT_EQ(validate(state), "tandem.robot_state_t: field joint_names[0] contains a NUL byte");
}

TEST(CheckedDecode, DecodeReplacesAReusedMessageCompletely) {
  // lcm-gen's decode keeps stale elements when a count is 0 (it skips the resize): decoding into
  // a fresh object and moving it out avoids that.
  tandem::octomap_t big{};
  big.num_bytes = 3;
  big.data = {1, 2, 3};
  big.frame = "world";
  tandem::octomap_t empty{};
  tandem::octomap_t out{};
  ASSERT_EQ(decode_error_of(encode_to_vector(big), out), "");
  ASSERT_EQ(out.data.size(), 3u);
  ASSERT_EQ(decode_error_of(encode_to_vector(empty), out), "");
  EXPECT_EQ(out.num_bytes, 0);
  EXPECT_TRUE(out.data.empty());
  EXPECT_EQ(out.frame, "");
}

// Any bytes decode_checked() accepts are a faithful encoding: they encode back to themselves.
TEST(CheckedDecode, RandomCorruptionIsRejectedOrRoundTrips) {
  std::mt19937_64 rng(23);
  for_each_message([&]<class T>() {
    SCOPED_TRACE(Reflect<T>::name);
    for (int i = 0; i < 300; ++i) {
      std::vector<std::uint8_t> bytes = encode_to_vector(random_message<T>(rng));
      const int flips = 1 + static_cast<int>(rng() % 4);
      for (int f = 0; f < flips; ++f) {
        // Mostly after the fingerprint, or almost nothing would get past it.
        const std::size_t at = 8 + rng() % (bytes.size() - 8);
        bytes[at] = static_cast<std::uint8_t>(rng());
      }
      T out{};
      if (decode_error_of(bytes, out).empty()) {
        EXPECT_EQ(encode_to_vector(out), bytes);
      }
    }
  });
}

}  // namespace
}  // namespace tandem::messaging
