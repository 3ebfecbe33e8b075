// SPDX-License-Identifier: BSD-3-Clause
// endpoint.cpp - serial ports (raw termios) and UDP sockets, all non-blocking.
#include <arpa/inet.h>
#include <errno.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cstring>
#include <string>

#include "cli_io.h"
#include "link.h"

namespace quadlink {

namespace {

struct Rate {
  int baud;
  speed_t speed;
};
const Rate kRates[] = {{1200, B1200},     {2400, B2400},     {4800, B4800},    {9600, B9600},
                       {19200, B19200},   {38400, B38400},   {57600, B57600},  {115200, B115200},
                       {230400, B230400}, {460800, B460800}, {921600, B921600}};

std::string errno_text(int e) { return std::strerror(e); }

sockaddr_in address(const std::string& host, int port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons((uint16_t)port);
  if (inet_pton(AF_INET, host.c_str(), &a.sin_addr) != 1) {
    throw cli_io::CommandLineError("'" + host + "' is not an IPv4 address (e.g. 127.0.0.1)");
  }
  return a;
}

}  // namespace

unsigned termios_speed(int baud) {
  for (const Rate& r : kRates) {
    if (r.baud == baud) return (unsigned)r.speed;
  }
  throw cli_io::CommandLineError("--baud " + std::to_string(baud) +
                                 " is not a standard rate (9600, 19200, 38400, 57600, 115200, ...)");
}

EndpointSpec parse_udp(const std::string& text, EndpointSpec::Kind kind) {
  EndpointSpec s;
  s.kind = kind;
  const size_t colon = text.rfind(':');
  const std::string port = colon == std::string::npos ? text : text.substr(colon + 1);
  if (colon != std::string::npos && colon > 0) s.host = text.substr(0, colon);
  char* end = nullptr;
  const long p = std::strtol(port.c_str(), &end, 10);
  if (port.empty() || *end != '\0' || p < 1 || p > 65535) {
    throw cli_io::CommandLineError(cli_io::excerpt(text) + " is not HOST:PORT (a port 1..65535)");
  }
  s.port = (int)p;
  address(s.host, s.port);  // checks the host
  return s;
}

Endpoint::Endpoint(const EndpointSpec& spec) : spec_(spec) {
  if (spec.kind == EndpointSpec::Kind::kSerial) {
    const speed_t speed = (speed_t)termios_speed(spec.baud);
    fd_ = ::open(spec.device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) {
      const int e = errno;
      std::string why = errno_text(e);
      if (e == ENOENT) why = "no such serial port (is the XBee plugged in? see ls /dev/ttyUSB*)";
      if (e == EACCES) why = "permission denied (add yourself to the dialout group, then log in again)";
      throw cli_io::BadInput(spec.device + ": " + why);
    }
    termios t{};
    if (tcgetattr(fd_, &t) != 0) {
      const int e = errno;
      ::close(fd_);
      fd_ = -1;
      throw cli_io::BadInput(spec.device + ": not a serial port (" + errno_text(e) + ")");
    }
    // Raw 8N1, no flow control, no modem lines: the XBee's serial side as X-CTU sets it.
    cfmakeraw(&t);
    t.c_cflag &= ~(tcflag_t)(CSTOPB | PARENB | CRTSCTS);
    t.c_cflag |= CLOCAL | CREAD | CS8;
    t.c_cc[VMIN] = 0;
    t.c_cc[VTIME] = 0;
    cfsetispeed(&t, speed);
    cfsetospeed(&t, speed);
    if (tcsetattr(fd_, TCSANOW, &t) != 0) {
      const int e = errno;
      ::close(fd_);
      fd_ = -1;
      throw cli_io::BadInput(spec.device + ": cannot set " + std::to_string(spec.baud) + " baud (" + errno_text(e) +
                             ")");
    }
    tcflush(fd_, TCIOFLUSH);
    have_peer_ = true;
    return;
  }
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw cli_io::BadInput("cannot open a UDP socket (" + errno_text(errno) + ")");
  if (spec.kind == EndpointSpec::Kind::kUdpIn) {
    const sockaddr_in a = address(spec.host, spec.port);
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
      const int e = errno;
      ::close(fd_);
      fd_ = -1;
      throw cli_io::BadInput("cannot listen on UDP " + spec.host + ":" + std::to_string(spec.port) + " (" +
                             errno_text(e) + (e == EADDRINUSE ? ": is a ground station already listening there?" : "") +
                             ")");
    }
  } else {
    const sockaddr_in a = address(spec.host, spec.port);
    peer_.assign(reinterpret_cast<const uint8_t*>(&a), reinterpret_cast<const uint8_t*>(&a) + sizeof a);
    have_peer_ = true;
  }
}

Endpoint::~Endpoint() {
  if (fd_ >= 0) ::close(fd_);
}

std::string Endpoint::describe() const {
  switch (spec_.kind) {
    case EndpointSpec::Kind::kSerial: return spec_.device + " at " + std::to_string(spec_.baud) + " baud";
    case EndpointSpec::Kind::kUdpOut: return "udp " + spec_.host + ":" + std::to_string(spec_.port);
    case EndpointSpec::Kind::kUdpIn: return "udp listening on " + spec_.host + ":" + std::to_string(spec_.port);
  }
  return "?";
}

size_t Endpoint::read(std::vector<uint8_t>* out) {
  uint8_t buf[2048];
  size_t total = 0;
  for (;;) {
    ssize_t n;
    if (spec_.kind == EndpointSpec::Kind::kSerial) {
      n = ::read(fd_, buf, sizeof buf);
      if (n == 0) break;  // VMIN 0: nothing there
      if (n < 0 && (errno == EAGAIN || errno == EINTR)) break;
      if (n < 0) throw cli_io::BadInput(spec_.device + ": the serial port went away (" + errno_text(errno) + ")");
    } else {
      sockaddr_in from{};
      socklen_t len = sizeof from;
      n = ::recvfrom(fd_, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from), &len);
      if (n < 0) break;  // EAGAIN, or ECONNREFUSED from a peer not listening yet: not fatal
      if (spec_.kind == EndpointSpec::Kind::kUdpIn) {
        peer_.assign(reinterpret_cast<const uint8_t*>(&from), reinterpret_cast<const uint8_t*>(&from) + sizeof from);
        have_peer_ = true;
      }
    }
    out->insert(out->end(), buf, buf + n);
    total += (size_t)n;
  }
  return total;
}

bool Endpoint::write(const uint8_t* p, size_t n) {
  if (n == 0) return true;
  if (spec_.kind == EndpointSpec::Kind::kSerial) {
    if (queue_.size() + n > kSerialQueueBytes) {
      dropped_ += n;
      return false;
    }
    queue_.insert(queue_.end(), p, p + n);
    flush();
    return true;
  }
  if (!have_peer_) {
    dropped_ += n;
    return false;
  }
  const ssize_t sent =
      ::sendto(fd_, p, n, MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(peer_.data()), (socklen_t)peer_.size());
  if (sent != (ssize_t)n) {
    dropped_ += n;  // nobody listening (ECONNREFUSED) or a full socket buffer
    return false;
  }
  return true;
}

void Endpoint::flush() {
  while (!queue_.empty()) {
    const ssize_t n = ::write(fd_, queue_.data(), queue_.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno == EAGAIN) return;
    if (n < 0) throw cli_io::BadInput(spec_.device + ": the serial port went away (" + errno_text(errno) + ")");
    queue_.erase(queue_.begin(), queue_.begin() + n);
    if (n == 0) return;
  }
}

}  // namespace quadlink
