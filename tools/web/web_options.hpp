// afsd-web's guards, kept apart from the server so unit tests reach them: where it may listen, the
// token file, the constant-time token comparison and the Host header check.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace afsd::web {

// "ADDR:PORT": an IPv4 address, a bracketed IPv6 address ("[::1]:8090") or "localhost"; port 0
// lets the system choose.
struct ListenAddress {
  std::string host;  // as httplib binds it: without brackets
  int port = 0;
};

// None, with the reason in `error`, when the text is no such address.
std::optional<ListenAddress> parse_listen(const std::string& text, std::string& error);

// 127.0.0.0/8, ::1 or localhost: reachable from this host only.
bool is_loopback(const std::string& host);

// The token: the file's text up to its first line end, which must not be empty. Throws
// std::runtime_error naming the file and the reason.
std::string read_token_file(const std::string& path);

// a == b in a time that depends on b's length only, not on where they first differ.
bool constant_time_equal(std::string_view a, std::string_view b);

// The Host header names this host (localhost, 127.x.x.x or [::1], with or without a port): a page
// of another site that a DNS name of its own points at 127.0.0.1 (DNS rebinding) is refused.
bool host_header_is_local(const std::string& host_header);

}  // namespace afsd::web
