#pragma once
// Three random draws for one 3-D vector, in a fixed order. `Vec(d(rng), d(rng), d(rng))`
// leaves the order of the draws to the compiler: GCC draws the arguments last to first
// on x86-64 and first to last on aarch64, so the same seed gave another synthetic user
// (another noise on every marker) on a kiosk's CPU than on the build machine. The order
// fixed here is last to first, the one every figure in docs/ was measured with on
// x86-64, so those figures stay as they are and now hold on every target.
namespace kata {

template <class Vector, class Distribution, class Engine>
Vector draw_vector3(Distribution& distribution, Engine& rng) {
  using Scalar = typename Vector::Scalar;
  const auto z = static_cast<Scalar>(distribution(rng));
  const auto y = static_cast<Scalar>(distribution(rng));
  const auto x = static_cast<Scalar>(distribution(rng));
  return Vector(x, y, z);
}

}  // namespace kata
