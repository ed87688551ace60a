// foot_contact_t bytes on FOOT_CONTACT through the modules that subscribe it (see pipeline.hpp).
#include "../pipeline.hpp"

namespace hmcl::fuzz {

int foot_contact(const uint8_t* data, size_t size) { return dispatchRecords(defaultChannels().foot_contact, data, size); }

}  // namespace hmcl::fuzz
