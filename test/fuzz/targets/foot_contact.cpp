// foot_contact_t bytes on FOOT_CONTACT through the modules that subscribe it (see pipeline.hpp).
#include "../pipeline.hpp"

namespace hmcl::fuzz {

int foot_contact(const uint8_t* data, size_t size) {
  Pipeline pipeline;
  for (const Bytes& record : splitRecords(data, size)) pipeline.dispatch(pipeline.channels().foot_contact, record);
  return 0;
}

}  // namespace hmcl::fuzz
