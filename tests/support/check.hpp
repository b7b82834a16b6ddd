#pragma once
/// A minimal test harness (CTest runs the executables; no GoogleTest by design).
/// TEST_CASE(name) { CHECK(...); CHECK_NEAR(a, b, tol); CHECK_THROWS(expr, Type); }
/// Each test executable links unisph_test_support, whose main runs every case (or the ones
/// named on the command line) and prints "N passed, N failed".
#include <cmath>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

namespace unisph::test {

struct Case {
  const char* name;
  std::function<void()> fn;
};
std::vector<Case>& registry();
void report_failure(const char* file, int line, const std::string& msg);

struct Registrar {
  Registrar(const char* name, std::function<void()> fn) { registry().push_back({name, std::move(fn)}); }
};

}  // namespace unisph::test

#define UNISPH_TEST_CAT2(a, b) a##b
#define UNISPH_TEST_CAT(a, b) UNISPH_TEST_CAT2(a, b)
#define TEST_CASE(name)                                                                        \
  static void UNISPH_TEST_CAT(unisph_test_fn_, __LINE__)();                                    \
  static ::unisph::test::Registrar UNISPH_TEST_CAT(unisph_test_reg_, __LINE__)(               \
      name, &UNISPH_TEST_CAT(unisph_test_fn_, __LINE__));                                      \
  static void UNISPH_TEST_CAT(unisph_test_fn_, __LINE__)()

#define CHECK(cond)                                                                            \
  do {                                                                                         \
    if (!(cond)) ::unisph::test::report_failure(__FILE__, __LINE__, "CHECK(" #cond ") failed"); \
  } while (0)

#define CHECK_MSG(cond, msg)                                                                   \
  do {                                                                                         \
    if (!(cond)) {                                                                             \
      std::ostringstream unisph_os_;                                                           \
      unisph_os_ << "CHECK(" #cond ") failed: " << msg;                                        \
      ::unisph::test::report_failure(__FILE__, __LINE__, unisph_os_.str());                    \
    }                                                                                          \
  } while (0)

#define CHECK_NEAR(a, b, tol)                                                                  \
  do {                                                                                         \
    const double unisph_a_ = static_cast<double>(a), unisph_b_ = static_cast<double>(b);       \
    const double unisph_t_ = static_cast<double>(tol);                                         \
    if (!(std::abs(unisph_a_ - unisph_b_) <= unisph_t_)) {                                     \
      std::ostringstream unisph_os_;                                                           \
      unisph_os_.precision(10);                                                                \
      unisph_os_ << "CHECK_NEAR(" #a ", " #b ", " #tol "): " << unisph_a_ << " vs " << unisph_b_ \
                 << " (diff " << std::abs(unisph_a_ - unisph_b_) << " > " << unisph_t_ << ")"; \
      ::unisph::test::report_failure(__FILE__, __LINE__, unisph_os_.str());                    \
    }                                                                                          \
  } while (0)

#define CHECK_THROWS(expr, Type)                                                               \
  do {                                                                                         \
    bool unisph_thrown_ = false;                                                               \
    try {                                                                                      \
      (void)(expr);                                                                            \
    } catch (const Type&) {                                                                    \
      unisph_thrown_ = true;                                                                   \
    } catch (...) {                                                                            \
    }                                                                                          \
    if (!unisph_thrown_)                                                                       \
      ::unisph::test::report_failure(__FILE__, __LINE__, "CHECK_THROWS(" #expr ", " #Type ") did not throw " #Type); \
  } while (0)
