#include "harness.hpp"

#include "hmcl/core/config.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace hmcl::fuzz {

std::vector<Bytes> splitRecords(const uint8_t* data, size_t size) {
  std::vector<Bytes> out;
  size_t pos = 0;
  while (pos < size) {
    if (pos + 2 > size) {
      out.push_back({data + pos, size - pos});
      break;
    }
    const size_t n = std::min<size_t>(data[pos] | (size_t(data[pos + 1]) << 8), size - pos - 2);
    out.push_back({data + pos + 2, n});
    pos += 2 + n;
  }
  return out;
}

std::vector<std::pair<uint8_t, Bytes>> splitChannelRecords(const uint8_t* data, size_t size) {
  std::vector<std::pair<uint8_t, Bytes>> out;
  size_t pos = 0;
  while (pos + 3 <= size) {
    const uint8_t channel = data[pos];
    const size_t n = std::min<size_t>(data[pos + 1] | (size_t(data[pos + 2]) << 8), size - pos - 3);
    out.push_back({channel, {data + pos + 3, n}});
    pos += 3 + n;
  }
  return out;
}

const Channels& defaultChannels() {
  static const Channels channels = Channels::fromConfig(Config::fromString("{}"));
  return channels;
}

const std::string& scratchDir() {
  // Never destroyed: the atexit handler below runs after static destructors would have run.
  static const std::string& dir = *new std::string([] {
    const char* tmp = std::getenv("TMPDIR");
    const std::filesystem::path path =
        std::filesystem::path(tmp && *tmp ? tmp : "/tmp") / ("hmcl-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(path);
    return path.string();
  }());
  static const bool cleanup_registered = [] {
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    });
    return true;
  }();
  (void)cleanup_registered;
  return dir;
}

std::string scratchFile(const std::string& name, const uint8_t* data, size_t size) {
  const std::string path = scratchDir() + "/" + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) throw std::runtime_error("fuzz harness: cannot write " + path);
  return path;
}

}  // namespace hmcl::fuzz
