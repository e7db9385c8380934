#pragma once
// A ControlMac that counts the tags it verifies, wrapping the real one: the control
// datagram and receiver tests use it to show which rejections come before the MAC.
#include <cstdint>
#include <span>

#include "engine/protocol/control_datagram.hpp"

namespace kata::test {

class CountingMac final : public ControlMac {
 public:
  explicit CountingMac(ControlMac& inner) : inner_(inner) {}
  bool compute(std::span<const std::uint8_t> m, std::span<std::uint8_t, kControlMacBytes> t) noexcept override {
    return inner_.compute(m, t);
  }
  bool verify(std::span<const std::uint8_t> m, std::span<const std::uint8_t, kControlMacBytes> t) noexcept override {
    ++verified;
    return inner_.verify(m, t);
  }
  int verified = 0;

 private:
  ControlMac& inner_;
};

}  // namespace kata::test
