// A callback queue that calls each callback as it is added: on roscpp's network thread, the one
// that read the message. For a subscription whose callback only hands the message on (a mutex and
// a condition variable) it saves the wake-up of a spinner thread per message, which on a loaded
// machine is most of a message's latency. Not for callbacks that block or take long: they would
// hold up every connection of the node.
#pragma once

#include <ros/callback_queue_interface.h>

namespace bamddpg {
namespace nodes {

class InlineCallbackQueue : public ros::CallbackQueueInterface {
 public:
  void addCallback(const ros::CallbackInterfacePtr& callback, uint64_t /*owner_id*/) override {
    // A subscription's callback is ready at once; TryAgain is for services waiting on others.
    while (callback->ready() && callback->call() == ros::CallbackInterface::TryAgain) {
    }
  }
  void removeByID(uint64_t /*owner_id*/) override {}
};

}  // namespace nodes
}  // namespace bamddpg
