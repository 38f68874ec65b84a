#include "scene/budget.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "scene/number_text.hpp"

namespace talus::scene {

std::uint64_t available_memory_bytes() {
  std::uint64_t available = 0;
  std::ifstream meminfo("/proc/meminfo");
  std::string line;
  while (std::getline(meminfo, line)) {
    std::istringstream fields(line);
    std::string name;
    std::uint64_t kb = 0;
    if (fields >> name >> kb && name == "MemAvailable:") available = kb * 1024;
  }
  rlimit limit{};
  if (getrlimit(RLIMIT_AS, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY)
    available = available == 0 ? limit.rlim_cur : std::min<std::uint64_t>(available, limit.rlim_cur);
  return available;
}

std::string check_work(const Scene& scene, const std::string& key, double steps, double items,
                       const std::string& item_name, const std::string& why) {
  const double work = steps * items;
  const std::string projection = number_text(steps, 4) + " steps x " + number_text(items) + " " + item_name +
                                 "s = " + number_text(work, 4) + " " + item_name + "-steps";
  if (!std::isfinite(steps) || !(steps >= 0.5))
    scene.fail(key, "makes a run of " + number_text(steps, 4) + " steps (" + why + "): nothing to compute");
  if (steps > kMaxSteps || work > 9.2e18)
    scene.fail(key, "makes a run of " + projection + " (" + why + "), more than the " + number_text(kMaxSteps, 3) +
                        " steps (or 9.2e18 " + item_name + "-steps) a run can count; it would never finish");
  return projection;
}

std::string bytes_text(double bytes) {
  const char* units[] = {"B", "kB", "MB", "GB", "TB", "PB"};
  int u = 0;
  while (bytes >= 1000 && u < 5) bytes /= 1000, ++u;
  return number_text(bytes, 3) + " " + units[u];
}

void check_memory(const Scene& scene, const std::string& key, double bytes, const std::string& what) {
  const std::uint64_t available = available_memory_bytes();
  if (available == 0 || bytes <= static_cast<double>(available)) return;
  scene.fail(key, what + " needs about " + bytes_text(bytes) + " of memory, more than the " +
                      bytes_text(static_cast<double>(available)) + " available to this process");
}

}  // namespace talus::scene
