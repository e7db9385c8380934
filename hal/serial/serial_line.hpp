#pragma once
// Opening a serial device the way the pose link needs it (docs/protocol.md): termios
// raw mode (cfmakeraw: no translation of 0x0D/0x0A, no signal on 0x03, no XON/XOFF),
// 8N1, no hardware flow control, modem lines ignored (CLOCAL), the given baud rate, and
// non-blocking reads and writes (VMIN = VTIME = 0, O_NONBLOCK). The sink writes through
// it (serial_pose_sink), the display reads through it (kata display). No exceptions,
// no allocation in open_raw_serial_line: the sink reopens a vanished device from its send().
#include <string>
#include <string_view>

namespace kata::serial {

struct SerialSpec {
  std::string device;
  int baud = 115200;
};

// "DEVICE" or "DEVICE@BAUD" (the command line's serial:DEVICE[@BAUD]); the baud rate
// must be supported (below). Throws std::invalid_argument naming the spec.
SerialSpec parse_serial_spec(std::string_view spec);

// The rates the sink accepts: 9600 19200 38400 57600 115200 230400 460800 500000 576000
// 921600 1000000 1500000 2000000 3000000 4000000. False for any other.
bool is_supported_baud(int baud) noexcept;
// "9600, 19200, ..." for error messages.
std::string supported_bauds_text();

// A device opened by open_raw_serial_line, or why it could not be.
struct OpenedLine {
  int fd = -1;                   // >= 0 on success; the caller closes it
  int error = 0;                 // errno of the step that failed
  const char* failed_step = "";  // what failed, in words ("cannot open", ...)
};

// Opens `device` (access: O_RDONLY, O_WRONLY or O_RDWR) non-blocking and sets it raw at
// `baud`; an unsupported baud fails with EINVAL ("unsupported baud rate"). A writer
// takes the line exclusively (flock, and TIOCEXCL against other openers but root): a
// second writer fails with "in use by another process (locked)".
OpenedLine open_raw_serial_line(const char* device, int baud, int access) noexcept;

}  // namespace kata::serial
