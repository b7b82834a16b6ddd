#pragma once
/// A writer-neutral, non-owning view of one output frame: the time, the point positions and a
/// list of named point arrays. The VTK and HDF5 writers both take it, so a caller fills it once
/// per output step (usually by walking the output fields of a ParticleSet).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <ranges>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "unisph/util/errors.hpp"

namespace unisph::io {

/// Element type of a frame array.
enum class ScalarType { float32, float64, int32, int64 };

/// Size in bytes of one element of `type`.
constexpr std::size_t size_of(ScalarType type) {
  return (type == ScalarType::float32 || type == ScalarType::int32) ? 4 : 8;
}

/// The ScalarType of a C++ element type (float, double, int32_t, int64_t).
template <class T>
constexpr ScalarType scalar_type_of() {
  static_assert(std::is_same_v<T, float> || std::is_same_v<T, double> ||
                    std::is_same_v<T, std::int32_t> || std::is_same_v<T, std::int64_t>,
                "frame arrays hold float, double, int32_t or int64_t");
  if constexpr (std::is_same_v<T, float>) return ScalarType::float32;
  else if constexpr (std::is_same_v<T, double>) return ScalarType::float64;
  else if constexpr (std::is_same_v<T, std::int32_t>) return ScalarType::int32;
  else return ScalarType::int64;
}

/// One named point array: n tuples of `components` values, interleaved (x, y[, z] for vectors).
struct ArrayView {
  std::string name;
  ScalarType type = ScalarType::float64;
  int components = 1;  ///< 1 (scalar), 2 or 3 (vector; writers pad 2 to 3 with z = 0)
  const void* data = nullptr;
};

/// Point positions: n tuples of 2 or 3 float or double coordinates, interleaved.
struct PointsView {
  ScalarType type = ScalarType::float64;
  int components = 3;  ///< 2 or 3; writers store 3 with z = 0 for 2D
  const void* data = nullptr;
};

/// A contiguous range of values a frame may point into: a std::span, or a container passed as
/// an lvalue such as std::vector (a temporary container would dangle, so it does not compile).
template <class R>
concept FrameSource = std::ranges::contiguous_range<R> && std::ranges::sized_range<R> &&
                      (std::is_lvalue_reference_v<R> || std::ranges::borrowed_range<R>);

/// One frame. It does not own data: everything handed to it must outlive the write() call.
///
///     FrameData f;
///     f.time = t;
///     f.set_points(x_flat, 2);                 // n * 2 interleaved values; sets n
///     f.add_vector("velocity", v_flat, 2);
///     f.add_scalar("id", id);                  // std::vector<std::int64_t>, or a std::span
///     writer.write(f);
struct FrameData {
  double time = 0.0;       ///< simulation time of the frame
  std::size_t n = 0;       ///< number of points
  PointsView points;       ///< positions (required)
  std::vector<ArrayView> arrays;

  /// Sets the positions from `xyz` (n * components float or double values), and n.
  template <FrameSource R>
  void set_points(R&& xyz, int components) {
    using T = std::remove_cv_t<std::ranges::range_value_t<R>>;
    static_assert(std::is_floating_point_v<T>, "positions are float or double");
    const std::size_t size = std::ranges::size(xyz);
    if (components != 2 && components != 3)
      throw IoError("frame positions: " + std::to_string(components) + " components; valid: 2, 3");
    if (size % static_cast<std::size_t>(components) != 0)
      throw IoError("frame positions: " + std::to_string(size) + " values is not a multiple of " +
                    std::to_string(components));
    n = size / static_cast<std::size_t>(components);
    points = PointsView{scalar_type_of<T>(), components, std::ranges::data(xyz)};
  }

  /// Adds a scalar array of n values (float, double, int32_t or int64_t).
  template <FrameSource R>
  void add_scalar(std::string name, R&& values) {
    using T = std::remove_cv_t<std::ranges::range_value_t<R>>;
    add_array(std::move(name), scalar_type_of<T>(), 1, std::ranges::data(values),
              std::ranges::size(values));
  }

  /// Adds a vector array of n tuples of `components` (2 or 3) interleaved values.
  template <FrameSource R>
  void add_vector(std::string name, R&& xyz, int components) {
    using T = std::remove_cv_t<std::ranges::range_value_t<R>>;
    if (components != 2 && components != 3)
      throw IoError("frame array '" + name + "': " + std::to_string(components) +
                    " components; valid: 2, 3");
    add_array(std::move(name), scalar_type_of<T>(), components, std::ranges::data(xyz),
              std::ranges::size(xyz));
  }

  /// Checks what the writers rely on: positions set with 2 or 3 components, every array has
  /// n tuples of 1, 2 or 3 components, data present when n > 0, and names that are unique and
  /// made of letters, digits, '_', '-', '.' (they become XML attributes and HDF5 link names),
  /// and a finite time.
  /// Throws IoError naming the first problem.
  void validate() const {
    if (!std::isfinite(time)) throw IoError("frame time is not finite");
    if (points.components != 2 && points.components != 3)
      throw IoError("frame positions: " + std::to_string(points.components) +
                    " components; valid: 2, 3");
    if (points.type != ScalarType::float32 && points.type != ScalarType::float64)
      throw IoError("frame positions must be float or double");
    if (n > 0 && points.data == nullptr) throw IoError("frame positions are not set");
    for (std::size_t a = 0; a < arrays.size(); ++a) {
      const ArrayView& array = arrays[a];
      check_name(array.name);
      if (array.components < 1 || array.components > 3)
        throw IoError("frame array '" + array.name + "': " + std::to_string(array.components) +
                      " components; valid: 1, 2, 3");
      if (n > 0 && array.data == nullptr)
        throw IoError("frame array '" + array.name + "' has no data");
      for (std::size_t b = 0; b < a; ++b)
        if (arrays[b].name == array.name)
          throw IoError("frame array name '" + array.name + "' appears twice");
    }
  }

 private:
  void add_array(std::string name, ScalarType type, int components, const void* data,
                 std::size_t count) {
    check_name(name);
    const std::size_t expected = n * static_cast<std::size_t>(components);
    if (count != expected)
      throw IoError("frame array '" + name + "': " + std::to_string(count) + " values, expected " +
                    std::to_string(expected) + " (n = " + std::to_string(n) + " points x " +
                    std::to_string(components) + "); call set_points first");
    arrays.push_back(ArrayView{std::move(name), type, components, data});
  }

  static void check_name(const std::string& name) {
    bool ok = !name.empty() && name != "." && name != "..";
    for (char c : name)
      ok = ok && ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                  c == '_' || c == '-' || c == '.');
    if (!ok)
      throw IoError("frame array name '" + name +
                    "' is invalid; use letters, digits, '_', '-' and '.'");
  }
};

}  // namespace unisph::io
