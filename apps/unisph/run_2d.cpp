// The 2D instantiations of the run loop (split from the other dimension so that the two
// compile in parallel).
#include "run_loop.hpp"

namespace unisph::cli {

int run_2d(const io::Case& c, RunContext& ctx) {
  const bool wendland = c.particles.kernel == io::KernelType::wendland_c2;
  if (c.scalar == io::Precision::float32)
    return wendland ? run_case<2, float, WendlandC2<2, float>>(c, ctx)
                    : run_case<2, float, CubicSpline<2, float>>(c, ctx);
  return wendland ? run_case<2, double, WendlandC2<2, double>>(c, ctx)
                  : run_case<2, double, CubicSpline<2, double>>(c, ctx);
}

}  // namespace unisph::cli
