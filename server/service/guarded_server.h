// cpp-httplib's server with the connection handling of the service: every connection is
// counted (in all and per client address; over a cap it is answered 503 and closed at once),
// and every request must arrive in time and in size — its request line and headers within
// `header_timeout_s` and `max_header_bytes`, its body (after the pre-routing handler has seen
// the headers and called allow_body) within `body_timeout_s` and the bytes allowed. A client
// that sends slowly (slowloris) or too much is cut off without holding a worker thread for long.
//
// The worker pool has max_connections + a few threads, so a connection over the cap can always
// be refused, and the API answers whatever the open connections are doing.
#pragma once

#include <httplib.h>

#include <cstddef>
#include <map>
#include <mutex>
#include <string>

#include "server/service/limits.h"

namespace demcal::service {

class GuardedServer : public httplib::Server {
 public:
  explicit GuardedServer(ConnectionLimits limits);
  const ConnectionLimits& limits() const { return limits_; }

  /// From the pre-routing handler (the connection's own thread): the headers are in and
  /// acceptable; the body may take `body_bytes` more bytes and body_timeout_s seconds.
  static void allow_body(std::size_t body_bytes);
  /// The connection is closed after the current response (its body was left unread).
  static void close_after_response();

  int open_connections();

  /// bind_to_port, then a listen queue of `backlog` connections: cpp-httplib's own is 5, and a
  /// burst beyond it is completed by the kernel's SYN-ACK retries seconds late (past the header
  /// deadline that should have cut a slow client). Linux takes a second listen() as a resize.
  bool bind_with_backlog(const std::string& host, int port, int backlog);

 private:
  bool process_and_close_socket(socket_t sock) override;
  ConnectionLimits limits_;
  std::mutex mutex_;
  int open_ = 0;
  std::map<std::string, int> per_client_;
};

}  // namespace demcal::service
