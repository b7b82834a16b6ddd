#pragma once
/// A minimal test harness (CTest runs the executables; no GoogleTest by design).
/// TEST_CASE(name) { CHECK(...); CHECK_NEAR(a, b, tol); CHECK_THROWS(expr, Type); SKIP(why); }
/// Each test executable links unisph_test_support, whose main runs every case (or the ones
/// named on the command line) and prints "N passed, N failed, N skipped"; `--list` prints the
/// case names, one per line, which CMake reads at build time to register one CTest test per
/// case (unisph_discover_cases in cmake/UnisphTesting.cmake).
/// Exit code: 1 if a case failed, else skip_return_code (77, CTest's SKIP_RETURN_CODE of every
/// registered case) if a case was skipped, else 0. A case that cannot check what it is for on
/// this machine (no AVX-512, no OpenMP) calls SKIP: CTest reports it "Skipped", never "Passed".
#include <cmath>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

namespace unisph::test {

/// The exit code of a run in which a case skipped and none failed (CTest's SKIP_RETURN_CODE).
inline constexpr int skip_return_code = 77;

/// Thrown by SKIP(why): the case stops and counts as skipped (unless it already failed).
struct Skipped {
  std::string why;
};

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

#define SKIP(why)                                                                              \
  do {                                                                                         \
    std::ostringstream unisph_os_;                                                             \
    unisph_os_ << why;                                                                         \
    throw ::unisph::test::Skipped{unisph_os_.str()};                                           \
  } while (0)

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
