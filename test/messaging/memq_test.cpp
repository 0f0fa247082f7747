// Publish and receive through LCM's in-process memq:// provider: no network at all.
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include <tandem/messaging/checked_subscriber.hpp>

#include "message_testing.hpp"

namespace tandem::messaging {
namespace {

struct Inbox {
  std::vector<tandem::robot_state_t> states;
  std::vector<std::string> errors;
};

void handle_until(lcm::LCM& lcm, const Inbox& inbox, std::size_t count) {
  for (int i = 0; i < 20 && inbox.states.size() + inbox.errors.size() < count; ++i) {
    lcm.handleTimeout(50);
  }
}

TEST(Memq, RoundTrip) {
  lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  Inbox inbox;
  CheckedSubscriber<tandem::robot_state_t> subscriber(
      lcm, "TANDEM_ROBOT_STATE",
      [&](const tandem::robot_state_t& msg, const std::string&) { inbox.states.push_back(msg); },
      [&](const std::string& error, const std::string&) { inbox.errors.push_back(error); });

  tandem::robot_state_t sent{};
  sent.utime = 1234567;
  sent.robot_id = "robot_a";
  sent.num_joints = 2;
  sent.joint_names = {"base_x", "arm_1"};
  sent.q = {0.5, -1.0};
  sent.qd = {0.0, 0.25};
  sent.tau = {1.5, -2.5};
  const std::vector<std::uint8_t> bytes = encode_to_vector(sent);
  ASSERT_EQ(lcm.publish("TANDEM_ROBOT_STATE", bytes.data(), static_cast<unsigned>(bytes.size())),
            0);
  handle_until(lcm, inbox, 1);
  ASSERT_EQ(inbox.states.size(), 1u);
  const tandem::robot_state_t& got = inbox.states[0];
  EXPECT_EQ(testing::flatten(got), testing::flatten(sent));  // every field

  // A truncated message on the same channel is reported, not crashed on.
  lcm.publish("TANDEM_ROBOT_STATE", bytes.data(), static_cast<unsigned>(bytes.size() - 3));
  handle_until(lcm, inbox, 2);
  ASSERT_EQ(inbox.errors.size(), 1u);
  EXPECT_NE(inbox.errors[0].find("truncated"), std::string::npos) << inbox.errors[0];
}

}  // namespace
}  // namespace tandem::messaging
