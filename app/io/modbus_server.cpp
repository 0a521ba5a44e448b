// app/io/modbus_server.cpp — Modbus servers: TCP via libmodbus listen/receive, RTU on a libmodbus-configured port with own framing; RegisterMap answers.
#include "io/modbus_server.hpp"

#include <modbus/modbus.h>
#include <poll.h>
#include <pthread.h>
#include <sys/select.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

namespace hc::app::io {
namespace {

constexpr int kClientCap = 64;           // matches the schema's modbus.tcp.max_clients maximum
constexpr int kSelectSliceMs = 200;      // how quickly a thread notices stop()
constexpr int kMbapBytes = 7;            // transaction id, protocol id, length, unit id
constexpr std::uint32_t kByteTimeoutUs = 200000;  // RTU: a frame that stalls mid-way is dropped after this
// TCP: a request must arrive whole within this from its first byte, and the bytes its MBAP length
// announces beyond it likewise; a reply that the client does not take within kSendTimeoutMs drops
// the client. One thread serves every client, so these bound how long one client can hold the others.
constexpr std::uint32_t kFrameTimeoutUs = 200000;
constexpr int kSendTimeoutMs = 100;

modbus_t* as_ctx(void* p) { return static_cast<modbus_t*>(p); }

bool send_all(int fd, const std::uint8_t* p, int n) {
  while (n > 0) {
    const ssize_t w = ::send(fd, p, static_cast<std::size_t>(n), MSG_NOSIGNAL);
    if (w < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN) {  // the client does not read its replies: give up after kSendTimeoutMs
        pollfd pf{fd, POLLOUT, 0};
        if (::poll(&pf, 1, kSendTimeoutMs) <= 0) return false;
        continue;
      }
      return false;
    }
    p += w;
    n -= static_cast<int>(w);
  }
  return true;
}

// Reads and discards `n` bytes the client announced in its MBAP length but libmodbus did not
// consume (a function code it does not know). False if they have not all arrived within
// kFrameTimeoutUs (a deadline for all of them: with one per byte, a client trickling the bytes
// held every other client for up to 25 s).
bool drain(int fd, int n) {
  std::uint8_t sink[64];
  timespec t0{};
  ::clock_gettime(CLOCK_MONOTONIC, &t0);
  while (n > 0) {
    timespec t{};
    ::clock_gettime(CLOCK_MONOTONIC, &t);
    const long waited_ms = (t.tv_sec - t0.tv_sec) * 1000 + (t.tv_nsec - t0.tv_nsec) / 1000000;
    const long left_ms = static_cast<long>(kFrameTimeoutUs / 1000) - waited_ms;
    if (left_ms <= 0) return false;
    pollfd pf{fd, POLLIN, 0};
    if (::poll(&pf, 1, static_cast<int>(left_ms)) <= 0) return false;
    const ssize_t r = ::recv(fd, sink, static_cast<std::size_t>(n < 64 ? n : 64), 0);
    if (r <= 0) return false;
    n -= static_cast<int>(r);
  }
  return true;
}

}  // namespace

bool ModbusServer::start_tcp(const TcpServerConfig& cfg, std::string& err) {
  tcp_cfg_ = cfg;
  if (tcp_cfg_.max_clients > kClientCap) tcp_cfg_.max_clients = kClientCap;
  modbus_t* ctx = modbus_new_tcp(cfg.bind.c_str(), cfg.port);
  if (!ctx) {
    err = "modbus tcp: cannot create a context for " + cfg.bind + ":" + std::to_string(cfg.port);
    return false;
  }
  // No byte timeout: the indication timeout then bounds the whole request (select() counts down
  // the one timeval libmodbus passes it for every read of a frame). With a 200 ms byte timeout
  // a client sending one byte every 150 ms held every other client for the whole frame.
  modbus_set_byte_timeout(ctx, 0, 0);
  modbus_set_indication_timeout(ctx, 0, kFrameTimeoutUs);
  listen_fd_ = modbus_tcp_listen(ctx, tcp_cfg_.max_clients + 1);
  if (listen_fd_ < 0) {
    err = "modbus tcp: cannot listen on " + cfg.bind + ":" + std::to_string(cfg.port) + ": " +
          modbus_strerror(errno);
    modbus_free(ctx);
    return false;
  }
  tcp_ctx_ = ctx;
  stats_.tcp_listening.store(true);
  stop_.store(false);
  tcp_thread_ = std::thread([this] {
    pthread_setname_np(pthread_self(), "hc-modbus-tcp");
    tcp_loop();
  });
  return true;
}

bool ModbusServer::start_rtu(const RtuServerConfig& cfg, std::string& err) {
  rtu_cfg_ = cfg;
  modbus_t* ctx = modbus_new_rtu(cfg.device.c_str(), cfg.baud, cfg.parity, 8, cfg.stop_bits);
  if (!ctx) {
    err = "modbus rtu: bad serial parameters for " + cfg.device;
    return false;
  }
  modbus_set_slave(ctx, cfg.unit_id);
  modbus_set_byte_timeout(ctx, 0, kByteTimeoutUs);
  if (modbus_connect(ctx) != 0) {
    err = "modbus rtu: cannot open " + cfg.device + ": " + modbus_strerror(errno);
    modbus_free(ctx);
    return false;
  }
  rtu_ctx_ = ctx;
  stats_.rtu_open.store(true);
  stop_.store(false);
  rtu_thread_ = std::thread([this] {
    pthread_setname_np(pthread_self(), "hc-modbus-rtu");
    rtu_loop();
  });
  return true;
}

void ModbusServer::stop() {
  stop_.store(true);
  if (tcp_thread_.joinable()) tcp_thread_.join();
  if (rtu_thread_.joinable()) rtu_thread_.join();
  if (listen_fd_ >= 0) ::close(listen_fd_);
  listen_fd_ = -1;
  if (tcp_ctx_) {
    modbus_set_socket(as_ctx(tcp_ctx_), -1);
    modbus_free(as_ctx(tcp_ctx_));
    tcp_ctx_ = nullptr;
  }
  if (rtu_ctx_) {
    modbus_close(as_ctx(rtu_ctx_));
    modbus_free(as_ctx(rtu_ctx_));
    rtu_ctx_ = nullptr;
  }
  stats_.tcp_listening.store(false);
  stats_.rtu_open.store(false);
}

void ModbusServer::tcp_loop() {
  modbus_t* ctx = as_ctx(tcp_ctx_);
  struct Client {
    int fd = -1;
    std::uint64_t last_us = 0;
  };
  Client clients[kClientCap];
  std::uint8_t query[MODBUS_TCP_MAX_ADU_LENGTH];
  std::uint8_t reply[kMbapBytes + kMaxPduBytes];
  const std::uint64_t idle_us = static_cast<std::uint64_t>(tcp_cfg_.idle_timeout_s) * 1000000u;
  auto drop = [&](Client& c) {
    ::close(c.fd);
    c.fd = -1;
    stats_.clients.fetch_sub(1);
  };

  while (!stop_.load()) {
    fd_set rd;
    FD_ZERO(&rd);
    FD_SET(listen_fd_, &rd);
    int maxfd = listen_fd_;
    for (const Client& c : clients) {
      if (c.fd < 0) continue;
      FD_SET(c.fd, &rd);
      if (c.fd > maxfd) maxfd = c.fd;
    }
    timeval tv{0, kSelectSliceMs * 1000};
    const int r = ::select(maxfd + 1, &rd, nullptr, nullptr, &tv);
    const std::uint64_t now = src_.now_us();
    if (r < 0 && errno != EINTR) break;
    if (r > 0 && FD_ISSET(listen_fd_, &rd)) {
      // Non-blocking: send_all() gives up on a client that does not read its replies (a blocking
      // send() waited for it for ever, and no other client was served meanwhile).
      const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
      if (fd >= 0) {
        Client* slot = nullptr;
        if (stats_.clients.load() < tcp_cfg_.max_clients) {
          for (Client& c : clients) {
            if (c.fd < 0) {
              slot = &c;
              break;
            }
          }
        }
        if (slot) {
          slot->fd = fd;
          slot->last_us = now;
          stats_.clients.fetch_add(1);
        } else {
          ::close(fd);  // over the limit: refused cleanly; the connected clients are untouched
          stats_.refused.fetch_add(1);
        }
      }
    }
    for (Client& c : clients) {
      if (c.fd < 0) continue;
      if (r > 0 && FD_ISSET(c.fd, &rd)) {
        modbus_set_socket(ctx, c.fd);
        const int n = modbus_receive(ctx, query);
        if (n < 0) {  // closed by the peer, or a malformed/stalled frame
          if (errno != ECONNRESET) stats_.bad_frames.fetch_add(1);
          drop(c);
          continue;
        }
        c.last_us = now;
        if (n < kMbapBytes + 1) continue;
        const int mbap_len = (query[4] << 8) | query[5];  // unit id + PDU
        if (mbap_len < 2 || mbap_len > kMaxPduBytes + 1) {
          stats_.bad_frames.fetch_add(1);
          drop(c);
          continue;
        }
        if (6 + mbap_len > n && !drain(c.fd, 6 + mbap_len - n)) {
          drop(c);
          continue;
        }
        const Snapshot snap = src_.snapshot();
        const int pdu_len = n - kMbapBytes;  // what libmodbus framed; extra announced bytes were drained
        const int rlen = map_.process(query + kMbapBytes, pdu_len, snap, now, reply + kMbapBytes);
        reply[0] = query[0];
        reply[1] = query[1];
        reply[2] = 0;
        reply[3] = 0;
        reply[4] = static_cast<std::uint8_t>((rlen + 1) >> 8);
        reply[5] = static_cast<std::uint8_t>((rlen + 1) & 0xFF);
        reply[6] = query[6];  // unit id echoed
        if (!send_all(c.fd, reply, kMbapBytes + rlen)) {
          drop(c);
          continue;
        }
        stats_.served.fetch_add(1);
      } else if (idle_us != 0 && now - c.last_us > idle_us) {
        drop(c);
        stats_.idle_closed.fetch_add(1);
      }
    }
  }
  for (Client& c : clients) {
    if (c.fd >= 0) drop(c);
  }
}

// RTU framing is done here rather than by modbus_receive(): libmodbus, after a request for
// another unit, treats the next frame as that unit's reply and drops it — on a point-to-point
// link (or a missing unit) that swallows the master's retry. Here a frame is complete when its
// function code's length is reached and its CRC matches, or — for a function code this server
// does not implement — at the next line silence if the CRC over the whole frame matches (it is
// answered "illegal function"); anything else (another unit's reply, noise, a torn frame) is
// discarded at the next line silence (t3.5, at least 1.75 ms).
namespace {
bool known_function(std::uint8_t fc) { return (fc >= 1 && fc <= 6) || fc == 15 || fc == 16; }
}  // namespace

void ModbusServer::rtu_loop() {
  modbus_t* ctx = as_ctx(rtu_ctx_);
  const int fd = modbus_get_socket(ctx);
  std::uint8_t buf[MODBUS_RTU_MAX_ADU_LENGTH];
  int len = 0;
  bool discard = false;  // skip to the next silence
  std::uint8_t reply[1 + kMaxPduBytes + 2];
  const int char_us = 11 * 1000000 / (rtu_cfg_.baud > 0 ? rtu_cfg_.baud : 19200);
  const int silence_ms = (char_us * 35 / 10 < 1750 ? 1750 : char_us * 35 / 10) / 1000 + 2;  // + scheduling margin
  // Answers the complete, CRC-checked request in buf[0..frame_len) (nothing for another unit or
  // a broadcast).
  auto answer = [&](int frame_len) {
    const std::uint8_t unit = buf[0];
    if (unit != rtu_cfg_.unit_id && unit != 0) return;  // for another unit
    const Snapshot snap = src_.snapshot();
    const int rlen = map_.process(buf + 1, frame_len - 3, snap, src_.now_us(), reply + 1);
    if (unit == 0) return;  // broadcast: executed, never answered
    reply[0] = unit;
    const std::uint16_t rcrc = crc16_modbus(reply, 1 + rlen);
    reply[1 + rlen] = static_cast<std::uint8_t>(rcrc & 0xFF);
    reply[2 + rlen] = static_cast<std::uint8_t>(rcrc >> 8);
    int left = 3 + rlen;
    const std::uint8_t* p = reply;
    while (left > 0) {
      const ssize_t w = ::write(fd, p, static_cast<std::size_t>(left));
      if (w < 0) {
        if (errno == EINTR) continue;
        if (errno == EAGAIN) {
          pollfd po{fd, POLLOUT, 0};
          if (::poll(&po, 1, 100) > 0) continue;
        }
        break;
      }
      p += w;
      left -= static_cast<int>(w);
    }
    if (left == 0) stats_.served.fetch_add(1);
  };
  while (!stop_.load()) {
    pollfd pf{fd, POLLIN, 0};
    const int r = ::poll(&pf, 1, len > 0 || discard ? silence_ms : kSelectSliceMs);
    if (r == 0) {  // silence: a frame of unknown function code ends here; anything else is not for us
      const bool unknown_fc = len >= 4 && !discard && !known_function(buf[1]);
      if (unknown_fc && crc16_modbus(buf, len - 2) == static_cast<std::uint16_t>(buf[len - 2] | (buf[len - 1] << 8))) {
        answer(len);  // "illegal function", whatever data it carried
      } else if (len > 0 && !discard) {
        stats_.bad_frames.fetch_add(1);
      }
      len = 0;
      discard = false;
      continue;
    }
    if (r < 0) continue;
    if (pf.revents & (POLLHUP | POLLERR | POLLNVAL)) {
      ::usleep(kSelectSliceMs * 1000);  // the other end of a pty went away; wait for it to return
      if (!(pf.revents & POLLIN)) continue;
    }
    // A frame being discarded keeps nothing: read on into the start of buf (with a full buffer the
    // read asked for 0 bytes, and the server spun on a readable line for ever).
    if (discard) len = 0;
    const ssize_t n = ::read(fd, buf + len, sizeof buf - static_cast<std::size_t>(len));
    if (n <= 0) continue;
    if (discard) continue;
    len += static_cast<int>(n);
    // Length of the request from its function code (unit, fc, data, CRC).
    int need = 0;
    if (len >= 2) {
      const std::uint8_t fc = buf[1];
      if (fc >= 1 && fc <= 6) {
        need = 8;
      } else if (fc == 15 || fc == 16) {
        need = len >= 7 ? 9 + buf[6] : 0;
      }  // an unknown function code: its length is unknown, so the frame ends at the next silence
    }
    if (need == 0 || len < need) {
      if (len >= static_cast<int>(sizeof buf)) discard = true;
      continue;
    }
    const std::uint16_t crc = static_cast<std::uint16_t>(buf[need - 2] | (buf[need - 1] << 8));
    if (crc16_modbus(buf, need - 2) != crc || len > need) {
      discard = true;  // noise, a torn frame, or another unit's reply
      if (len == need) stats_.bad_frames.fetch_add(1);
      continue;
    }
    answer(need);
    len = 0;
  }
}

}  // namespace hc::app::io
