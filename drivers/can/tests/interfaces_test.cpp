// The kernel's view of CAN interfaces, on what every Linux machine has: a loopback interface
// (type ARPHRD_LOOPBACK, 772, not CAN) and names that exist nowhere. The positive cases (a vcan
// interface, a bound socket raising the count) run on the bus: vcan_tests use both.
#include "handrig/can/interfaces.hpp"

#include <gtest/gtest.h>

namespace {

using handrig::can::is_can_interface;
using handrig::can::registered_receivers;

TEST(CanInterfaces, LoopbackAndMissingNames_AreNotCan) {
  EXPECT_FALSE(is_can_interface("lo"));
  EXPECT_FALSE(is_can_interface("nosuch0"));
  EXPECT_FALSE(is_can_interface(""));
  EXPECT_FALSE(is_can_interface("../lo"));  // not a path into sysfs
}

TEST(CanInterfaces, MissingInterface_HasNoReceivers) { EXPECT_EQ(registered_receivers("nosuch0"), 0); }

}  // namespace
