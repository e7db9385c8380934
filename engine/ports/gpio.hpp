#pragma once
// Port: the cabinet's digital lines: a start/mode button (debounced by the adapter), a
// status LED and a latency pin toggled when a packet is sent (for an external scope).
namespace kata {

class Gpio {
 public:
  virtual ~Gpio() = default;
  // The button's debounced state (true = pressed). Non-blocking.
  virtual bool button_pressed() noexcept = 0;
  virtual void set_status_led(bool on) noexcept = 0;
  virtual void toggle_latency_pin() noexcept = 0;
};

}  // namespace kata
