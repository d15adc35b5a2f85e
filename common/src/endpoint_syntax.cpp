#include "hf/endpoint_syntax.hpp"

#include <cctype>

namespace hf {

std::string endpoint_fault(const std::string& endpoint, bool bind) {
  if (endpoint.rfind("ipc://", 0) == 0)
    return endpoint.size() > 6 ? "" : "ipc:// needs the path of a socket file";
  if (endpoint.rfind("tcp://", 0) != 0) return "must start with tcp:// or ipc://";
  const std::size_t colon = endpoint.rfind(':'); // after the host, [::1] included
  if (colon <= 6 || colon + 1 == endpoint.size()) return "needs tcp://HOST:PORT";
  const std::string port = endpoint.substr(colon + 1);
  if (port == "*") return bind ? "" : "needs a port to connect to, not *";
  const std::string bad = "port " + port + " is not a number from 0 to 65535";
  long value = 0;
  for (const char c : port) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return bad;
    value = 10 * value + (c - '0');
    if (value > 65535) return bad;
  }
  if (value == 0) return bind ? "" : "needs a port to connect to, not 0"; // bound: any free port
  return "";
}

} // namespace hf
