#pragma once
// A kata::Gpio with no hardware: the test sets the (already debounced) button state and
// reads back the LED and the latency pin, and how often the pin was toggled. Every
// member is a relaxed atomic, so the loop's threads and the test may use it at once.
#include <atomic>
#include <cstdint>

#include "engine/ports/gpio.hpp"

namespace kata {

class SimulatedGpio final : public Gpio {
 public:
  bool button_pressed() noexcept override { return button_.load(std::memory_order_relaxed); }
  void set_status_led(bool on) noexcept override { led_.store(on, std::memory_order_relaxed); }
  void toggle_latency_pin() noexcept override {
    pin_.store(!pin_.load(std::memory_order_relaxed), std::memory_order_relaxed);
    toggles_.fetch_add(1, std::memory_order_relaxed);
  }

  void set_button(bool pressed) noexcept { button_.store(pressed, std::memory_order_relaxed); }
  bool status_led() const noexcept { return led_.load(std::memory_order_relaxed); }
  bool latency_pin() const noexcept { return pin_.load(std::memory_order_relaxed); }
  std::uint64_t latency_toggles() const noexcept { return toggles_.load(std::memory_order_relaxed); }

 private:
  std::atomic<bool> button_{false};
  std::atomic<bool> led_{false};
  std::atomic<bool> pin_{false};
  std::atomic<std::uint64_t> toggles_{0};
};

}  // namespace kata
