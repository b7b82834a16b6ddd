// Links unisph::io from an installed unisph (its HDF5/zlib link dependencies must resolve).
#include <unisph/config.hpp>

#include <cstdio>
#include <cstring>

int main() {
  if (std::strcmp(unisph::version_string(), UNISPH_VERSION_STRING) != 0) return 1;
  std::printf("consumer_io: linked unisph::io %s: ok\n", unisph::version_string());
  return 0;
}
