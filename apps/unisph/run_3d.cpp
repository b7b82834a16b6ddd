// The 3D instantiations of the run loop (split from the other dimension so that the two
// compile in parallel).
#include "run_loop.hpp"

namespace unisph::cli {

int run_3d(const io::Case& c, RunContext& ctx) {
  const bool wendland = c.particles.kernel == io::KernelType::wendland_c2;
  if (c.scalar == io::Precision::float32)
    return wendland ? run_case<3, float, WendlandC2<3, float>>(c, ctx)
                    : run_case<3, float, CubicSpline<3, float>>(c, ctx);
  return wendland ? run_case<3, double, WendlandC2<3, double>>(c, ctx)
                  : run_case<3, double, CubicSpline<3, double>>(c, ctx);
}

}  // namespace unisph::cli
