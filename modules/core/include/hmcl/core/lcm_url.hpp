// LCM URLs for live mode. LCM's UDP multicast provider warns "kernel UDP receive buffer is very
// small" when a message is larger than the socket's receive buffer (Linux default 208 KB) and
// then drops such messages under load. The buffer can be raised per socket through the URL
// (recv_buf_size), up to the kernel's limit net.core.rmem_max; see docs/distributed.md.
#pragma once

#include <string>

namespace hmcl {

// LCM's default URL when `url` is empty ($LCM_DEFAULT_URL, else udpm://239.255.76.67:7667?ttl=0);
// for udpm:// URLs without recv_buf_size, adds recv_buf_size = min(8 MB, net.core.rmem_max).
// Other providers (file://, tcpq://, memq://) are returned unchanged.
std::string lcmUrlWithReceiveBuffer(const std::string& url);

// The receive buffer the kernel allows a socket (net.core.rmem_max), 0 when unknown.
long kernelReceiveBufferMax();

}  // namespace hmcl
