#pragma once
// Subscribing to a channel with checked decoding: the typed lcm::LCM::subscribe would use
// lcm-gen's unchecked decode, so the raw bytes go through decode_checked, and each message
// reaches either the message callback or, with the reason, the error callback.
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

  CheckedSubscriber(lcm::LCM& lcm, const std::string& channel, OnMessage on_message,
                    OnError on_error)
      : lcm_(lcm), on_message_(std::move(on_message)), on_error_(std::move(on_error)) {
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
    T msg{};
    const std::string error = decode_checked(rbuf->data, static_cast<int>(rbuf->data_size), msg);
    if (error.empty())
      self->on_message_(msg, channel);
    else
      self->on_error_(error, channel);
  }

  lcm::LCM& lcm_;
  OnMessage on_message_;
  OnError on_error_;
  lcm::Subscription* subscription_ = nullptr;
};

}  // namespace tandem::messaging
