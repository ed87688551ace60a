#include "hmcl/core/lcm_url.hpp"

#include <algorithm>
#include <cstdlib>
#include <fstream>

namespace hmcl {

long kernelReceiveBufferMax() {
  std::ifstream in("/proc/sys/net/core/rmem_max");
  long value = 0;
  return (in >> value) ? value : 0;
}

std::string lcmUrlWithReceiveBuffer(const std::string& url) {
  std::string full = url;
  if (full.empty()) {
    const char* env = std::getenv("LCM_DEFAULT_URL");
    full = env && *env ? env : "udpm://239.255.76.67:7667?ttl=0";
  }
  if (full.rfind("udpm://", 0) != 0 || full.find("recv_buf_size=") != std::string::npos) return full;
  constexpr long kWanted = 8L << 20;
  const long max = kernelReceiveBufferMax();
  const long size = max > 0 ? std::min(kWanted, max) : kWanted;  // above the limit Linux silently caps
  return full + (full.find('?') == std::string::npos ? "?" : "&") + "recv_buf_size=" + std::to_string(size);
}

}  // namespace hmcl
