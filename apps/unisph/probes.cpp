#include "probes.hpp"

namespace unisph::cli {

std::vector<std::string> probe_columns(const io::Case& c) {
  std::vector<std::string> cols{"t"};
  static const char* const axes[] = {"x", "y", "z"};
  for (const auto& p : c.probes) {
    if (p.kind == io::ProbeKind::velocity)
      for (int a = 0; a < c.dimension; ++a) cols.push_back(p.name + "_" + axes[a]);
    else
      cols.push_back(p.name);
  }
  return cols;
}

}  // namespace unisph::cli
