#include "procedures/monitor/metrics_server.hpp"

#include <httplib.h>
#include <sys/socket.h>

#include <charconv>
#include <mutex>
#include <optional>
#include <thread>

#include <fmt/format.h>

#include "core/errors.hpp"

namespace timerig::procedures::monitor {

namespace {

struct Address {
  std::string host;
  int port = 0;
};

Address parse_address(const std::string& host_port) {
  const auto colon = host_port.rfind(':');
  auto bad = [&] {
    return BadInput(fmt::format(
        "--metrics: got \"{}\", expected HOST:PORT (e.g. 127.0.0.1:9464; port 0 takes a free one)", host_port));
  };
  if (colon == std::string::npos || colon == 0 || colon + 1 == host_port.size()) {
    throw bad();
  }
  Address a;
  a.host = host_port.substr(0, colon);
  if (a.host.size() > 2 && a.host.front() == '[' && a.host.back() == ']') {
    a.host = a.host.substr(1, a.host.size() - 2);
  }
  const std::string port = host_port.substr(colon + 1);
  const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), a.port);
  if (ec != std::errc{} || end != port.data() + port.size() || a.port < 0 || a.port > 65535) {
    throw bad();
  }
  return a;
}

}  // namespace

struct MetricsServer::Impl {
  httplib::Server server;
  std::thread thread;
  std::mutex mutex;
  std::optional<std::string> text;
  std::string host;
  int port = 0;
};

MetricsServer::MetricsServer(const std::string& host_port) : impl_(std::make_unique<Impl>()) {
  const Address address = parse_address(host_port);
  auto& i = *impl_;
  i.host = address.host;
  // SO_REUSEADDR only: httplib's default adds SO_REUSEPORT, which would let a second monitor bind
  // the same port and take half of the scrapes without an error.
  i.server.set_socket_options([](socket_t sock) {
    int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
  });
  i.server.Get("/metrics", [&i](const httplib::Request&, httplib::Response& res) {
    const std::lock_guard lock(i.mutex);
    if (!i.text) {
      res.status = 503;
      res.set_content("the monitor has not completed its first second yet\n", "text/plain");
      return;
    }
    res.set_content(*i.text, "text/plain; version=0.0.4; charset=utf-8");
  });
  if (address.port == 0) {
    i.port = i.server.bind_to_any_port(address.host);
  } else if (i.server.bind_to_port(address.host, address.port)) {
    i.port = address.port;
  } else {
    i.port = -1;
  }
  if (i.port <= 0) {
    throw DeviceError(fmt::format("--metrics {}: cannot listen there (address in use, or not this host's)", host_port));
  }
  i.thread = std::thread([&i] { i.server.listen_after_bind(); });
}

MetricsServer::~MetricsServer() {
  impl_->server.stop();
  if (impl_->thread.joinable()) {
    impl_->thread.join();
  }
}

void MetricsServer::publish(std::string text) {
  const std::lock_guard lock(impl_->mutex);
  impl_->text = std::move(text);
}

int MetricsServer::port() const { return impl_->port; }

std::string MetricsServer::url() const {
  const bool v6 = impl_->host.find(':') != std::string::npos;
  return fmt::format("http://{}{}{}:{}/metrics", v6 ? "[" : "", impl_->host, v6 ? "]" : "", impl_->port);
}

}  // namespace timerig::procedures::monitor
