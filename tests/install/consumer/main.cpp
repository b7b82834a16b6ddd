// Built by the install test against an installed unisph: headers, config.hpp and the library.
#include <unisph/config.hpp>
#include <unisph/kernel/cubic_spline.hpp>

#include <cstdio>
#include <cstring>

int main(int argc, char** argv) {
  const unisph::CubicSpline<3, double> k(0.1);
  const double w0 = k.w(0.0);
  if (!(w0 > 0.0)) {
    std::fprintf(stderr, "consumer: CubicSpline w(0) = %g, expected > 0\n", w0);
    return 1;
  }
  if (!(k.support() > 0.19 && k.support() < 0.21)) {
    std::fprintf(stderr, "consumer: CubicSpline support() = %g, expected 0.2\n", k.support());
    return 1;
  }
  if (std::strcmp(unisph::version_string(), UNISPH_VERSION_STRING) != 0) {
    std::fprintf(stderr, "consumer: library version %s != header version %s\n",
                 unisph::version_string(), UNISPH_VERSION_STRING);
    return 1;
  }
  if (argc > 1 && std::strcmp(argv[1], UNISPH_VERSION_STRING) != 0) {
    std::fprintf(stderr, "consumer: installed version %s, expected %s\n", UNISPH_VERSION_STRING, argv[1]);
    return 1;
  }
  std::printf("consumer: unisph %s (%s, OpenMP %d, library SIMD %s), w(0) = %g, support = %g: ok\n",
              unisph::version_string(), UNISPH_BUILD_TYPE, UNISPH_HAVE_OPENMP, UNISPH_SIMD_LEVEL, w0, k.support());
  return 0;
}
