#pragma once
/// Frames of a run: the series writers the case asks for (VTK .vtp + frames.pvd, HDF5
/// frames.h5 + frames.xmf), and the FrameData of a solver state: position (the points),
/// velocity, density, pressure, id, then the case's output.fields in their order.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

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

/// Builds the FrameData of a solver's current state. Holds the arrays it computes (neighbour
/// counts), so it must outlive the write.
template <class Solver>
class FrameBuilder {
 public:
  using Scalar = typename Solver::VecT::Scalar;
  static constexpr int dim = Solver::VecT::RowsAtCompileTime;

  explicit FrameBuilder(std::vector<std::string> fields) : fields_(std::move(fields)) {}

  io::FrameData build(const Solver& s) {
    static_assert(sizeof(typename Solver::VecT) == dim * sizeof(Scalar), "vectors are packed");
    const auto& f = s.fluid();
    const auto n = static_cast<std::size_t>(f.size());
    io::FrameData frame;
    frame.time = s.time();
    frame.set_points(flat(f.x()), dim);
    frame.add_vector("velocity", flat(f.v()), dim);
    frame.add_scalar("density", s.density());
    frame.add_scalar("pressure", s.pressure());
    frame.add_scalar("id", f.id());
    for (const auto& name : fields_) {
      if (name == "acceleration") {
        frame.add_vector(name, flat(s.acceleration()), dim);
      } else if (name == "a_ii") {
        frame.add_scalar(name, s.diagonal());
      } else if (name == "neighbors") {
        neighbors_.resize(n);
        for (std::size_t i = 0; i < n; ++i) neighbors_[i] = s.neighbor_count(static_cast<Index>(i));
        frame.add_scalar(name, neighbors_);
      } else {
        // pressure_<solve>: checked against the method before the run (setup.hpp).
        const auto h = f.template find<Scalar>(name);
        if (!h.valid()) throw ConfigError("frame field \"" + name + "\" does not exist for this method");
        frame.add_scalar(name, f[h]);
      }
    }
    return frame;
  }

 private:
  template <class V>
  static std::span<const Scalar> flat(std::span<const V> v) {
    return {reinterpret_cast<const Scalar*>(v.data()), v.size() * static_cast<std::size_t>(dim)};
  }
  std::vector<std::string> fields_;
  std::vector<std::int32_t> neighbors_;
};

}  // namespace unisph::cli
