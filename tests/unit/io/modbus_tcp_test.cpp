// tests/unit/io/modbus_tcp_test.cpp — the Modbus TCP server on loopback: one slow or greedy client cannot hold the others.
#include <gtest/gtest.h>
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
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

int connect_to(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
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
    for (int attempt = 0; attempt < 10 && port_ < 0; ++attempt) {
      TcpServerConfig cfg;
      cfg.bind = "127.0.0.1";
      cfg.port = free_port();
      if (cfg.port > 0 && server_.start_tcp(cfg, err)) port_ = cfg.port;
    }
    ASSERT_GT(port_, 0) << err;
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

}  // namespace
