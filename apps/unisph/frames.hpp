#pragma once
/// Frames of a run: the series writers the case asks for (VTK .vtp + frames.pvd, HDF5
/// frames.h5 + frames.xmf), and the FrameData of a solver state, walked from the fluid's field
/// registry: position (the points), the output fields, then the case's output.fields in order.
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
  /// With `resume` (--restart): the frames with these times are on disk already and are kept
  /// (later ones of the interrupted run are dropped); the next write() continues after them.
  FrameSeries(const std::filesystem::path& dir, const io::Case& c, const std::string& case_text,
              const std::vector<double>* resume = nullptr);
  ~FrameSeries();
  FrameSeries(const FrameSeries&) = delete;
  FrameSeries& operator=(const FrameSeries&) = delete;

  /// Writes one frame with every writer.
  void write(const io::FrameData& frame);
  /// The times of the frames written so far (for a checkpoint).
  const std::vector<double>& times() const { return times_; }
  std::size_t count() const { return times_.size(); }
  /// The files a user opens: frames.pvd and/or frames.xmf.
  std::vector<std::filesystem::path> index_files() const;

 private:
  std::unique_ptr<io::VtkSeriesWriter> vtk_;
  std::unique_ptr<io::Hdf5SeriesWriter> hdf5_;
  std::vector<double> times_;
};

/// Builds the FrameData of a solver's current state by walking its fluid field registry:
/// position (the points), every other role_output field in registry order, then the optional
/// output fields (role_optional_output) named in output.fields, in that order.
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
      if (fields[slot].has(role_output) && fields[slot].name != "position") items_.push_back(slot);
    for (const auto& name : optional) items_.push_back(resolve(fields, name));
  }

  io::FrameData build(const Solver& s) {
    static_assert(sizeof(VecT) == dim * sizeof(Scalar), "vectors are packed");
    const auto& f = s.fluid();
    io::FrameData frame;
    frame.time = s.time();
    frame.set_points(flat(f.x()), dim);
    for (const std::size_t slot : items_) {
      const std::string& name = f.fields()[slot].name;
      std::visit(
          [&](const auto& column) {
            using T = typename std::decay_t<decltype(column)>::value_type;
            if constexpr (std::is_same_v<T, VecT>) frame.add_vector(name, flat(std::span<const T>(column)), dim);
            else frame.add_scalar(name, column);
          },
          f.column(slot));
    }
    return frame;
  }

 private:
  static std::size_t resolve(const std::vector<FieldInfo>& fields, const std::string& name) {
    for (std::size_t slot = 0; slot < fields.size(); ++slot)
      if (fields[slot].name == name && fields[slot].has(role_optional_output)) return slot;
    throw ConfigError("frame field \"" + name + "\" does not exist for this method");
  }

  template <class V>
  static std::span<const Scalar> flat(std::span<const V> v) {
    return {reinterpret_cast<const Scalar*>(v.data()), v.size() * static_cast<std::size_t>(dim)};
  }

  std::vector<std::size_t> items_;  ///< registry slots, in frame order
};

}  // namespace unisph::cli
