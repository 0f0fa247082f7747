#pragma once
// Subscribing to a channel with checked decoding: the typed lcm::LCM::subscribe would use
// lcm-gen's unchecked decode, so the raw bytes go through decode_checked, and each message
// reaches either the message callback or, with the reason, the error callback.
#include <algorithm>
#include <climits>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <lcm/lcm-cpp.hpp>
#include <string>

#include "tandem/messaging/checked.hpp"

namespace tandem::messaging {

template <Message T>
class CheckedSubscriber {
 public:
  using OnMessage = std::function<void(const T& msg, const std::string& channel)>;
  using OnError = std::function<void(const std::string& error, const std::string& channel)>;

  /// Messages beyond `limits` (size, the length of any string) go to on_error.
  CheckedSubscriber(lcm::LCM& lcm, const std::string& channel, OnMessage on_message,
                    OnError on_error, DecodeLimits limits = {})
      : lcm_(lcm),
        on_message_(std::move(on_message)),
        on_error_(std::move(on_error)),
        limits_(limits) {
    // A plain function with a context: lcm::LCM::subscribe with a member function crashes in
    // LCM 1.3.1's callback when built with GCC 12's -fsanitize=vptr (the debug preset).
    subscription_ = lcm_.subscribeFunction(channel, &CheckedSubscriber::receive, this);
  }
  ~CheckedSubscriber() { lcm_.unsubscribe(subscription_); }
  CheckedSubscriber(const CheckedSubscriber&) = delete;
  CheckedSubscriber& operator=(const CheckedSubscriber&) = delete;

 private:
  static void receive(const lcm::ReceiveBuffer* rbuf, const std::string& channel,
                      CheckedSubscriber* self) {
    // Nothing may be thrown through LCM's C code: what on_message throws goes to on_error, what
    // that throws to stderr.
    try {
      T msg{};
      // decode_checked takes an int size: larger buffers are refused as it would refuse them.
      const int size = static_cast<int>(
          std::min<std::uint32_t>(rbuf->data_size, static_cast<std::uint32_t>(INT32_MAX)));
      std::string error = decode_checked(rbuf->data, size, msg, self->limits_.max_bytes);
      if (error.empty()) error = check_string_lengths(msg, self->limits_.max_string_bytes);
      if (!error.empty()) return self->on_error_(error, channel);
      try {
        self->on_message_(msg, channel);
      } catch (const std::exception& e) {
        self->on_error_(std::string("handling it threw: ") + e.what(), channel);
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "CheckedSubscriber on %s: %.200s\n", channel.c_str(), e.what());
    } catch (...) {
      std::fprintf(stderr, "CheckedSubscriber on %s: an exception of unknown type\n",
                   channel.c_str());
    }
  }

  lcm::LCM& lcm_;
  OnMessage on_message_;
  OnError on_error_;
  DecodeLimits limits_;
  lcm::Subscription* subscription_ = nullptr;
};

}  // namespace tandem::messaging
