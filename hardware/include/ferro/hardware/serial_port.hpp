#pragma once
// A serial device (or pseudo-terminal) in raw 8N1 mode without flow control, read and written
// with timeouts. The port is locked (flock) while open, so two programs cannot drive one DSP.

#include <cstddef>
#include <cstdint>
#include <string>

namespace ferro::hardware {

class SerialPort {
 public:
  /// Throws InputError for a path that cannot be opened or is not a terminal,
  /// std::invalid_argument for a baud rate termios does not offer (see supportsBaud), and
  /// std::runtime_error when another program holds it.
  SerialPort(const std::string& path, int baud);
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  enum class Io { kDone, kTimeout, kGone };
  /// Writes all of `data` within timeout_s. kGone: the device hung up or failed.
  Io write(const std::uint8_t* data, std::size_t size, double timeout_s);
  /// Waits up to timeout_s for input and reads what is there (up to `capacity` bytes) into
  /// `buffer`; `received` is 0 on kTimeout. Signals do not cut the wait short.
  Io read(std::uint8_t* buffer, std::size_t capacity, double timeout_s, std::size_t& received);
  /// Reads whatever has arrived, without waiting.
  Io readAvailable(std::uint8_t* buffer, std::size_t capacity, std::size_t& received);
  /// Throws away input not read yet.
  void discardInput();

  const std::string& path() const { return path_; }
  static bool supportsBaud(int baud);

 private:
  int fd_ = -1;
  std::string path_;
};

}  // namespace ferro::hardware
