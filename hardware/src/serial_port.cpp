#include "ferro/hardware/serial_port.hpp"

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>

#include <fcntl.h>
#include <linux/serial.h>
#include <poll.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <fmt/format.h>

#include "ferro/model/input_error.hpp"

namespace ferro::hardware {
namespace {

struct BaudRate {
  int baud;
  speed_t speed;
};

constexpr BaudRate kBaudRates[] = {
    {9600, B9600},       {19200, B19200},     {38400, B38400},     {57600, B57600},     {115200, B115200},
    {230400, B230400},   {460800, B460800},   {500000, B500000},   {576000, B576000},   {921600, B921600},
    {1000000, B1000000}, {1152000, B1152000}, {1500000, B1500000}, {2000000, B2000000}, {2500000, B2500000},
    {3000000, B3000000}, {3500000, B3500000}, {4000000, B4000000},
};

bool speedOf(int baud, speed_t& speed) {
  for (const BaudRate& rate : kBaudRates) {
    if (rate.baud == baud) {
      speed = rate.speed;
      return true;
    }
  }
  return false;
}

using Clock = std::chrono::steady_clock;

/// Milliseconds left until `deadline` for poll(), rounded up so that a wait never ends early.
int msUntil(Clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::microseconds>(deadline - Clock::now()).count();
  return left <= 0 ? 0 : static_cast<int>((left + 999) / 1000);
}

Clock::time_point after(double seconds) {
  return Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

/// Waits for `events` until the deadline, through signals. kDone when ready.
SerialPort::Io waitFor(int fd, short events, Clock::time_point deadline) {
  for (;;) {
    pollfd p{fd, events, 0};
    const int n = ::poll(&p, 1, msUntil(deadline));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return SerialPort::Io::kGone;
    if (n == 0) {
      if (Clock::now() < deadline) continue;
      return SerialPort::Io::kTimeout;
    }
    // Data still buffered is readable even after a hang-up; read() then says so.
    if ((p.revents & events) != 0) return SerialPort::Io::kDone;
    return SerialPort::Io::kGone;
  }
}

}  // namespace

bool SerialPort::supportsBaud(int baud) {
  speed_t speed{};
  return speedOf(baud, speed);
}

SerialPort::SerialPort(const std::string& path, int baud) : path_(path) {
  speed_t speed{};
  if (!speedOf(baud, speed)) {
    throw std::invalid_argument(
        fmt::format("{}: baud rate {} is not one termios offers (e.g. 115200, 230400, 460800, 921600)", path, baud));
  }
  fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) throw InputError(path + ": cannot open the serial port: " + std::strerror(errno));
  termios tio{};
  if (::tcgetattr(fd_, &tio) != 0) {
    const int error = errno;
    ::close(fd_);
    throw InputError(path + ": not a serial port: " + std::strerror(error));
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd_);
    throw std::runtime_error(path + ": the serial port is in use by another program");
  }
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~(CSTOPB | PARENB | CRTSCTS);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  ::cfsetispeed(&tio, speed);
  ::cfsetospeed(&tio, speed);
  if (::tcsetattr(fd_, TCSANOW, &tio) != 0) {
    const int error = errno;
    ::close(fd_);
    throw InputError(path + ": cannot configure the serial port: " + std::strerror(error));
  }
  // USB-serial adapters (FTDI and others) hold received bytes back for up to their latency
  // timer (16 ms by default) before passing them on: a 22-byte reply would miss every reply
  // timeout. Low-latency mode sets that timer to 1 ms. Best effort: terminals that are not
  // such adapters (a pseudo-terminal) do not have it.
  serial_struct serial{};
  if (::ioctl(fd_, TIOCGSERIAL, &serial) == 0 && (serial.flags & ASYNC_LOW_LATENCY) == 0) {
    serial.flags |= ASYNC_LOW_LATENCY;
    ::ioctl(fd_, TIOCSSERIAL, &serial);
  }
  discardInput();
}

SerialPort::~SerialPort() {
  if (fd_ >= 0) ::close(fd_);
}

void SerialPort::discardInput() { ::tcflush(fd_, TCIFLUSH); }

SerialPort::Io SerialPort::write(const std::uint8_t* data, std::size_t size, double timeout_s) {
  const Clock::time_point deadline = after(timeout_s);
  while (size > 0) {
    const ssize_t n = ::write(fd_, data, size);
    if (n > 0) {
      data += n;
      size -= static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno != EAGAIN) return Io::kGone;
    const Io ready = waitFor(fd_, POLLOUT, deadline);
    if (ready != Io::kDone) return ready;
  }
  return Io::kDone;
}

SerialPort::Io SerialPort::readAvailable(std::uint8_t* buffer, std::size_t capacity, std::size_t& received) {
  received = 0;
  for (;;) {
    const ssize_t n = ::read(fd_, buffer, capacity);
    if (n > 0) {
      received = static_cast<std::size_t>(n);
      return Io::kDone;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno != EAGAIN) return Io::kGone;
    // In raw mode with VMIN = VTIME = 0 an empty terminal reads as 0 bytes, like end of file:
    // only poll() tells a hang-up from silence.
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, 0) > 0 && (p.revents & (POLLHUP | POLLERR | POLLNVAL)) != 0) return Io::kGone;
    return Io::kTimeout;
  }
}

SerialPort::Io SerialPort::read(std::uint8_t* buffer, std::size_t capacity, double timeout_s, std::size_t& received) {
  received = 0;
  const Io ready = waitFor(fd_, POLLIN, after(timeout_s));
  if (ready != Io::kDone) return ready;
  return readAvailable(buffer, capacity, received);
}

}  // namespace ferro::hardware
