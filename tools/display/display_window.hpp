#pragma once
// The window of `kata display` (SDL2): resizable, or full screen on the desktop's mode
// for a kiosk; each picture (a Canvas) is uploaded as a streaming texture and presented
// (in step with the display's refresh when the driver offers vsync). SDL is initialised
// by the first window and shut down by its destructor, never in headless mode. SDL's own
// SIGINT/SIGTERM handlers are turned off: kata's stop signals (platform/linux) stop it.
// One thread (the one that created it).
#include <memory>

#include "tools/picture/canvas.hpp"

namespace kata::display {

struct WindowEvents {
  bool quit = false;     // the window was closed, or Esc / q pressed
  bool resized = false;  // the drawable size changed: size() has the new one
  bool exposed = false;  // the window needs its picture again
};

class DisplayWindow {
 public:
  // Throws std::runtime_error with SDL's message (no display server, no video driver).
  DisplayWindow(const char* title, int width, int height, bool fullscreen);
  ~DisplayWindow();
  DisplayWindow(const DisplayWindow&) = delete;
  DisplayWindow& operator=(const DisplayWindow&) = delete;

  // Handles every pending event without waiting.
  WindowEvents poll_events();
  // The drawable size in pixels (what a picture should be drawn at).
  int width() const noexcept { return width_; }
  int height() const noexcept { return height_; }
  // The display's refresh rate in Hz (60 when the driver does not say).
  int refresh_hz() const noexcept { return refresh_hz_; }
  // Uploads and presents; a picture of another size is scaled to the window.
  void present(const picture::Canvas& canvas);
  const char* driver() const noexcept;

 private:
  struct Sdl;
  std::unique_ptr<Sdl> sdl_;
  int width_ = 0, height_ = 0, refresh_hz_ = 60;
};

}  // namespace kata::display
