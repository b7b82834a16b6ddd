#pragma once
/// Structure-of-arrays particle storage with a field registry (design.md, "core abstractions").
#include <algorithm>
#include <array>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "unisph/core/types.hpp"
#include "unisph/util/errors.hpp"
#include "unisph/util/parallel.hpp"

namespace unisph {

/// What a field takes part in: frame output (always, or when a case names it in
/// `output.fields`), the Morton reorder, checkpoints. A field with no role is scratch that is
/// recomputed before it is read; it is still owned (sized) by the registry.
enum FieldRole : unsigned {
  role_none = 0,
  role_output = 1,           ///< written to every frame
  role_reorder = 2,          ///< follows the particles through reorder()
  role_checkpoint = 4,       ///< part of the state a restart needs
  role_optional_output = 8,  ///< written to frames when the case asks for it (output.fields)
};

/// Element type of a field: Scalar, Vec<Dim, Scalar>, std::int64_t (ids), std::int32_t (counts).
enum class FieldKind { scalar, vector, id, count };

/// Registry entry of one field.
struct FieldInfo {
  std::string name;
  std::string unit;
  FieldKind kind;
  unsigned roles;
  bool has(FieldRole r) const { return (roles & r) != 0; }
};

/// Typed handle of a registered field; cheap to copy, valid for the set that issued it.
template <class T>
struct FieldHandle {
  std::size_t slot = static_cast<std::size_t>(-1);
  bool valid() const { return slot != static_cast<std::size_t>(-1); }
};

/// Particles of one kind (fluid or boundary samples): every per-particle quantity is one
/// contiguous array. Built-in fields: position `x`, velocity `v` and persistent `id`; anything
/// else is registered with add_scalar/add_vector. Adding a field is one line: writers walk the
/// output fields, reorder() permutes every reorder field, checkpoints take the checkpoint ones.
template <int Dim, class Scalar>
class ParticleSet {
 public:
  using VecT = Vec<Dim, Scalar>;
  using Column = std::variant<std::vector<Scalar>, std::vector<VecT>, std::vector<std::int64_t>, std::vector<std::int32_t>>;

  ParticleSet() {
    x_ = add_vector("position", "m", role_output | role_reorder | role_checkpoint);
    v_ = add_vector("velocity", "m/s", role_output | role_reorder | role_checkpoint);
    id_ = add_column<std::int64_t>("id", "1", FieldKind::id, role_output | role_reorder | role_checkpoint);
  }

  Index size() const { return n_; }

  /// Registers a scalar field (zero-filled) and returns its handle. Names are unique.
  FieldHandle<Scalar> add_scalar(const std::string& name, const std::string& unit, unsigned roles) {
    return add_column<Scalar>(name, unit, FieldKind::scalar, roles);
  }
  FieldHandle<VecT> add_vector(const std::string& name, const std::string& unit, unsigned roles) {
    return add_column<VecT>(name, unit, FieldKind::vector, roles);
  }
  /// Registers a per-particle count (std::int32_t, zero-filled).
  FieldHandle<std::int32_t> add_count(const std::string& name, const std::string& unit, unsigned roles) {
    return add_column<std::int32_t>(name, unit, FieldKind::count, roles);
  }

  /// Handle of a field by name; invalid handle if absent or of another type.
  template <class T>
  FieldHandle<T> find(const std::string& name) const {
    for (std::size_t s = 0; s < info_.size(); ++s)
      if (info_[s].name == name && std::holds_alternative<std::vector<T>>(cols_[s])) return {s};
    return {};
  }

  template <class T>
  std::span<T> operator[](FieldHandle<T> h) { return std::get<std::vector<T>>(cols_.at(h.slot)); }
  template <class T>
  std::span<const T> operator[](FieldHandle<T> h) const { return std::get<std::vector<T>>(cols_.at(h.slot)); }

  std::span<VecT> x() { return (*this)[x_]; }
  std::span<const VecT> x() const { return (*this)[x_]; }
  std::span<VecT> v() { return (*this)[v_]; }
  std::span<const VecT> v() const { return (*this)[v_]; }
  std::span<std::int64_t> id() { return (*this)[id_]; }
  std::span<const std::int64_t> id() const { return (*this)[id_]; }

  /// Appends one particle at x with velocity v; other fields get zero; id = first unused id.
  Index push_back(const VecT& x, const VecT& v) {
    resize(n_ + 1);
    this->x()[n_ - 1] = x;
    this->v()[n_ - 1] = v;
    id()[n_ - 1] = next_id_++;
    return n_ - 1;
  }

  /// Resizes every field; new entries are zero (ids of new particles must be set by the caller
  /// or through push_back).
  void resize(Index n) {
    for (auto& c : cols_) std::visit([&](auto& vec) { vec.resize(static_cast<std::size_t>(n), zero_of(vec)); }, c);
    n_ = n;
  }

  /// Applies new[k] = old[perm[k]] to every reorder field. Other fields are left as they are
  /// (they are recomputed each step). Spans taken before are invalidated.
  void reorder(std::span<const Index> perm) {
    if (static_cast<Index>(perm.size()) != n_) throw std::invalid_argument("reorder: permutation size mismatch");
    for (std::size_t s = 0; s < cols_.size(); ++s) {
      if (!info_[s].has(role_reorder)) continue;
      // Gather into a scratch column of the same type (kept between calls), then swap.
      std::visit(
          [&](auto& vec) {
            auto& out = std::get<std::remove_reference_t<decltype(vec)>>(scratch_[cols_[s].index()]);
            out.resize(vec.size());
            parallel_for(n_, [&](Index k) { out[static_cast<std::size_t>(k)] = vec[static_cast<std::size_t>(perm[k])]; });
            vec.swap(out);
          },
          cols_[s]);
    }
  }

  /// Copies the columns of the fields that have every role in `mask` into `out`, in slot order
  /// (reusing out's buffers: no allocation once sized). With role_reorder that is every field
  /// that carries state across a step; the others are recomputed each step (see reorder()).
  void save_columns(unsigned mask, std::vector<Column>& out) const {
    std::size_t k = 0;
    for (std::size_t s = 0; s < cols_.size(); ++s) {
      if (!has_roles(s, mask)) continue;
      if (k == out.size()) out.emplace_back(cols_[s]);
      else out[k] = cols_[s];
      ++k;
    }
    out.resize(k, Column(std::in_place_index<0>));
  }
  /// Puts back what save_columns(mask, saved) copied (the same mask, no field registered or
  /// particle added since); the other fields keep their values.
  void restore_columns(unsigned mask, const std::vector<Column>& saved) {
    std::size_t count = 0;
    for (std::size_t s = 0; s < cols_.size(); ++s) count += has_roles(s, mask) ? 1 : 0;
    if (count != saved.size()) throw std::invalid_argument("restore_columns: saved columns do not match the fields");
    std::size_t k = 0;
    for (std::size_t s = 0; s < cols_.size(); ++s)
      if (has_roles(s, mask)) cols_[s] = saved[k++];
    const auto n = std::visit([](const auto& vec) { return vec.size(); }, cols_[x_.slot]);
    if (static_cast<Index>(n) != n_) resize(static_cast<Index>(n));  // the other fields follow the count
  }

  const std::vector<FieldInfo>& fields() const { return info_; }
  const Column& column(std::size_t slot) const { return cols_.at(slot); }

  /// Bytes held by all fields (for the memory-per-particle figures).
  std::size_t bytes() const {
    std::size_t b = 0;
    for (const auto& c : cols_) std::visit([&](const auto& vec) { b += vec.capacity() * sizeof(vec[0]); }, c);
    for (const auto& c : scratch_) std::visit([&](const auto& vec) { b += vec.capacity() * sizeof(vec[0]); }, c);
    return b;
  }

 private:
  bool has_roles(std::size_t slot, unsigned mask) const { return (info_[slot].roles & mask) == mask; }

  template <class T>
  static T zero_of(const std::vector<T>&) {
    if constexpr (std::is_same_v<T, VecT>) return VecT::Zero();
    else return T(0);
  }

  template <class T>
  FieldHandle<T> add_column(const std::string& name, const std::string& unit, FieldKind kind, unsigned roles) {
    for (const auto& f : info_)
      if (f.name == name) throw ConfigError("particle field \"" + name + "\" registered twice");
    info_.push_back({name, unit, kind, roles});
    std::vector<T> col(static_cast<std::size_t>(n_), zero_of(std::vector<T>{}));
    cols_.emplace_back(std::move(col));
    return {cols_.size() - 1};
  }

  std::vector<FieldInfo> info_;
  std::vector<Column> cols_;
  /// reorder()'s gather target, one column per element type (each swap leaves the previous
  /// buffer here for the next field of that type).
  std::array<Column, std::variant_size_v<Column>> scratch_{Column(std::in_place_index<0>), Column(std::in_place_index<1>),
                                                          Column(std::in_place_index<2>), Column(std::in_place_index<3>)};
  Index n_ = 0;
  std::int64_t next_id_ = 0;
  FieldHandle<VecT> x_, v_;
  FieldHandle<std::int64_t> id_;
};

}  // namespace unisph
