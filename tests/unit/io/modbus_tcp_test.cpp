// tests/unit/io/modbus_tcp_test.cpp — the Modbus TCP server on loopback: one slow or greedy client cannot hold the others.
#include <gtest/gtest.h>
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <dirent.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "io/modbus_server.hpp"
#include "io/register_map.hpp"
#include "running_source.hpp"

namespace {

using namespace hc::app::io;
using Clock = std::chrono::steady_clock;


int free_port() {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  if (s < 0 || ::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    return -1;
  }
  ::close(s);
  return ntohs(a.sin_port);
}

// rcvbuf > 0: the socket's receive buffer, set before connecting (set after, it shrinks a window
// already offered: the kernel then drops reply data the server had the right to send, discards the
// server's acknowledgements as out of window, and the connection wedges in both directions).
int connect_to(int port, int rcvbuf = 0) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd >= 0 && rcvbuf > 0) ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  if (fd < 0 || ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) return -1;
  return fd;
}

// Sends bytes[0..n) one at a time, gap_ms apart, on its own thread (until stop is set).
std::thread trickle(int fd, std::vector<std::uint8_t> bytes, int gap_ms, std::atomic<bool>& stop) {
  return std::thread([fd, bytes = std::move(bytes), gap_ms, &stop] {
    for (std::uint8_t b : bytes) {
      if (stop.load()) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(gap_ms));
      if (::send(fd, &b, 1, MSG_NOSIGNAL) != 1) return;
    }
  });
}

// A server on a free loopback port, and the request it must keep answering.
class IoModbusTcp : public ::testing::Test {
 protected:
  void SetUp() override {
    map_.configure({});
    std::string err;
    port_ = start_on_free_port(server_, TcpServerConfig{}, err);
    ASSERT_GT(port_, 0) << err;
  }
  // Starts `server` on loopback at a free port (a few tries: another process may take the port
  // first); the port, or -1 with err set.
  static int start_on_free_port(ModbusServer& server, TcpServerConfig cfg, std::string& err) {
    cfg.bind = "127.0.0.1";
    for (int attempt = 0; attempt < 10; ++attempt) {
      cfg.port = free_port();
      if (cfg.port > 0 && server.start_tcp(cfg, err)) return cfg.port;
    }
    return -1;
  }
  void TearDown() override { server_.stop(); }

  // Seconds until client fd's read of input register 0 is answered with the map version; -1 if
  // not within timeout_s.
  static double answer_time_s(int fd, double timeout_s) {
    const std::uint8_t req[12] = {0, 9, 0, 0, 0, 6, 1, 0x04, 0, 0, 0, 1};
    const std::uint8_t want[11] = {0, 9, 0, 0, 0, 5, 1, 0x04, 2, 0, static_cast<std::uint8_t>(kMapVersion)};
    const auto t0 = Clock::now();
    if (::send(fd, req, sizeof req, MSG_NOSIGNAL) != static_cast<ssize_t>(sizeof req)) return -1;
    std::string got;
    const auto end = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
    while (Clock::now() < end && got.size() < sizeof want) {
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, 10) <= 0) continue;
      char buf[64];
      const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
      if (n <= 0) return -1;
      got.append(buf, static_cast<std::size_t>(n));
    }
    if (got != std::string(reinterpret_cast<const char*>(want), sizeof want)) return -1;
    return std::chrono::duration<double>(Clock::now() - t0).count();
  }

  // `slow` sends `head`, then 40 zero bytes one every `gap_ms` while another client asks once:
  // that client's answer time in s (< 0: none within 5 s).
  double answer_time_while_trickling(const std::uint8_t* head, std::size_t n, int gap_ms) {
    const int slow = connect_to(port_), other = connect_to(port_);
    double s = -1;
    if (slow >= 0 && other >= 0 && answer_time_s(other, 2.0) >= 0 &&
        ::send(slow, head, n, 0) == static_cast<ssize_t>(n)) {
      std::atomic<bool> stop{false};
      std::thread t = trickle(slow, std::vector<std::uint8_t>(40, 0), gap_ms, stop);
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      s = answer_time_s(other, 5.0);
      stop.store(true);
      t.join();
    }
    if (slow >= 0) ::close(slow);
    if (other >= 0) ::close(other);
    return s;
  }


  // A good client's polls: `n` reads of register 0, `gap_ms` apart; the slowest answer and which.
  struct PollTimes {
    double worst_s = 0;
    int worst_i = -1;
    int failed = 0;
  };
  static PollTimes poll_repeatedly(int fd, int n, int gap_ms) {
    PollTimes t;
    for (int i = 0; i < n; ++i) {
      const double s = answer_time_s(fd, 2.0);
      if (s < 0) {
        ++t.failed;
      } else if (s > t.worst_s) {
        t.worst_s = s;
        t.worst_i = i;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(gap_ms));
    }
    return t;
  }

  // True when the server closes fd (end of stream or reset) within timeout_ms; what it sends
  // before that is read and ignored.
  static bool closed_by_server(int fd, int timeout_ms) {
    const auto end = Clock::now() + std::chrono::milliseconds(timeout_ms);
    while (Clock::now() < end) {
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, 5) <= 0) continue;
      char buf[512];
      const ssize_t n = ::recv(fd, buf, sizeof buf, MSG_DONTWAIT);
      if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR)) return true;
    }
    return false;
  }

  // What the server sends on fd until `want` bytes have come or timeout_ms has passed.
  static std::string read_for(int fd, std::size_t want, int timeout_ms) {
    std::string got;
    const auto end = Clock::now() + std::chrono::milliseconds(timeout_ms);
    while (Clock::now() < end && got.size() < want) {
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, 5) <= 0) continue;
      char buf[512];
      const ssize_t n = ::recv(fd, buf, sizeof buf, MSG_DONTWAIT);
      if (n <= 0) break;
      got.append(buf, static_cast<std::size_t>(n));
    }
    return got;
  }

  // A good client's answer may take the work itself plus a few ms, never the time another
  // client's request or reply is allowed (200 / 100 ms).
  static constexpr double kFairS = 0.050;
  // Records the worst poll (gtest XML property worst_poll_us) and checks that every poll was
  // answered, the slowest within kFairS.
  void expect_fair(const PollTimes& t) {
    RecordProperty("worst_poll_us", static_cast<int>(t.worst_s * 1e6));
    EXPECT_EQ(t.failed, 0) << "polls not answered";
    EXPECT_LT(t.worst_s, kFairS) << "worst poll " << t.worst_s * 1e3 << " ms (poll " << t.worst_i << ")";
  }

  RegisterMap map_;
  hc::test::RunningSource src_;
  ModbusServer server_{map_, src_};
  int port_ = -1;
};


TEST_F(IoModbusTcp, RequestSplitAcrossWritesIsStillAnswered) {
  const int fd = connect_to(port_);
  ASSERT_GE(fd, 0);
  const std::uint8_t head[5] = {0, 9, 0, 0, 0};
  ASSERT_EQ(::send(fd, head, sizeof head, 0), 5);
  std::this_thread::sleep_for(std::chrono::milliseconds(30));  // well within the frame timeout
  const std::uint8_t req[12] = {0, 9, 0, 0, 0, 6, 1, 0x04, 0, 0, 0, 1};
  ASSERT_EQ(::send(fd, req + 5, 7, 0), 7);
  char buf[64];
  pollfd p{fd, POLLIN, 0};
  ASSERT_GT(::poll(&p, 1, 2000), 0);
  EXPECT_EQ(::recv(fd, buf, sizeof buf, 0), 11);
  EXPECT_GE(answer_time_s(fd, 2.0), 0.0) << "the client was dropped after a split request";
  ::close(fd);
}

TEST_F(IoModbusTcp, ClientTricklingARequestDoesNotHoldTheOthers) {
  // Write multiple registers, 120 of them: 253 bytes, sent one byte every 150 ms (under the old
  // 200 ms byte timeout): every other client waited for the whole frame (6 s for 40 bytes).
  const std::uint8_t head[13] = {0, 1, 0, 0, 0, 247, 1, 16, 0, 0, 0, 120, 240};
  const double s = answer_time_while_trickling(head, sizeof head, 150);
  EXPECT_GE(s, 0.0) << "not answered within 5 s";
  EXPECT_LT(s, 1.0) << "answered only after " << s << " s";
}

TEST_F(IoModbusTcp, ClientTricklingAnnouncedBytesDoesNotHoldTheOthers) {
  // An unknown function code whose MBAP length announces 200 bytes more than libmodbus frames:
  // the server reads them away, and used to wait 100 ms for each, so a byte every 90 ms held it.
  const std::uint8_t head[8] = {0, 1, 0, 0, 0, 202, 1, 0x41};
  const double s = answer_time_while_trickling(head, sizeof head, 90);
  EXPECT_GE(s, 0.0) << "not answered within 5 s";
  EXPECT_LT(s, 1.0) << "answered only after " << s << " s";
}

TEST_F(IoModbusTcp, ClientThatNeverReadsItsRepliesDoesNotWedgeTheServer) {
  const int greedy = connect_to(port_), other = connect_to(port_);
  ASSERT_GE(greedy, 0);
  ASSERT_GE(other, 0);
  int small = 4096;
  ::setsockopt(greedy, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
  ::fcntl(greedy, F_SETFL, ::fcntl(greedy, F_GETFL) | O_NONBLOCK);
  // Requests for 125 registers (259-byte replies), pipelined, never read: the server's send()
  // blocked once the socket buffers were full, and nobody was served until this client went.
  const std::uint8_t req[12] = {0, 1, 0, 0, 0, 6, 1, 0x04, 0, 0, 0, 125};
  std::vector<std::uint8_t> burst;
  for (int i = 0; i < 100000; ++i) burst.insert(burst.end(), req, req + sizeof req);
  std::size_t off = 0;
  const auto end = Clock::now() + std::chrono::seconds(3);
  while (off < burst.size() && Clock::now() < end) {
    const ssize_t w = ::send(greedy, burst.data() + off, burst.size() - off, MSG_NOSIGNAL);
    if (w > 0) {
      off += static_cast<std::size_t>(w);
    } else if (w < 0 && errno != EAGAIN) {
      break;  // dropped by the server
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const double s = answer_time_s(other, 3.0);
  EXPECT_GE(s, 0.0) << "another client was not answered within 3 s while this one did not read";
  ::close(greedy);
  ::close(other);
}

// ---- Fairness: what one client does never delays another's answer by more than a few ms ----------
// (One thread serves every client; it used to read each request with a blocking receive, so a
// client that had sent part of one held every other client for up to 200 ms, and one that did not
// read its replies for up to 100 ms.)

TEST_F(IoModbusTcp, PartialHeaderHeldOpenDoesNotDelayOthers) {
  const int bad = connect_to(port_), good = connect_to(port_);
  ASSERT_GE(bad, 0);
  ASSERT_GE(good, 0);
  const std::uint32_t bad_before = server_.stats().bad_frames.load();
  const std::uint8_t head[3] = {0, 1, 0};  // three bytes of a seven-byte MBAP header, then nothing
  ASSERT_EQ(::send(bad, head, sizeof head, 0), 3);
  const PollTimes t = poll_repeatedly(good, 25, 15);  // ~400 ms: across the 200 ms limit
  expect_fair(t);
  EXPECT_TRUE(closed_by_server(bad, 1000)) << "the client holding a partial header was not dropped";
  EXPECT_GT(server_.stats().bad_frames.load(), bad_before) << "the stalled request was not counted";
  ::close(bad);
  ::close(good);
}

TEST_F(IoModbusTcp, ClientTricklingOneByteEvery50msDoesNotDelayOthers) {
  const int slow = connect_to(port_), good = connect_to(port_);
  ASSERT_GE(slow, 0);
  ASSERT_GE(good, 0);
  const std::uint32_t bad_before = server_.stats().bad_frames.load();
  // A valid read, one byte every 50 ms: 600 ms for the 12 bytes, past the 200 ms limit.
  std::atomic<bool> stop{false};
  std::thread t = trickle(slow, {0, 9, 0, 0, 0, 6, 1, 0x04, 0, 0, 0, 1}, 50, stop);
  const PollTimes p = poll_repeatedly(good, 40, 15);  // ~650 ms: the whole trickle
  stop.store(true);
  t.join();
  expect_fair(p);
  EXPECT_TRUE(closed_by_server(slow, 1000)) << "the trickling client was not dropped";
  EXPECT_GT(server_.stats().bad_frames.load(), bad_before) << "the stalled request was not counted";
  ::close(slow);
  ::close(good);
}

TEST_F(IoModbusTcp, LengthFieldOf5000IsDroppedAtOnceAndDoesNotDelayOthers) {
  const int bad = connect_to(port_), good = connect_to(port_);
  ASSERT_GE(bad, 0);
  ASSERT_GE(good, 0);
  const std::uint32_t bad_before = server_.stats().bad_frames.load();
  // MBAP length 5000 (0x1388): more than the 254 a Modbus TCP ADU can carry. Header only, held open.
  const std::uint8_t head[7] = {0, 1, 0, 0, 0x13, 0x88, 1};
  const auto t0 = Clock::now();
  ASSERT_EQ(::send(bad, head, sizeof head, 0), 7);
  const PollTimes p = poll_repeatedly(good, 10, 15);
  expect_fair(p);
  EXPECT_TRUE(closed_by_server(bad, 1000)) << "not dropped for a bad length";
  EXPECT_GT(server_.stats().bad_frames.load(), bad_before) << "the bad length was not counted";
  // At once, not at the 200 ms limit of a partial request (the polls above took ~150 ms: the
  // close must have been there by the first of them).
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 0.5);
  pollfd pf{bad, POLLIN, 0};
  EXPECT_EQ(::poll(&pf, 1, 0), 1);
  ::close(bad);
  ::close(good);
}

TEST_F(IoModbusTcp, ClientThatNeverReadsItsRepliesDoesNotDelayOthers) {
  const int greedy = connect_to(port_, 4096), good = connect_to(port_);
  ASSERT_GE(greedy, 0);
  ASSERT_GE(good, 0);
  ::fcntl(greedy, F_SETFL, ::fcntl(greedy, F_GETFL) | O_NONBLOCK);
  const std::uint32_t slow_before = server_.stats().slow_readers.load();
  // 125-register reads (259-byte replies), pipelined and never read, while the good client polls.
  std::atomic<bool> stop{false};
  std::thread t([&] {
    const std::uint8_t req[12] = {0, 1, 0, 0, 0, 6, 1, 0x04, 0, 0, 0, 125};
    std::vector<std::uint8_t> burst;
    for (int i = 0; i < 1000; ++i) burst.insert(burst.end(), req, req + sizeof req);
    std::size_t off = 0;
    while (!stop.load()) {  // until the server drops it (the socket buffers take megabytes first)
      const ssize_t w = ::send(greedy, burst.data() + off, burst.size() - off, MSG_NOSIGNAL);
      if (w > 0) {
        off = (off + static_cast<std::size_t>(w)) % burst.size();
      } else if (w < 0 && errno != EAGAIN) {
        return;  // dropped by the server
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    }
  });
  const PollTimes p = poll_repeatedly(good, 40, 10);
  const auto end = Clock::now() + std::chrono::seconds(3);
  while (server_.stats().slow_readers.load() == slow_before && Clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  stop.store(true);
  t.join();
  expect_fair(p);
  EXPECT_GT(server_.stats().slow_readers.load(), slow_before)
      << "the client that did not read was not dropped (clients " << server_.stats().clients.load() << ", served "
      << server_.stats().served.load() << ", bad frames " << server_.stats().bad_frames.load() << ")";
  ::close(greedy);
  ::close(good);
}

TEST_F(IoModbusTcp, ConnectionFloodBeyondTheLimitDoesNotDelayOthers) {
  const int good = connect_to(port_);
  ASSERT_GE(good, 0);
  ASSERT_GE(answer_time_s(good, 2.0), 0.0);
  const std::uint32_t refused_before = server_.stats().refused.load();
  // 60 connections (the limit is 8), each sending the first byte of a request and staying open.
  std::atomic<bool> stop{false};
  std::vector<int> flood;
  std::thread t([&] {
    for (int i = 0; i < 60 && !stop.load(); ++i) {
      const int fd = connect_to(port_);
      if (fd < 0) continue;
      const std::uint8_t b = 0;
      ::send(fd, &b, 1, MSG_NOSIGNAL);
      flood.push_back(fd);
      std::this_thread::sleep_for(std::chrono::milliseconds(3));
    }
  });
  const PollTimes p = poll_repeatedly(good, 30, 10);
  stop.store(true);
  t.join();
  expect_fair(p);
  EXPECT_GE(server_.stats().refused.load() - refused_before, 40u) << "connections over the limit not refused";
  for (int fd : flood) ::close(fd);
}

// ---- Framing by the MBAP header --------------------------------------------------------------

TEST_F(IoModbusTcp, PipelinedRequestsAreAnsweredInOrderWithTheirTransactionIds) {
  const int fd = connect_to(port_);
  ASSERT_GE(fd, 0);
  // Three requests in one write: a read of register 0 (tid 0x0102, unit 7), a read whose MBAP
  // length announces two bytes more than function 04 needs (tid 3: they belong to it and are not
  // taken for the start of the next request), and a read past the map's end (tid 4, unit 0).
  constexpr int kPastEnd = kInputCount - 2;  // + 10 runs past the map's end
  const std::uint8_t reqs[] = {1, 2, 0, 0, 0, 6, 7, 0x04, 0, 0, 0, 1,
                               0, 3, 0, 0, 0, 8, 1, 0x04, 0, 0, 0, 1, 0xAA, 0xBB,
                               0, 4, 0, 0, 0, 6, 0, 0x04, kPastEnd >> 8, kPastEnd & 0xFF, 0, 10};
  ASSERT_EQ(::send(fd, reqs, sizeof reqs, 0), static_cast<ssize_t>(sizeof reqs));
  const std::uint8_t want[] = {1, 2, 0, 0, 0, 5, 7, 0x04, 2, 0, static_cast<std::uint8_t>(kMapVersion),
                               0, 3, 0, 0, 0, 5, 1, 0x04, 2, 0, static_cast<std::uint8_t>(kMapVersion),
                               0, 4, 0, 0, 0, 3, 0, 0x84, 0x02};  // illegal data address
  EXPECT_EQ(read_for(fd, sizeof want, 2000), std::string(reinterpret_cast<const char*>(want), sizeof want));
  EXPECT_GE(answer_time_s(fd, 2.0), 0.0) << "the connection is not usable after them";
  ::close(fd);
}

TEST_F(IoModbusTcp, AnIdleClientIsDisconnectedAndCounted) {
  ModbusServer idle_server{map_, src_};
  TcpServerConfig cfg;
  cfg.idle_timeout_s = 1;
  std::string err;
  const int port = start_on_free_port(idle_server, cfg, err);
  ASSERT_GT(port, 0) << err;
  const int fd = connect_to(port);
  ASSERT_GE(fd, 0);
  EXPECT_GE(answer_time_s(fd, 2.0), 0.0);
  EXPECT_EQ(idle_server.stats().idle_closed.load(), 0u);
  EXPECT_TRUE(closed_by_server(fd, 3000)) << "not disconnected after 1 s of silence";
  EXPECT_EQ(idle_server.stats().idle_closed.load(), 1u);
  ::close(fd);
  idle_server.stop();
}

TEST_F(IoModbusTcp, ARequestWithAnotherProtocolIdIsDiscardedAndTheNextIsAnswered) {
  const int fd = connect_to(port_);
  ASSERT_GE(fd, 0);
  const std::uint32_t bad0 = server_.stats().bad_frames.load();
  // Protocol id 0x0001 (not Modbus) with a well-formed read, then a Modbus read in the same write:
  // only the second is answered, and the first is counted as a bad frame.
  const std::uint8_t reqs[] = {0, 7, 0, 1, 0, 6, 1, 0x04, 0, 0, 0, 1, 0, 8, 0, 0, 0, 6, 1, 0x04, 0, 0, 0, 1};
  ASSERT_EQ(::send(fd, reqs, sizeof reqs, 0), static_cast<ssize_t>(sizeof reqs));
  const std::uint8_t want[] = {0, 8, 0, 0, 0, 5, 1, 0x04, 2, 0, static_cast<std::uint8_t>(kMapVersion)};
  EXPECT_EQ(read_for(fd, sizeof want + 1, 500), std::string(reinterpret_cast<const char*>(want), sizeof want));
  EXPECT_EQ(server_.stats().bad_frames.load(), bad0 + 1);
  EXPECT_GE(answer_time_s(fd, 2.0), 0.0) << "the connection stays usable";
  ::close(fd);
}

TEST_F(IoModbusTcp, LengthShorterThanTheFunctionNeedsIsATruncatedRequest) {
  const int fd = connect_to(port_);
  ASSERT_GE(fd, 0);
  // MBAP length 3 (unit, function 04, one byte): the request ends there, answered "illegal data
  // value"; the next request on the connection is framed from its own header.
  const std::uint8_t reqs[] = {0, 5, 0, 0, 0, 3, 1, 0x04, 0, 0, 6, 0, 0, 0, 6, 1, 0x04, 0, 0, 0, 1};
  ASSERT_EQ(::send(fd, reqs, sizeof reqs, 0), static_cast<ssize_t>(sizeof reqs));
  const std::uint8_t want[] = {0, 5, 0, 0, 0, 3, 1, 0x84, 0x03,
                               0, 6, 0, 0, 0, 5, 1, 0x04, 2, 0, static_cast<std::uint8_t>(kMapVersion)};
  EXPECT_EQ(read_for(fd, sizeof want, 2000), std::string(reinterpret_cast<const char*>(want), sizeof want));
  ::close(fd);
}

TEST_F(IoModbusTcp, RequestThenHalfCloseIsAnsweredThenClosed) {
  const int fd = connect_to(port_);
  ASSERT_GE(fd, 0);
  const std::uint8_t req[12] = {0, 9, 0, 0, 0, 6, 1, 0x04, 0, 0, 0, 1};
  ASSERT_EQ(::send(fd, req, sizeof req, 0), 12);
  ::shutdown(fd, SHUT_WR);
  const std::uint8_t want[11] = {0, 9, 0, 0, 0, 5, 1, 0x04, 2, 0, static_cast<std::uint8_t>(kMapVersion)};
  EXPECT_EQ(read_for(fd, sizeof want, 2000), std::string(reinterpret_cast<const char*>(want), sizeof want));
  EXPECT_TRUE(closed_by_server(fd, 1000));
  ::close(fd);
}

TEST_F(IoModbusTcp, LengthOutsideTheModbusRangeDropsTheClient) {
  // 0 and 1 (no unit id and function) and 255 (one more than a 260-byte ADU carries): dropped at
  // once, counted; 254 (the largest) is a request and answered.
  for (int len : {0, 1, 255, 5000, 65535}) {
    const int fd = connect_to(port_);
    ASSERT_GE(fd, 0);
    const std::uint32_t bad_before = server_.stats().bad_frames.load();
    const std::uint8_t head[7] = {0, 1, 0, 0, static_cast<std::uint8_t>(len >> 8), static_cast<std::uint8_t>(len & 0xFF), 1};
    ASSERT_EQ(::send(fd, head, sizeof head, 0), 7);
    EXPECT_TRUE(closed_by_server(fd, 100)) << "length " << len;
    EXPECT_EQ(server_.stats().bad_frames.load(), bad_before + 1) << "length " << len;
    ::close(fd);
  }
  const int fd = connect_to(port_);
  ASSERT_GE(fd, 0);
  std::vector<std::uint8_t> req = {0, 1, 0, 0, 0, 254, 1, 0x41};  // an unknown function, 252 data bytes
  req.resize(6 + 254, 0x55);
  ASSERT_EQ(::send(fd, req.data(), req.size(), 0), static_cast<ssize_t>(req.size()));
  const std::uint8_t want[9] = {0, 1, 0, 0, 0, 3, 1, 0xC1, 0x01};  // illegal function
  EXPECT_EQ(read_for(fd, sizeof want, 2000), std::string(reinterpret_cast<const char*>(want), sizeof want));
  ::close(fd);
}

}  // namespace

namespace {
// An open descriptor of /proc/self/task/TID/stat for this process's thread named `name`; -1 if none.
int open_thread_stat(const char* name) {
  DIR* d = ::opendir("/proc/self/task");
  if (!d) return -1;
  int out = -1;
  while (const dirent* e = ::readdir(d)) {
    if (e->d_name[0] == '.' || out >= 0) continue;
    const std::string base = std::string("/proc/self/task/") + e->d_name;
    char comm[32] = {};
    const int c = ::open((base + "/comm").c_str(), O_RDONLY | O_CLOEXEC);
    if (c < 0) continue;
    const ssize_t n = ::read(c, comm, sizeof comm - 1);
    ::close(c);
    if (n > 0 && std::string(comm) == std::string(name) + "\n") out = ::open((base + "/stat").c_str(), O_RDONLY | O_CLOEXEC);
  }
  ::closedir(d);
  return out;
}
// CPU time (utime + stime, clock ticks) from a thread's stat descriptor (re-read from offset 0); -1 on error.
long thread_cpu_ticks(int stat_fd) {
  char buf[1024] = {};
  const ssize_t n = ::pread(stat_fd, buf, sizeof buf - 1, 0);
  const char* p = n > 0 ? std::strrchr(buf, ')') : nullptr;  // fields after "pid (comm)": state is field 3
  unsigned long ut = 0, st = 0;
  if (!p || std::sscanf(p + 2, "%*c %*d %*d %*d %*d %*d %*u %*u %*u %*u %*u %lu %lu", &ut, &st) != 2) return -1;
  return static_cast<long>(ut + st);
}
}  // namespace

// Out of file descriptors, accept() fails and the connection stays queued, so the listening socket
// stays readable: the server must pause accepting, not spin on it (a spin takes a whole core from
// the vision pipeline). The process's descriptor limit is lowered until only the client's socket
// fits, so that the server's accept() fails with EMFILE.
TEST_F(IoModbusTcp, OutOfDescriptorsTheServerPausesAcceptingInsteadOfSpinning) {
#if defined(__SANITIZE_ADDRESS__)
  // The sanitizer runtimes probe memory through a pipe of their own: with every descriptor taken,
  // UBSan's vptr check reports the server's source object as invalid. The plain build runs it.
  GTEST_SKIP() << "needs every file descriptor; the sanitizer runtimes need some of their own";
#endif
  int stat_fd = -1;  // opened now: later there is no descriptor to spare (the thread names itself on start)
  for (int i = 0; i < 100 && stat_fd < 0; ++i) {
    stat_fd = open_thread_stat("hc-modbus-tcp");
    if (stat_fd < 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_GE(stat_fd, 0) << "no thread named hc-modbus-tcp";
  rlimit old{};
  ASSERT_EQ(::getrlimit(RLIMIT_NOFILE, &old), 0);
  std::vector<int> held;  // fill every descriptor below the new limit but one
  rlimit low = old;
  int top = 0;
  for (int fd = 0; fd < 4096; ++fd)
    if (::fcntl(fd, F_GETFD) != -1) top = fd;
  low.rlim_cur = static_cast<rlim_t>(top + 8);
  ASSERT_EQ(::setrlimit(RLIMIT_NOFILE, &low), 0);
  for (;;) {
    const int fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
    if (fd < 0) break;
    held.push_back(fd);
  }
  ASSERT_FALSE(held.empty());
  ::close(held.back());
  held.pop_back();
  const int client = connect_to(port_);  // takes the last descriptor; the server's accept() has none
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const long t0 = thread_cpu_ticks(stat_fd);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const long t1 = thread_cpu_ticks(stat_fd);
  const std::uint32_t failures = server_.stats().accept_failures.load();
  for (const int fd : held) ::close(fd);
  ::setrlimit(RLIMIT_NOFILE, &old);
  ASSERT_GE(client, 0);
  ::close(stat_fd);
  ASSERT_GE(t0, 0);
  EXPECT_GT(failures, 0u) << "accept() did not fail: the test did not exhaust the descriptors";
  const long hz = ::sysconf(_SC_CLK_TCK);
  EXPECT_LT(t1 - t0, hz / 10) << "the server thread used " << (t1 - t0) << " ticks of " << hz
                              << "/s in 0.5 s: it spins on the listening socket";
  EXPECT_LE(failures, 10u) << "accept() retried " << failures << " times in 0.55 s";
  // With descriptors back, the queued client is accepted and answered.
  EXPECT_GE(answer_time_s(client, 2.0), 0) << "the queued client was never served";
  ::close(client);
}
