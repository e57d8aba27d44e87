#include "handrig/can/interfaces.hpp"

#include <fstream>
#include <sstream>

namespace handrig::can {

bool is_can_interface(const std::string& name) {
  if (name.empty() || name.find('/') != std::string::npos) return false;
  std::ifstream type{"/sys/class/net/" + name + "/type"};
  int value = 0;
  return static_cast<bool>(type >> value) && value == 280;  // ARPHRD_CAN
}

int registered_receivers(const std::string& name) {
  int count = 0;
  for (const char* list : {"rcvlist_all", "rcvlist_fil", "rcvlist_inv", "rcvlist_sff", "rcvlist_eff", "rcvlist_err"}) {
    std::ifstream in{std::string{"/proc/net/can/"} + list};
    std::string line;
    while (std::getline(in, line)) {
      std::istringstream words{line};
      std::string first;
      words >> first;
      if (first == name) ++count;
    }
  }
  return count;
}

}  // namespace handrig::can
