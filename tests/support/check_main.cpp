#include <cstdio>
#include <cstring>
#include <exception>

#include "check.hpp"

namespace unisph::test {

std::vector<Case>& registry() {
  static std::vector<Case> cases;
  return cases;
}

namespace {
int g_failures = 0;
}

void report_failure(const char* file, int line, const std::string& msg) {
  ++g_failures;
  std::fprintf(stderr, "%s:%d: %s\n", file, line, msg.c_str());
}

}  // namespace unisph::test

int main(int argc, char** argv) {
  using namespace unisph::test;
  if (argc == 2 && std::strcmp(argv[1], "--list") == 0) {
    for (const auto& c : registry()) std::printf("%s\n", c.name);
    return 0;
  }
  int passed = 0, failed = 0, skipped = 0, run = 0;
  for (const auto& c : registry()) {
    bool selected = argc < 2;
    for (int a = 1; a < argc; ++a) selected = selected || std::strcmp(argv[a], c.name) == 0;
    if (!selected) continue;
    ++run;
    const int before = g_failures;
    std::string skip_reason;
    bool skip = false;
    try {
      c.fn();
    } catch (const Skipped& s) {
      skip = true;
      skip_reason = s.why;
    } catch (const std::exception& e) {
      report_failure(c.name, 0, std::string("unexpected exception: ") + e.what());
    } catch (...) {
      report_failure(c.name, 0, "unexpected non-standard exception");
    }
    const bool ok = g_failures == before;
    if (ok && skip) {
      std::printf("[skip] %s: %s\n", c.name, skip_reason.c_str());
      ++skipped;
    } else {
      std::printf("[%s] %s\n", ok ? "pass" : "FAIL", c.name);
      (ok ? passed : failed) += 1;
    }
  }
  std::printf("%d passed, %d failed, %d skipped\n", passed, failed, skipped);
  if (run == 0) {
    std::fprintf(stderr, "no test case matched\n");
    return 1;
  }
  if (failed > 0) return 1;
  return skipped > 0 ? skip_return_code : 0;
}
