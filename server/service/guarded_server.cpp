#include "server/service/guarded_server.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <vector>

namespace demcal::service {

namespace {

using Clock = std::chrono::steady_clock;

std::string address_of(const sockaddr_storage& a, int* port) {
  char buf[INET6_ADDRSTRLEN] = {0};
  if (a.ss_family == AF_INET) {
    const auto* in = reinterpret_cast<const sockaddr_in*>(&a);
    inet_ntop(AF_INET, &in->sin_addr, buf, sizeof buf);
    if (port) *port = ntohs(in->sin_port);
  } else if (a.ss_family == AF_INET6) {
    const auto* in6 = reinterpret_cast<const sockaddr_in6*>(&a);
    inet_ntop(AF_INET6, &in6->sin6_addr, buf, sizeof buf);
    if (port) *port = ntohs(in6->sin6_port);
  }
  return buf;
}

/// A socket stream whose reads stop at a deadline and a byte budget per request.
class DeadlineStream : public httplib::Stream {
 public:
  DeadlineStream(int sock, time_t read_s, time_t write_s) : sock_(sock), read_s_(read_s), write_s_(write_s) {}

  void begin(std::size_t budget, int timeout_s) {
    budget_ = budget;
    deadline_ = Clock::now() + std::chrono::seconds(timeout_s);
  }
  /// A read of this request stopped at its deadline (the client was too slow): the answer is
  /// its last on the connection, which is not kept alive for another request.
  bool timed_out() const { return timed_out_; }
  bool buffered() const { return off_ < len_; }

  bool is_readable() const override { return buffered() || wait_to_read(); }
  bool is_writable() const override { return wait(POLLOUT, static_cast<int>(write_s_ * 1000)) > 0; }

  ssize_t read(char* ptr, size_t size) override {
    if (off_ < len_) {
      const size_t n = std::min(size, len_ - off_);
      std::memcpy(ptr, buf_.data() + off_, n);
      off_ += n;
      return static_cast<ssize_t>(n);
    }
    if (budget_ == 0) return -1;
    if (!wait_to_read()) return -1;
    off_ = len_ = 0;
    if (size >= buf_.size()) {
      const ssize_t n = ::recv(sock_, ptr, std::min(size, budget_), 0);
      if (n > 0) budget_ -= static_cast<size_t>(n);
      return n;
    }
    const ssize_t n = ::recv(sock_, buf_.data(), std::min(buf_.size(), budget_), 0);
    if (n <= 0) return n;
    budget_ -= static_cast<size_t>(n);
    len_ = static_cast<size_t>(n);
    const size_t k = std::min(size, len_);
    std::memcpy(ptr, buf_.data(), k);
    off_ = k;
    return static_cast<ssize_t>(k);
  }

  ssize_t write(const char* ptr, size_t size) override {
    if (wait(POLLOUT, static_cast<int>(write_s_ * 1000)) <= 0) return -1;
    return ::send(sock_, ptr, size, MSG_NOSIGNAL);
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    sockaddr_storage a{};
    socklen_t len = sizeof a;
    port = 0;
    if (::getpeername(sock_, reinterpret_cast<sockaddr*>(&a), &len) == 0) ip = address_of(a, &port);
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    sockaddr_storage a{};
    socklen_t len = sizeof a;
    port = 0;
    if (::getsockname(sock_, reinterpret_cast<sockaddr*>(&a), &len) == 0) ip = address_of(a, &port);
  }
  socket_t socket() const override { return sock_; }

 private:
  /// The read timeout, shortened to what is left before the request's deadline (0 once past).
  int read_timeout_ms() const {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline_ - Clock::now()).count();
    if (left <= 0) return 0;
    return static_cast<int>(std::min<long long>(left, read_s_ * 1000));
  }
  /// Data to read before the deadline; a wait that ends at the deadline marks the request.
  bool wait_to_read() const {
    const int ms = read_timeout_ms();
    if (wait(POLLIN, ms) > 0) return true;
    // A wait for what was left of the request's time (not the plain read timeout): the
    // deadline. (poll's whole milliseconds may end it a fraction before the deadline itself.)
    if (ms < read_s_ * 1000) timed_out_ = true;
    return false;
  }
  int wait(short events, int timeout_ms) const {
    if (timeout_ms <= 0 && events == POLLIN) return 0;
    pollfd p{sock_, events, 0};
    int r;
    do {
      r = ::poll(&p, 1, timeout_ms);
    } while (r < 0 && errno == EINTR);
    if (r > 0 && (p.revents & (POLLERR | POLLNVAL))) return -1;
    return r;
  }

  int sock_;
  time_t read_s_, write_s_;
  Clock::time_point deadline_ = Clock::now();
  size_t budget_ = 0;
  std::vector<char> buf_ = std::vector<char>(4096);
  size_t off_ = 0, len_ = 0;
  mutable bool timed_out_ = false;
};

struct Current {
  DeadlineStream* stream = nullptr;
  const ConnectionLimits* limits = nullptr;
  bool close = false;
};
thread_local Current t_current;

void refuse(int sock) {
  static const std::string body =
      "{\"error\": {\"message\": \"the server has too many open connections; try again\", "
      "\"rule\": \"the server has too many open connections; try again\"}}\n";
  const std::string msg = "HTTP/1.1 503 Service Unavailable\r\nContent-Type: application/json\r\nRetry-After: 1\r\n"
                          "Connection: close\r\nContent-Length: " +
                          std::to_string(body.size()) + "\r\n\r\n" + body;
  timeval tv{1, 0};
  ::setsockopt(sock, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
  (void)::send(sock, msg.data(), msg.size(), MSG_NOSIGNAL);
}

}  // namespace

GuardedServer::GuardedServer(ConnectionLimits limits) : limits_(limits) {
  const int threads = limits_.max_connections + 8;
  new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<size_t>(threads)); };
}

void GuardedServer::allow_body(std::size_t body_bytes) {
  if (t_current.stream && t_current.limits) t_current.stream->begin(body_bytes, t_current.limits->body_timeout_s);
}

void GuardedServer::close_after_response() { t_current.close = true; }

bool GuardedServer::bind_with_backlog(const std::string& host, int port, int backlog) {
  if (!bind_to_port(host.c_str(), port)) return false;
  return ::listen(svr_sock_, backlog) == 0;
}

int GuardedServer::open_connections() {
  std::lock_guard<std::mutex> lock(mutex_);
  return open_;
}

bool GuardedServer::process_and_close_socket(socket_t sock) {
  std::string client;
  {
    sockaddr_storage a{};
    socklen_t len = sizeof a;
    if (::getpeername(sock, reinterpret_cast<sockaddr*>(&a), &len) == 0) client = address_of(a, nullptr);
  }
  bool admitted = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    int& mine = per_client_[client];
    if (open_ < limits_.max_connections && mine < limits_.max_connections_per_client) {
      ++open_;
      ++mine;
      admitted = true;
    } else if (mine == 0) {
      per_client_.erase(client);
    }
  }
  bool ret = false;
  if (!admitted) {
    refuse(sock);
  } else {
    DeadlineStream strm(sock, std::max<time_t>(1, read_timeout_sec_), std::max<time_t>(1, write_timeout_sec_));
    t_current = {&strm, &limits_, false};
    size_t count = keep_alive_max_count_;
    while (svr_sock_ != INVALID_SOCKET && count > 0) {
      // Wait for the next request (the keep-alive timeout), noticing a stopping server.
      bool ready = strm.buffered();
      const auto until = Clock::now() + std::chrono::seconds(std::max<time_t>(1, keep_alive_timeout_sec_));
      while (!ready && svr_sock_ != INVALID_SOCKET && Clock::now() < until) {
        pollfd p{sock, POLLIN, 0};
        const int r = ::poll(&p, 1, 100);
        if (r < 0 && errno != EINTR) break;
        if (r > 0) ready = true;
      }
      if (!ready) break;
      strm.begin(limits_.max_header_bytes, limits_.header_timeout_s);
      t_current.close = false;
      bool closed = false;
      try {
        ret = process_request(strm, count == 1, closed, nullptr);
      } catch (...) {
        ret = false;
      }
      if (!ret || closed || t_current.close || strm.timed_out()) break;
      --count;
    }
    if (t_current.close) {
      // A refused request's body was left unread: read what the client still sends (a second
      // at most) before closing, so that it gets the answer instead of a reset.
      ::shutdown(sock, SHUT_WR);
      char sink[4096];
      const auto until = Clock::now() + std::chrono::seconds(1);
      std::size_t drained = 0;
      while (Clock::now() < until && drained < (4u << 20)) {
        pollfd p{sock, POLLIN, 0};
        if (::poll(&p, 1, 100) <= 0) continue;
        const ssize_t n = ::recv(sock, sink, sizeof sink, 0);
        if (n <= 0) break;
        drained += static_cast<std::size_t>(n);
      }
    }
    t_current = {};
  }
  ::shutdown(sock, SHUT_RDWR);
  ::close(sock);
  if (admitted) {
    std::lock_guard<std::mutex> lock(mutex_);
    --open_;
    auto it = per_client_.find(client);
    if (it != per_client_.end() && --it->second <= 0) per_client_.erase(it);
  }
  return ret;
}

}  // namespace demcal::service
