#pragma once
/// Frames of a run: the series writers the case asks for (VTK .vtp + frames.pvd, HDF5
/// frames.h5 + frames.xmf), and the FrameData of a solver state, walked from the fluid's field
/// registry: position (the points), the output fields, then the case's output.fields in order.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "unisph/core/particle_set.hpp"
#include "unisph/core/types.hpp"
#include "unisph/io/case.hpp"
#include "unisph/io/frame.hpp"

namespace unisph::io {
class VtkSeriesWriter;
class Hdf5SeriesWriter;
}  // namespace unisph::io

namespace unisph::cli {

/// The writers of one run. Each writer renames finished files into place, so a frame on
/// disk is never damaged by a later failure. Throws unisph::IoError.
class FrameSeries {
 public:
  FrameSeries(const std::filesystem::path& dir, const io::Case& c, const std::string& case_text);
  ~FrameSeries();
  FrameSeries(const FrameSeries&) = delete;
  FrameSeries& operator=(const FrameSeries&) = delete;

  /// Writes one frame with every writer.
  void write(const io::FrameData& frame);
  std::size_t count() const { return count_; }
  double last_time() const { return last_time_; }
  /// The files a user opens: frames.pvd and/or frames.xmf.
  std::vector<std::filesystem::path> index_files() const;

 private:
  std::unique_ptr<io::VtkSeriesWriter> vtk_;
  std::unique_ptr<io::Hdf5SeriesWriter> hdf5_;
  std::size_t count_ = 0;
  double last_time_ = -1;
};

/// The role bit of a field written only when the case's output.fields names it.
/// TEMPORARY (issue 14 merge): stands for unisph::role_optional_output (= 8) until the solver's
/// registry has it; the coordinator replaces this constant with that enumerator.
inline constexpr unsigned optional_output_role = 8;

/// Builds the FrameData of a solver's current state by walking its fluid field registry:
/// position (the points), every other role_output field in registry order, then the optional
/// output fields named in output.fields, in that order. Holds the arrays it computes, so it
/// must outlive the write.
template <class Solver>
class FrameBuilder {
 public:
  using Scalar = typename Solver::VecT::Scalar;
  using VecT = typename Solver::VecT;
  static constexpr int dim = VecT::RowsAtCompileTime;

  /// Resolves the fields once (the registry is complete when the solver exists). Throws
  /// ConfigError for a name in `optional` that is not an optional output field of `s`.
  FrameBuilder(const Solver& s, const std::vector<std::string>& optional) {
    const auto& fields = s.fluid().fields();
    for (std::size_t slot = 0; slot < fields.size(); ++slot)
      if (fields[slot].has(role_output) && fields[slot].name != "position") items_.push_back({slot, Computed::none});
    for (const auto& name : optional) items_.push_back(resolve(fields, name));
  }

  io::FrameData build(const Solver& s) {
    static_assert(sizeof(VecT) == dim * sizeof(Scalar), "vectors are packed");
    const auto& f = s.fluid();
    io::FrameData frame;
    frame.time = s.time();
    frame.set_points(flat(f.x()), dim);
    for (const Item& item : items_) {
      if (item.computed != Computed::none) {
        add_computed(frame, s, item.computed);
        continue;
      }
      const std::string& name = f.fields()[item.slot].name;
      std::visit(
          [&](const auto& column) {
            using T = typename std::decay_t<decltype(column)>::value_type;
            if constexpr (std::is_same_v<T, VecT>) frame.add_vector(name, flat(std::span<const T>(column)), dim);
            else frame.add_scalar(name, column);
          },
          f.column(item.slot));
    }
    return frame;
  }

 private:
  // TEMPORARY (issue 14 merge): acceleration, a_ii and neighbors are not registry fields of
  // the solver yet, so they are taken from its accessors; the coordinator removes Computed,
  // add_computed and the fallback in resolve() when the solver registers them.
  enum class Computed { none, acceleration, a_ii, neighbors };

  struct Item {
    std::size_t slot;   ///< the registry slot (computed == none)
    Computed computed;
  };

  static bool optional_output(const FieldInfo& info) {
    // TEMPORARY (issue 14 merge): pressure_<solve> is not yet registered with the optional role.
    return (info.roles & optional_output_role) != 0 || info.name.starts_with("pressure_");
  }

  static Item resolve(const std::vector<FieldInfo>& fields, const std::string& name) {
    for (std::size_t slot = 0; slot < fields.size(); ++slot)
      if (fields[slot].name == name && optional_output(fields[slot])) return {slot, Computed::none};
    // TEMPORARY (issue 14 merge): the three fields the solver does not register yet.
    if (name == "acceleration") return {0, Computed::acceleration};
    if (name == "a_ii") return {0, Computed::a_ii};
    if (name == "neighbors") return {0, Computed::neighbors};
    throw ConfigError("frame field \"" + name + "\" does not exist for this method");
  }

  // TEMPORARY (issue 14 merge): see Computed.
  void add_computed(io::FrameData& frame, const Solver& s, Computed what) {
    if (what == Computed::acceleration) {
      frame.add_vector("acceleration", flat(s.acceleration()), dim);
    } else if (what == Computed::a_ii) {
      frame.add_scalar("a_ii", s.diagonal());
    } else {
      const auto n = static_cast<std::size_t>(s.fluid().size());
      neighbors_.resize(n);
      for (std::size_t i = 0; i < n; ++i) neighbors_[i] = s.neighbor_count(static_cast<Index>(i));
      frame.add_scalar("neighbors", neighbors_);
    }
  }

  template <class V>
  static std::span<const Scalar> flat(std::span<const V> v) {
    return {reinterpret_cast<const Scalar*>(v.data()), v.size() * static_cast<std::size_t>(dim)};
  }

  std::vector<Item> items_;
  std::vector<std::int32_t> neighbors_;
};

}  // namespace unisph::cli
