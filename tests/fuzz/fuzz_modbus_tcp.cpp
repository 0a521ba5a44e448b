// tests/fuzz/fuzz_modbus_tcp.cpp — arbitrary bytes from several Modbus TCP clients at once (ModbusServer over libmodbus on 127.0.0.1): it always recovers.
// The server (max 4 clients, unlock code 4321) listens on a free loopback port for the whole run.
// Input: [flags][split lengths ...][payload]. flags bits 0-2: 1 + n clients (more than the server
// takes: the rest are refused); bit 3: half-close each client (shutdown SHUT_WR) after its last
// write; bit 4: close with a reset (SO_LINGER 0) instead of a FIN; bits 5-7: n splits. Each split
// byte gives the length of the next chunk of payload (bits 0-6; bit 7: pause 1 ms before writing
// it); the last chunk is the rest. Chunk j goes to client j % n. What comes back is read until the
// clients have been quiet for 5 ms (not checked), then every client is closed.
// Invariants: afterwards a fresh client's read-holding-registers request (4 registers from 0) is
// answered within 3 s with a well-formed reply (transaction id echoed, MBAP length 11, function
// 03, 8 data bytes, values in their documented ranges), and once that client has gone the server
// holds no client slot within 2 s (a leaked slot would end in every client being refused).
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "io/modbus_server.hpp"
#include "io/register_map.hpp"
#include "../unit/io/running_source.hpp"

namespace {

using namespace hc::app::io;
using Clock = std::chrono::steady_clock;

constexpr int kMaxClients = 4;  // the server's limit; an input may open up to 8

struct Server {
  int port = 0;
  RegisterMap map;
  hc::test::RunningSource src{true};
  ModbusServer* server = nullptr;
};

// A loopback port nobody listens on now (bound to port 0, read back, released).
int free_port() {
  const int s = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  if (s < 0 || ::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    std::perror("fuzz_modbus_tcp: free port");
    std::abort();
  }
  ::close(s);
  return ntohs(a.sin_port);
}

Server& server() {
  static Server* s = [] {
    ::signal(SIGPIPE, SIG_IGN);  // a refused client's write must not kill the run
    auto* n = new Server;
    RegisterMapConfig rc;
    rc.unlock_code = 4321;
    n->map.configure(rc);
    n->server = new ModbusServer(n->map, n->src);
    std::string err;
    for (int attempt = 0; attempt < 20; ++attempt) {  // the free port may be taken in between
      TcpServerConfig cfg;
      cfg.bind = "127.0.0.1";
      cfg.port = free_port();
      cfg.max_clients = kMaxClients;
      cfg.idle_timeout_s = 60;
      if (n->server->start_tcp(cfg, err)) {
        n->port = cfg.port;
        if (std::getenv("HC_FUZZ_STATS")) {  // what the inputs made the server do, printed at exit
          std::atexit([] {
            const ModbusStats& st = server().server->stats();
            std::fprintf(stderr, "fuzz_modbus_tcp: served %u, refused %u, bad frames %u, slow readers %u, idle closed %u\n",
                         st.served.load(), st.refused.load(), st.bad_frames.load(), st.slow_readers.load(),
                         st.idle_closed.load());
          });
        }
        return n;
      }
    }
    std::fprintf(stderr, "fuzz_modbus_tcp: %s\n", err.c_str());
    std::abort();
  }();
  return *s;
}

// A connected, non-blocking client socket, or -1 if the connection did not complete within timeout_ms.
int connect_client(int port, int timeout_ms) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) return -1;
  const int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);  // each write its own segment
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    if (errno != EINPROGRESS) {
      ::close(fd);
      return -1;
    }
    pollfd p{fd, POLLOUT, 0};
    int soerr = 0;
    socklen_t len = sizeof soerr;
    if (::poll(&p, 1, timeout_ms) <= 0 || ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &soerr, &len) != 0 || soerr != 0) {
      ::close(fd);
      return -1;
    }
  }
  return fd;
}

// Writes what the socket takes within ~100 ms (a refused or reset client takes nothing).
void write_some(int fd, const std::uint8_t* p, std::size_t n) {
  const auto end = Clock::now() + std::chrono::milliseconds(100);
  while (n > 0 && Clock::now() < end) {
    const ssize_t w = ::send(fd, p, n, MSG_NOSIGNAL);
    if (w < 0) {
      if (errno != EAGAIN && errno != EINTR) return;
      pollfd po{fd, POLLOUT, 0};
      ::poll(&po, 1, 10);
      continue;
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
}

// Reads (and throws away) what comes back on any client until all have been quiet for quiet_ms,
// or deadline_ms has passed.
void drain(const std::vector<int>& fds, int quiet_ms, int deadline_ms) {
  const auto end = Clock::now() + std::chrono::milliseconds(deadline_ms);
  std::vector<pollfd> p;
  for (int fd : fds) p.push_back({fd, POLLIN, 0});
  while (Clock::now() < end) {
    if (::poll(p.data(), p.size(), quiet_ms) <= 0) return;
    bool any = false;
    for (pollfd& q : p) {
      if (q.fd < 0 || !(q.revents & (POLLIN | POLLHUP | POLLERR))) continue;
      char buf[512];
      const ssize_t n = ::recv(q.fd, buf, sizeof buf, 0);
      if (n > 0) {
        any = true;
      } else {
        q.fd = -1;  // closed by the server (refused, dropped) or reset: poll ignores it from now on
      }
    }
    if (!any) {
      bool open = false;
      for (const pollfd& q : p) open = open || q.fd >= 0;
      if (!open) return;
    }
  }
}

void close_client(int fd, bool reset) {
  if (reset) {
    const linger l{1, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_LINGER, &l, sizeof l);
  }
  ::close(fd);
}

// One read-holding-registers exchange on a fresh client. True when a well-formed reply came back
// within the deadline; `why` says what went wrong otherwise.
bool probe(int port, std::uint16_t tid, const Clock::time_point& deadline, std::string& why) {
  const int fd = connect_client(port, 500);
  if (fd < 0) {
    why = "cannot connect";
    return false;
  }
  const std::uint8_t req[12] = {static_cast<std::uint8_t>(tid >> 8), static_cast<std::uint8_t>(tid & 0xFF), 0, 0, 0, 6, 1,
                                0x03, 0, 0, 0, 4};
  write_some(fd, req, sizeof req);
  std::vector<std::uint8_t> got;
  while (Clock::now() < deadline && got.size() < 17) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 20) <= 0) continue;
    std::uint8_t buf[64];
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;  // refused (the server had no free slot yet) or dropped
    got.insert(got.end(), buf, buf + n);
  }
  ::close(fd);
  if (got.size() < 17) {
    why = got.empty() ? "no reply" : "a short reply (" + std::to_string(got.size()) + " bytes:";
    for (std::uint8_t b : got) why += " " + std::to_string(b);
    if (!got.empty()) why += ")";
    return false;
  }
  const std::uint8_t head[9] = {req[0], req[1], 0, 0, 0, 11, 1, 0x03, 8};
  for (int i = 0; i < 9; ++i) {
    if (got[static_cast<std::size_t>(i)] != head[i]) {
      std::fprintf(stderr, "fuzz_modbus_tcp: a malformed reply to a valid request (byte %d is 0x%02x, not 0x%02x)\n", i,
                   got[static_cast<std::size_t>(i)], head[i]);
      std::abort();  // a wrong answer is a bug at once, not a retry
    }
  }
  auto reg = [&](int i) { return (got[9 + 2 * static_cast<std::size_t>(i)] << 8) | got[10 + 2 * static_cast<std::size_t>(i)]; };
  if (reg(hr::kUnlock) > 1 || reg(hr::kCommand) != 0 || reg(hr::kMidnightReset) > 1 || reg(hr::kResetMinute) > 1439) {
    std::fprintf(stderr, "fuzz_modbus_tcp: holding registers out of range: %d %d %d %d\n", reg(0), reg(1), reg(2), reg(3));
    std::abort();
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1 || size > 4096) return 0;
  Server& s = server();
  const std::uint8_t flags = data[0];
  const int n_clients = 1 + (flags & 7);
  const bool half_close = flags & 0x08;
  const bool reset = flags & 0x10;
  const int n_splits = flags >> 5;
  std::size_t pos = 1;
  std::vector<std::uint8_t> split;
  for (int i = 0; i < n_splits && pos < size; ++i) split.push_back(data[pos++]);

  std::vector<int> fds;
  for (int i = 0; i < n_clients; ++i) {
    const int fd = connect_client(s.port, 500);
    if (fd >= 0) fds.push_back(fd);
  }
  if (!fds.empty()) {
    for (std::size_t j = 0; j <= split.size() && pos <= size; ++j) {
      std::size_t len = size - pos;
      if (j < split.size()) {
        len = std::min<std::size_t>(len, split[j] & 0x7F);
        if (split[j] & 0x80) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
      write_some(fds[j % fds.size()], data + pos, len);
      pos += len;
    }
    if (half_close) {
      for (int fd : fds) ::shutdown(fd, SHUT_WR);
    }
    drain(fds, 5, 300);
  }
  for (int fd : fds) close_client(fd, reset);

  // The server must answer a fresh client again. A refusal right after the input is allowed (the
  // server may see the new connection before the closes); the probe then retries.
  const auto deadline = Clock::now() + std::chrono::seconds(3);
  static std::uint16_t tid = 0;
  std::string why;
  bool ok = false;
  while (!ok && Clock::now() < deadline) {
    ok = probe(s.port, ++tid, deadline, why);
    if (!ok) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (!ok) {
    std::fprintf(stderr, "fuzz_modbus_tcp: a valid request was not answered within 3 s after this input (last try: %s)\n",
                 why.c_str());
    std::abort();
  }
  const auto slots_deadline = Clock::now() + std::chrono::seconds(2);
  while (s.server->stats().clients.load() != 0) {
    if (Clock::now() > slots_deadline) {
      std::fprintf(stderr, "fuzz_modbus_tcp: %d client slots still held 2 s after every client closed\n",
                   s.server->stats().clients.load());
      std::abort();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return 0;
}
