#include "tools/web/web_options.hpp"

#include <arpa/inet.h>

#include <charconv>
#include <fstream>
#include <stdexcept>

namespace afsd::web {

std::optional<ListenAddress> parse_listen(const std::string& text, std::string& error) {
  const std::size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size()) {
    error = "expected ADDR:PORT, e.g. 127.0.0.1:8090 or [::1]:8090";
    return std::nullopt;
  }
  ListenAddress out;
  out.host = text.substr(0, colon);
  if (out.host.front() == '[') {
    if (out.host.back() != ']') {
      error = "an IPv6 address goes in brackets: [::1]:8090";
      return std::nullopt;
    }
    out.host = out.host.substr(1, out.host.size() - 2);
  }
  const std::string port = text.substr(colon + 1);
  const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), out.port);
  if (ec != std::errc() || end != port.data() + port.size() || out.port < 0 || out.port > 65535) {
    error = "port '" + port + "' is not a number from 0 to 65535";
    return std::nullopt;
  }
  in_addr v4{};
  in6_addr v6{};
  if (out.host != "localhost" && inet_pton(AF_INET, out.host.c_str(), &v4) != 1 &&
      inet_pton(AF_INET6, out.host.c_str(), &v6) != 1) {
    error = "'" + out.host + "' is not an IP address (or localhost)";
    return std::nullopt;
  }
  return out;
}

bool is_loopback(const std::string& host) {
  if (host == "localhost") return true;
  in_addr v4{};
  if (inet_pton(AF_INET, host.c_str(), &v4) == 1) return (ntohl(v4.s_addr) >> 24) == 127;
  in6_addr v6{};
  if (inet_pton(AF_INET6, host.c_str(), &v6) == 1) return IN6_IS_ADDR_LOOPBACK(&v6);
  return false;
}

std::string read_token_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("--token-file " + path + ": cannot be read");
  std::string token;
  std::getline(in, token);
  if (!token.empty() && token.back() == '\r') token.pop_back();
  if (token.empty()) throw std::runtime_error("--token-file " + path + ": the first line (the token) is empty");
  return token;
}

bool constant_time_equal(std::string_view a, std::string_view b) {
  // Every byte of b is compared, against a byte of a or a zero: the loop runs b.size() times
  // whatever a is, and the length difference is folded into the result.
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < b.size(); ++i) {
    const unsigned char ca = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    diff |= static_cast<unsigned char>(ca ^ static_cast<unsigned char>(b[i]));
  }
  return diff == 0;
}

bool host_header_is_local(const std::string& host_header) {
  std::string host = host_header;
  if (!host.empty() && host.front() == '[') {
    const std::size_t close = host.find(']');
    if (close == std::string::npos) return false;
    host = host.substr(1, close - 1);
  } else if (const std::size_t colon = host.find(':'); colon != std::string::npos) {
    host = host.substr(0, colon);
  }
  return is_loopback(host);
}

}  // namespace afsd::web
