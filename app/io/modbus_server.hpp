// app/io/modbus_server.hpp — Modbus TCP and RTU servers (libmodbus transport), each on its own thread.
#pragma once
#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

#include "io/register_map.hpp"
#include "state.hpp"

namespace hc::app::io {

// Where the servers read the state they answer from (a seqlock copy: consistent, never blocks
// the writer). Called on the server threads.
class SnapshotSource {
 public:
  virtual ~SnapshotSource() = default;
  virtual Snapshot snapshot() const = 0;
  virtual std::uint64_t now_us() const = 0;
};

struct TcpServerConfig {
  std::string bind = "0.0.0.0";
  int port = 502;
  int max_clients = 8;
  int idle_timeout_s = 60;  // 0 = never
};

struct RtuServerConfig {
  std::string device;
  int baud = 19200;
  char parity = 'E';  // 'N', 'E', 'O'
  int stop_bits = 1;
  int unit_id = 1;
};

// Counters the servers keep (read from any thread).
struct ModbusStats {
  std::atomic<std::uint32_t> refused{0};         // TCP connections over max_clients, closed at once
  std::atomic<std::uint32_t> idle_closed{0};     // TCP clients disconnected for idleness
  std::atomic<std::uint32_t> served{0};          // responses sent (TCP + RTU)
  std::atomic<std::uint32_t> bad_frames{0};      // CRC errors, truncated or malformed frames; TCP: bad
                                                 // MBAP lengths, requests not whole within 200 ms
  std::atomic<std::uint32_t> slow_readers{0};    // TCP clients dropped for not taking a reply within 100 ms
  std::atomic<std::uint32_t> accept_failures{0}; // accept() out of descriptors or memory (accepting pauses 100 ms)
  std::atomic<int> clients{0};                   // TCP clients connected now
  std::atomic<bool> tcp_listening{false};
  std::atomic<bool> rtu_open{false};
};

// Both servers share one RegisterMap (its state is atomic). start_*() allocate the libmodbus
// context and the thread; after that, serving a request allocates nothing. stop() joins.
// TCP: one thread polls the listening socket and every client and never waits for any one of
// them; it frames requests by their MBAP header in a fixed slot per client (one 260-byte ADU in,
// one reply out). max_clients (at most 64, the schema's cap and the number of slots) bounds the
// clients; one more is accepted and closed at once (refused).
class ModbusServer {
 public:
  ModbusServer(RegisterMap& map, const SnapshotSource& src) : map_(map), src_(src) {}
  ~ModbusServer() { stop(); }
  ModbusServer(const ModbusServer&) = delete;
  ModbusServer& operator=(const ModbusServer&) = delete;

  [[nodiscard]] bool start_tcp(const TcpServerConfig& cfg, std::string& err);
  [[nodiscard]] bool start_rtu(const RtuServerConfig& cfg, std::string& err);
  void stop();
  const ModbusStats& stats() const { return stats_; }

 private:
  void tcp_loop();
  void rtu_loop();

  RegisterMap& map_;
  const SnapshotSource& src_;
  ModbusStats stats_;
  std::atomic<bool> stop_{false};
  TcpServerConfig tcp_cfg_;
  RtuServerConfig rtu_cfg_;
  void* tcp_ctx_ = nullptr;  // modbus_t*
  void* rtu_ctx_ = nullptr;
  int listen_fd_ = -1;
  std::thread tcp_thread_;
  std::thread rtu_thread_;
};

}  // namespace hc::app::io
