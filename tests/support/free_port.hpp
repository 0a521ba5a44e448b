// tests/support/free_port.hpp — a TCP port on 127.0.0.1 that nothing holds right now, for a test's own server.
#pragma once
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

namespace hc::test {

// Binds a socket to 127.0.0.1:0, reads back the port the kernel chose, closes it; -1 if the
// socket calls fail. The port is only free at that moment: another process may take it before the
// test's server listens on it, so a caller retries with a new port when the listen fails.
inline int free_loopback_port() {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  if (s < 0) return -1;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  const bool ok = ::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
                  ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len) == 0;
  ::close(s);
  return ok ? ntohs(a.sin_port) : -1;
}

}  // namespace hc::test
