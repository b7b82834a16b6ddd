/// The schema's texts that are code: why an entry of an array of tables does not take a key.
#include "case_schema.hpp"

namespace unisph::io::detail {

std::string block_why_not(const FluidBlock& b, int dim, const Field<FluidBlock>& f) {
  if (f.group == 0) {
    const char* shape = b.shape == BlockShape::box ? "box" : dim == 3 ? "sphere" : "circle";
    return std::string("not used by a ") + shape + " block";
  }
  return "not used with initial_velocity = \"" + std::string(to_string(b.initial_velocity)) + "\"";
}

std::string wall_why_not(const Wall& w, int, const Field<Wall>&) {
  return "not used by a \"" + std::string(to_string(w.kind)) + "\" wall";
}

std::string probe_why_not(const Probe& p, int dim, const Field<Probe>& f) {
  if (f.key == "z" && dim == 2 && p.kind == ProbeKind::water_height) return "not used in 2D";
  return "not used by a \"" + std::string(to_string(p.kind)) + "\" probe";
}

}  // namespace unisph::io::detail
