#pragma once
// What the kernel says about its CAN interfaces, for set-up code (never the cyclic path: these
// read sysfs and procfs files).

#include <string>

namespace handrig::can {

/// Whether `name` is a CAN network interface on this machine (its sysfs type is ARPHRD_CAN,
/// 280): vcan, vxcan, or a real controller such as can0.
[[nodiscard]] bool is_can_interface(const std::string& name);

/// How many CAN receivers (raw sockets and their filters) are registered on `name`, from the
/// receive lists in /proc/net/can; 0 where the kernel has no CAN. A process that has bound a
/// CAN_RAW socket to `name` adds at least one, so a rising count says it now hears the bus.
[[nodiscard]] int registered_receivers(const std::string& name);

}  // namespace handrig::can
