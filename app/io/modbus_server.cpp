// app/io/modbus_server.cpp — Modbus servers: TCP on a libmodbus-opened listening socket with own MBAP framing (poll, per-client slots), RTU on a libmodbus-configured port with own framing; RegisterMap answers.
#include "io/modbus_server.hpp"

#include <modbus/modbus.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <pthread.h>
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
// TCP. One thread serves every client and never waits for one: it polls them all, keeps what each
// has sent so far in that client's slot, and answers a request once the bytes its MBAP header
// announces are all there. A request must be whole within kFrameTimeoutUs of its first byte, and a
// client must take a reply within kSendTimeoutUs of the server's first failed try to send it
// (socket buffers full), else the client is dropped.
constexpr std::uint64_t kFrameTimeoutUs = 200000;
constexpr std::uint64_t kSendTimeoutUs = 100000;
// MBAP length = unit id + PDU: at least a function code, at most a 260-byte ADU.
constexpr int kMinMbapLength = 2;
constexpr int kMaxMbapLength = 1 + kMaxPduBytes;
constexpr int kMaxAdu = kMbapBytes - 1 + kMaxMbapLength;
static_assert(kMaxAdu == MODBUS_TCP_MAX_ADU_LENGTH, "a client slot holds one whole Modbus TCP ADU");
constexpr int kAcceptBurst = 16;  // connections taken per poll round (a flood cannot starve the clients)
// accept() failing for want of descriptors or memory leaves the connection in the backlog and the
// listening socket readable: accepting pauses this long instead of spinning on it.
constexpr std::uint64_t kAcceptPauseUs = 100000;

modbus_t* as_ctx(void* p) { return static_cast<modbus_t*>(p); }

std::uint64_t mono_us() {
  timespec t{};
  ::clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::uint64_t>(t.tv_sec) * 1000000u + static_cast<std::uint64_t>(t.tv_nsec) / 1000u;
}

// One TCP client's slot: fixed size, so kClientCap of them are the server's whole memory for
// clients. `in` holds at most one request (with the start of the next when they were pipelined);
// `out` holds the rest of one reply the socket did not take, and while it does the client's
// further requests wait in its socket.
struct TcpClient {
  int fd = -1;
  std::uint64_t last_us = 0;      // source clock: last byte received (idle timeout)
  std::uint64_t frame_us = 0;     // monotonic: first byte of the partial request in `in`
  std::uint64_t blocked_us = 0;   // monotonic: when sending `out` first found the socket full
  bool eof = false;               // the client half-closed: answer what is in `in`, then close
  int in_len = 0;
  int out_off = 0;
  int out_len = 0;
  std::uint8_t in[kMaxAdu];
  std::uint8_t out[kMaxAdu];
};

enum class SendResult { done, pending, failed };

// Sends what is left of c.out without waiting.
SendResult flush(TcpClient& c, std::uint64_t mono) {
  while (c.out_off < c.out_len) {
    const ssize_t w = ::send(c.fd, c.out + c.out_off, static_cast<std::size_t>(c.out_len - c.out_off), MSG_NOSIGNAL);
    if (w < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN || errno == EWOULDBLOCK) {
        if (c.blocked_us == 0) c.blocked_us = mono;
        return SendResult::pending;
      }
      return SendResult::failed;
    }
    c.out_off += static_cast<int>(w);
  }
  c.out_off = c.out_len = 0;
  c.blocked_us = 0;
  return SendResult::done;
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
  // libmodbus only opens the listening socket; tcp_loop() frames the requests itself (MBAP
  // header) and the register map answers them.
  listen_fd_ = modbus_tcp_listen(ctx, tcp_cfg_.max_clients + 1);
  if (listen_fd_ < 0) {
    err = "modbus tcp: cannot listen on " + cfg.bind + ":" + std::to_string(cfg.port) + ": " +
          modbus_strerror(errno);
    modbus_free(ctx);
    return false;
  }
  // Non-blocking: tcp_loop() accepts until the backlog is empty without ever waiting in accept().
  ::fcntl(listen_fd_, F_SETFL, ::fcntl(listen_fd_, F_GETFL) | O_NONBLOCK);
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
  TcpClient clients[kClientCap];
  pollfd pfd[1 + kClientCap];
  int slot_of[1 + kClientCap];
  std::uint8_t reply_pdu[kMaxPduBytes];
  const std::uint64_t idle_us = static_cast<std::uint64_t>(tcp_cfg_.idle_timeout_s) * 1000000u;
  auto drop = [&](TcpClient& c) {
    ::close(c.fd);
    c = TcpClient{};
    stats_.clients.fetch_sub(1);
  };
  // Answers the whole requests at the front of c.in, one after another, until a reply has to
  // wait for the client to read. False when the client was dropped (a bad MBAP length, or the
  // socket failed).
  auto serve = [&](TcpClient& c, std::uint64_t mono) {
    while (c.out_len == 0 && c.in_len >= kMbapBytes - 1) {
      const int mbap_len = (c.in[4] << 8) | c.in[5];  // unit id + PDU
      if (mbap_len < kMinMbapLength || mbap_len > kMaxMbapLength) {
        stats_.bad_frames.fetch_add(1);  // not Modbus, or a length that would never end: at once
        drop(c);
        return false;
      }
      const int frame = kMbapBytes - 1 + mbap_len;
      if (c.in_len < frame) return true;  // the rest has not come yet
      if (c.in[2] != 0 || c.in[3] != 0) {
        // Not Modbus (protocol id 0): discarded unanswered, as the Modbus TCP implementation guide
        // has a server do; its length still frames it, so the next request is read as usual.
        stats_.bad_frames.fetch_add(1);
        c.in_len -= frame;
        if (c.in_len > 0) {
          std::memmove(c.in, c.in + frame, static_cast<std::size_t>(c.in_len));
          c.frame_us = mono;
        }
        continue;
      }
      // The PDU is what the MBAP length announces: bytes beyond what the function needs belong
      // to this request (the map ignores them), and a PDU too short for its function is answered
      // as a truncated request.
      const Snapshot snap = src_.snapshot();
      const int rlen = map_.process(c.in + kMbapBytes, mbap_len - 1, snap, src_.now_us(), reply_pdu);
      c.out[0] = c.in[0];  // transaction id echoed
      c.out[1] = c.in[1];
      c.out[2] = 0;  // protocol id: Modbus
      c.out[3] = 0;
      c.out[4] = static_cast<std::uint8_t>((rlen + 1) >> 8);
      c.out[5] = static_cast<std::uint8_t>((rlen + 1) & 0xFF);
      c.out[6] = c.in[6];  // unit id echoed (any unit is answered over TCP)
      std::memcpy(c.out + kMbapBytes, reply_pdu, static_cast<std::size_t>(rlen));
      c.out_len = kMbapBytes + rlen;
      c.out_off = 0;
      c.in_len -= frame;
      if (c.in_len > 0) {  // the start of a pipelined request, read with this one
        std::memmove(c.in, c.in + frame, static_cast<std::size_t>(c.in_len));
        c.frame_us = mono;
      }
      const SendResult sr = flush(c, mono);
      if (sr == SendResult::failed) {
        drop(c);
        return false;
      }
      if (sr == SendResult::done) stats_.served.fetch_add(1);  // else counted once the rest is sent
    }
    return true;
  };

  std::uint64_t accept_paused_until = 0;
  while (!stop_.load()) {
    // Wait for the listening socket and every client, no longer than the nearest deadline.
    std::uint64_t mono = mono_us();
    int timeout_ms = kSelectSliceMs;
    auto until = [&](std::uint64_t deadline) {
      const std::uint64_t ms = deadline > mono ? (deadline - mono + 999) / 1000 : 0;
      if (ms < static_cast<std::uint64_t>(timeout_ms)) timeout_ms = static_cast<int>(ms);
    };
    const bool accepting = mono >= accept_paused_until;
    if (!accepting) until(accept_paused_until);
    pfd[0] = {listen_fd_, static_cast<short>(accepting ? POLLIN : 0), 0};
    int n = 1;
    for (int i = 0; i < kClientCap; ++i) {
      const TcpClient& c = clients[i];
      if (c.fd < 0) continue;
      // While a reply waits, the client's next requests wait in its socket: it is flow-controlled,
      // and its slot never holds more than one reply.
      pfd[n] = {c.fd, static_cast<short>(c.out_len > 0 ? POLLOUT : POLLIN), 0};
      slot_of[n++] = i;
      if (c.out_len > 0) {
        until(c.blocked_us + kSendTimeoutUs);
      } else if (c.in_len > 0) {
        until(c.frame_us + kFrameTimeoutUs);
      }
    }
    const int r = ::poll(pfd, static_cast<nfds_t>(n), timeout_ms);
    if (r < 0 && errno != EINTR) break;
    mono = mono_us();
    const std::uint64_t now = src_.now_us();
    if (r > 0 && (pfd[0].revents & POLLIN)) {
      for (int k = 0; k < kAcceptBurst; ++k) {
        const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
        if (fd < 0) {  // backlog empty; or out of descriptors or memory: pause, do not spin
          if (errno == EMFILE || errno == ENFILE || errno == ENOBUFS || errno == ENOMEM) {
            accept_paused_until = mono + kAcceptPauseUs;
            stats_.accept_failures.fetch_add(1);
          }
          break;
        }
        TcpClient* slot = nullptr;
        if (stats_.clients.load() < tcp_cfg_.max_clients) {
          for (TcpClient& c : clients) {
            if (c.fd < 0) {
              slot = &c;
              break;
            }
          }
        }
        if (!slot) {
          ::close(fd);  // over the limit: refused cleanly; the connected clients are untouched
          stats_.refused.fetch_add(1);
          continue;
        }
        const int one = 1;  // each reply is one whole message: no waiting for the previous one's ACK
        ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
        slot->fd = fd;
        slot->last_us = now;
        stats_.clients.fetch_add(1);
      }
    }
    for (int k = 1; r > 0 && k < n; ++k) {
      TcpClient& c = clients[slot_of[k]];
      const short ev = pfd[k].revents;
      if (c.fd != pfd[k].fd || ev == 0) continue;
      if (c.out_len > 0) {  // a reply waited for room
        const SendResult sr = flush(c, mono);
        if (sr == SendResult::failed) {
          drop(c);
          continue;
        }
        if (sr == SendResult::pending) continue;
        stats_.served.fetch_add(1);
      } else if (c.in_len < kMaxAdu) {  // (always: serve() leaves less than a whole ADU unanswered)
        // One read per round, at most what completes the slot: every client gets its turn.
        const ssize_t got = ::recv(c.fd, c.in + c.in_len, static_cast<std::size_t>(kMaxAdu - c.in_len), 0);
        if (got > 0) {
          if (c.in_len == 0) c.frame_us = mono;
          c.in_len += static_cast<int>(got);
          c.last_us = now;
        } else if (got == 0) {
          c.eof = true;
        } else if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
          if (c.in_len > 0) stats_.bad_frames.fetch_add(1);  // reset in the middle of a request
          drop(c);
          continue;
        }
      }
      if (!serve(c, mono)) continue;
      if (c.eof && c.out_len == 0) {  // half-closed, and every whole request answered
        if (c.in_len > 0) stats_.bad_frames.fetch_add(1);  // closed in the middle of a request
        drop(c);
      }
    }
    // Deadlines: a reply not taken, a request not whole in time, an idle client.
    for (TcpClient& c : clients) {
      if (c.fd < 0) continue;
      if (c.out_len > 0) {
        if (mono - c.blocked_us >= kSendTimeoutUs) {
          stats_.slow_readers.fetch_add(1);
          drop(c);
        }
      } else if (c.in_len > 0) {
        if (mono - c.frame_us >= kFrameTimeoutUs) {
          stats_.bad_frames.fetch_add(1);
          drop(c);
        }
      } else if (idle_us != 0 && now - c.last_us > idle_us) {
        stats_.idle_closed.fetch_add(1);  // counted before the close, so a client that sees it can read it
        drop(c);
      }
    }
  }
  for (TcpClient& c : clients) {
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
