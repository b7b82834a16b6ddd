#pragma once
/// The log sink: the only way the library reports anything. The caller decides where it goes.
#include <functional>
#include <string_view>

namespace unisph {

enum class LogLevel { debug, info, warning, error };

/// A callable taking (level, message). An empty sink discards everything.
using LogSink = std::function<void(LogLevel, std::string_view)>;

inline const char* to_string(LogLevel l) {
  switch (l) {
    case LogLevel::debug: return "debug";
    case LogLevel::info: return "info";
    case LogLevel::warning: return "warning";
    case LogLevel::error: return "error";
  }
  return "?";
}

}  // namespace unisph
