// LCM over UDP multicast, end to end. Only ever run through tools/netns-run: the test refuses to
// publish unless it sits in a network namespace whose only interface is lo and the URL has ttl=0.
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include <tandem/messaging/checked_subscriber.hpp>

#include "message_testing.hpp"

namespace {

std::vector<std::string> sys_class_net() {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator("/sys/class/net")) {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

// /proc/self/net/dev always shows this process's namespace, even under a host's /sys.
std::vector<std::string> proc_net_dev() {
  std::ifstream in("/proc/self/net/dev");
  std::vector<std::string> names;
  std::string line;
  for (int skip = 0; skip < 2 && std::getline(in, line); ++skip) {
  }
  while (std::getline(in, line)) {
    const auto colon = line.find(':');
    const auto first = line.find_first_not_of(' ');
    if (colon != std::string::npos && first < colon)
      names.push_back(line.substr(first, colon - first));
  }
  std::sort(names.begin(), names.end());
  return names;
}

struct Inbox {
  std::vector<tandem::robot_state_t> states;
  std::string error;
};

TEST(LcmUdpm, RoundTripInPrivateNamespace) {
  const std::vector<std::string> only_lo = {"lo"};
  ASSERT_EQ(sys_class_net(), only_lo) << "not in a private network namespace: run through "
                                         "tools/netns-run";
  ASSERT_EQ(proc_net_dev(), only_lo) << "not in a private network namespace: run through "
                                        "tools/netns-run";
  const char* env = std::getenv("TANDEM_LCM_URL");
  ASSERT_NE(env, nullptr) << "TANDEM_LCM_URL unset: run through tools/netns-run";
  const std::string url = env;
  ASSERT_EQ(url.rfind("udpm://", 0), 0u) << url;
  ASSERT_NE(url.find("ttl=0"), std::string::npos) << url;

  lcm::LCM lcm(url);
  ASSERT_TRUE(lcm.good()) << url;
  Inbox inbox;
  tandem::messaging::CheckedSubscriber<tandem::robot_state_t> subscriber(
      lcm, "TANDEM_NET_TEST",
      [&](const tandem::robot_state_t& msg, const std::string&) { inbox.states.push_back(msg); },
      [&](const std::string& error, const std::string&) { inbox.error = error; });

  tandem::robot_state_t sent{};
  sent.utime = 987654321;
  sent.robot_id = "robot_b";
  sent.num_joints = 3;
  sent.joint_names = {"x", "y", "yaw"};
  sent.q = {1.0, -2.0, 0.5};
  sent.qd = {0.1, 0.2, 0.3};
  sent.tau = {-1.0, 0.0, 1.0};
  const std::vector<std::uint8_t> bytes = tandem::messaging::encode_to_vector(sent);

  // Multicast may need a moment after joining the group: publish again until it arrives.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (inbox.states.empty() && inbox.error.empty() &&
         std::chrono::steady_clock::now() < deadline) {
    ASSERT_EQ(lcm.publish("TANDEM_NET_TEST", bytes.data(), static_cast<unsigned>(bytes.size())), 0);
    lcm.handleTimeout(200);
  }
  ASSERT_EQ(inbox.error, "");
  ASSERT_FALSE(inbox.states.empty()) << "nothing received on " << url;
  const tandem::robot_state_t& got = inbox.states.front();
  EXPECT_EQ(tandem::messaging::testing::flatten(got),
            tandem::messaging::testing::flatten(sent));  // every field
}

}  // namespace
