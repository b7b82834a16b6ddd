// ParticleSet: the field registry (unique names, kinds, roles, lookup), push_back ids, resize,
// and reorder (every reorder field permuted, other fields untouched, particles followed by id).
#include <algorithm>
#include <cstdint>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "../support/check.hpp"
#include "unisph/core/particle_set.hpp"

using namespace unisph;

namespace {

template <int Dim, class Scalar>
Vec<Dim, Scalar> vec_of(double base) {
  Vec<Dim, Scalar> v;
  for (int a = 0; a < Dim; ++a) v[a] = Scalar(base + 0.25 * a);
  return v;
}

template <int Dim, class Scalar>
void check_registry() {
  using Set = ParticleSet<Dim, Scalar>;
  Set s;
  // Built-in fields: position, velocity, id; all output + reorder + checkpoint.
  const auto& f0 = s.fields();
  CHECK(f0.size() == 3);
  const char* builtin[] = {"position", "velocity", "id"};
  for (std::size_t k = 0; k < 3; ++k) {
    CHECK(f0[k].name == builtin[k]);
    CHECK(f0[k].has(role_output) && f0[k].has(role_reorder) && f0[k].has(role_checkpoint));
  }
  CHECK(f0[0].kind == FieldKind::vector && f0[1].kind == FieldKind::vector && f0[2].kind == FieldKind::id);

  const auto mass = s.add_scalar("mass", "kg", role_reorder | role_checkpoint);
  const auto rho = s.add_scalar("density", "kg/m^3", role_output);
  const auto acc = s.add_vector("acceleration", "m/s^2", role_none);
  CHECK(mass.valid() && rho.valid() && acc.valid());
  CHECK(mass.slot != rho.slot && rho.slot != acc.slot);
  CHECK(s.fields().size() == 6);
  const FieldInfo& fm = s.fields()[mass.slot];
  CHECK(fm.name == "mass" && fm.unit == "kg" && fm.kind == FieldKind::scalar);
  CHECK(fm.has(role_reorder) && fm.has(role_checkpoint) && !fm.has(role_output));
  const FieldInfo& fr = s.fields()[rho.slot];
  CHECK(fr.has(role_output) && !fr.has(role_reorder) && !fr.has(role_checkpoint));
  const FieldInfo& fa = s.fields()[acc.slot];
  CHECK(fa.kind == FieldKind::vector && fa.roles == role_none);

  // Names are unique, whatever the type or roles of the second registration.
  CHECK_THROWS(s.add_scalar("mass", "g", role_none), ConfigError);
  CHECK_THROWS(s.add_vector("mass", "kg", role_output), ConfigError);
  CHECK_THROWS(s.add_scalar("position", "m", role_none), ConfigError);
  CHECK_THROWS(s.add_vector("velocity", "m/s", role_none), ConfigError);
  CHECK_THROWS(s.add_scalar("id", "1", role_none), ConfigError);
  CHECK(s.fields().size() == 6);  // a refused registration leaves the registry unchanged

  // Lookup by name and type.
  CHECK(s.template find<Scalar>("mass").slot == mass.slot);
  using V = Vec<Dim, Scalar>;
  CHECK(s.template find<V>("acceleration").slot == acc.slot);
  CHECK(s.template find<V>("position").valid());
  CHECK(s.template find<std::int64_t>("id").valid());
  CHECK(!s.template find<Scalar>("acceleration").valid());  // wrong type
  CHECK(!s.template find<Scalar>("nothing").valid());
  CHECK(!s.template find<V>("mass").valid());

  // Fields registered after particles exist are sized and zero-filled.
  s.push_back(vec_of<Dim, Scalar>(1), vec_of<Dim, Scalar>(2));
  s.push_back(vec_of<Dim, Scalar>(3), vec_of<Dim, Scalar>(4));
  const auto late = s.add_scalar("late", "1", role_output);
  CHECK(s[late].size() == 2 && s[late][0] == Scalar(0) && s[late][1] == Scalar(0));
  const auto late_v = s.add_vector("late_v", "1", role_output);
  CHECK(s[late_v].size() == 2 && s[late_v][1].squaredNorm() == Scalar(0));
  CHECK(s.bytes() >= 2 * (2 * sizeof(Vec<Dim, Scalar>) + sizeof(std::int64_t) + 4 * sizeof(Scalar)));
}

template <int Dim, class Scalar>
void check_push_back() {
  ParticleSet<Dim, Scalar> s;
  const auto m = s.add_scalar("mass", "kg", role_reorder);
  const auto a = s.add_vector("acceleration", "m/s^2", role_none);
  for (int k = 0; k < 50; ++k) {
    const Index i = s.push_back(vec_of<Dim, Scalar>(k), vec_of<Dim, Scalar>(-k));
    CHECK(i == k);
    CHECK(s.size() == k + 1);
    s[m][i] = Scalar(k + 1);
  }
  // Every field has the set's size; ids increase from 0; values stay where they were written.
  CHECK(s.x().size() == 50 && s.v().size() == 50 && s.id().size() == 50 && s[m].size() == 50 && s[a].size() == 50);
  for (Index i = 0; i < 50; ++i) {
    CHECK(s.id()[i] == i);
    CHECK(s.x()[i] == (vec_of<Dim, Scalar>(i)));
    CHECK(s.v()[i] == (vec_of<Dim, Scalar>(-i)));
    CHECK(s[m][i] == Scalar(i + 1));
    CHECK(s[a][i].squaredNorm() == Scalar(0));
  }
  // Ids keep increasing after a reorder (the next id is the first never used).
  std::vector<Index> rev(50);
  std::iota(rev.rbegin(), rev.rend(), 0);
  s.reorder(rev);
  const Index j = s.push_back(vec_of<Dim, Scalar>(99), vec_of<Dim, Scalar>(0));
  CHECK(j == 50 && s.id()[j] == 50);
  std::vector<std::int64_t> ids(s.id().begin(), s.id().end());
  std::sort(ids.begin(), ids.end());
  CHECK(std::adjacent_find(ids.begin(), ids.end()) == ids.end());  // unique
  // resize keeps existing values and zero-fills the new entries.
  s.resize(60);
  CHECK(s.size() == 60 && s[m].size() == 60 && s.x()[59].squaredNorm() == Scalar(0) && s[m][59] == Scalar(0));
  CHECK(s.id()[50] == 50 && s.x()[50] == (vec_of<Dim, Scalar>(99)));
  s.resize(10);
  CHECK(s.size() == 10 && s.id().size() == 10 && s[a].size() == 10);
}

template <int Dim, class Scalar>
void check_reorder() {
  using V = Vec<Dim, Scalar>;
  ParticleSet<Dim, Scalar> s;
  const auto mass = s.add_scalar("mass", "kg", role_reorder | role_checkpoint);
  const auto pr = s.add_scalar("pressure_density", "Pa", role_reorder);
  const auto nrm = s.add_vector("normal", "1", role_reorder);
  const auto rho = s.add_scalar("density", "kg/m^3", role_output);        // not reordered
  const auto acc = s.add_vector("acceleration", "m/s^2", role_checkpoint);  // not reordered
  const Index n = 257;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (Index i = 0; i < n; ++i) s.push_back(vec_of<Dim, Scalar>(u(rng)), vec_of<Dim, Scalar>(u(rng)));
  // Distinct, id-derived values in every field, so the expected value of particle `id` is known.
  auto val = [](std::int64_t id, int field) { return Scalar(double(id) * 0.5 + field * 1000.0); };
  auto vval = [](std::int64_t id, int field) {
    V v;
    for (int a = 0; a < Dim; ++a) v[a] = Scalar(double(id) + 0.125 * a + field * 1000.0);
    return v;
  };
  for (Index i = 0; i < n; ++i) {
    const std::int64_t id = s.id()[i];
    s.x()[i] = vval(id, 1);
    s.v()[i] = vval(id, 2);
    s[mass][i] = val(id, 3);
    s[pr][i] = val(id, 4);
    s[nrm][i] = vval(id, 5);
    s[rho][i] = val(id, 6);
    s[acc][i] = vval(id, 7);
  }
  const std::vector<Scalar> rho_before(s[rho].begin(), s[rho].end());
  const std::vector<V> acc_before(s[acc].begin(), s[acc].end());

  std::vector<Index> perm(static_cast<std::size_t>(n));
  std::iota(perm.begin(), perm.end(), 0);
  for (int round = 0; round < 3; ++round) {
    std::shuffle(perm.begin(), perm.end(), rng);
    const std::vector<std::int64_t> ids_before(s.id().begin(), s.id().end());
    s.reorder(perm);
    CHECK(s.size() == n);
    for (Index k = 0; k < n; ++k) {
      // new[k] = old[perm[k]]: the particle now at k is the one that was at perm[k].
      const std::int64_t id = s.id()[k];
      CHECK(id == ids_before[static_cast<std::size_t>(perm[static_cast<std::size_t>(k)])]);
      CHECK(s.x()[k] == vval(id, 1));
      CHECK(s.v()[k] == vval(id, 2));
      CHECK(s[mass][k] == val(id, 3));
      CHECK(s[pr][k] == val(id, 4));
      CHECK(s[nrm][k] == vval(id, 5));
      // Fields without role_reorder keep their order (they are recomputed each step).
      CHECK(s[rho][k] == rho_before[static_cast<std::size_t>(k)]);
      CHECK(s[acc][k] == acc_before[static_cast<std::size_t>(k)]);
    }
  }
  // Ids remain a permutation of 0..n-1.
  std::vector<std::int64_t> ids(s.id().begin(), s.id().end());
  std::sort(ids.begin(), ids.end());
  for (Index i = 0; i < n; ++i) CHECK(ids[static_cast<std::size_t>(i)] == i);
  // A permutation of the wrong size is refused and leaves the set unchanged.
  const std::vector<std::int64_t> before(s.id().begin(), s.id().end());
  std::vector<Index> short_perm(static_cast<std::size_t>(n - 1));
  std::iota(short_perm.begin(), short_perm.end(), 0);
  CHECK_THROWS(s.reorder(short_perm), std::invalid_argument);
  CHECK(std::equal(before.begin(), before.end(), s.id().begin()));
}

}  // namespace

TEST_CASE("registry: built-ins, unique names, roles, lookup") {
  check_registry<2, float>();
  check_registry<2, double>();
  check_registry<3, float>();
  check_registry<3, double>();
}

TEST_CASE("push_back assigns increasing ids; resize") {
  check_push_back<2, float>();
  check_push_back<2, double>();
  check_push_back<3, float>();
  check_push_back<3, double>();
}

TEST_CASE("reorder permutes every reorder field and keeps ids") {
  check_reorder<2, float>();
  check_reorder<2, double>();
  check_reorder<3, float>();
  check_reorder<3, double>();
}

TEST_CASE("two sets are independent values") {
  ParticleSet<2, double> a, b;
  a.add_scalar("mass", "kg", role_reorder);
  b.add_scalar("mass", "kg", role_reorder);  // registries are per set
  a.push_back(Vec<2, double>(1, 2), Vec<2, double>::Zero());
  CHECK(a.size() == 1 && b.size() == 0);
  ParticleSet<2, double> c = a;  // a copy is a value too
  c.x()[0] = Vec<2, double>(5, 6);
  CHECK((a.x()[0] == Vec<2, double>(1, 2)));
  CHECK(c.push_back(Vec<2, double>::Zero(), Vec<2, double>::Zero()) == 1 && c.id()[1] == 1);
}

TEST_CASE("save_columns / restore_columns put the saved fields back, order included") {
  // The step rejection's checkpoint: the role_reorder fields saved, a try that changes and
  // reorders them, then the saved state back; a field without the role is left as the try left it.
  using Set = ParticleSet<2, double>;
  Set s;
  const auto p = s.add_scalar("p", "Pa", role_reorder);
  const auto scratch = s.add_scalar("scratch", "1", role_none);
  for (int k = 0; k < 5; ++k) s.push_back(vec_of<2, double>(k), vec_of<2, double>(-k));
  for (Index i = 0; i < 5; ++i) s[p][i] = 10.0 * double(i);
  std::vector<Set::Column> saved;
  s.save_columns(role_reorder, saved);
  CHECK(saved.size() == 4);  // position, velocity, id, p
  const std::vector<Index> perm{4, 2, 0, 3, 1};
  s.reorder(perm);
  for (Index i = 0; i < 5; ++i) {
    s[p][i] += 1;
    s.x()[i][0] += 1;
    s[scratch][i] = 7;
  }
  s.save_columns(role_reorder, saved);  // a second save reuses the buffers
  s.restore_columns(role_reorder, saved);
  CHECK(s.x()[0][0] == 4.0 + 1 && s[p][0] == 41.0);  // the state of the second save
  std::vector<Set::Column> first;
  Set t;
  const auto tp = t.add_scalar("p", "Pa", role_reorder);
  t.add_scalar("scratch", "1", role_none);
  for (int k = 0; k < 5; ++k) t.push_back(vec_of<2, double>(k), vec_of<2, double>(-k));
  for (Index i = 0; i < 5; ++i) t[tp][i] = 10.0 * double(i);
  t.save_columns(role_reorder, first);
  t.reorder(perm);
  t[tp][0] = -1;
  t.restore_columns(role_reorder, first);
  for (Index i = 0; i < 5; ++i) {
    CHECK(t.id()[i] == i);
    CHECK(t[tp][i] == 10.0 * double(i));
    CHECK(t.x()[i] == (vec_of<2, double>(double(i))));
  }
  std::vector<Set::Column> wrong(2, Set::Column(std::in_place_index<0>));
  bool threw = false;
  try {
    t.restore_columns(role_reorder, wrong);
  } catch (const std::invalid_argument&) {
    threw = true;
  }
  CHECK(threw);
}
